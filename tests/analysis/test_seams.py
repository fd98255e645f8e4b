"""The seam comparison of a windowed cut (dempipe.analysis.seams) on series built by hand."""

import numpy as np
import pytest

from dempipe.analysis.seams import seam_signature

W, BAND = 5e-3, 1e-3
SEAMS = np.arange(1, 8) * W  # seven seams over a 40 mm cut
X = np.linspace(0.0, 0.04, 40_001)


def noisy(seed: int) -> np.ndarray:
    # a force with a chip-length (2 mm) correlation: smoothed white noise about -100 kN/m
    rng = np.random.default_rng(seed)
    c = np.concatenate([[0.0], np.cumsum(rng.standard_normal(X.size + 1999))])
    return -1e5 + 3e4 * (c[2000:] - c[:-2000]) / np.sqrt(2000)  # moving sums of 2000 samples


def test_a_bulk_series_shows_no_seam():
    # 20 seeds: at 95 % about one resolves by chance; more than 4 would be p < 0.003 (binomial)
    resolved = [seam_signature(X, noisy(s), SEAMS, BAND).resolved for s in range(20)]
    assert sum(resolved) <= 4, resolved


def test_a_weaker_seam_is_found_and_measured():
    f = noisy(1)
    weak = f + 2e4 * (np.min(np.abs(X[:, None] - SEAMS[None, :]), axis=1) <= BAND)
    sig = seam_signature(X, weak, SEAMS, BAND)
    base = seam_signature(X, f, SEAMS, BAND)
    assert sig.resolved
    assert sig.difference - base.difference == pytest.approx(2e4, rel=1e-9)  # the step, exactly
    assert sig.near.batches == 7 and sig.far.batches == 6  # one stretch per seam, one between each pair


def test_seams_closer_than_two_bands_are_refused():
    with pytest.raises(ValueError, match="more than 2 x band apart"):
        seam_signature(X, noisy(0), [0.01, 0.0115], BAND)
