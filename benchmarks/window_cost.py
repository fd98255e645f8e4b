"""A windowed cut's cost against its length (issue 16 item 4):
    python benchmarks/window_cost.py [RUNS] > benchmarks/window-cost.md
cuts the test rock through the moving window (5 tiles of 5 mm, tests/scenes/test_window_cut.py)
in depth mode at 1 mm for 50, 100 and 200 mm, one after the other on one rank, and writes per cut
the LAMMPS loop time, the atom-steps (each run's steps x atoms, from log.lammps), the peak memory
of a rank (the largest "Per MPI rank memory allocation") and the first two per mm of cut. The
window bounds the disks, so the cost per mm should not grow with the length (the issue: within
10 %) and the memory should stay flat."""
from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))  # the tests' cut definitions

from tests.scenes.test_cutting import SMALL_CUT, cut_folder  # noqa: E402
from tests.scenes.test_window_cut import WINDOW  # noqa: E402
from dempipe.study import written_by

LENGTHS = (0.05, 0.10, 0.20)  # m
DEPTH = ["cutter.control=depth", "cutter.depth=1e-3"]


def measure(runs: pathlib.Path, length: float) -> dict:
    from dempipe.io.fix_print import read_fix_print
    from dempipe.io.log import read_log

    over = [w for w in WINDOW if not w.startswith("window.cut_length")] + [f"window.cut_length={length}"]
    folder = cut_folder(runs / f"L{length:g}", None, *DEPTH, *over)  # the cut's metrics are not needed
    log = read_log(folder / "log.lammps")
    done = [r for r in log.runs if r.complete]
    x = read_fix_print(folder / "cutting_series.txt")["x"]
    return {"length_mm": 1e3 * length, "cut_mm": 1e3 * (x.iloc[-1] - x.iloc[0]),
            "loop_s": sum(r.loop_time_s for r in done), "atom_steps": sum(r.steps * r.atoms for r in done),
            "steps": sum(r.steps for r in done), "max_atoms": max(r.atoms for r in done),
            "memory_mb": max(r.memory_mb for r in done if r.memory_mb is not None), "runs": len(done)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="?", type=pathlib.Path, metavar="RUNS_DIR",
                        help="where the cuts go (default: a new temporary folder)")
    runs = parser.parse_args().runs or pathlib.Path(tempfile.mkdtemp(prefix="dempipe-wcost-"))
    rows = [measure(runs, L) for L in LENGTHS]
    ref = rows[0]
    lines = ["| cut length (mm) | cut (mm) | steps | disks at most | atom-steps | LAMMPS loop (s) | atom-steps / mm "
             "| loop s / mm | vs 50 mm (atom-steps / mm, s / mm) | peak memory a rank (MB) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        a, t = r["atom_steps"] / r["cut_mm"], r["loop_s"] / r["cut_mm"]
        a0, t0 = ref["atom_steps"] / ref["cut_mm"], ref["loop_s"] / ref["cut_mm"]
        lines.append(f"| {r['length_mm']:.0f} | {r['cut_mm']:.1f} | {r['steps']:,} | {r['max_atoms']} | {r['atom_steps']:.4g} "
                     f"| {r['loop_s']:.1f} | {a:.4g} | {t:.3g} | {100 * (a / a0 - 1):+.1f} %, {100 * (t / t0 - 1):+.1f} % "
                     f"| {r['memory_mb']:.2f} |")
    command = " ".join(["python benchmarks/window_cost.py"] + sys.argv[1:])
    sys.stdout.write(
        written_by(command, ", one cut at a time on 1 rank") + ": the test rock cut in depth "
        "mode at 1 mm through a window of 5 tiles of 5 mm, at three lengths.\n\n" + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
