"""What the specimen cache saves: a specimen generated in a fresh cache, then the same specimen
loaded from it into another run folder, side by side in one go (the ratio, not the seconds, is
the claim: these machines are shared and noisy). This was a timing assertion in
tests/scenes/test_specimen.py (load < 0.35 x generation); the test now checks that the load runs
only the loading deck, and the time lives here.

Usage: python benchmarks/cache_load.py [REPEATS] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

from dempipe.runs import execute
from dempipe.scenes import RunOptions
from dempipe.study import written_by

SMALL = ["rock.width=0.02", "rock.height=0.01", "rock.min_diameter=0.0008"]


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("repeats", nargs="?", type=int, default=3)
    parser.add_argument("--set", action="extend", nargs="+", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    repeats, overrides = args.repeats, SMALL + args.set
    print(written_by(f"python benchmarks/cache_load.py {' '.join(argv)}".strip(),
                     f", {platform.machine()}, Python {platform.python_version()}"))
    print("| repeat | generate (s) | load (s) | ratio |\n|---|---|---|---|")
    for i in range(repeats):
        work = Path(tempfile.mkdtemp(prefix="dempipe-cache-load-"))
        opts = RunOptions(runs_dir=work / "runs-a", cache_dir=work / "cache")
        t0 = time.perf_counter()
        execute("specimen", overrides, opts)
        t1 = time.perf_counter()
        again = execute("specimen", overrides, RunOptions(runs_dir=work / "runs-b", cache_dir=work / "cache"))
        t2 = time.perf_counter()
        assert again.metrics["from_cache"]
        print(f"| {i} | {t1 - t0:.2f} | {t2 - t1:.2f} | {(t2 - t1) / (t1 - t0):.3f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
