"""benchmarks/materials_population.py's statistics (issue 15 item 4), on hand values."""

import importlib.util
from pathlib import Path

import pytest
from scipy import stats

spec = importlib.util.spec_from_file_location("materials_population",
                                              Path(__file__).parent.parent / "benchmarks" / "materials_population.py")
materials_population = importlib.util.module_from_spec(spec)
spec.loader.exec_module(materials_population)


def _row(case: str, seed: int, metrics: dict, scale: int = 1) -> dict:
    """A re-test's row as the data file keeps it."""
    return {"rock": "medium", "material_sha256": "a", "case": case, "scale": scale, "seed": seed, "metrics": metrics,
            "wall_time_s": 1.0}


def test_the_summary_is_the_mean_the_sample_sd_and_the_student_t_half_width():
    # 1, 2, 3, 4, 5: mean 3, sample sd sqrt(2.5), half-width t(0.975, 4) sqrt(2.5) / sqrt(5)
    s = materials_population.summary([1.0, 2.0, 3.0, 4.0, 5.0])
    assert s["n"] == 5 and s["mean"] == 3.0
    assert s["sd"] == pytest.approx(2.5 ** 0.5, rel=1e-12)  # round-off
    assert s["half"] == pytest.approx(2.7764451 * 2.5 ** 0.5 / 5 ** 0.5, rel=1e-7)  # t table to 8 digits


def test_the_specimens_for_a_tolerance_are_the_fewest_whose_interval_fits():
    # sd 10 % of the mean, +-5 %: t(n-1) 0.1 / sqrt(n) <= 0.05 first at n = 18
    # (t(16) 2.1199 / sqrt(17) = 0.5142 > 0.5; t(17) 2.1098 / sqrt(18) = 0.4973)
    n = materials_population.specimens_for(10.0, 100.0)
    assert n == 18
    assert stats.t.ppf(0.975, n - 1) * 0.1 / n ** 0.5 <= 0.05 < stats.t.ppf(0.975, n - 2) * 0.1 / (n - 1) ** 0.5
    assert materials_population.specimens_for(0.0, 100.0) == 2  # no scatter: the fewest a sd needs


def test_a_property_row_reads_its_case_and_seeds_alone():
    # medium's UCS on seeds 1-4: 40, 50, 60, 50 MPa -> mean 50, sd sqrt(200/3) = 8.165, CI
    # t(0.975, 3) 3.1824 x 8.165 / 2 = 12.99 (the target 48.9 inside), +2.2 % off; a seed outside
    # the range (99 MPa on seed 5) and another case's rows are not read
    rows = [_row("ucs", s, {"ucs_Pa": u * 1e6, "young_fit_Pa": 39e9, "poisson_fit": 0.25})
            for s, u in ((1, 40), (2, 50), (3, 60), (4, 50), (5, 99))]
    rows += [_row("tension", s, {"tensile_strength_Pa": 17e6 + s * 1e5}) for s in range(1, 5)]
    out = materials_population.property_rows(rows, "medium", range(1, 5))
    ucs = next(r for r in out if "UCS" in r).split(" | ")
    assert ucs[5] == "50.00" and ucs[4] == "50.00"  # mean of 1-3 is 50 too
    assert ucs[6].startswith("± 12.99") and ucs[7].startswith("8.16") and ucs[9] == "yes" and ucs[10] == "+2.2 %"
    assert sum("T (MPa)" in r for r in out) == 1 and sum("nu" in r for r in out) == 1


def test_a_rock_file_changed_since_its_rows_ran_loses_them_and_only_it(tmp_path):
    # rows of medium under its file's digest stand, a medium row under another digest is dropped,
    # a rock not being measured keeps its rows whatever their digest
    rows = [{"rock": "medium", "material_sha256": "now", "seed": 1}, {"rock": "medium", "material_sha256": "old", "seed": 2},
            {"rock": "weak", "material_sha256": "old", "seed": 1}]
    kept = materials_population.current_rows(rows, {"medium": "now"})
    assert [(r["rock"], r["seed"]) for r in kept] == [("medium", 1), ("weak", 1)]


def test_rows_kept_for_the_rock_file_as_it_is_are_not_run_again(tmp_path):
    # every task of medium on seeds 1-3 is in the data file under medium's digest: measure reads
    # them back and starts no run (no run folder is made)
    from tests.materials.test_builtin_materials import material_digest

    data = tmp_path / "population.json"
    digest = material_digest("medium")
    rows = [{"rock": "medium", "material_sha256": digest, "case": case, "scale": 1, "seed": s,
             "metrics": {"ucs_Pa": 4e7 + s}, "wall_time_s": 1.0, "date": f"2026-01-0{s} 00:00 UTC", "machine": "m"}
            for case in ("tension", "ucs") for s in (1, 2, 3)]
    materials_population.save_data(data, {"rows": rows})
    out, dates = materials_population.measure(tmp_path / "work", data, ["medium"], 3, None, 2, [], 1)
    assert sorted((r["case"], r["seed"]) for r in out) == [(c, s) for c in ("tension", "ucs") for s in (1, 2, 3)]
    assert dates == ["2026-01-01 00:00 UTC", "2026-01-02 00:00 UTC", "2026-01-03 00:00 UTC"]
    assert not (tmp_path / "work" / "runs").exists()


def test_the_out_of_sample_line_counts_the_targets_inside_their_intervals_and_names_the_others():
    # medium on seeds 5-8 (calibrated on 1-4): UCS 40, 50, 60, 50 MPa has 48.9 inside 50 +- 12.99;
    # E 30, 31, 32, 31 GPa misses 39.14 (31 +- 1.30, -20.8 %, the farthest); nu 0.25 each: inside
    # (a zero-width interval on the target); T is held as measured: not counted
    rows = [_row("ucs", s + 4, {"ucs_Pa": u * 1e6, "young_fit_Pa": e * 1e9, "poisson_fit": 0.25})
            for s, u, e in ((1, 40, 30), (2, 50, 31), (3, 60, 32), (4, 50, 31))]
    rows += [_row("tension", s + 4, {"tensile_strength_Pa": 17e6 + s * 1e5}) for s in range(1, 5)]
    line = materials_population.out_of_sample_line(rows, ["medium"], 4)
    assert "of the 3 properties" in line and "2 have the target inside" in line
    assert "(outside: medium's E)" in line and "medium's E, -20.8 %" in line
