"""The seed-to-seed scatter of the lab tests' results at the size the tests run them, written to
tests/data/scatter.json (with date, machine and command) for the tests to take their tolerances
from (issue 20: every tolerance has a source; this is "the measured scatter at the test's size").

Each case is one test's scenario with `rock.seed` = 1..N (the tests run seed 1, the default): a
new disk arrangement each, all else equal. The tests accept their seed-1 value within
mean +- K sd of these N (K in tests/scatter.py), which a factor-2 bug in a stiffness or a strength
leaves far behind.

Usage: python benchmarks/scatter.py [N]   (N = 6 seeds: ~2 min on one core of this machine)
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from dempipe.runs import execute
from dempipe.scenes import RunOptions

TEST_ROCK = Path(__file__).resolve().parents[1] / "tests" / "data" / "test_rock.toml"
ROCK = f'material="{TEST_ROCK}"'
OUT = TEST_ROCK.parent / "scatter.json"
# (scene, the test's overrides, the metrics the tests bound): tests/scenes/test_ucs.py and
# test_tension.py run these scenarios exactly
CASES = {
    "ucs": ("ucs", [ROCK], ["ucs_Pa", "young_fit_Pa", "young_half_peak_Pa", "poisson_fit", "poisson_half_peak"]),
    "tension": ("tension", [ROCK], ["tensile_strength_Pa"]),
}


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("n", nargs="?", type=int, default=6, metavar="N")
    n = parser.parse_args(argv).n
    work = Path(tempfile.mkdtemp(prefix="dempipe-scatter-"))
    out = {"command": f"python benchmarks/scatter.py {' '.join(argv)}".strip(), "date": time.strftime("%Y-%m-%d"),
           "machine": f"{platform.machine()}, {platform.node()}, Python {platform.python_version()}",
           "seeds": list(range(1, n + 1)), "cases": {}}
    for case, (scene, overrides, names) in CASES.items():
        values = {name: [] for name in names}
        for seed in out["seeds"]:
            run = execute(scene, [*overrides, f"rock.seed={seed}"],
                          RunOptions(runs_dir=work / "runs", cache_dir=work / "cache"))
            for name in names:
                values[name].append(run.metrics[name])
            print(case, seed, {k: f"{v[-1]:.4g}" for k, v in values.items()}, flush=True)
        out["cases"][case] = {name: {"values": v, "mean": statistics.fmean(v), "sd": statistics.stdev(v)}
                              for name, v in values.items()}
    OUT.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main(sys.argv[1:])
