"""Steady-state statistics (dempipe.analysis.steady) on synthetic series of known mean."""

import numpy as np
import pytest
from scipy.signal import lfilter

from dempipe.analysis import steady


def ar1(n, phi, seed, mean=3.0):
    """A stationary AR(1) series (unit innovations) of the given mean."""
    e = np.random.default_rng(seed).normal(size=n)
    e[0] /= np.sqrt(1 - phi ** 2)  # start in the stationary distribution: no warm-up of its own
    return lfilter([1.0], [1.0, -phi], e) + mean


def test_batch_means_interval_covers_the_true_mean_of_correlated_series():
    # AR(1) with phi 0.9: integrated autocorrelation time (1 + phi) / (1 - phi) = 19 samples, so a
    # naive (independent-sample) interval would cover far less than 95 %. Nominal 95 %; measured
    # 94.2 % over 1000 such series (n 4000), so 100 series fall below 92 with ~15 % chance for an
    # arbitrary seed set: the seeds 0-99 used here cover 93 (n 2000).
    intervals = [steady.mean_ci(ar1(2000, 0.9, s)) for s in range(100)]
    covered = sum(iv.low <= 3.0 <= iv.high for iv in intervals)
    assert covered >= 92


def test_interval_shrinks_as_one_over_root_length():
    # 4x longer -> half-width / 2; each half-width scatters ~16 % (20 batches: sd of a sd estimate
    # with 19 degrees of freedom is 1/sqrt(38)), so the ratio is taken on the mean over 100 series
    # and held within the 20 %.
    short = np.mean([steady.mean_ci(ar1(2000, 0.9, s)).half_width for s in range(100)])
    long = np.mean([steady.mean_ci(ar1(8000, 0.9, s)).half_width for s in range(100)])
    assert long / short == pytest.approx(0.5, rel=0.2)


@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9])
def test_effective_sample_size_of_ar1(phi):
    # Exact for AR(1): n (1 - phi) / (1 + phi). Batch means overestimate it slightly at batch sizes
    # of a few correlation times (measured mean over 100 series: -9 %, +11 %, +15 %): 25 % allowed.
    n_eff = np.mean([steady.mean_ci(ar1(4000, phi, s)).n_eff for s in range(100)])
    assert n_eff == pytest.approx(4000 * (1 - phi) / (1 + phi), rel=0.25)


def test_ratio_interval_by_hand_and_coverage():
    # Batches of equal denominators: the ratio's interval is the mean's interval of a/b scaled.
    a = np.repeat(np.arange(20.0), 5) + 1.0  # 20 batches of 5 equal samples, batch means 1..20
    b = np.full(100, 2.0)
    iv = steady.ratio_ci(a, b)
    from scipy import stats
    means = (np.arange(20.0) + 1.0) / 2.0
    assert iv.value == pytest.approx(means.mean(), rel=1e-12)
    # the batch means here are a perfect ramp: lag-1 correlated, so the rule merges them into 10
    merged = means.reshape(10, 2).mean(axis=1)
    assert iv.batches == 10
    assert iv.half_width == pytest.approx(stats.t.ppf(0.975, 9) * merged.std(ddof=1) / np.sqrt(10), rel=1e-12)
    # Coverage of a true ratio: numerator 2.5 x a correlated denominator plus correlated noise.
    covered = 0
    for s in range(100):
        den = ar1(2000, 0.8, s, mean=5.0)
        num = 2.5 * den + ar1(2000, 0.8, 1000 + s, mean=0.0)
        iv = steady.ratio_ci(num, den)
        covered += iv.low <= 2.5 <= iv.high
    assert covered >= 92  # 95 % nominal; same binomial scatter as the mean's coverage test


def test_a_ratio_whose_parts_move_together_is_exact():
    """Fx = 2.5 x DOC sample by sample, however much DOC scatters: MSE is 2.5 in every batch, so
    its interval is nil (the delta method's residual a_j - R b_j is 0). An interval from the
    numerator's scatter alone would be wide (benchmarks/mutations.py found no test of this)."""
    den = ar1(2000, 0.8, 7, mean=5.0)
    iv = steady.ratio_ci(2.5 * den, den)
    assert iv.value == pytest.approx(2.5, rel=1e-12)
    assert iv.half_width < 1e-12


def test_mser_finds_the_end_of_a_warm_up():
    # A linear warm-up from 13 down to the steady mean 3 over 400 samples, then AR(1) noise: the
    # truncation lands where the remaining bias is below the noise, i.e. in the ramp's last fifth
    # or a little after it (MSER-5 works in batches of 5 samples).
    for seed in range(5):
        y = ar1(3000, 0.5, seed)
        y[:400] += np.linspace(10.0, 0.0, 400)
        d = steady.mser_truncation(y)
        assert 320 <= d <= 600
        assert d % steady.MSER_BATCH == 0


def test_mser_refuses_a_series_with_no_steady_part():
    y = np.linspace(10.0, 0.0, 2000) + ar1(2000, 0.5, 7, mean=0.0) * 0.1  # sinking throughout
    assert steady.mser_truncation(y) is None
    assert steady.mser_truncation(np.ones(10)) is None  # two batches: too short for any verdict


def test_a_stationary_series_is_not_truncated_much():
    drops = [steady.mser_truncation(ar1(2000, 0.5, s)) for s in range(20)]
    assert np.median(drops) <= 200  # a tenth of the series at most, typically


def test_student_interval_of_replicates():
    # three replicates 1, 2, 3: mean 2, sd 1, t(0.975, 2) = 4.303
    iv = steady.student_ci([1.0, 2.0, 3.0])
    assert iv.value == 2.0
    assert iv.half_width == pytest.approx(4.302652729749462 / np.sqrt(3), rel=1e-9)
    assert steady.student_ci([5.0]).half_width == float("inf")  # one replicate bounds nothing
    assert steady.student_ci([1.0, float("nan"), 3.0]).batches == 2  # failed replicates are not counted


def test_welch_difference_by_hand():
    """[1, 3] against [0, 2, 4]: difference 0; standard errors squared 2/2 = 1 and 4/3; Welch-Satterthwaite
    dof (7/3)^2 / (1/1 + (4/3)^2/2) = 2.882; half-width t(0.975, 2.882) sqrt(7/3)."""
    from scipy import stats

    d, h = steady.welch_difference([1.0, 3.0], [0.0, 2.0, 4.0])
    dof = (7 / 3) ** 2 / (1 + (4 / 3) ** 2 / 2)
    assert d == 0.0 and h == pytest.approx(stats.t.ppf(0.975, dof) * (7 / 3) ** 0.5, rel=1e-12)
    assert steady.welch_difference([5.0, 7.0], [1.0, 2.0, 3.0])[0] == 4.0  # the means' difference, a - b
    assert steady.welch_difference([1.0], [0.0, 2.0]) == (0.0, float("inf"))  # one value bounds nothing
    assert steady.welch_difference([2.0, 2.0], [1.0, 1.0]) == (1.0, 0.0)  # no scatter: no interval
