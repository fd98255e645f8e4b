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

import argparse
import datetime
import json
import math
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


def trials_of(stamp_path: Path, summary: dict) -> int | None:
    """The trials a pass ran (tests of one kind at one point of micro-parameters, each on its plan's
    specimens): its summary's count; for a pass from before the summaries kept one, its tests where
    each was a trial (one specimen, no confined test), else the rows of its iterations.csv at which
    its test count rose (a reused trial costs none); None without any of these."""
    import csv

    if "trials" in summary:
        return summary["trials"]
    plan = summary["plan"]
    if plan.get("seeds", 1) == 1 and "friction" not in plan["steps"]:
        return summary["tests"]  # one specimen, no confined test: a test a trial
    table = stamp_path.with_suffix(".trials.csv")
    if not table.exists():
        return None
    counts = [int(float(r["tests_so_far"])) for r in csv.DictReader(table.open())]
    return sum(b > a for a, b in zip([0, *counts], counts))


def render() -> str:
    from dempipe.components.material import builtin_materials
    from dempipe.study import written_by  # after __main__ puts the checkout first on sys.path

    passes: dict[str, list] = {}
    for path in sorted(STORE.glob("*.json")):
        s = json.loads(path.read_text())
        s["trials"] = trials_of(path, s)
        passes.setdefault(s["material"], []).append((path.stem.rsplit("-", 1)[-1], s))
    lines = [written_by("python benchmarks/calibration_budget.py") + " from the calibrations' own summaries (benchmarks/calibrations/*.json, each "
             "the summary.json `dempipe calibrate` wrote). Tests: simulated tests run (a confined test counts one per "
             "pressure, an averaged test one per specimen); reused tests cost none. Worst error: the kept re-test's, "
             "over the targets the pass searched, in units of its tolerance (within: <= 1; '-': the pass kept no complete re-test). "
             "Trials: the tests of one kind (UCS, strong-bond UCS, tension, a confined set) at one point of micro-parameters "
             "the pass ran, each on its specimens ('-': a pass from before the calibrations kept their trials).\n",
             "| rock | pass (UTC) | steps | specimens per trial | tolerance | tests | trials | reused | wall time (s) | worst error / tolerance | stopped | ships |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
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
                         f"{100 * plan['tolerance']:.0f} % | {s['tests']} | {'-' if s['trials'] is None else s['trials']} | {s['tests_reused']} | {s['wall_time_s']:.0f} | "
                         f"{'-' if math.isnan(worst) else f'{worst:.2f}'} | {s['stop']} | {'yes' if ships(s) else 'no'} |")
        if shipping:
            # the pass that wrote the file: the first of the last unbroken run of passes that keep
            # its parameters (a later one that ends where it began is a re-run, counted in the total)
            first = shipping[-1]
            while first - 1 in shipping:
                first -= 1
            last = rows[first][1]
            upto = rows[: shipping[-1] + 1]
            totals.append((name, last["tests"], last["trials"], last["plan"].get("seeds", 1), last["wall_time_s"],
                           len(upto), sum(s["tests"] for _, s in upto)))
    floors = resolving_floor()
    lines += ["", "The pass that wrote the shipped file started from the file the pass before it wrote (or, for the "
              "first, the rock's earlier file; where the material file's comments say so, from micro-parameters set "
              "by hand from earlier passes' measurements); all passes: every pass listed above up to it, failed ones "
              "included. The floor: the fewest tests one complete re-test needs for the 95 % interval of each "
              "property held to its target to be within the 5 % tolerance (`specimens_for` in "
              "benchmarks/materials_population.py, from one specimen's seed-to-seed sd on seeds 1-10 of the shipped "
              "file, benchmarks/materials-population.json), summed over the re-test's kinds of test (a flat-joint "
              "rock's E and nu are a strong-bond test of their own); the property that sets each kind's count is "
              "named. A calibration that shows its targets met to 5 % on the rock, not on its own few specimens, "
              "costs at least this, before any search. Its trials: the issue counts an averaged test as one where "
              "averaging is measured to be cheaper overall (its item 4); a trial on one specimen resolves no target to "
              "5 % (the floor), nor does one twice as large per second (benchmarks/materials-population.md, its last "
              "table).", "",
              "| rock | tests of the pass that wrote the shipped file | within the issue's 25 tests | its trials (specimens each) | within 25 trials | its wall time (s) | passes listed up to it | their tests | floor: tests to resolve the targets to 5 % |",
              "|---|---|---|---|---|---|---|---|---|"]
    for name, tests, trials, seeds, wall, n, all_tests in totals:
        lines.append(f"| `{name}` | {tests} | {'yes' if tests <= 25 else '**no**'} | "
                     f"{'-' if trials is None else f'{trials} ({seeds})'} | "
                     f"{'-' if trials is None else ('yes' if trials <= 25 else '**no**')} | {wall:.0f} | {n} | {all_tests} | "
                     f"{floors.get(name, '-')} |")
    missing = sorted(set(builtin_materials()) - {t[0] for t in totals})
    if missing:
        lines.append(f"\nNo summary here ships: {', '.join(f'`{m}`' for m in missing)} (their files' comments tell how "
                     f"they were made).")
    return "\n".join(lines) + "\n"


def resolving_floor() -> dict[str, str]:
    """{rock: 'N (case: property n, ...)'} for every rock with rows of its shipped file in the
    population data (`floor_of`)."""
    from benchmarks.materials_population import DATA, load_data
    from tests.materials.test_builtin_materials import held_metrics, material_digest

    rows = load_data(DATA)["rows"]
    out = {}
    for name in sorted({r["rock"] for r in rows}):
        need = floor_of(rows, name, held_metrics(name), material_digest(name))
        if need:
            out[name] = f"{sum(n for n, _ in need.values())} (" + ", ".join(
                f"{case}: {prop} {n}" for case, (n, prop) in sorted(need.items())) + ")"
    return out


def floor_of(rows: list[dict], name: str, held: dict, digest: str, seeds: range = range(1, 11)) -> dict:
    """{case: (specimens, property)}: for each kind of re-test, the specimens its mean needs for the
    95 % interval of every property held to its target to be within the tolerance, and the property
    that needs the most; from the population rows of that rock file (sha256 `digest`) on `seeds`;
    none where a target held to lacks three rows."""
    import statistics

    from benchmarks.materials_population import PROPERTIES, TOLERANCE, seed_values, specimens_for

    need: dict = {}
    for prop, (case, metric, how) in held.items():
        if how != "target" or prop not in PROPERTIES:
            continue
        v = seed_values(rows, name, case, metric, seeds, digest=digest)
        if len(v) < 3:
            return {}  # a target without the rows to measure its scatter: no floor, rather than a low one
        n = specimens_for(statistics.stdev(v), statistics.fmean(v), TOLERANCE)
        if n > need.get(case, (0, ""))[0]:
            need[case] = (n, prop)
    return need


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("calibrations", nargs="*", type=Path, metavar="CALIBRATION_FOLDER",
                        help="calibration folders whose summary.json to add to benchmarks/calibrations/")
    collect(parser.parse_args().calibrations)
    TABLE.write_text(render())
    print(f"wrote {TABLE}")
