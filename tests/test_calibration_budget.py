"""benchmarks/calibration_budget.py's floor: the specimens a re-test needs to resolve its targets."""
import statistics
import sys
from pathlib import Path

sys.path.append(str(Path(__file__).resolve().parents[1]))  # after the installed dempipe (--import-mode=append)

from benchmarks.calibration_budget import floor_of  # noqa: E402
from benchmarks.materials_population import specimens_for  # noqa: E402


def _rows(case, metrics: dict, digest="a"):
    n = len(next(iter(metrics.values())))
    return [{"rock": "r", "case": case, "scale": 1, "seed": i + 1, "material_sha256": digest,
             "metrics": {k: v[i] for k, v in metrics.items()}} for i in range(n)]


HELD = {"ucs": ("ucs", "ucs_Pa", "target"), "young": ("ucs", "young_fit_Pa", "target"),
        "tensile": ("tension", "t", "measured")}


def test_each_case_needs_the_specimens_of_its_noisiest_target_and_measured_ones_do_not_count():
    ucs = [40.0, 50.0, 60.0, 45.0, 55.0]  # sd 7.9 on 50: 16 %
    young = [39.0, 40.0, 41.0, 40.5, 39.5]  # sd 0.79 on 40: 2 %
    rows = _rows("ucs", {"ucs_Pa": ucs, "young_fit_Pa": young}) + _rows("tension", {"t": [1.0, 3.0, 2.0]})
    need = floor_of(rows, "r", HELD, "a")
    assert need == {"ucs": (specimens_for(statistics.stdev(ucs), 50.0), "ucs")}
    # hand value: t(n-1) 7.91 / sqrt(n) <= 2.5 MPa, n >= (1.96 x 3.16)^2 = 38.5 and a little more for t
    assert 39 <= need["ucs"][0] <= 45


def test_rows_of_another_version_of_the_rock_file_are_not_used():
    rows = _rows("ucs", {"ucs_Pa": [40.0, 50.0, 60.0]}, digest="old")
    assert floor_of(rows, "r", HELD, "new") == {}


def test_a_target_without_three_rows_gives_no_floor_rather_than_a_low_one():
    rows = _rows("ucs", {"ucs_Pa": [40.0, 50.0, 60.0], "young_fit_Pa": [39.0, 40.0, 41.0]})
    held = HELD | {"tensile": ("tension", "t", "target")}  # T held to its target, never measured
    assert floor_of(rows, "r", held, "a") == {}


def test_a_pass_s_trials_are_the_rows_at_which_its_test_count_rose(tmp_path):
    # ten specimens a trial: 10, 20, a reused trial (still 20), 30 tests -> three trials run
    from benchmarks.calibration_budget import trials_of

    path = tmp_path / "rock-20261224T000000.json"
    path.with_suffix(".trials.csv").write_text("order,tests_so_far\n1,10\n2,20\n3,20\n4,30\n")
    plan = {"seeds": 10, "steps": ["ucs"]}
    assert trials_of(path, {"tests": 30, "plan": plan}) == 3
    assert trials_of(path, {"tests": 30, "trials": 4, "plan": plan}) == 4  # a summary's own count first
    lone = tmp_path / "rock-20261217T000000.json"  # no table kept: a one-specimen UCS pass has a trial a test
    assert trials_of(lone, {"tests": 7, "plan": {"seeds": 1, "steps": ["ucs"]}}) == 7
    assert trials_of(lone, {"tests": 7, "plan": {"seeds": 1, "steps": ["friction"]}}) is None  # two pressures a trial
    assert trials_of(lone, {"tests": 30, "plan": plan}) is None
