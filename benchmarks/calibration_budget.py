"""What each shipped rock's calibration cost (issue 15, "Speed" and item 4), from the calibrations'
own summaries, not typed by hand:

    python benchmarks/calibration_budget.py [CALIBRATION_FOLDER ...]

Each folder given (a `dempipe calibrate` output folder) has its summary.json copied to
benchmarks/calibrations/<material>-<time>.json (and its iterations.csv, every test of the pass, to
<material>-<time>.trials.csv); then every summary there is tabulated, pass by pass
in time order, into benchmarks/calibration-budget.md. A pass "ships" when its kept
micro-parameters are those of the shipped material file; a rock's tests to the shipped file are
the passes up to and including the last one that ships, and the pass that wrote it is the first of
the last unbroken run of passes that ship (a later one ended where it began) (each later pass started from the file the
one before wrote, as the material files' comments tell)."""
from __future__ import annotations

import datetime
import json
import math
import os
import platform
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STORE = ROOT / "benchmarks" / "calibrations"
TABLE = ROOT / "benchmarks" / "calibration-budget.md"


def collect(folders: list[Path]) -> None:
    STORE.mkdir(exist_ok=True)
    for folder in folders:
        summary = json.loads((folder / "summary.json").read_text())
        stamp = folder.name.rsplit("-", 1)[-1]
        shutil.copyfile(folder / "summary.json", STORE / f"{summary['material']}-{stamp}.json")
        if (folder / "iterations.csv").exists():  # the pass's tests, as it printed them
            shutil.copyfile(folder / "iterations.csv", STORE / f"{summary['material']}-{stamp}.trials.csv")


def ships(summary: dict) -> bool:
    from dempipe.calibrate import Micro
    from dempipe.components.material import builtin_materials, load_material

    if summary["material"] not in builtin_materials():
        return False
    shipped = Micro.of(load_material(summary["material"])).__dict__
    return all(abs(shipped[k] - summary["micro"][k]) <= 1e-9 * abs(shipped[k]) for k in shipped)


def render() -> str:
    from dempipe.components.material import builtin_materials

    passes: dict[str, list] = {}
    for path in sorted(STORE.glob("*.json")):
        s = json.loads(path.read_text())
        passes.setdefault(s["material"], []).append((path.stem.rsplit("-", 1)[-1], s))
    lines = [f"Written by `python benchmarks/calibration_budget.py` on "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC ({platform.node() or 'vm'}, "
             f"{os.cpu_count()} cores) from the calibrations' own summaries (benchmarks/calibrations/*.json, each "
             f"the summary.json `dempipe calibrate` wrote). Tests: simulated tests run (a confined test counts one per "
             f"pressure, an averaged test one per specimen); reused tests cost none. Worst error: the kept re-test's, "
             f"over the targets the pass searched, in units of its tolerance (within: <= 1; '-': the pass kept no complete re-test).\n",
             "| rock | pass (UTC) | steps | specimens per test | tolerance | tests | reused | wall time (s) | worst error / tolerance | stopped | ships |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    totals = []
    for name in sorted(passes):
        rows = sorted(passes[name], key=lambda p: p[0])
        shipping = [i for i, (_, s) in enumerate(rows) if ships(s)]
        for stamp, s in rows:
            plan = s["plan"]
            worst = max((abs(r["error"]) / (plan["angle_tolerance_deg"] if r["property"] == "friction_angle" else plan["tolerance"])
                         for r in s["table"] if r.get("searched", True) and r["error"] is not None
                         and not (r["property"] == "tensile" and "T (given up" in s["stop"])), default=float("nan"))
            when = datetime.datetime.strptime(stamp, "%Y%m%dT%H%M%S").strftime("%Y-%m-%d %H:%M")
            lines.append(f"| `{name}` | {when} | {', '.join(plan['steps'])} | {plan.get('seeds', 1)} | "
                         f"{100 * plan['tolerance']:.0f} % | {s['tests']} | {s['tests_reused']} | {s['wall_time_s']:.0f} | "
                         f"{'-' if math.isnan(worst) else f'{worst:.2f}'} | {s['stop']} | {'yes' if ships(s) else 'no'} |")
        if shipping:
            # the pass that wrote the file: the first of the last unbroken run of passes that keep
            # its parameters (a later one that ends where it began is a re-run, counted in the total)
            first = shipping[-1]
            while first - 1 in shipping:
                first -= 1
            last = rows[first][1]
            upto = rows[: shipping[-1] + 1]
            totals.append((name, last["tests"], last["wall_time_s"], len(upto), sum(s["tests"] for _, s in upto)))
    lines += ["", "The pass that wrote the shipped file started from the file the pass before it wrote (or, for the "
              "first, the rock's earlier file; where the material file's comments say so, from micro-parameters set "
              "by hand from earlier passes' measurements); all passes: every pass listed above up to it, failed ones "
              "included.", "",
              "| rock | tests of the pass that wrote the shipped file | its wall time (s) | within the issue's 25 tests | passes listed up to it | their tests |",
              "|---|---|---|---|---|---|"]
    for name, tests, wall, n, all_tests in totals:
        lines.append(f"| `{name}` | {tests} | {wall:.0f} | {'yes' if tests <= 25 else '**no**'} | {n} | {all_tests} |")
    missing = sorted(set(builtin_materials()) - {t[0] for t in totals})
    if missing:
        lines.append(f"\nNo summary here ships: {', '.join(f'`{m}`' for m in missing)} (their files' comments tell how "
                     f"they were made).")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    collect([Path(a) for a in sys.argv[1:]])
    TABLE.write_text(render())
    print(f"wrote {TABLE}")
