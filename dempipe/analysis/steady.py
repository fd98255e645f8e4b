"""Steady-state statistics of a time series: where the warm-up ends, and a 95 % confidence
interval on a time average that accounts for autocorrelation.

A cut is a chaotic process: one run's time average is a sample, not the value. These functions
turn a series into a measurement:

* :func:`mser_truncation` finds the end of the warm-up transient by MSER-m (White 1997, "An
  effective truncation heuristic for bias reduction in simulation output", Simulation 69(6);
  MSER-5 as in White, Cobb & Spratt 2000, Proc. Winter Simulation Conference);
* :func:`ratio_ci` gives the 95 % confidence interval of a ratio of sums (MSE = work / swept
  volume) or, with a denominator of ones, of a mean, by non-overlapping batch means (Schmeiser
  1982, "Batch size effects in the analysis of simulation output", Oper. Res. 30(3): 10-30
  batches; here 20) with the delta method for the ratio. When the 20 batch means are still
  correlated (lag-1 autocorrelation above its one-sided 95 % null bound 1.645/sqrt(20), the test of
  Fishman & Yarberry 1997's LBATCH rule), adjacent batches are merged to 10. The effective number
  of independent samples is the sample variance over the variance of the mean the batches give.

Pure: arrays in, numbers out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["MSER_BATCH", "N_BATCHES", "Interval", "mser_truncation", "ratio_ci", "mean_ci", "student_ci",
           "welch_difference"]

MSER_BATCH = 5  # MSER-5 (White, Cobb & Spratt 2000)
N_BATCHES = 20  # Schmeiser (1982): 10 to 30 batches
MIN_BATCHES = 10


@dataclass(frozen=True)
class Interval:
    """An estimate with its 95 % half-width, the effective number of independent samples and the
    number of batches the interval stands on."""

    value: float
    half_width: float
    n_eff: float
    batches: int

    @property
    def low(self) -> float:
        return self.value - self.half_width

    @property
    def high(self) -> float:
        return self.value + self.half_width


def mser_truncation(y, batch: int = MSER_BATCH, max_fraction: float = 0.5) -> int | None:
    """The number of leading samples to drop as warm-up, by MSER-``batch`` (White 1997).

    The series is cut into batches of ``batch`` samples (a trailing remainder is ignored); for
    each candidate truncation d (in batches) MSER(d) = sum_{j > d} (Z_j - mean_{j > d} Z)^2 /
    (k - d)^2 over the k batch means Z_j, the squared standard error of the truncated mean. The
    d minimising it over the first ``max_fraction`` of the series is the truncation; a minimum on
    that boundary means the series is too short to hold a steady part (the rule's verdict: run
    longer): None. Returns samples.
    """
    y = np.asarray(y, dtype=float)
    k = y.size // batch
    if k < 4:
        return None
    z = y[: k * batch].reshape(k, batch).mean(axis=1)
    z = z - z.mean()  # centred: the suffix sums below then lose no digits to a large mean
    # suffix sums give every truncated mean and sum of squares at once
    tail_n = np.arange(k, 0, -1, dtype=float)  # batches left after dropping d = 0..k-1
    s1 = np.cumsum(z[::-1])[::-1]
    s2 = np.cumsum((z * z)[::-1])[::-1]
    sse = np.maximum(s2 - s1 * s1 / tail_n, 0.0)
    score = sse / tail_n ** 2
    # searched over the first half only (White 1997): further on, few batches remain and their
    # score is small by chance; a minimum on the half's boundary means the series was still
    # settling there
    limit = max(1, int(np.floor(max_fraction * k)))
    d = int(np.argmin(score[: limit + 1]))
    if d >= limit:
        return None
    return d * batch


def _batch_sums(v: np.ndarray, batches: int) -> np.ndarray:
    m = v.size // batches
    return v[: m * batches].reshape(batches, m).sum(axis=1)


def ratio_ci(numerator, denominator=None, batches: int = N_BATCHES, level: float = 0.95) -> Interval:
    """sum(numerator) / sum(denominator) with its ``level`` confidence interval by batch means.

    Each batch j gives sums a_j and b_j; the ratio R = sum a / sum b; by the delta method its
    variance is var(a_j - R b_j) / (B mean(b)^2), with Student's t on B - 1 degrees of freedom.
    ``denominator`` None is a mean. Samples that do not fill the last batch are left out of the
    interval, not of the value. Raises ValueError for fewer than 2 samples per batch.
    """
    a = np.asarray(numerator, dtype=float)
    b = np.ones_like(a) if denominator is None else np.asarray(denominator, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError("numerator and denominator must be 1D and equally long")
    if a.size < 2 * batches:
        raise ValueError(f"{a.size} samples: at least {2 * batches} needed for {batches} batches")
    total_b = b.sum()
    if total_b == 0:
        raise ValueError("the denominator sums to 0")
    value = float(a.sum() / total_b)
    n_b = batches
    while True:
        aj, bj = _batch_sums(a, n_b), _batch_sums(b, n_b)
        r = aj.sum() / bj.sum()
        z = (aj - r * bj) / bj.mean()
        if n_b // 2 < MIN_BATCHES or not _correlated(z):
            break
        n_b //= 2
    sd = float(np.std(z, ddof=1))
    half = float(stats.t.ppf(0.5 + level / 2, n_b - 1) * sd / np.sqrt(n_b))
    # per-sample residuals: their variance over the variance of the estimate is the sample count
    # an uncorrelated series of the same scatter would need for the same interval
    m = a.size // n_b
    per_sample = (a[: m * n_b] - r * b[: m * n_b]) / (bj.mean() / m)
    var_estimate = sd ** 2 / n_b
    n_eff = float(np.var(per_sample, ddof=1) / var_estimate) if var_estimate > 0 else float(a.size)
    return Interval(value, half, min(n_eff, float(a.size)), n_b)


def _correlated(z: np.ndarray) -> bool:
    """Lag-1 autocorrelation of batch means above its one-sided 95 % bound under independence."""
    d = z - z.mean()
    denom = float(np.dot(d, d))
    if denom == 0:
        return False
    r1 = float(np.dot(d[:-1], d[1:]) / denom)
    return r1 > 1.645 / np.sqrt(z.size)


def mean_ci(y, batches: int = N_BATCHES, level: float = 0.95) -> Interval:
    """The time average of an evenly sampled series with its confidence interval (batch means)."""
    return ratio_ci(y, None, batches, level)


def student_ci(values, level: float = 0.95) -> Interval:
    """Mean of independent replicates with Student's t interval (between-replicate scatter).

    One value gives an infinite half-width: a single replicate bounds nothing.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return Interval(float("nan"), float("nan"), 0.0, 0)
    if v.size == 1:
        return Interval(float(v[0]), float("inf"), 1.0, 1)
    half = float(stats.t.ppf(0.5 + level / 2, v.size - 1) * np.std(v, ddof=1) / np.sqrt(v.size))
    return Interval(float(v.mean()), half, float(v.size), int(v.size))


def welch_difference(a, b, level: float = 0.95) -> tuple[float, float]:
    """mean(a) - mean(b) of two sets of independent values and Welch's half-width of it (their
    standard errors combined, t on the Welch-Satterthwaite degrees of freedom). A set of fewer than
    two values gives an infinite half-width; two sets without scatter, 0."""
    a, b = (np.asarray(v, dtype=float) for v in (a, b))
    d = float(a.mean() - b.mean()) if a.size and b.size else float("nan")
    if a.size < 2 or b.size < 2:
        return d, float("inf")
    se_a2, se_b2 = np.var(a, ddof=1) / a.size, np.var(b, ddof=1) / b.size
    se2 = float(se_a2 + se_b2)
    if se2 == 0:
        return d, 0.0
    dof = se2 ** 2 / (se_a2 ** 2 / (a.size - 1) + se_b2 ** 2 / (b.size - 1))
    return d, float(stats.t.ppf(0.5 + level / 2, dof) * np.sqrt(se2))
