"""The seed-to-seed scatter of every shipped rock's re-tests at the re-tests' size (issue 15 item 3),
written to tests/data/materials-scatter.json for tests/materials to take its tolerances from, and
benchmarks/materials-scatter.md (the table, with date, machine and command):

    python benchmarks/materials_scatter.py [--seeds 3] [--jobs 2] [NAME ...]   (default: every rock)

Per rock and seed (rock.seed = 1, 2, 3; the re-tests run seed 1, the scenes' default), the re-tests
of tests/materials (`retest_cases` there) at the scenes' defaults: the UCS test (UCS, E, nu); for a
flat-joint rock also the strong-bond UCS test its E and nu are calibrated and re-tested on (seed 6.2
steps 1-2); the tension test where the rock has a T target; the confined test at 0 and 2000 psi (the
calibration's friction step) where it has a friction-angle target. It also runs them all, as CI's
rotating subset does not. Each rock's entry records the sha256 of its
material file: the re-tests refuse an entry measured on another file. Naming rocks re-measures
those and keeps the others' entries. The runs go to a scratch folder (reused on a second call with
--work)."""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
JSON = ROOT / "tests" / "data" / "materials-scatter.json"
TABLE = ROOT / "benchmarks" / "materials-scatter.md"
METRICS = {"ucs": ["ucs_Pa", "young_fit_Pa", "poisson_fit"], "stiffness": ["young_fit_Pa", "poisson_fit"],
           "tension": ["tensile_strength_Pa"], "ccs": ["friction_angle_deg"]}


def measure(names: list[str], seeds: int, jobs: int, work: Path) -> dict:
    from dempipe.components.material import load_material
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions
    from tests.materials.test_builtin_materials import material_digest, retest_cases

    opts = RunOptions(runs_dir=work / "runs", cache_dir=work / "cache")
    tasks = [(name, case, scene, over, seed) for name in names for case, (scene, over) in retest_cases(name, work).items()
             for seed in range(1, seeds + 1)]
    # the longest first (confined, then the rotational rock's), so the last ones running are short
    order = {"ccs": 0, "ucs": 1, "stiffness": 2, "tension": 3}
    tasks.sort(key=lambda t: (order[t[1]], load_material(t[0]).bond.model != "rotational"))

    def one(task):
        name, case, scene, over, seed = task
        t0 = time.time()
        run = execute(scene, [*over, f"rock.seed={seed}"], opts)
        status = json.loads((run.path / "status.json").read_text())
        print(f"{name:18s} {case:9s} seed {seed}: " + ", ".join(f"{k} {run.metrics[k]:.4g}" for k in METRICS[case])
              + f"  ({time.time() - t0:.0f} s)", flush=True)
        return task, {k: run.metrics[k] for k in METRICS[case]}, status.get("wall_time_s")

    with ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(one, tasks))
    rocks: dict = {}
    for (name, case, _, _, seed), metrics, wall in sorted(results, key=lambda r: r[0][4]):
        entry = rocks.setdefault(name, {"material_sha256": material_digest(name),
                                        "bond_model": load_material(name).bond.model, "cases": {}})
        c = entry["cases"].setdefault(case, {"wall_time_s": [], **{k: {"values": []} for k in METRICS[case]}})
        c["wall_time_s"].append(wall)
        for k, v in metrics.items():
            c[k]["values"].append(v)
    for entry in rocks.values():
        for c in entry["cases"].values():
            for k, q in c.items():
                if k != "wall_time_s":
                    q["mean"] = statistics.fmean(q["values"])
                    q["sd"] = statistics.stdev(q["values"])
    return rocks


LABELS = {"ucs_Pa": ("UCS", 1e-6, "MPa"), "young_fit_Pa": ("E", 1e-9, "GPa"), "poisson_fit": ("nu", 1.0, ""),
          "tensile_strength_Pa": ("T", 1e-6, "MPa"), "friction_angle_deg": ("phi", 1.0, "deg")}


def render(data: dict) -> str:
    from dempipe.components.material import load_material

    lines = [f"Written by `python benchmarks/materials_scatter.py` (each rock's row names the call and date that measured it): each shipped rock's re-tests "
             f"(tests/materials) on rock.seed 1-{len(data['seeds'])} at the scenes' defaults, 10 mm x 20 mm, "
             f"0.5 mm minimum diameter. CV: the seeds' sample standard deviation over their mean (for the "
             f"friction angle, the standard deviation in degrees). 'strong bonds': the flat-joint rocks' "
             f"E and nu test (seed 6.2 steps 1-2). tests/data/materials-scatter.json holds the values.\n",
             "| rock | property | test | seed 1 | mean | scatter | target | mean vs target | wall time per test (s) |",
             "|---|---|---|---|---|---|---|---|---|"]
    footer = ["", "| rock | measured by | on | machine |", "|---|---|---|---|"]
    keys = {"ucs_Pa": "ucs", "young_fit_Pa": "young", "poisson_fit": "poisson", "tensile_strength_Pa": "tensile",
            "friction_angle_deg": "friction_angle"}
    for name, entry in data["rocks"].items():
        targets = load_material(name).targets
        footer.append(f"| `{name}` | `{entry['command']}` | {entry['date']} | {entry['machine']} |")
        for case, c in entry["cases"].items():
            wall = statistics.fmean(w for w in c["wall_time_s"] if w is not None)
            for k, q in c.items():
                if k == "wall_time_s" or (entry["cases"].get("stiffness") and case == "ucs" and k != "ucs_Pa"):
                    continue  # a flat-joint rock's E and nu are held on strong bonds
                label, s, unit = LABELS[k]
                target = getattr(targets, keys[k])
                if k == "friction_angle_deg":
                    spread = f"{q['sd']:.1f} deg"
                    versus = "-" if target is None else f"{q['mean'] - target:+.1f} deg"
                else:
                    spread = f"{100 * q['sd'] / abs(q['mean']):.1f} %"
                    versus = "-" if target is None else f"{100 * (q['mean'] / target - 1):+.1f} %"
                test = {"ucs": "UCS", "stiffness": "UCS, strong bonds", "tension": "tension",
                        "ccs": "confined, 0 and 2000 psi"}[case]
                lines.append(f"| `{name}` | {label} | {test} | {q['values'][0] * s:.4g} {unit} | {q['mean'] * s:.4g} {unit} "
                             f"| {spread} | {'-' if target is None else f'{target * s:.4g} {unit}'} | {versus} | {wall:.0f} |")
    return "\n".join(lines + footer) + "\n"


def main(argv: list[str]) -> None:
    from dempipe.components.material import builtin_materials

    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--work", type=Path, default=None)
    a = ap.parse_args(argv)
    names = a.names or sorted(builtin_materials())
    work = a.work or Path(tempfile.mkdtemp(prefix="dempipe-materials-scatter-"))
    rocks = measure(names, a.seeds, a.jobs, work)
    old = json.loads(JSON.read_text()) if JSON.exists() else {"rocks": {}}  # read late: another call may have written
    data = {"command": "python benchmarks/materials_scatter.py" + (" " + " ".join(argv) if argv else ""),
            "date": f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC",
            "machine": f"{platform.machine()}, {platform.node() or 'vm'}, {os.cpu_count()} cores, Python {platform.python_version()}",
            "seeds": list(range(1, a.seeds + 1))}
    for entry in rocks.values():  # each rock says when and how it was measured (a call may name a few)
        entry.update(command=data["command"], date=data["date"], machine=data["machine"])
    data["rocks"] = {n: (rocks.get(n) or old["rocks"][n]) for n in sorted(set(old["rocks"]) | set(rocks))}
    JSON.write_text(json.dumps(data, indent=1) + "\n")
    TABLE.write_text(render(data))
    print(f"wrote {JSON} and {TABLE}")


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main(sys.argv[1:])
