"""Elastic moduli from compression curves (seed Appendix A), on synthetic curves with known answers."""

import numpy as np
import pytest
from scipy import stats

from dempipe.analysis import lab

E_TRUE = 30e9  # Pa
NU_TRUE = 0.25


def synthetic_curve(noise=0.003, seed=0, n=2000, toe=0.2, lin_end=0.7, eps_peak=0.002):
    """Stress-strain curve: quadratic crack-closure toe over the first `toe` of the pre-peak strain,
    joined tangentially to a line of slope E_TRUE, a pre-peak roll-over from `lin_end` to the peak,
    then linear post-peak softening.  Lateral strain is -NU_TRUE * sigma / E plus dilatancy past `lin_end`,
    so d(lateral)/d(axial) = -NU_TRUE on the linear part only.  Gaussian noise of `noise` x peak stress."""
    rng = np.random.default_rng(seed)
    et, el = toe * eps_peak, lin_end * eps_peak
    eps = np.linspace(0.0, 1.6 * eps_peak, n)
    sig = np.where(eps < et, E_TRUE * eps**2 / (2 * et), E_TRUE * (eps - et / 2))
    sig_l = E_TRUE * (el - et / 2)
    sig = np.where(eps > el, sig_l + E_TRUE * (eps - el) - E_TRUE * (eps - el) ** 2 / (2 * (eps_peak - el)), sig)
    sig_peak = sig_l + E_TRUE * (eps_peak - el) / 2
    sig = np.where(eps > eps_peak, sig_peak - 0.5 * E_TRUE * (eps - eps_peak), sig)
    lat = -NU_TRUE * sig / E_TRUE - np.where(eps > el, 2.0 * (eps - el) ** 2 / eps_peak, 0.0)
    sig = sig + rng.normal(0.0, noise * sig_peak, n)
    lat = lat + rng.normal(0.0, noise * NU_TRUE * eps_peak / 2, n)
    return eps, sig, lat, et, el, sig_peak


def test_peak_strength():
    eps, sig, _, _, _, sig_peak = synthetic_curve(noise=0.0)
    assert lab.peak_strength(sig) == pytest.approx(sig_peak, rel=1e-6)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("noise", [0.0, 0.003, 0.01])
def test_linear_fit_recovers_E_and_nu(seed, noise):
    eps, sig, lat, et, el, sig_peak = synthetic_curve(noise=noise, seed=seed)
    r = lab.moduli_linear_fit(eps, sig, lat)
    assert r.E_Pa == pytest.approx(E_TRUE, rel=0.02)
    assert r.nu == pytest.approx(NU_TRUE, rel=0.02)
    # The window leaves out the non-linear start.  A toe that joins the line tangentially has its
    # last part within noise of the line, so "non-linear" here means: bent away from the line by
    # more than 1.5 x the per-sample noise (0.5 % of peak when noise-free), which no single sample
    # can show.  The strongly curved first half of the toe is always out.
    eps_peak = 0.002
    bend_allowed = max(1.5 * noise, 0.005) * sig_peak
    toe_bend = E_TRUE * max(et - r.strain_start, 0.0) ** 2 / (2 * et)
    roll_bend = E_TRUE * max(r.strain_end - el, 0.0) ** 2 / (2 * (eps_peak - el))
    assert r.strain_start > 0.5 * et
    assert toe_bend <= bend_allowed
    assert roll_bend <= bend_allowed
    # It is a long window, not a sliver: most of the true linear part is used.
    assert (r.strain_end - r.strain_start) >= 0.8 * (el - et)
    assert r.r2 > 0.99


def test_full_range_fit_would_fail():
    """The range matters: one line over the whole pre-peak curve misses E by far more than 2 %."""
    eps, sig, lat, *_ = synthetic_curve(noise=0.003)
    ipk = int(np.argmax(sig))
    naive = stats.linregress(eps[: ipk + 1], sig[: ipk + 1]).slope
    assert abs(naive / E_TRUE - 1) > 0.05
    assert lab.moduli_linear_fit(eps, sig, lat).E_Pa == pytest.approx(E_TRUE, rel=0.02)


def test_half_peak_secant_is_eq_A1_A2_at_point_B():
    # Purely linear loading: point B = half the peak stress, secant = slope.
    eps = np.linspace(0, 0.002, 201)
    sig = E_TRUE * eps
    lat = -NU_TRUE * eps
    r = lab.moduli_at_half_peak(eps, sig, lat)
    assert r.E_Pa == pytest.approx(E_TRUE, rel=1e-9)
    assert r.nu == pytest.approx(NU_TRUE, rel=1e-9)
    assert r.strain_start == pytest.approx(0.001, rel=1e-9)


def test_half_peak_secant_biased_by_toe_tangent_not():
    """Appendix A's warning: one point B misleads on a non-linear curve; the tangent at B does not here."""
    eps, sig, lat, *_ = synthetic_curve(noise=0.0)
    secant = lab.moduli_at_half_peak(eps, sig, lat)
    tangent = lab.moduli_at_half_peak(eps, sig, lat, kind="tangent")
    assert secant.E_Pa < 0.85 * E_TRUE  # the toe drags the secant down
    assert tangent.E_Pa == pytest.approx(E_TRUE, rel=0.01)
    assert tangent.nu == pytest.approx(NU_TRUE, rel=0.01)


def test_no_lateral_strain_gives_nan_nu():
    eps, sig, *_ = synthetic_curve()
    assert np.isnan(lab.moduli_linear_fit(eps, sig).nu)
    assert np.isnan(lab.moduli_at_half_peak(eps, sig).nu)


def test_bad_input_raises():
    with pytest.raises(ValueError):
        lab.moduli_linear_fit([0, 1], [0, 1])
    with pytest.raises(ValueError):
        lab.moduli_at_half_peak([0, 1, 2], [0, 1])
    with pytest.raises(ValueError):
        lab.moduli_at_half_peak([0, 1, 2], [0, 1, 2], kind="chord")


@pytest.mark.parametrize("n", [60, 400])
def test_linear_fit_skips_the_unloaded_start(n):
    """Platens closing on the specimen: zero stress over the first fifth of the strain (a
    perfectly straight, flat stretch), then a loaded curve whose line carries a 1 % waviness, so
    no window of it passes as linear (as a real 54-sample UCS curve did not). The fit must still
    measure the loaded line, not fall back to the flat start (it returned E = 0 before)."""
    eps, sig, lat, et, el, sig_peak = synthetic_curve(noise=0.0, seed=1, n=n)
    sig = sig + 0.01 * sig_peak * np.sin(2 * np.pi * eps / 5e-4)
    gap = 0.25 * eps.max()
    shifted = np.concatenate([np.linspace(0, gap, n // 4, endpoint=False), gap + eps])
    stress = np.concatenate([np.zeros(n // 4), sig])
    lateral = np.concatenate([np.zeros(n // 4), lat])
    r = lab.moduli_linear_fit(shifted, stress, lateral)
    assert r.E_Pa == pytest.approx(E_TRUE, rel=0.02)
    assert r.strain_start > gap


def test_fit_lines_carry_their_intercept():
    """The line each method found (drawn by dempipe.plots): sigma = intercept + E eps."""
    eps, sig, lat, et, *_ = synthetic_curve(noise=0.0)
    fit = lab.moduli_linear_fit(eps, sig, lat)
    assert fit.intercept_Pa == pytest.approx(-E_TRUE * et / 2, rel=0.02)  # the line past the toe
    half = lab.moduli_at_half_peak(eps, sig, lat)
    # the secant runs from the first sample to point B
    assert half.intercept_Pa + half.E_Pa * eps[0] == pytest.approx(sig[0], abs=1e-6)
    sig_b = half.intercept_Pa + half.E_Pa * half.strain_end
    assert sig_b == pytest.approx(0.5 * sig.max(), rel=1e-9)


def test_post_peak_strain_measures_how_gradually_the_load_drops():
    from dempipe.analysis.lab import post_peak_strain

    eps = np.linspace(0, 0.004, 401)
    brittle = np.where(eps <= 0.002, eps / 0.002, 0.1)  # drops to a tenth at once
    ductile = np.where(eps <= 0.002, eps / 0.002, 1.0 - 200.0 * (eps - 0.002))  # 0.8 x peak at +0.001
    assert post_peak_strain(eps, brittle) == pytest.approx(1e-5, abs=1e-9)
    assert post_peak_strain(eps, ductile) == pytest.approx(0.001, abs=2e-5)
    assert np.isnan(post_peak_strain(eps, np.minimum(eps / 0.002, 1.0)))  # never drops


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("noise", [0.0, 0.003, 0.01])
def test_average_moduli_recover_E_and_nu(seed, noise):
    """ISRM/ASTM average moduli on stress bands: exact on the noise-free curve (30-70 % of the peak
    lies on its straight part; the lateral strain is -nu sigma / E up to the roll-over, toe
    included). Tolerances: the errors measured on these 15 curves, at most 0.4 % (E) and 0.9 %
    (nu) at 0.3 % noise, 1.3 % and 3.6 % at 1 % noise (noise in sigma biases the lat-on-sigma slope)."""
    eps, sig, lat, *_ = synthetic_curve(noise=noise, seed=seed)
    r = lab.moduli_average(eps, sig, lat)
    tol_e, tol_nu = {0.0: (1e-9, 1e-9), 0.003: (0.01, 0.02), 0.01: (0.02, 0.05)}[noise]
    assert r.E_Pa == pytest.approx(E_TRUE, rel=tol_e)
    assert r.nu == pytest.approx(NU_TRUE, rel=tol_nu)
    assert r.method == "average_modulus"


def test_average_moduli_read_the_first_peak_not_a_higher_reloading():
    """A specimen that fails, drops and reloads to a higher second peak (carthage seed 2 did): the
    bands belong to the first loading. With the highest stress as the reference, 30 % of it falls
    where the first loading is already rolling over and the stiffer reloading branch is never
    reached, or worse; with the first peak the line is the first loading's."""
    eps = np.linspace(0.0, 0.006, 3001)
    first = E_TRUE * eps  # straight to 60 MPa at 0.002
    sig = np.where(eps <= 0.002, first, 60e6 - 60e6 * 0.5 * (eps - 0.002) / 0.0005)  # drops to 30 MPa
    reload = 30e6 + 2 * E_TRUE * (eps - 0.0025)  # a stiffer second branch up to 100 MPa
    sig = np.where(eps > 0.0025, np.minimum(reload, 100e6), sig)
    lat = -NU_TRUE * np.where(eps <= 0.002, eps, 0.002) - np.where(eps > 0.002, eps - 0.002, 0.0)
    assert lab.first_peak(sig) == 1000  # eps = 0.002
    r = lab.moduli_average(eps, sig, lat)
    assert r.E_Pa == pytest.approx(E_TRUE, rel=1e-9)
    assert r.nu == pytest.approx(NU_TRUE, rel=1e-9)
    assert r.strain_end <= 0.002


def test_average_moduli_bad_input():
    eps, sig, lat, *_ = synthetic_curve(noise=0.0)
    with pytest.raises(ValueError, match="band"):
        lab.moduli_average(eps, sig, lat, band=(0.7, 0.3))
    with pytest.raises(ValueError, match="samples between"):
        lab.moduli_average(eps[::200], sig[::200], lat[::200])  # 10 samples: < 5 in the band
    assert np.isnan(lab.moduli_average(eps, sig).nu)
