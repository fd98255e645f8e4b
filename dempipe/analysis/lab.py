"""Elastic properties and strength from a compression-test stress-strain curve.

Seed section 3.4 and Appendix A.  Sign convention: compression positive, so
``axial_stress`` (Pa) and ``axial_strain`` (-) grow during loading, and the
lateral strain of a bulging specimen is negative; Poisson's ratio is then
nu = -eps_lat / eps_ax (Eq. A.2).  Strains are dimensionless, stresses in Pa.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import ndimage, stats

__all__ = [
    "ElasticModuli",
    "peak_strength",
    "moduli_at_half_peak",
    "moduli_linear_fit",
    "first_peak",
    "moduli_average",
]


@dataclass(frozen=True)
class ElasticModuli:
    """Young's modulus ``E_Pa`` and Poisson's ratio ``nu`` with how they were got.

    ``strain_start``/``strain_end`` bound the axial strain used (equal for a
    one-point method); ``r2`` is the stress-strain fit's R^2 (NaN if no fit).
    """

    E_Pa: float
    nu: float
    strain_start: float
    strain_end: float
    r2: float
    method: str
    intercept_Pa: float = float("nan")  # stress where the line meets zero strain: draws the line

    def as_dict(self) -> dict:
        return asdict(self)


def _as_curve(axial_strain, axial_stress, lateral_strain):
    eps = np.asarray(axial_strain, dtype=float)
    sig = np.asarray(axial_stress, dtype=float)
    lat = None if lateral_strain is None else np.asarray(lateral_strain, dtype=float)
    if eps.ndim != 1 or eps.shape != sig.shape or (lat is not None and lat.shape != eps.shape):
        raise ValueError("axial_strain, axial_stress (and lateral_strain) must be 1-D and equally long")
    if eps.size < 3:
        raise ValueError("need at least 3 points on the stress-strain curve")
    return eps, sig, lat


def peak_strength(axial_stress) -> float:
    """Peak axial stress (Pa): the UCS, or the CCS under confinement (seed 3.4)."""
    sig = np.asarray(axial_stress, dtype=float)
    if sig.size == 0:
        raise ValueError("empty stress record")
    return float(np.nanmax(sig))


def post_peak_strain(axial_strain, axial_stress, fraction: float = 0.8) -> float:
    """Axial strain from the peak to where the stress first falls below `fraction` x peak: how
    gradually a specimen fails (the seed's Weak2 holds its load longer than Weak1, 6.4.4; a
    brittle specimen drops at once). NaN if the stress never falls that far."""
    eps = np.asarray(axial_strain, dtype=float)
    sig = np.asarray(axial_stress, dtype=float)
    ipk = int(np.nanargmax(sig))
    below = np.nonzero(sig[ipk:] < fraction * sig[ipk])[0]
    return float(eps[ipk + below[0]] - eps[ipk]) if below.size else float("nan")


def moduli_at_half_peak(
    axial_strain,
    axial_stress,
    lateral_strain=None,
    *,
    fraction: float = 0.5,
    kind: str = "secant",
    tangent_halfwidth: float = 0.05,
) -> ElasticModuli:
    """E and nu at point B of Appendix A: the point ``fraction`` of the way to the peak stress.

    Appendix A: PFC picks stress, lateral and axial strain at a single point B,
    by default "exactly halfway before failure", and applies Eq. A.1/A.2 to it.
    We read "halfway" as half of the peak *stress*, taken at its first crossing
    on the loading branch by linear interpolation between samples (the text
    does not say stress or strain; ``fraction`` moves B).

    ``kind="secant"`` (default, Eq. A.1/A.2 at B, measured from the first
    sample so a seating offset does not count):
        E = (sigma_B - sigma_0) / (eps_B - eps_0),  nu = -(lat_B - lat_0) / (eps_B - eps_0).
    ``kind="tangent"``: local slopes at B, from straight-line fits over the
        pre-peak points whose stress lies within ``fraction +/- tangent_halfwidth``
        of the peak; nu = -d(eps_lat)/d(eps_ax) over the same points.

    As Appendix A warns, on weak or toe-shaped curves B may sit in a non-linear
    part; use :func:`moduli_linear_fit` there.
    """
    eps, sig, lat = _as_curve(axial_strain, axial_stress, lateral_strain)
    if not 0.0 < fraction < 1.0:
        raise ValueError("fraction must lie in (0, 1)")
    ipk = int(np.nanargmax(sig))
    target = fraction * sig[ipk]
    # First crossing of the target on the loading branch; interpolate between the bracketing samples.
    above = np.nonzero(sig[: ipk + 1] >= target)[0]
    i = int(above[0])
    if i == 0:
        raise ValueError("curve starts above the half-peak stress; no loading branch to sample")
    w = (target - sig[i - 1]) / (sig[i] - sig[i - 1])
    eps_b = eps[i - 1] + w * (eps[i] - eps[i - 1])
    lat_b = np.nan if lat is None else lat[i - 1] + w * (lat[i] - lat[i - 1])

    if kind == "secant":
        E = (target - sig[0]) / (eps_b - eps[0])
        nu = -(lat_b - (np.nan if lat is None else lat[0])) / (eps_b - eps[0])
        return ElasticModuli(float(E), float(nu), float(eps_b), float(eps_b), float("nan"), "half_peak_secant",
                             float(sig[0] - E * eps[0]))
    if kind == "tangent":
        band = np.abs(sig[: ipk + 1] / sig[ipk] - fraction) <= tangent_halfwidth
        idx = np.nonzero(band)[0]
        if idx.size < 3:
            raise ValueError("too few points near the half-peak stress for a tangent; widen tangent_halfwidth")
        fit = stats.linregress(eps[idx], sig[idx])
        nu = np.nan if lat is None else -stats.linregress(eps[idx], lat[idx]).slope
        return ElasticModuli(
            float(fit.slope), float(nu), float(eps[idx].min()), float(eps[idx].max()),
            float(fit.rvalue**2), "half_peak_tangent", float(fit.intercept),
        )
    raise ValueError(f"kind must be 'secant' or 'tangent', not {kind!r}")


def _noise_std(y: np.ndarray) -> float:
    """Robust std of point-to-point noise: MAD of second differences (var of d2 = 6 sigma^2 for white noise)."""
    d2 = np.diff(y, n=2)
    if d2.size == 0:
        return 0.0
    return float(stats.median_abs_deviation(d2, scale="normal") / np.sqrt(6.0))


def moduli_linear_fit(
    axial_strain,
    axial_stress,
    lateral_strain=None,
    *,
    min_span: float = 0.2,
    rel_tol: float = 0.001,
    k_sigma: float = 3.0,
    n_nodes: int = 80,
    n_eval: int = 400,
    loaded_fraction: float = 0.05,
    peak_fraction: float = 0.95,
) -> ElasticModuli:
    """E and nu from a straight line over the linear part of the pre-peak curve, found automatically.

    Appendix A, Eq. A.3 (E = slope of line AB, nu = slope CD / slope AB): the
    thesis picked A and B by eye in Matlab; this picks them by a rule.

    Rule (longest window whose fit stays within a noise band, everywhere):

    1. Only the loading branch is searched: from where the stress first reaches
       ``loaded_fraction`` of the peak (before that the platens are still closing
       on the specimen, a flat stretch that is perfectly straight but is no
       modulus) to where it first reaches ``peak_fraction`` of it (a ductile
       specimen, flat joints with slit contacts, may hold a long plateau before
       its highest point: straight too, and no modulus either).  Strain and
       stress are scaled to [0, 1] by the pre-peak strain range and the peak.
    2. Candidate windows [A, B] have ends on ``n_nodes`` evenly spaced sample
       indices and span at least ``min_span`` of the pre-peak strain range.
       Each gets a least-squares line through its raw samples.
    3. The curve is smoothed by a moving average of k = max(5, n/50) samples
       applied to strain and stress alike (this keeps straight parts exactly
       straight, whatever the strain steps).  A window is *linear* if the
       smoothed curve stays within ``tau`` of its line at every one of up to
       ``n_eval`` check points inside it, with
       ``tau = k_sigma * s_noise / sqrt(k) + rel_tol`` (fractions of peak
       stress); ``s_noise`` is the stress noise estimated from second
       differences.  Checking the worst point, not the RMS, stops a long
       window from hiding a bent end.
    4. The linear window with the widest strain span is used (ties: smallest
       worst deviation).  If none is linear, the one with the smallest worst
       deviation per unit span is used.

    The crack-closure toe and the pre-peak roll-over both bend away from the
    line by more than ``tau`` and so fall outside the window, except the part
    of a tangentially joining toe whose bend is below the noise.

    nu = -slope of lateral vs axial strain over the same samples (NaN without
    lateral strain).  Returns :class:`ElasticModuli` with the strain range used
    and the stress fit's R^2.
    """
    eps, sig, lat = _as_curve(axial_strain, axial_stress, lateral_strain)
    ipk = int(np.argmax(sig >= peak_fraction * np.nanmax(sig)))
    if ipk < 4:
        raise ValueError("fewer than 5 points before the peak; cannot fit a linear section")
    m = ipk + 1
    e, s = eps[:m], sig[:m]
    # O(1) scales keep the prefix-sum regression below well conditioned.
    es, ss = (e - e[0]) / (e[-1] - e[0]), s / s[-1]
    k = max(5, m // 50)
    e_sm = ndimage.uniform_filter1d(es, k, mode="nearest")
    s_sm = ndimage.uniform_filter1d(ss, k, mode="nearest")
    tau = k_sigma * _noise_std(ss) / np.sqrt(k) + rel_tol

    # Every candidate window at once; line coefficients from prefix sums, O(1) per window.
    nodes = np.unique(np.linspace(0, ipk, min(n_nodes, m)).round().astype(int))
    cs = lambda v: np.concatenate(([0.0], np.cumsum(v)))  # noqa: E731
    S1, Sx, Sy, Sxx, Sxy = cs(np.ones(m)), cs(es), cs(ss), cs(es * es), cs(es * ss)
    A, B = np.meshgrid(nodes, nodes, indexing="ij")
    first_loaded = int(np.argmax(ss >= loaded_fraction))
    ok = (B - A >= 4) & (es[B] - es[A] >= min_span) & (A >= first_loaded)
    A, B = A[ok], B[ok]
    if A.size == 0:
        raise ValueError("pre-peak curve too short for the requested min_span")
    seg = lambda S: S[B + 1] - S[A]  # noqa: E731
    n, sx, sy, sxx, sxy = seg(S1), seg(Sx), seg(Sy), seg(Sxx), seg(Sxy)
    slope = (sxy - sx * sy / n) / (sxx - sx**2 / n)
    icpt = (sy - slope * sx) / n

    ev = np.unique(np.linspace(0, ipk, min(n_eval, m)).round().astype(int))
    inside = (ev >= A[:, None]) & (ev <= B[:, None])
    dev = np.abs(s_sm[ev] - (icpt[:, None] + slope[:, None] * e_sm[ev]))
    worst = np.where(inside, dev, 0.0).max(axis=1)
    span = es[B] - es[A]

    good = np.nonzero(worst <= tau)[0]
    if good.size:
        best = good[np.lexsort((worst[good], -span[good]))[0]]
    else:
        best = int(np.argmin(worst / span))
    a, b = int(A[best]), int(B[best]) + 1

    fit = stats.linregress(e[a:b], s[a:b])
    nu = np.nan if lat is None else -stats.linregress(e[a:b], lat[a:b]).slope
    return ElasticModuli(
        float(fit.slope), float(nu), float(e[a]), float(e[b - 1]), float(fit.rvalue**2), "linear_fit_auto",
        float(fit.intercept),
    )


def first_peak(axial_stress, *, drop: float = 0.10) -> int:
    """Index of the first peak: the highest stress before the curve first falls `drop` below its
    running maximum (on a moving average of max(5, n/50) samples, once past half the highest stress).

    A bonded-disk specimen may hold a stick-slip plateau, or fail, reload and climb to a higher
    second peak; the elastic part belongs to the loading up to the first failure.
    """
    sig = np.asarray(axial_stress, dtype=float)
    if sig.ndim != 1 or sig.size < 3:
        raise ValueError("need a 1-D stress record of at least 3 points")
    smooth = ndimage.uniform_filter1d(sig, max(5, sig.size // 50), mode="nearest")
    running = np.maximum.accumulate(smooth)
    fallen = np.nonzero((smooth < (1.0 - drop) * running) & (running >= 0.5 * np.nanmax(smooth)))[0]
    end = int(fallen[0]) if fallen.size else sig.size
    return int(np.nanargmax(sig[:end]))


def _band(sig: np.ndarray, ipk: int, lo: float, hi: float, min_points: int) -> slice:
    """The loading-branch samples from the first crossing of lo of the way from the first sample's
    stress to the peak's to the first crossing of hi of it (a seated test starts at its seat stress)."""
    pre = sig[: ipk + 1]
    rise = sig[ipk] - sig[0]
    a, b = int(np.argmax(pre >= sig[0] + lo * rise)), int(np.argmax(pre >= sig[0] + hi * rise))
    if b - a + 1 < min_points:
        raise ValueError(f"only {b - a + 1} samples between {lo:g} and {hi:g} of the first peak; "
                         f"need {min_points} (sample the loading more often)")
    return slice(a, b + 1)


def moduli_average(
    axial_strain,
    axial_stress,
    lateral_strain=None,
    *,
    band: tuple = (0.3, 0.7),
    lateral_band: tuple = (0.1, 0.4),
    drop: float = 0.10,
    min_points: int = 5,
) -> ElasticModuli:
    """E and nu as the average moduli of ISRM (1979) / ASTM D7012, on stress bands of the first peak.

    E is the least-squares slope of stress against axial strain over the loading-branch samples
    between the first crossings of ``band`` x the first peak (:func:`first_peak`; fractions of the
    rise from the first sample, so a test seated at a preload reads its own loading); nu = E / E_lat,
    E_lat = -(slope of stress against lateral strain) over ``lateral_band`` x the first peak
    (ASTM D7012: nu = -E_axial / E_lateral).  Appendix A's line AB and CD, with A, B, C, D set by
    stress level instead of by eye.

    Why these bands: measured on 72 UCS curves of this project's rocks (24 materials x 3 seeds),
    the longest straight window (:func:`moduli_linear_fit`) picks different straight pieces on
    different seeds (a strong-bond flat joint keeps stiffening; a stick-slip plateau; a reloading
    branch after a drop), 14 of 72 E values off their materials' median by > 25 %; on 30-70 % of the
    first peak 1 of 72, and the median seed-to-seed CV of E fell from 16.5 % to 7.3 %.  The lateral
    strain turns non-linear (dilation, nu -> 0.5 and beyond) from about half the peak, while the
    axial curve is still straight: nu is read below it (median CV 29 % -> 15 %).

    ``r2`` is the axial fit's R^2; ``strain_start``/``strain_end`` bound the axial band.
    """
    eps, sig, lat = _as_curve(axial_strain, axial_stress, lateral_strain)
    for name, (lo, hi) in (("band", band), ("lateral_band", lateral_band)):
        if not 0.0 <= lo < hi <= 1.0:
            raise ValueError(f"{name} must be (lo, hi) with 0 <= lo < hi <= 1, not {(lo, hi)}")
    ipk = first_peak(sig, drop=drop)
    ax = _band(sig, ipk, *band, min_points)
    fit = stats.linregress(eps[ax], sig[ax])
    nu = np.nan
    if lat is not None:
        lb = _band(sig, ipk, *lateral_band, min_points)
        # d(lat)/d(sigma) = -1 / E_lat; nu = E / E_lat
        nu = -fit.slope * stats.linregress(sig[lb], lat[lb]).slope
    return ElasticModuli(
        float(fit.slope), float(nu), float(eps[ax.start]), float(eps[ax.stop - 1]), float(fit.rvalue**2),
        "average_modulus", float(fit.intercept),
    )
