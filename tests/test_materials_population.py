"""benchmarks/materials_population.py's statistics (issue 15 item 4), on hand values."""

import importlib.util
from pathlib import Path

import pytest
from scipy import stats

spec = importlib.util.spec_from_file_location("materials_population",
                                              Path(__file__).parent.parent / "benchmarks" / "materials_population.py")
materials_population = importlib.util.module_from_spec(spec)
spec.loader.exec_module(materials_population)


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
