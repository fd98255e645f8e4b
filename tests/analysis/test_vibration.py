"""analysis.vibration.following on synthetic responses with known answers."""

import numpy as np
import pytest

from dempipe.analysis.vibration import following


def test_a_rigid_follower_reads_the_applied_motion():
    # 10 periods of 50 Hz at 40 samples a period, on a rest position of 8 mm with a slow creep
    t = np.arange(400) / (40 * 50.0)
    y = 8e-3 + 1e-4 * t + 5e-6 * np.sin(2 * np.pi * 50 * t)
    r = following(t, y, 5e-6, 50.0)
    assert r.amplitude_ratio == pytest.approx(1.0, abs=1e-9)
    assert r.phase_lag_deg == pytest.approx(0.0, abs=1e-6)
    assert abs(r.peak_frequency_Hz - 50.0) <= r.frequency_resolution_Hz
    assert r.frequency_resolution_Hz == pytest.approx(5.0)  # 0.2 s record
    assert r.residual_rms < 1e-12


def test_a_lagging_smaller_response_and_noise():
    t = np.arange(800) / (40 * 60.0)
    rng = np.random.default_rng(3)
    y = 0.8 * 5e-6 * np.sin(2 * np.pi * 60 * t - np.radians(30)) + rng.normal(0, 1e-7, t.size)
    r = following(t, y, 5e-6, 60.0)
    # least squares on 800 samples of noise 1e-7: amplitude sd ~ 1e-7 sqrt(2/800) = 5e-9 (0.1 %)
    assert r.amplitude_ratio == pytest.approx(0.8, abs=0.005)
    assert r.phase_lag_deg == pytest.approx(30.0, abs=1.0)
    assert abs(r.peak_frequency_Hz - 60.0) <= r.frequency_resolution_Hz
    assert r.residual_rms == pytest.approx(1e-7, rel=0.1)


def test_bad_input():
    with pytest.raises(ValueError, match="8 samples"):
        following([0, 1], [0, 1], 1.0, 1.0)
    with pytest.raises(ValueError, match="positive"):
        following(np.arange(10.0), np.zeros(10), 0.0, 1.0)
