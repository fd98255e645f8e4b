"""Overhead of dempipe's engine over the bare `lmp` of the wheel, on the same cutting deck.

Runs the rendered deck alternately through `dempipe.engine.run_deck` (the child worker
`dempipe run` uses) and through `lmp -in in.lammps`, several repeats, in one go, and prints the
ratio of wall times. Usage: python benchmarks/overhead.py [REPEATS] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from dempipe import engine
from dempipe.runs import resolve, run_inputs, write_inputs
from dempipe.scenes import RunOptions
from dempipe.study import written_by

SMALL = ["rock.width=0.025", "rock.height=0.006", "cutter.length=0.004", "damping_layer.thickness=0.002",
         "study.margin=0.004", "output.density_scale=100.0"]


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("repeats", nargs="?", type=int, default=3)
    parser.add_argument("--set", action="extend", nargs="+", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    repeats, overrides = args.repeats, SMALL + args.set
    res = resolve("cutting-demo", overrides)
    work = Path(tempfile.mkdtemp(prefix="dempipe-overhead-"))
    spec = run_inputs(res, RunOptions(runs_dir=work / "runs", cache_dir=work / "cache"))["specimen"]
    restart = spec.path / "specimen.restart"
    rows = []
    for i in range(repeats):
        for how in ("lmp", "dempipe"):
            folder = work / f"{how}-{i}"
            write_inputs(folder, res)
            shutil.copy2(restart, folder / "specimen.restart")
            t0 = time.perf_counter()
            if how == "lmp":
                subprocess.run([str(engine.lmp_binary()), "-in", "in.lammps", "-log", "log.lammps", "-screen", "none"],
                               cwd=folder, check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
            else:
                engine.run_deck(folder, "in.lammps", res.prepared.styles)
            rows.append((how, i, time.perf_counter() - t0))
    lmp_t = [t for h, _, t in rows if h == "lmp"]
    dp_t = [t for h, _, t in rows if h == "dempipe"]
    print(written_by(f"python benchmarks/overhead.py {' '.join(argv)}".strip(),
                     f", {platform.machine()}, Python {platform.python_version()}"))
    print(f"deck: cutting-demo with {' '.join(overrides)}; {res.prepared.extra['context']['steps']} steps")
    print("| repeat | lmp (s) | dempipe (s) | ratio |")
    print("|---|---|---|---|")
    for i in range(repeats):
        print(f"| {i} | {lmp_t[i]:.2f} | {dp_t[i]:.2f} | {dp_t[i] / lmp_t[i]:.3f} |")
    print(f"| all | {sum(lmp_t):.2f} | {sum(dp_t):.2f} | {sum(dp_t) / sum(lmp_t):.3f} |")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:])
