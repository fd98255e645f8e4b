"""The moving rock window against a fixed specimen (issue 16 item 3), as replicates:
    python benchmarks/window_equivalence.py [--replicates N] [RUNS] > benchmarks/window-equivalence.md
cuts the test rock 35 mm long in depth mode at 2 mm, N seeds each (default 4, 2 at a time, 1 rank
each), once on a fixed 35 mm specimen and once through a window of 5 tiles of 5 mm (the tests'
small cut, tests/scenes/test_cutting.py and test_window_cut.py), and writes each time-averaged
metric's pooled mean with its between-replicate 95 % interval (Student t), the difference and
whether it is beyond the combined interval. A depth-mode cut sets its DOC, so the comparison is of
the forces and the specific energy; a seed is a different packing in the two (one specimen against
periodic tiles), so equivalence is of distributions, not of cut for cut."""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))  # the tests' cut definitions
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from demo_vs_reference import comparison  # noqa: E402
from tests.scenes.test_cutting import SMALL_CUT  # noqa: E402
from tests.scenes.test_window_cut import WINDOW  # noqa: E402
from dempipe.study import written_by

DEPTH = ["cutter.control=depth", "cutter.depth=2e-3"]
LENGTH = 0.035  # the window's cut_length (tests/scenes/test_window_cut.py)
WHOLE = SMALL_CUT + DEPTH + [f"rock.width={LENGTH}"]
WINDOWED = SMALL_CUT + DEPTH + WINDOW
METRICS = [("mse_x_Pa", "MSE_x", 1e-6, "MPa"), ("mean_fx_N_per_m", "mean Fx", 1e-3, "kN/m"),
           ("mean_fy_N_per_m", "mean Fy", 1e-3, "kN/m"), ("mean_doc_m", "DOC (set)", 1e3, "mm")]


def replicates(runs: pathlib.Path, overrides: list[str], n: int) -> dict:
    from dempipe.replicates import run_replicates
    from dempipe.scenes import RunOptions

    folder = run_replicates("cutting-demo", overrides, n=n, jobs=2, options=RunOptions(runs_dir=runs)).path
    return json.loads((folder / "summary.json").read_text())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--replicates", type=int, default=4)
    ap.add_argument("runs", nargs="?", type=pathlib.Path)
    args = ap.parse_args()
    runs = args.runs or pathlib.Path(tempfile.mkdtemp(prefix="dempipe-window-"))
    windowed, whole = replicates(runs, WINDOWED, args.replicates), replicates(runs, WHOLE, args.replicates)
    failed = "".join(f"\n{name} replicate {f['replicate']} (rock.seed = {f['seed']}) failed: "
                     f"{' '.join(str(f['reason']).split())[:200]}"
                     for name, s in (("windowed", windowed), ("whole", whole)) for f in s["failed"])
    command = " ".join(["python benchmarks/window_equivalence.py"] + sys.argv[1:])
    sys.stdout.write(
        written_by(command, ", 1 rank a replicate, 2 at a time") + f": the test rock cut "
        f"{1e3 * LENGTH:.0f} mm in depth mode at 2 mm through the moving window ({windowed['replicates_done']} of "
        f"{windowed['replicates']} replicates done) and on a fixed specimen ({whole['replicates_done']} of "
        f"{whole['replicates']}), each pooled over the replicates that finished (Student t, 95 %).\n\n"
        + "\n".join(comparison(windowed, whole, ("windowed", "whole"), METRICS)) + "\n" + failed + "\n")


if __name__ == "__main__":
    main()
