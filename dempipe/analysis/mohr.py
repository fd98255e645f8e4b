"""Mohr circles, tangent friction angles and a Mohr-Coulomb fit (seed Appendix B).

Stresses are principal stresses at failure, compression positive: ``sigma3``
is the confining pressure and ``sigma1`` the peak axial stress (Pa, or any
one consistent unit; angles do not depend on it).  Angles are in degrees.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

__all__ = [
    "MohrCoulombFit",
    "tangent_friction_angles",
    "tangent_lines",
    "mohr_coulomb_fit",
    "envelope",
    "mohr_circle",
]


def _pairs(sigma3, sigma1):
    s3 = np.asarray(sigma3, dtype=float).ravel()
    s1 = np.asarray(sigma1, dtype=float).ravel()
    if s3.shape != s1.shape or s3.size < 2:
        raise ValueError("sigma3 and sigma1 need equal length, at least 2 tests")
    order = np.argsort(s3, kind="stable")
    return s3[order], s1[order]


def tangent_friction_angles(sigma3, sigma1) -> np.ndarray:
    """Friction angle (deg) of the line tangent to each pair of successive Mohr circles.

    Appendix B: for each CCS test a straight line is drawn tangent to its
    circle and to the circle of the test at the next lower pressure (line AB
    for CCS1 with the UCS circle, BC for CCS2 with CCS1, ...), and its slope
    is the friction angle at that pressure.  Tests are sorted by ``sigma3``;
    element k belongs to the pair (k, k+1), i.e. to the (k+1)-th pressure.

    With centre c = (s1 + s3)/2 and radius r = (s1 - s3)/2, a line at angle
    phi tangent to both circles satisfies sin(phi) = (r2 - r1) / (c2 - c1).
    NaN where no such line exists (equal pressures, or one circle inside the
    other, |sin(phi)| > 1).
    """
    s3, s1 = _pairs(sigma3, sigma1)
    c, r = (s1 + s3) / 2.0, (s1 - s3) / 2.0
    dc, dr = np.diff(c), np.diff(r)
    with np.errstate(divide="ignore", invalid="ignore"):
        sin_phi = dr / dc
    sin_phi = np.where((dc > 0) & (np.abs(sin_phi) <= 1.0), sin_phi, np.nan)
    return np.degrees(np.arcsin(sin_phi))


def tangent_lines(sigma3, sigma1) -> list[tuple[float, float]]:
    """The Appendix B tangent lines as (friction angle in degrees, intercept tau at sigma_n = 0).

    One per pair of successive circles, in the order of :func:`tangent_friction_angles`.  A line
    tau = b + sigma_n tan(phi) touches a circle (c, r) when its distance from the centre is r:
    b = r / cos(phi) - c tan(phi), taken on the lower-pressure circle.  (NaN, NaN) where no
    tangent exists.
    """
    s3, s1 = _pairs(sigma3, sigma1)
    c, r = (s1 + s3) / 2.0, (s1 - s3) / 2.0
    out = []
    for k, phi in enumerate(tangent_friction_angles(s3, s1)):
        if np.isnan(phi):
            out.append((float("nan"), float("nan")))
            continue
        p = np.radians(phi)
        out.append((float(phi), float(r[k] / np.cos(p) - c[k] * np.tan(p))))
    return out


@dataclass(frozen=True)
class MohrCoulombFit:
    """Linear Mohr-Coulomb envelope: tau = cohesion_Pa + sigma_n * tan(friction_angle_deg)."""

    cohesion_Pa: float
    friction_angle_deg: float
    ucs_fit_Pa: float  # intercept of sigma1 = ucs + q * sigma3
    q: float  # slope (1 + sin phi) / (1 - sin phi)
    r2: float

    def as_dict(self) -> dict:
        return asdict(self)


def mohr_coulomb_fit(sigma3, sigma1) -> MohrCoulombFit:
    """Least-squares Mohr-Coulomb criterion from (sigma3, sigma1) failure pairs (Pa).

    Fits sigma1 = UCS_fit + q * sigma3 by ordinary least squares, then
    sin(phi) = (q - 1) / (q + 1) (inverse of q = (1 + sin phi)/(1 - sin phi))
    and c = UCS_fit * (1 - sin phi) / (2 cos phi).  One angle for the whole
    pressure range, unlike the pairwise angles of Appendix B; R^2 is that of
    the sigma1-sigma3 line (1 by construction for two tests).
    """
    s3, s1 = _pairs(sigma3, sigma1)
    if np.ptp(s3) == 0:
        raise ValueError("need at least two different confining pressures")
    fit = stats.linregress(s3, s1)
    q, ucs = float(fit.slope), float(fit.intercept)
    sin_phi = (q - 1.0) / (q + 1.0)
    phi = np.arcsin(sin_phi)
    cohesion = ucs * (1.0 - sin_phi) / (2.0 * np.cos(phi))
    r2 = 1.0 if s3.size == 2 else float(fit.rvalue**2)
    return MohrCoulombFit(float(cohesion), float(np.degrees(phi)), ucs, q, r2)


def envelope(cohesion, phi_deg, sigma_n) -> np.ndarray:
    """Shear stress on the Mohr-Coulomb line, tau = c + sigma_n tan(phi), in the units of c."""
    return cohesion + np.asarray(sigma_n, dtype=float) * np.tan(np.radians(phi_deg))


def mohr_circle(sigma3, sigma1, n: int = 181) -> tuple[np.ndarray, np.ndarray]:
    """Upper half of the Mohr circle of (sigma3, sigma1): arrays (sigma_n, tau) of n points.

    Points run from sigma3 (theta = 0) to sigma1 (theta = pi), tau >= 0, as in
    the usual Mohr diagram (Figure B-1).
    """
    c, r = (sigma1 + sigma3) / 2.0, (sigma1 - sigma3) / 2.0
    theta = np.linspace(0.0, np.pi, n)
    return c - r * np.cos(theta), r * np.sin(theta)
