"""How far a rock's three-specimen calibration stands from its population (issue 15 item 4: a
noisy UCS at the specimen size?). Every shipped rock's re-tests (tests/materials' cases, at the
scenes' defaults) on rock.seed 1..N, each property it has a target for but the friction angle
(UCS, E, nu, T): the calibrations aim at the mean of seeds 1-3 (`dempipe calibrate --seeds 3`, the
same three packings every trial), the re-tests hold seeds 1-3; a user who runs other seeds draws
from the population, whose mean is estimated here from N specimens with its Student-t 95 %
confidence interval.

The table says, per rock and property: the target, the mean of seeds 1-3, the mean of seeds 1-N
with its CI, the seed-to-seed standard deviation, whether the target lies in the CI, and how many
specimens a mean needs for its 95 % CI to be +-5 % (the calibrations' tolerance) at that scatter.

`--larger ROCK` also runs ROCK's UCS test on a specimen twice as wide and tall (seeds 1..M,
`--larger-seeds`) and compares the two sizes by what resolves a mean for the same wall time: the
squared coefficient of variation of one specimen's UCS times its wall time (lower resolves more
per second). `--holdout ROCK` also re-tests ROCK on seeds N+1..2N: for a rock calibrated on seeds
1-N, the main table is in sample and this one is not (repeatable: every rock calibrated on 1-N).

    python benchmarks/materials_population.py [--work DIR] [--data FILE] [--seeds 10] [--jobs 2] \
        [--larger medium-fj --larger-seeds 6] [--holdout medium-fj ...] [ROCK ...] > benchmarks/materials-population.md

The runs go to DIR (reused when done). Each finished re-test's metrics are kept in FILE (default
benchmarks/materials-population.json, written after every run) with its rock file's sha256: a
later invocation re-runs only the rocks whose file changed (or re-tests it has not got), so a
recalibrated rock's rows are re-measured without re-running the other rocks, and an interrupted
invocation loses no finished run. The report is rendered from FILE's rows for the tasks asked."""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "benchmarks" / "materials-population.json"
TOLERANCE = 0.05  # the calibrations' tolerance on UCS, E, nu, T (benchmarks/calibration-budget.md: --tolerance 0.05)
# the properties measured (the friction angle's confined tests cost ~100 s a seed: left out), with
# their table label, unit scale and format
PROPERTIES = {"ucs": ("UCS (MPa)", 1e6, ".2f"), "young": ("E (GPa)", 1e9, ".2f"),
              "poisson": ("nu", 1.0, ".3f"), "tensile": ("T (MPa)", 1e6, ".3f")}


def t95(n: int) -> float:
    from scipy import stats

    return float(stats.t.ppf(0.975, n - 1))


def summary(values: list[float]) -> dict:
    """Mean, sample sd and the mean's Student-t 95 % half-width (analysis.steady.student_ci) of a
    list of one-specimen values."""
    from dempipe.analysis.steady import student_ci

    ci = student_ci(values)
    return {"n": ci.batches, "mean": ci.value, "sd": statistics.stdev(values), "half": ci.half_width}


def specimens_for(sd: float, mean: float, tolerance: float = TOLERANCE) -> int:
    """Fewest specimens n whose mean's 95 % CI half-width t(n-1) sd / sqrt(n) is within tolerance x mean."""
    n = 2
    while t95(n) * sd / n ** 0.5 > tolerance * mean:
        n += 1
        if n > 10_000:
            break
    return n


def load_data(path: Path) -> dict:
    """FILE's rows, {"rows": [...]}; an absent file has none."""
    return json.loads(path.read_text()) if path.exists() else {"rows": []}


def save_data(path: Path, data: dict) -> None:
    """Write FILE whole through a temporary file, so an interrupted write leaves the last one."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)


def current_rows(rows: list[dict], digest: dict[str, str]) -> list[dict]:
    """The rows still standing: a rock being measured whose file changed since its row ran is
    another rock, so its rows are dropped; rocks not being measured keep theirs."""
    return [r for r in rows if r["rock"] not in digest or r["material_sha256"] == digest[r["rock"]]]


def measure(work: Path, data_path: Path, names: list[str], seeds: int, larger: str | None, larger_seeds: int,
            holdout: list[str], jobs: int):
    """One row per (rock, case, scale, seed): the re-test's metrics and its wall time. The holdout
    rocks also run on seeds N+1..2N (a rock calibrated on seeds 1-N is checked out of sample). A
    task whose row FILE holds for the rock file as it is now is not run again."""
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions
    from tests.materials.test_builtin_materials import held_metrics, material_digest, retest_cases

    opts = RunOptions(runs_dir=work / "runs", cache_dir=work / "cache")
    rocks = list(dict.fromkeys([*names, *([larger] if larger else []), *holdout]))
    digest = {n: material_digest(n) for n in rocks}
    data = load_data(data_path)
    data["rows"] = current_rows(data["rows"], digest)
    kept = {(r["rock"], r["case"], r["seed"], r["scale"]): r for r in data["rows"]}
    lock = threading.Lock()
    # once per rock, before the pool: retest_cases writes a flat-joint rock's strong-bond file
    cases = {n: retest_cases(n, work) for n in rocks}
    machine = f"{platform.machine()}, {platform.node() or 'vm'}, {os.cpu_count()} cores"

    def one(task):
        name, case, seed, scale = task
        if task in kept:
            return kept[task]
        scene, over = cases[name][case]
        extra = [f"rock.width={0.01 * scale!r}", f"rock.height={0.02 * scale!r}"] if scale != 1 else []
        run = execute(scene, [*over, *extra, f"rock.seed={seed}"], opts)
        metrics = json.loads((run.path / "metrics.json").read_text())
        wanted = {m for _, (c, m, _) in held_metrics(name).items() if c == case} | {"ucs_Pa"}
        row = {"rock": name, "material_sha256": digest[name], "case": case, "scale": scale, "seed": seed,
               "metrics": {m: metrics[m] for m in sorted(wanted) if m in metrics},
               "wall_time_s": json.loads((run.path / "status.json").read_text())["wall_time_s"],
               "date": f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC", "machine": machine}
        with lock:
            data["rows"].append(row)
            save_data(data_path, data)
        return row

    def held(n):
        return sorted({case for p, (case, _, _) in held_metrics(n).items() if p in PROPERTIES})

    tasks = [(n, c, s, 1) for n in names for c in held(n) for s in range(1, seeds + 1)]
    for name in holdout:
        tasks += [(name, c, s, 1) for c in held(name) for s in range(seeds + 1, 2 * seeds + 1)]
    if larger:
        tasks += [(larger, "ucs", s, 1) for s in range(1, seeds + 1) if (larger, "ucs", s, 1) not in tasks]
        tasks += [(larger, "ucs", s, 2) for s in range(1, larger_seeds + 1)]
    with ThreadPoolExecutor(jobs) as pool:
        out = list(pool.map(one, tasks))
    return out, sorted({r["date"] for r in out})


HEAD = ["held", "target", "seeds 1-3", "mean", "95 % CI", "sd", "sd of a mean of three", "target in the CI",
        "mean / target", "specimens for +-5 %"]


def seed_values(rows: list[dict], name: str, case: str, metric: str, seeds: range, scale: int = 1,
                digest: str | None = None) -> list[float]:
    """One specimen's `metric` per seed in `seeds`, in seed order: the rows of rock `name`'s re-test
    `case` at specimen `scale` (and, given `digest`, of that version of its file). A row without the
    metric raises KeyError rather than let a later seed stand in for its seed."""
    return [r["metrics"][metric] for r in sorted(rows, key=lambda r: r["seed"])
            if r["rock"] == name and r["case"] == case and r["scale"] == scale and r["seed"] in seeds
            and (digest is None or r["material_sha256"] == digest)]


def property_stats(rows, name: str, seed_range: range) -> list[dict]:
    """Per property the rock has a target for, over the seeds in seed_range: its values, their
    summary, the target, and whether the target lies in the mean's 95 % interval."""
    from dempipe.components.material import load_material
    from tests.materials.test_builtin_materials import held_metrics

    targets, out = load_material(name).targets, []
    for prop, (case, metric, how) in held_metrics(name).items():
        if prop not in PROPERTIES:
            continue
        label, scale, fmt = PROPERTIES[prop]
        v = [x / scale for x in seed_values(rows, name, case, metric, seed_range)]
        if len(v) < 3:  # a rock measured for the size table alone has its UCS only
            continue
        s = summary(v)
        target = getattr(targets, prop) / scale
        out.append({"rock": name, "prop": prop, "label": label, "fmt": fmt, "how": how, "values": v, "s": s,
                    "target": target, "inside": abs(s["mean"] - target) <= s["half"]})
    return out


def property_rows(rows, name: str, seed_range: range) -> list[str]:
    """One table row per property the rock has a target for, over the seeds in seed_range."""
    out = []
    for p in property_stats(rows, name, seed_range):
        s, fmt, target, v = p["s"], p["fmt"], p["target"], p["values"]
        out.append(f"| `{name}` | {p['label']} | {p['how']} | {target:{fmt}} | {statistics.fmean(v[:3]):{fmt}} | "
                   f"{s['mean']:{fmt}} | ± {s['half']:{fmt}} ({100 * s['half'] / s['mean']:.0f} %) | "
                   f"{s['sd']:{fmt}} ({100 * s['sd'] / s['mean']:.0f} %) | "
                   f"{100 * s['sd'] / 3 ** 0.5 / s['mean']:.0f} % | {'yes' if p['inside'] else 'no'} | "
                   f"{100 * (s['mean'] / target - 1):+.1f} % | {specimens_for(s['sd'], s['mean'])} |")
    return out


def out_of_sample_line(rows, names: list[str], seeds: int) -> str:
    """How the targets held to fared on the seeds the rocks were not calibrated on."""
    held = [p for n in names for p in property_stats(rows, n, range(seeds + 1, 2 * seeds + 1)) if p["how"] == "target"]
    if not held:
        return ""
    outside = [f"{p['rock']}'s {p['label'].split(' ')[0]}" for p in held if not p["inside"]]
    worst = max(held, key=lambda p: abs(p["s"]["mean"] / p["target"] - 1))
    return (f"Out of sample: of the {len(held)} properties the rocks above are held to their targets for, "
            f"{len(held) - len(outside)} have the target inside their mean's 95 % interval"
            + (f" (outside: {', '.join(outside)})" if outside else "")
            + f"; the mean farthest from its target is {worst['rock']}'s {worst['label'].split(' ')[0]}, "
              f"{100 * (worst['s']['mean'] / worst['target'] - 1):+.1f} %, against the calibrations' "
              f"{100 * TOLERANCE:.0f} %.")


def render(rows, command: str, seeds: int, dates: list[str] | None = None, kept_in: str = "") -> str:
    from dempipe.study import written_by  # after __main__ puts the checkout first on sys.path

    measured = (f"; the re-tests, kept in {kept_in}, ran {dates[0]} to {dates[-1]}"
                if dates and dates[0] != dates[-1] else "")
    lines = [written_by(command, measured) + f": each shipped rock's re-tests at the scenes' "
             f"defaults (10 mm x 20 mm; tests/materials' cases: a flat-joint rock's E and nu on strong bonds) on "
             f"rock.seed 1-{seeds}, every property the rock has a target for but the friction angle. Held: as the "
             f"re-tests hold it, to its target or as measured (the model does not reach the target). Mean: of the "
             f"{seeds} seeds; CI: the mean's Student-t 95 % interval; sd: one specimen's, seed to seed (and over "
             f"the mean, %); sd of a mean of three: sd / sqrt(3) over the mean; 'for +-{100 * TOLERANCE:.0f} %': the "
             f"specimens a mean needs for its CI to be within +-{100 * TOLERANCE:.0f} % at that sd.", "",
             "| rock | property | " + " | ".join(HEAD) + " |", "|---" * (len(HEAD) + 2) + "|"]
    names = list(dict.fromkeys(r["rock"] for r in rows if r["scale"] == 1 and r["seed"] <= seeds))
    for name in names:
        lines += property_rows(rows, name, range(1, seeds + 1))
    out = sorted({r["rock"] for r in rows if r["seed"] > seeds and r["scale"] == 1})
    for name in out:
        lines += ["", f"`{name}` out of sample, on rock.seed {seeds + 1}-{2 * seeds} (it was calibrated on seeds "
                  f"1-{seeds}; 'seeds 1-3' here: its seeds {seeds + 1}-{seeds + 3}):", "",
                  "| rock | property | " + " | ".join(HEAD) + " |", "|---" * (len(HEAD) + 2) + "|"]
        lines += property_rows(rows, name, range(seeds + 1, 2 * seeds + 1))
    if out:
        lines += ["", out_of_sample_line(rows, out, seeds)]
    big = [r for r in rows if r["scale"] == 2]
    if big:
        name = big[0]["rock"]
        lines += ["", f"`{name}`'s UCS by specimen size (the same micro-parameters; seeds from 1). What resolves a "
                  "mean for the same wall time: (sd / mean)² x the wall time a specimen (lower: more per second).", "",
                  "| specimen | specimens | mean UCS (MPa) | 95 % CI | sd (MPa) | wall time a specimen (s) | "
                  "(sd / mean)² x wall time (s) |", "|---|---|---|---|---|---|---|"]
        for scale, label in ((1, "10 mm x 20 mm"), (2, "20 mm x 40 mm")):
            sel = [r for r in rows if r["rock"] == name and r["case"] == "ucs" and r["scale"] == scale and r["seed"] <= seeds]
            s = summary([r["metrics"]["ucs_Pa"] / 1e6 for r in sel])
            wall = statistics.fmean(r["wall_time_s"] for r in sel)
            lines.append(f"| {label} | {s['n']} | {s['mean']:.2f} | ± {s['half']:.2f} | {s['sd']:.2f} | {wall:.1f} | "
                         f"{(s['sd'] / s['mean']) ** 2 * wall:.3f} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> None:
    from tests.materials.test_builtin_materials import RETESTS

    ap = argparse.ArgumentParser()
    ap.add_argument("--work", type=Path, default=None)
    ap.add_argument("--data", type=Path, default=DATA, help="the re-tests' rows, kept between invocations")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--larger", default=None, help="also run this rock on a 20 mm x 40 mm specimen")
    ap.add_argument("--larger-seeds", type=int, default=6)
    ap.add_argument("--holdout", action="append", default=[],
                    help="also run this rock on seeds N+1..2N (out of sample; repeatable)")
    ap.add_argument("rocks", nargs="*", help="rocks to measure (default: every shipped rock)")
    a = ap.parse_args(argv)
    if a.seeds < 3:
        ap.error("--seeds must be at least 3 (the table compares seeds 1-3 with the rest)")
    if a.larger_seeds < 2:
        ap.error("--larger-seeds must be at least 2 (a standard deviation needs two)")
    work = a.work or Path(tempfile.mkdtemp(prefix="dempipe-materials-population-"))
    command = "python benchmarks/materials_population.py" + (" " + " ".join(argv) if argv else "")
    rows, dates = measure(work, a.data, a.rocks or sorted(RETESTS), a.seeds, a.larger, a.larger_seeds, a.holdout,
                          a.jobs)
    data = a.data.resolve()
    kept_in = str(data.relative_to(ROOT)) if data.is_relative_to(ROOT) else str(data)
    sys.stdout.write(render(rows, command, a.seeds, dates, kept_in))


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main(sys.argv[1:])
