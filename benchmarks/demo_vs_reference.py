"""The demo against its measurement-grade reference (issue 14 item 6), both as replicates:

    python benchmarks/demo_vs_reference.py [RUNS] > benchmarks/demo-vs-reference.md

runs the replicates of `dempipe run cutting-demo --replicates 10 --jobs 2` and `dempipe run cutting-reference
--replicates 4 --jobs 2` into RUNS (default: a scratch folder; done replicates are reused) and
writes, per time-averaged metric, each one's pooled mean with its between-replicate 95 % interval
(Student t) and the replicates it stands on, the demo's difference from the reference, whether
that difference is beyond the combined interval (sqrt(ci_demo^2 + ci_ref^2)) and whether it is
within the issue's 15 %; then each reference replicate's depth of cut in minimum diameters and
its steady length (the grade's two conditions: >= 10 and >= 50 mm). The reference cuts in depth
mode at the demo's depth of cut (its scenario file says why): its DOC is the set depth, and its
mean Fy is the WOB that depth takes on the finer rock."""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import tempfile

import pandas as pd
from dempipe.study import written_by

DEMO, REFERENCE = ("cutting-demo", 10), ("cutting-reference", 4)
METRICS = [("mse_x_Pa", "MSE_x", 1e-6, "MPa"), ("mse_total_Pa", "MSE_total", 1e-6, "MPa"),
           ("mse_total_work_Pa", "MSE_total (work)", 1e-6, "MPa"), ("mean_doc_m", "DOC", 1e3, "mm"),
           ("mean_fx_N_per_m", "mean Fx", 1e-3, "kN/m"), ("mean_fy_N_per_m", "mean Fy", 1e-3, "kN/m"),
           ("mrr_m2_per_s", "MRR", 1e6, "mm^2/s")]
# not ROP: Appendix C's 2D ROP is the window's mean DOC over the window's duration, so it falls as
# the window grows, and the reference's windows are 2-3 times the demo's
TARGET = 0.15  # the issue's: the demo within 15 % of the reference


def replicates(runs: pathlib.Path, scenario: str, n: int) -> pathlib.Path:
    """The summary folder of `dempipe run SCENARIO --replicates N --jobs 2 --runs-dir RUNS`."""
    from dempipe.replicates import run_replicates
    from dempipe.scenes import RunOptions

    return run_replicates(scenario, n=n, jobs=2, options=RunOptions(runs_dir=runs)).path


def fmt(m: dict, scale: float) -> str:
    half = m.get("ci95")
    half = "-" if half is None or not math.isfinite(half) else f"{abs(half * scale):.3g}"
    return f"{m['mean'] * scale:.4g} ± {half} ({m['n']})"


def comparison(d: dict, r: dict, names: tuple[str, str] = ("demo", "reference"), metrics=METRICS,
               target: float = TARGET) -> list[str]:
    """Markdown rows: each metric's pooled mean +- 95 % of two replicate summaries (summary.json),
    their difference, whether it is beyond the combined interval sqrt(ci_a^2 + ci_b^2) (two
    independent estimates) and whether it is within `target` of the second."""
    a, b = names
    rows = [f"| metric | {a}: mean ± 95 % (replicates) | {b}: mean ± 95 % (replicates) | {a} - {b} "
            f"| beyond the combined CI | within {100 * target:.0f} % |", "|---|---|---|---|---|---|"]
    for key, label, scale, unit in metrics:
        if key not in d["metrics"] or key not in r["metrics"]:
            continue
        dm, rm = d["metrics"][key], r["metrics"][key]
        diff = dm["mean"] - rm["mean"]
        halves = [m.get("ci95") for m in (dm, rm)]
        combined = math.sqrt(sum(h * h for h in halves)) if all(h is not None and math.isfinite(h) for h in halves) else math.nan
        beyond = "-" if not math.isfinite(combined) else ("yes" if abs(diff) > combined else "no")
        rel = diff / rm["mean"] if rm["mean"] else math.nan
        rows.append(f"| {label} ({unit}) | {fmt(dm, scale)} | {fmt(rm, scale)} | {diff * scale:+.3g} ({100 * rel:+.0f} %) "
                    f"| {beyond} | {'yes' if abs(rel) <= target else 'no'} |")
    return rows


def render(demo: pathlib.Path, ref: pathlib.Path) -> str:
    d, r = (json.loads((p / "summary.json").read_text()) for p in (demo, ref))
    rows = comparison(d, r)
    table = pd.read_csv(ref / "replicates.csv")
    scen = json.loads((ref / "study.json").read_text())
    from dempipe.runs import resolve
    from dempipe.study import rocks_line

    d_min = resolve(scen["scenario"], scen.get("set", [])).scenario.rock.min_diameter
    grade = ["| reference replicate (rock.seed) | state | DOC / minimum diameter | steady window (mm) |", "|---|---|---|---|"]
    for _, row in table.iterrows():
        if row["state"] == "done":
            grade.append(f"| {row['seed']} | done | {row['mean_doc_m'] / d_min:.1f} | "
                         f"{1e3 * row['x_start_m']:.1f}-{1e3 * row['x_end_m']:.1f} ({1e3 * (row['x_end_m'] - row['x_start_m']):.0f}) |")
        else:
            grade.append(f"| {row['seed']} | {row['state']}: {' '.join(str(row.get('reason', '')).split())[:160]} | | |")
    failed = lambda s, name: "".join(f"\n{name} replicate {f['replicate']} (rock.seed = {f['seed']}) failed: "
                                    f"{' '.join(str(f['reason']).split())[:200]}" for f in s["failed"])
    head = (written_by("python benchmarks/demo_vs_reference.py", ", 1 rank a replicate, 2 at a time") + f": `cutting-demo` ({d['replicates_done']} of "
            f"{d['replicates']} replicates done) against `cutting-reference` ({r['replicates_done']} of "
            f"{r['replicates']}), each pooled over the replicates that finished (Student t, 95 %). "
            f"{rocks_line([demo, ref])}".rstrip() + "\n")
    return (head + "\n" + "\n".join(rows) + "\n" + failed(d, "demo") + failed(r, "reference") + "\n\n"
            + "The reference's grade (issue 14: DOC >= 10 minimum diameters, >= 50 mm of steady cut):\n\n"
            + "\n".join(grade) + "\n")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="?", type=pathlib.Path, metavar="RUNS_DIR",
                        help="where the replicates go (default: a new temporary folder)")
    runs = parser.parse_args().runs or pathlib.Path(tempfile.mkdtemp(prefix="dempipe-ref-"))
    demo = replicates(runs, *DEMO)
    ref = replicates(runs, *REFERENCE)
    sys.stdout.write(render(demo, ref))
