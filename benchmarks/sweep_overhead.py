"""What `dempipe study sweep` costs per point beyond the runs themselves, local against Parsl.

    python benchmarks/sweep_overhead.py [--points 8] [--out benchmarks/sweep-overhead.md]

A sweep of tiny specimens (5 mm x 5 mm, 0.6 mm disks of the test rock, ~3 s each) is run once for
real; then the same sweep again on each executor, every point reused from its done run folder, so
what is timed is the scheduling alone: handing a point to the executor, its run folder's lock,
status and metrics read back (and for Parsl: the app's serialisation, the point resolved again on
the worker, the result's way back). Parsl's start (its interchange and worker pool) and its
shutdown are timed apart: paid once per sweep, not per point.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from dempipe import sweep  # noqa: E402
from dempipe.scenes import RunOptions  # noqa: E402
from dempipe.study import written_by  # noqa: E402

ROCK = ROOT / "tests" / "data" / "test_rock.toml"


def study_text(points: int) -> str:
    ratios = [round(1.3 + 0.5 * i / max(points // 2 - 1, 1), 4) for i in range(points // 2)]
    return f'''scenario = "specimen"
set = ["rock.width=0.005", "rock.height=0.005", "rock.min_diameter=6e-4", 'material="{ROCK}"']
[factors.diameter_ratio]
field = "rock.diameter_ratio"
levels = {ratios}
[factors.stress_fraction]
field = "packing.isotropic_stress_fraction"
levels = [0.005, 0.01]
'''


def timed_pass(s, options, ex) -> dict:
    t0 = time.perf_counter()
    ex.start(Path(options.runs_dir))
    t1 = time.perf_counter()
    rows, ends = [], []

    def done(task, row):
        rows.append(row)
        ends.append(time.perf_counter())

    ex.run(s, options, done, lambda t: None)
    t2 = time.perf_counter()
    ex.close()
    t3 = time.perf_counter()
    assert all(r["state"] == "done" and r.get("reused") for r in rows), rows
    # the first result waits for the workers to come up (Parsl: the worker pool starting and
    # importing dempipe); the points after it are the steady per-point cost
    return {"start_s": t1 - t0, "first_s": ends[0] - t1, "run_s": t2 - t1, "close_s": t3 - t2,
            "per_point_s": (ends[-1] - ends[0]) / max(len(ends) - 1, 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", type=int, default=8)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "sweep-overhead.md")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="sweep-overhead-"))
    path = work / "overhead.toml"
    path.write_text(study_text(args.points))
    opts = RunOptions(runs_dir=work / "runs", cache_dir=work / "cache")
    t0 = time.perf_counter()
    first = sweep.run_sweep(str(path), opts, jobs=min(2, os.cpu_count() or 1))
    real = time.perf_counter() - t0
    s = sweep.load(str(path))
    child = RunOptions(runs_dir=first.path, cache_dir=(work / "cache").resolve())
    results = {"local (1 job)": timed_pass(s, child, sweep.LocalExecutor(1)),
               "local (2 jobs)": timed_pass(s, child, sweep.LocalExecutor(2))}
    try:
        import parsl  # noqa: F401
    except ImportError:
        pass
    else:
        results["parsl (examples/parsl-local.py)"] = timed_pass(
            s, child, sweep.ParslExecutor(ROOT / "examples" / "parsl-local.py"))
    lines = [written_by(f"python benchmarks/sweep_overhead.py --points {args.points}",
                        f", load {os.getloadavg()[0]:.1f}") + ".", "",
             f"{len(s.points)} tiny specimens run for real first: {real:.1f} s for the whole sweep "
             f"(2 at a time). Then every point again, reused from its done folder:", "",
             "| executor | start (s) | first point back (s) | all points (s) | per point after the first (s) "
             "| shutdown (s) |", "|---|---|---|---|---|---|"]
    for name, r in results.items():
        lines.append(f"| {name} | {r['start_s']:.2f} | {r['first_s']:.2f} | {r['run_s']:.2f} | "
                     f"{r['per_point_s']:.3f} | {r['close_s']:.2f} |")
    text = "\n".join(lines) + "\n"
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
