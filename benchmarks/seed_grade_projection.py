"""What the seed's chapter 4 design costs at the seed's own grade (issue 17 item 5), projected from
a rate measured here:

    python benchmarks/seed_grade_projection.py RUN_FOLDER [RUN_FOLDER ...] > benchmarks/seed-grade-projection.md

RUN_FOLDER: finished cutting runs on the parallel bond (e.g. the `cutting-reference` replicates of
benchmarks/demo_vs_reference.py), 1 MPI rank each. Their rate, atom-steps per second of LAMMPS
time (`engine_done.json`: steps, wall; disks: the mean of the specimen's and the end's), is
applied to `cutting-ch4`'s deck as dempipe renders it (its steps counted by
`dempipe.render.deck_steps`, its disks by `dempipe.components.rock.Rock.disk_count`, no run).

The model, and what it assumes:
* one cut costs steps x disks / rate on one core (the rate per atom-step is taken as independent of
  the specimen's size: the plugin's own benchmark, benchmarks/RESULTS.md, measured 7.5e6 atom-steps
  per CPU s at 30,276 disks against the few thousand here, so the projection errs long, not short);
* the design's 27 points x R replicates are independent 1-rank runs, as many at a time as there
  are cores (`--jobs`, or Parsl's workers): the time is the number of rounds x one cut's (the
  slow speed's points, vx 0.5 m/s, take twice the steps of vx 1 m/s: rounds are counted on the
  design's own step counts, longest first);
* with the moving window (issue 16: `window.enabled`), a cut holds only the window's disks, here
  a window of W_MM mm of the 250 mm rock, so its cost scales by W_MM / 250 (the advances' own cost
  is not counted: docs/moving-window.md measured it only roughly).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

from dempipe.study import rocks_line, written_by

CORES = {"one core": 1, "a 32-core node": 32, "4 nodes of 32 cores (Parsl)": 128}
REPLICATES = (1, 3)
WINDOW_MM = 60.0  # a window of 5 tiles of 12 mm: the front layer, the chip's reach and the cutter's


def measured_rate(folders: list[pathlib.Path]) -> tuple[float, list[str]]:
    rates, rows = [], []
    for f in folders:
        done = json.loads((f / "engine_done.json").read_text())
        metrics = json.loads((f / "metrics.json").read_text())
        if done.get("ranks", 1) != 1:
            sys.exit(f"{f}: ran on {done['ranks']} ranks; the model needs 1-rank runs")
        disks = 0.5 * (metrics["specimen_disks"] + done["atoms"])
        rate = done["steps"] * disks / done["wall_s"]
        rates.append(rate)
        rows.append(f"| {f.name} | {done['steps']:,} | {disks:,.0f} | {done['wall_s']:.0f} | {rate:.3g} |")
    return sum(rates) / len(rates), rows


def ch4_points() -> tuple[list[dict], int]:
    from dempipe.render import deck_steps
    from dempipe.runs import resolve
    from dempipe.sweep import load

    design = load("chapter4-doe")
    base = resolve("cutting-ch4")
    disks = base.scenario.rock.disk_count()
    points = []
    for vx in sorted({p["vx_m_per_s"] for p in design.points}):
        res = resolve("cutting-ch4", [f"cutter.vx={vx!r}"])
        steps = max(deck_steps(d)[0] for d in res.prepared.decks.values())
        n = sum(1 for p in design.points if p["vx_m_per_s"] == vx)
        points.append({"vx": vx, "steps": steps, "count": n})
    return points, disks


def makespan(cut_s: list[float], cores: int) -> float:
    """Longest-first list scheduling of independent runs on `cores` workers."""
    workers = [0.0] * min(cores, len(cut_s))
    for t in sorted(cut_s, reverse=True):
        i = workers.index(min(workers))
        workers[i] += t
    return max(workers)


def human(s: float) -> str:
    return f"{s / 86400:.1f} days" if s >= 2 * 86400 else f"{s / 3600:.1f} h"


def main(folders: list[pathlib.Path]) -> str:
    rate, rate_rows = measured_rate(folders)
    points, disks = ch4_points()
    lines = [written_by(f"python benchmarks/seed_grade_projection.py {' '.join(str(f) for f in folders)}") + f". The model and its assumptions: the script's docstring. "
             f"{rocks_line(folders)}".rstrip(), "",
             "Measured rate (1 rank each):", "", "| run | steps | disks (mean) | LAMMPS wall (s) | atom-steps/s |",
             "|---|---|---|---|---|", *rate_rows, f"| mean | | | | {rate:.3g} |", "",
             f"`cutting-ch4` as rendered: {disks:,} disks; per cutter speed (the design's 27 points: 9 each):", "",
             "| vx (m/s) | steps | one cut, one core | one cut, window of {:.0f} mm |".format(WINDOW_MM), "|---|---|---|---|"]
    cuts = []
    for p in points:
        t = p["steps"] * disks / rate
        cuts += [t] * p["count"]
        lines.append(f"| {p['vx']:g} | {p['steps']:,} | {human(t)} | {human(t * WINDOW_MM / 250.0)} |")
    lines += ["", "The 27-point design (1-rank runs, as many at a time as cores):", "",
              "| replicates per point | runs | " + " | ".join(CORES) + " | " +
              " | ".join(f"{k}, windowed" for k in CORES) + " |", "|---|---|" + "---|" * (2 * len(CORES))]
    for r in REPLICATES:
        runs = cuts * r
        fixed = [human(makespan(runs, c)) for c in CORES.values()]
        windowed = [human(makespan([t * WINDOW_MM / 250.0 for t in runs], c)) for c in CORES.values()]
        lines.append(f"| {r} | {len(runs)} | " + " | ".join(fixed) + " | " + " | ".join(windowed) + " |")
    longest = max(cuts)
    lines += ["", f"No number of cores brings the design below its longest cut ({human(longest)} at vx "
              f"{min(p['vx'] for p in points):g} m/s, {human(longest * WINDOW_MM / 250.0)} windowed): below it only "
              "MPI ranks within a run help (LAMMPS's domain decomposition: the windowed cut's scaling, measured and "
              "projected, is benchmarks/window-scaling.md)."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", type=pathlib.Path, metavar="RUN_FOLDER")
    sys.stdout.write(main(parser.parse_args().folders))
