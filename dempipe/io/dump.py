"""Reader of LAMMPS text `dump custom` files: every frame, whatever its atom count (cleaning
deletes disks between frames), atoms sorted by id."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

import numpy as np
import pandas as pd


def iter_frames(path: str | Path) -> Iterator[tuple[int, pd.DataFrame]]:
    """(timestep, atoms) for each frame; atoms has the dump's columns, sorted by id."""
    path = Path(path)
    with open(path) as fh:
        line_no = 0
        while True:
            line = fh.readline()
            line_no += 1
            if not line:
                return
            if not line.startswith("ITEM: TIMESTEP"):
                raise ValueError(f"{path}, line {line_no}: expected 'ITEM: TIMESTEP', got {line.strip()!r}")
            step = int(fh.readline())
            fh.readline()  # ITEM: NUMBER OF ATOMS
            n = int(fh.readline())
            for _ in range(4):  # ITEM: BOX BOUNDS and its three lines
                fh.readline()
            cols = fh.readline().split()[2:]
            line_no += 8
            rows = [fh.readline() for _ in range(n)]
            line_no += n
            if n and not rows[-1].strip():
                raise ValueError(f"{path}, line {line_no}: frame at step {step} is truncated")
            data = np.loadtxt(rows, ndmin=2) if n else np.empty((0, len(cols)))
            frame = pd.DataFrame(data, columns=cols)
            for c in ("id", "type"):
                if c in frame:
                    frame[c] = frame[c].astype(np.int64)
            if "id" in frame:
                frame = frame.sort_values("id").reset_index(drop=True)
            yield step, frame


def read_dump(path: str | Path) -> list[tuple[int, pd.DataFrame]]:
    """All frames of a text dump."""
    return list(iter_frames(path))
