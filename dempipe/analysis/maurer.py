"""Maurer's drilling-rate law ROP = k WOB^a / UCS^b fitted on log-log axes (seed 6.5, Figures 6.21-6.25).

Maurer (1966, the seed's [44]) has ROP proportional to WOB^2 and to 1/S^2,
S the rock strength (UCS): a = b = 2.  The seed checks its runs against it
by plotting ROP against WOB^2 (Figure 6.25) and against UCS^-2 (6.23).
Here the exponents are estimated: ln ROP = ln k + a ln WOB - b ln UCS by
ordinary least squares (statsmodels), so a, b and ln k come with t-based
confidence intervals and R^2 is that of the log-log fit.

Units: any consistent ones (the 2D scene's WOB is the cutter's vertical
load, N per metre of thickness; UCS in Pa; ROP in m/s); a and b do not
depend on them, k does (k has the unit ROP UCS^b / WOB^a).

Identifiability: with one rock (UCS constant) the data say nothing about b,
and k cannot be told from UCS^b; then only a is estimated, ``b`` and ``k``
are NaN and ``prefactor`` is k / UCS^b at that UCS.  Likewise a constant WOB
leaves a unidentifiable.  Either exponent may instead be fixed by the caller
(e.g. b = 2, Maurer's value), which makes k identifiable again.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import statsmodels.api as sm

__all__ = ["MaurerFit", "maurer_fit"]

NAN_CI = (float("nan"), float("nan"))


@dataclass(frozen=True)
class MaurerFit:
    """ROP = k WOB^a / UCS^b on log-log axes.

    ``a``, ``b``: the exponents (NaN where not identifiable), each with a
    (low, high) confidence interval at ``confidence`` (a fixed exponent's is
    (value, value)).  ``k``: the coefficient, NaN unless both exponents are
    estimated or fixed.  ``prefactor``: exp of the fitted intercept, equal to
    k when k is identifiable, else k times the unidentified factor at the
    constant value (k / UCS^b for one UCS).  ``estimated``: which of a, b
    were fitted; ``note`` says in words what could not be identified.
    """

    k: float
    k_ci: tuple[float, float]
    a: float
    a_ci: tuple[float, float]
    b: float
    b_ci: tuple[float, float]
    prefactor: float
    r_squared: float
    n_points: int
    confidence: float
    estimated: tuple[str, ...]
    note: str
    wob_constant: float | None  # the single WOB of the data, when a is not identifiable
    ucs_constant: float | None  # the single UCS of the data, when b is not identifiable

    def predict(self, wob, ucs=None) -> np.ndarray:
        """ROP from the fit.  Where an exponent was not identifiable the fit only holds at its
        constant value; other values raise ValueError (``ucs`` may then be left out)."""
        wob = np.asarray(wob, dtype=float)
        rop = self.prefactor * np.ones_like(wob)
        if np.isnan(self.a):
            if not np.allclose(wob, self.wob_constant, rtol=1e-9):
                raise ValueError(f"a was not identifiable (all WOB = {self.wob_constant:g}); cannot predict other WOB")
        else:
            rop = rop * wob**self.a
        if np.isnan(self.b):
            if ucs is not None and not np.allclose(ucs, self.ucs_constant, rtol=1e-9):
                raise ValueError(f"b was not identifiable (all UCS = {self.ucs_constant:g}); cannot predict other UCS")
        else:
            if ucs is None:
                raise ValueError("ucs is needed: the fit has a UCS exponent")
            rop = rop / np.asarray(ucs, dtype=float) ** self.b
        return rop


def _positive(name, values, n=None):
    v = np.asarray(values, dtype=float).ravel()
    if n is not None and v.size == 1:
        v = np.full(n, v[0])
    if n is not None and v.size != n:
        raise ValueError(f"{name} has {v.size} values; the ROP has {n}")
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        bad = v[~(np.isfinite(v) & (v > 0))][0]
        raise ValueError(f"{name} = {bad:g}; allowed: finite and > 0 (the fit is on log axes)")
    return v


def maurer_fit(rop, wob, ucs, *, a: float | None = None, b: float | None = None,
               confidence: float = 0.95) -> MaurerFit:
    """Fit ROP = k WOB^a / UCS^b by least squares on log axes (seed 6.5, Maurer [44]).

    ``rop``, ``wob``, ``ucs``: one value per run (``ucs`` may be one number
    for a single rock).  ``a`` or ``b`` given: that exponent is held at the
    value instead of fitted.  An exponent neither given nor identifiable
    (its variable constant) is left out; the result's ``note`` says so, and
    a UserWarning says it too.
    Raises ValueError for non-positive values or too few runs for the
    unknowns plus an error estimate.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence!r}; allowed: between 0 and 1")
    rop = _positive("rop", rop)
    wob = _positive("wob", wob, rop.size)
    ucs = _positive("ucs", ucs, rop.size)
    log_rop, log_wob, log_ucs = np.log(rop), np.log(wob), np.log(ucs)
    offset = np.zeros_like(log_rop)
    columns, names, notes = [np.ones_like(log_rop)], ["ln_k"], []
    wob_constant = ucs_constant = None
    for name, fixed, logs, sign, var in (("a", a, log_wob, 1.0, "WOB"), ("b", b, log_ucs, -1.0, "UCS")):
        if fixed is not None:
            offset += sign * float(fixed) * logs
        elif np.ptp(logs) <= 1e-9:
            notes.append(f"{var} is constant ({np.exp(logs[0]):g}), so {name} is not identifiable and "
                         f"neither is k: prefactor is k times {var}^{'+' if sign > 0 else '-'}{name} at that {var}")
            if name == "a":
                wob_constant = float(np.exp(logs[0]))
            else:
                ucs_constant = float(np.exp(logs[0]))
        else:
            columns.append(sign * logs)
            names.append(name)
    if notes:
        warnings.warn("Maurer fit: " + "; ".join(notes), UserWarning, stacklevel=2)
    if rop.size <= len(columns):
        raise ValueError(f"{rop.size} runs cannot fit {len(columns)} unknowns ({', '.join(names)}) "
                         f"with an error estimate; need at least {len(columns) + 1}")
    result = sm.OLS(log_rop - offset, np.column_stack(columns)).fit()
    ci = result.conf_int(alpha=1.0 - confidence)
    est = dict(zip(names, result.params))
    cis = {n: (float(lo), float(hi)) for n, (lo, hi) in zip(names, ci)}

    def exponent(name, fixed):
        if fixed is not None:
            return float(fixed), (float(fixed), float(fixed))
        return (float(est[name]), cis[name]) if name in est else (float("nan"), NAN_CI)

    a_val, a_ci = exponent("a", a)
    b_val, b_ci = exponent("b", b)
    prefactor = float(np.exp(est["ln_k"]))
    identifiable = not notes
    # R^2 of ln ROP itself (with the fixed part included), so fixing an exponent does not inflate it.
    residual = log_rop - offset - result.fittedvalues
    total = log_rop - log_rop.mean()
    r_squared = float(1.0 - residual @ residual / (total @ total)) if total @ total > 0 else float("nan")
    return MaurerFit(
        k=prefactor if identifiable else float("nan"),
        k_ci=tuple(float(np.exp(v)) for v in cis["ln_k"]) if identifiable else NAN_CI,
        a=a_val, a_ci=a_ci, b=b_val, b_ci=b_ci,
        prefactor=prefactor,
        r_squared=r_squared,
        n_points=int(rop.size),
        confidence=float(confidence),
        estimated=tuple(n for n in names if n != "ln_k"),
        note="; ".join(notes) if notes else "a, b and k identified",
        wob_constant=wob_constant,
        ucs_constant=ucs_constant,
    )
