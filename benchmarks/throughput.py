"""Throughput of the cutting deck: atom-steps per second on 1 and 2 MPI ranks, three sizes.

Each size is the cutting-demo scene (depth mode, so every run does the same work) with a finer or
coarser minimum diameter; the specimen is generated first and not timed. Usage:
python benchmarks/throughput.py [MIN_DIAMETER ...]   (default 8e-4 6e-4 4.5e-4)
"""

from __future__ import annotations

import argparse
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

from dempipe import engine
from dempipe.runs import resolve, run_inputs, write_inputs
from dempipe.scenes import RunOptions

from dempipe.study import written_by
BASE = ["cutter.control=depth", "cutter.depth=2e-3", "rock.width=0.03", "rock.height=0.008"]


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("min_diameter", nargs="*", type=float, default=[8e-4, 6e-4, 4.5e-4], metavar="MIN_DIAMETER")
    sizes = parser.parse_args(argv).min_diameter
    work = Path(tempfile.mkdtemp(prefix="dempipe-throughput-"))
    rows = []
    for d in sizes:
        res = resolve("cutting-demo", BASE + [f"rock.min_diameter={d}"])
        run = run_inputs(res, RunOptions(runs_dir=work / "runs", cache_dir=work / "cache"))["specimen"]
        restart, spec = run.path / "specimen.restart", run.metrics
        for ranks in (1, 2):
            folder = work / f"d{d:g}-np{ranks}"
            write_inputs(folder, res)
            shutil.copy2(restart, folder / "specimen.restart")
            t0 = time.perf_counter()
            done = engine.run_deck(folder, "in.lammps", res.prepared.styles, ranks)
            wall = time.perf_counter() - t0
            disks = spec["disks"]
            rows.append((d, disks, ranks, done["steps"], wall, disks * done["steps"] / wall))
    print(written_by(f"python benchmarks/throughput.py {' '.join(argv)}".strip(),
                     f", {platform.machine()}, Python {platform.python_version()}"))
    print("| min diameter (mm) | disks | ranks | steps | wall (s) | atom-steps/s |")
    print("|---|---|---|---|---|---|")
    for d, n, r, s, w, rate in rows:
        print(f"| {d * 1e3:g} | {n} | {r} | {s} | {w:.1f} | {rate:.3g} |")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:])
