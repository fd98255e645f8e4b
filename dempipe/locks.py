"""File locks (the `filelock` package) that let several `dempipe` commands share a runs folder
and a specimen cache: one process owns a run folder or a cache entry while it runs or writes
it; the others wait, then find it done and reuse it. The lock is the kernel's (flock): a holder
that dies, kill -9 included, releases it, so no stale lock outlives a crash.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Optional

from filelock import FileLock, Timeout

from .errors import Interrupted


def lock_path(target: Path) -> Path:
    """The lock of a folder sits beside it (hidden): the folder itself may be moved aside."""
    return target.with_name(f".{target.name}.lock")


@contextmanager
def holding(target: Path, what: str, announce: bool = False,
            messages: Optional[list[str]] = None) -> Iterator[None]:
    """Own `target` (a run folder or a cache entry) for the block, waiting for its owner if needed.

    `what` names it in the messages; `announce` prints that we wait (stderr), `messages` gets
    how long we waited."""
    path = lock_path(Path(target))
    path.parent.mkdir(parents=True, exist_ok=True)
    # one instance per path in this process: a nested take of the same lock counts up, not deadlocks
    lock = FileLock(path, is_singleton=True)
    try:
        lock.acquire(timeout=0)
    except Timeout:
        if announce:
            print(f"waiting for another dempipe that is running {what} ...", file=sys.stderr, flush=True)
        t0 = time.time()
        try:
            lock.acquire()
        except KeyboardInterrupt:
            # Ctrl-C while waiting: nothing of ours started, the other command goes on
            raise Interrupted(f"interrupted by the user while waiting for another dempipe running {what}") from None
        if messages is not None:
            messages.append(f"waited {time.time() - t0:.1f} s for another dempipe that was running {what}")
    try:
        yield
    finally:
        lock.release()


@contextmanager
def holding_if_free(target: Path) -> Iterator[bool]:
    """Own `target` for the block if no one else does (True), without waiting (False): for a
    reader that would rather skip a folder another command is writing than wait for it."""
    lock = FileLock(lock_path(Path(target)), is_singleton=True)
    try:
        lock.acquire(timeout=0)
    except Timeout:
        yield False
        return
    try:
        yield True
    finally:
        lock.release()
