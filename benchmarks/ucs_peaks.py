"""What a UCS test's highest stress stands on (issue 15 item 4: why a rock's UCS will not
calibrate within 5 % on three specimens): every shipped rock's UCS re-test (tests/materials' case,
at the scenes' defaults) on rock.seed 1-3, each curve read three ways:

* the UCS as dempipe reads it, the highest stress of the test (ISRM's maximum load; seed 3.4);
* the first peak, the highest stress before the curve first falls 10 % (`analysis.lab.first_peak`,
  where the average moduli are read);
* the highest stress before the specimen's area first exceeds its initial one (2D: the lateral
  strain's magnitude above the axial strain's), after which the specimen is dilating apart.

A specimen may fail, reload and climb higher (a 2D specimen's columns locking again between the
frictionless platens); whether it does flips between seeds and with small changes of the
micro-parameters, so the three-specimen mean a calibration aims at jumps. The table says on how
many curves the highest stress lies past the first peak or past the dilation, and by how much.

    python benchmarks/ucs_peaks.py [--work DIR] [--jobs 2] > benchmarks/ucs-peaks.md

The runs go to DIR (reused when done: a folder analysed with other analysis code is analysed
again, dempipe.runs)."""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SEEDS = (1, 2, 3)
CLIMB = 0.10  # a highest stress this far above a reading is a climb past it (first_peak's 10 % fall)


HOLD = 5  # samples the dilation must last: one noisy sample of the gauge does not end the reading


def before_dilation(axial_strain, axial_stress, lateral_strain) -> int:
    """Index of the highest stress before the lateral strain's magnitude first exceeds the axial
    strain for HOLD samples running (the specimen's area above its initial one); the last
    sample's where it never does."""
    eps, sig, lat = (np.asarray(a, dtype=float) for a in (axial_strain, axial_stress, lateral_strain))
    apart = ((-lat > eps) & (eps > 0)).astype(int)
    held = np.nonzero(np.convolve(apart, np.ones(HOLD, dtype=int), mode="valid") == HOLD)[0]
    end = int(held[0]) if held.size else sig.size
    return int(np.nanargmax(sig[:max(end, 1)]))


def readings(series) -> dict:
    from dempipe.analysis import lab

    eps, sig, lat = (series[k].to_numpy() for k in ("axial_strain", "axial_stress", "lateral_strain"))
    top, first, dil = int(np.nanargmax(sig)), lab.first_peak(sig), before_dilation(eps, sig, lat)
    return {"ucs": sig[top], "ucs_strain": eps[top], "first": sig[first], "first_strain": eps[first],
            "dilation": sig[dil], "lat_ratio": -lat[top] / eps[top] if eps[top] > 0 else float("nan")}


def measure(work: Path, jobs: int) -> list[tuple[str, int, dict]]:
    from dempipe.io.fix_print import read_fix_print
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions
    from tests.materials.test_builtin_materials import RETESTS, retest_cases

    opts = RunOptions(runs_dir=work / "runs", cache_dir=work / "cache")

    def one(task):
        name, seed = task
        scene, over = retest_cases(name, work)["ucs"]
        run = execute(scene, [*over, f"rock.seed={seed}"], opts)
        return name, seed, readings(read_fix_print(run.path / "ucs_series.txt"))

    with ThreadPoolExecutor(jobs) as pool:
        return list(pool.map(one, [(n, s) for n in sorted(RETESTS) for s in SEEDS]))


def render(rows: list[tuple[str, int, dict]], command: str) -> str:
    from dempipe.study import written_by  # after __main__ puts the checkout first on sys.path

    lines = [written_by(command) + f": each shipped rock's UCS re-test at the scenes' "
             f"defaults on rock.seed {SEEDS[0]}-{SEEDS[-1]}, its curve read three ways (the script's docstring). "
             f"'climb': the UCS (the highest stress) over the reading, -1.", "",
             "| rock | seed | UCS (MPa) | at strain | first peak (MPa) | climb past it | before dilation (MPa) | "
             "climb past it | lateral / axial strain at the UCS |", "|---|---|---|---|---|---|---|---|---|"]
    for name, seed, r in rows:
        lines.append(f"| `{name}` | {seed} | {r['ucs'] / 1e6:.2f} | {r['ucs_strain']:.5f} | {r['first'] / 1e6:.2f} | "
                     f"{100 * (r['ucs'] / r['first'] - 1):+.1f} % | {r['dilation'] / 1e6:.2f} | "
                     f"{100 * (r['ucs'] / r['dilation'] - 1):+.1f} % | {r['lat_ratio']:.2f} |")
    n = len(rows)
    past_first = sum(r["ucs"] > (1 + CLIMB) * r["first"] for *_, r in rows)
    past_dil = sum(r["ucs"] > (1 + CLIMB) * r["dilation"] for *_, r in rows)
    both = sum(r["ucs"] > (1 + CLIMB) * max(r["first"], r["dilation"]) for *_, r in rows)
    lines += ["", f"Of {n} curves, the UCS lies more than {100 * CLIMB:.0f} % above the first peak on {past_first}, "
              f"above the highest stress before dilation on {past_dil}, above both on {both}.", "",
              "Each rock's three-specimen mean under each reading ± the seeds' sample standard deviation, MPa:", "",
              "| rock | UCS (MPa) | first peak (MPa) | before dilation (MPa) |", "|---|---|---|---|"]
    for name in dict.fromkeys(r[0] for r in rows):
        cells = []
        for key in ("ucs", "first", "dilation"):
            v = [r[key] / 1e6 for nm, _, r in rows if nm == name]
            cells.append(f"{statistics.fmean(v):.2f} ± {statistics.stdev(v):.2f}")
        lines.append(f"| `{name}` | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", type=Path, default=None)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    a = ap.parse_args(argv)
    work = a.work or Path(tempfile.mkdtemp(prefix="dempipe-ucs-peaks-"))
    command = "python benchmarks/ucs_peaks.py" + (" " + " ".join(argv) if argv else "")
    sys.stdout.write(render(measure(work, a.jobs), command))


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main(sys.argv[1:])
