"""Figures (matplotlib, Agg, PNG) of what the analyses computed: each function takes arrays,
DataFrames or fit results and an output path, draws, writes the PNG and returns its path.

No analysis happens here and no run folder is read: the scenes (`Scene.figures`) read the files
and call `dempipe.analysis`, then hand the numbers to these functions. Quantities come in SI
and are drawn in the units a drilling engineer reads (mm, kN/m, MPa), said on every axis.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Mapping, Optional, Sequence

import matplotlib

matplotlib.use("Agg")  # files only: no display on a cluster node or in CI

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402

from .analysis import mohr  # noqa: E402

MM = 1e3  # m -> mm
KN = 1e-3  # N/m -> kN/m
MPA = 1e-6  # Pa -> MPa
DPI = 110


def _save(fig, out) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return out


def _arrays(*values):
    arrs = [np.asarray(v, dtype=float) for v in values]
    n = {a.shape for a in arrs}
    if len(n) != 1 or arrs[0].ndim != 1:
        raise ValueError(f"plot data must be 1-D arrays of equal length, got shapes {sorted(n)}")
    return arrs


def cutter_path(x, y, surface_y: float, out, *, study: Optional[tuple[float, float]] = None,
                rock_width: Optional[float] = None, title: str = "Cutter path") -> Path:
    """Cutting-edge height against its position (seed Figures 4.2, C-1): the original rock
    surface, the depth of cut below it and the study region (seed 4.2.3) shaded."""
    x, y = _arrays(x, y)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(x * MM, y * MM, lw=1, color="C0", label="cutting edge")
    x_hi = max(x.max(), rock_width or x.max())
    ax.axhline(surface_y * MM, color="0.4", ls="--", lw=1, label="original rock surface")
    if rock_width is not None:
        depth = max(surface_y - y.min(), 1e-12)
        ax.fill_between([0, rock_width * MM], (y.min() - 0.2 * depth) * MM, surface_y * MM, color="tan", alpha=0.3,
                        label="rock (before the cut)")
    if study is not None:
        ax.axvspan(study[0] * MM, study[1] * MM, color="C2", alpha=0.15, label="steady window")
    ax.set_xlim(min(x.min(), 0) * MM, x_hi * MM)
    ax.set_xlabel("cutter position x (mm)")
    ax.set_ylabel("cutting-edge height y (mm)")
    ax.set_title(title)
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out)


def forces(time, fx, fy, out, *, study_time: Optional[tuple[float, float]] = None,
           title: str = "Rock force on the cutter", wob: Optional[float] = None,
           window_means: Optional[dict] = None) -> Path:
    """Horizontal and vertical force of the rock on the cutter (per metre) against time; the steady
    window shaded, the WOB (force mode) and the window's means with their 95 % CIs drawn.
    ``window_means``: {"fx": (mean, half-width), "fy": (...)}, N/m."""
    t, fx, fy = _arrays(time, fx, fy)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(t * 1e3, fx * KN, lw=0.8, label="$F_x$ (horizontal)")
    ax.plot(t * 1e3, fy * KN, lw=0.8, label="$F_y$ (vertical)")
    if study_time is not None:
        ax.axvspan(study_time[0] * 1e3, study_time[1] * 1e3, color="C2", alpha=0.15, label="steady window")
        for i, (name, (mean, half)) in enumerate((window_means or {}).items()):
            span = np.array(study_time) * 1e3
            ax.fill_between(span, (mean - half) * KN, (mean + half) * KN, color=f"C{i}", alpha=0.35, lw=0)
            ax.plot(span, [mean * KN] * 2, color=f"C{i}", lw=1.5, ls="-",
                    label=f"window mean {name} ± 95 % CI")
    if wob is not None:
        ax.axhline(wob * KN, color="k", ls=":", lw=1, label="WOB")
    ax.axhline(0, color="0.3", lw=0.5)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("force per metre (kN/m)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out)


def displacements(time, curves: Mapping[str, object], out, *, title: str = "Vertical displacement") -> Path:
    """Displacement histories against time (seed Figs 5.8-5.9: the table's and the rock's):
    ``curves`` maps a label to a displacement series in m, drawn in um."""
    if not curves:
        raise ValueError("no displacements to plot")
    (t,) = _arrays(time)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for i, (label, y) in enumerate(curves.items()):
        (y,) = _arrays(y)
        ax.plot(t * 1e3, y * 1e6, lw=1.2 if i == 0 else 0.8, ls="-" if i == 0 else "--", label=label)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("displacement (um)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out)


def spectra(curves: Mapping[str, tuple], out, *, title: str = "Amplitude spectra",
            max_frequency_Hz: Optional[float] = None) -> Path:
    """One panel per signal (seed Figures 4.6-4.8, 4.11): ``curves`` maps a label with its unit,
    e.g. ``"vertical velocity vy (m/s)"``, to (frequency in Hz, one-sided amplitude)."""
    if not curves:
        raise ValueError("no spectra to plot")
    fig, axes = plt.subplots(len(curves), 1, figsize=(8, 2.3 * len(curves)), squeeze=False)
    for ax, (label, (freq, amp)) in zip(axes[:, 0], curves.items()):
        freq, amp = _arrays(freq, amp)
        keep = freq > 0  # log axis: the slow sinking and the mean are detrended away anyway
        ax.semilogx(freq[keep], amp[keep], lw=0.8)
        if max_frequency_Hz is not None:
            ax.set_xlim(right=max_frequency_Hz)
        ax.set_ylabel(f"amplitude\n{label}", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("frequency (Hz, log scale)")
    axes[0, 0].set_title(title)
    return _save(fig, out)


def _fit_line(ax, moduli, eps_from: float, label: str, color: str, ls: str) -> None:
    e = np.array([eps_from, moduli.strain_end])
    ax.plot(e * 1e3, (moduli.intercept_Pa + moduli.E_Pa * e) * MPA, color=color, ls=ls, lw=1.5,
            label=f"{label}: E = {moduli.E_Pa / 1e9:.3g} GPa")


def stress_strain(axial_strain, axial_stress, out, *, lateral_strain=None, half_peak=None, fit=None,
                  title: str = "Stress-strain", stress_label: str = "axial stress") -> Path:
    """Axial (and lateral) strain against stress with the E fits of Appendix A: the half-peak
    secant (from the first sample to point B, Eq. A.1) and a fitted line (Eq. A.3: the average
    modulus or the longest straight window); both are `dempipe.analysis.lab.ElasticModuli`."""
    eps, sig = _arrays(axial_strain, axial_stress)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(eps * 1e3, sig * MPA, color="k", lw=1, label="axial strain")
    if lateral_strain is not None:
        (lat,) = _arrays(lateral_strain)
        ax.plot(lat * 1e3, sig * MPA, color="0.5", lw=1, label="lateral strain")
        ax.axvline(0, color="0.3", lw=0.5)
    if half_peak is not None:
        _fit_line(ax, half_peak, float(eps[0]), "half-peak secant", "C3", "--")
        ax.plot(half_peak.strain_end * 1e3, (half_peak.intercept_Pa + half_peak.E_Pa * half_peak.strain_end) * MPA,
                "o", color="C3", ms=4)
    if fit is not None:
        label = {"average_modulus": "average modulus"}.get(fit.method, "linear fit")
        _fit_line(ax, fit, fit.strain_start, f"{label} (R$^2$ {fit.r2:.4f})", "C0", "-")
    ax.set_xlabel("strain (10$^{-3}$)")
    ax.set_ylabel(f"{stress_label} (MPa)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out)


def stress_strain_family(curves: Sequence[tuple[str, object, object]], out, *,
                         title: str = "Stress-strain at each confining pressure") -> Path:
    """Several (label, axial strain, axial stress) curves on one axis (CCS tests, seed 6.4)."""
    if not curves:
        raise ValueError("no curves to plot")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, eps, sig in curves:
        eps, sig = _arrays(eps, sig)
        ax.plot(eps * 1e3, sig * MPA, lw=1, label=label)
    ax.set_xlabel("axial strain (10$^{-3}$)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out)


def mohr_circles(sigma3, sigma1, out, *, fit=None, tangents: Optional[Iterable[tuple[float, float]]] = None,
                 title: str = "Mohr circles at failure") -> Path:
    """The failure circles (Appendix B, Figure B-1), the least-squares Mohr-Coulomb envelope
    (`analysis.mohr.MohrCoulombFit`) and the tangent lines of successive circles, given as
    (friction angle in degrees, intercept in Pa) from `analysis.mohr.tangent_lines`."""
    s3, s1 = _arrays(sigma3, sigma1)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, (a, b) in enumerate(zip(s3, s1)):
        sn, tau = mohr.mohr_circle(a, b)
        ax.plot(sn * MPA, tau * MPA, lw=1, color=f"C{k % 10}", label=f"$\\sigma_3$ = {a * MPA:.3g} MPa")
    sn = np.linspace(0, s1.max() * 1.05, 50)
    if fit is not None:
        ax.plot(sn * MPA, mohr.envelope(fit.cohesion_Pa, fit.friction_angle_deg, sn) * MPA, "k-", lw=1.5,
                label=f"Mohr-Coulomb: $\\phi$ = {fit.friction_angle_deg:.1f}°, c = {fit.cohesion_Pa * MPA:.3g} MPa")
    tangents = list(tangents or ())
    for phi, intercept in tangents:
        if np.isfinite(phi):
            ax.plot(sn * MPA, mohr.envelope(intercept, phi, sn) * MPA, ":", lw=1, color="0.35")
    if tangents:
        angles = ", ".join("none" if not np.isfinite(phi) else f"{phi:.1f}°" for phi, _ in tangents)
        ax.plot([], [], ":", color="0.35", label=f"tangent to successive circles: $\\phi$ = {angles}")
    ax.set_xlim(0, s1.max() * 1.05 * MPA)
    ax.set_ylim(0, 0.6 * (s1 - s3).max() * MPA + 1e-12)
    ax.set_aspect("equal")
    ax.set_xlabel("normal stress $\\sigma_n$ (MPa)")
    ax.set_ylabel("shear stress $\\tau$ (MPa)")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))  # beside: the lines fill the axes
    ax.grid(alpha=0.3)
    return _save(fig, out)


def response_surface_contour(predict, x_name: str, x_range: tuple[float, float], y_name: str,
                             y_range: tuple[float, float], out, *, fixed: Optional[Mapping[str, float]] = None,
                             points: Optional[pd.DataFrame] = None, z_label: str = "MSE (MPa)",
                             x_label: Optional[str] = None, y_label: Optional[str] = None,
                             title: str = "Response surface", n: int = 60) -> Path:
    """Contour of a fitted response (seed Figure 4.4b) over two factors, the others held at
    ``fixed``. ``predict`` maps a DataFrame of factor columns to predicted values (a fit's
    own predict, e.g. a statsmodels formula result's); ``points`` marks the runs (x, y columns)."""
    xs = np.linspace(*x_range, n)
    ys = np.linspace(*y_range, n)
    gx, gy = np.meshgrid(xs, ys)
    grid = pd.DataFrame({x_name: gx.ravel(), y_name: gy.ravel()})
    for k, v in (fixed or {}).items():
        grid[k] = v
    z = np.asarray(predict(grid), dtype=float).reshape(gx.shape)
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    cs = ax.contourf(gx, gy, z, levels=14, cmap="viridis")
    ax.contour(gx, gy, z, levels=cs.levels, colors="k", linewidths=0.3)
    fig.colorbar(cs, ax=ax, label=z_label)
    if points is not None and len(points):
        ax.plot(points[x_name], points[y_name], "w^", mec="k", ms=6, label="runs", clip_on=False, zorder=5)
        ax.legend(fontsize=8)
    ax.set_xlabel(x_label or x_name)
    ax.set_ylabel(y_label or y_name)
    held = ", ".join(f"{k} = {v:g}" for k, v in (fixed or {}).items())
    ax.set_title(title + (f" ({held})" if held else ""))
    return _save(fig, out)


def predicted_vs_actual(actual, predicted, out, *, label: str = "MSE (MPa)", r2: Optional[float] = None,
                        title: str = "Predicted vs. actual") -> Path:
    """Predicted against actual response with the 1:1 line (seed Figures 4.3, 4.9)."""
    a, p = _arrays(actual, predicted)
    fig, ax = plt.subplots(figsize=(5, 5))
    lo, hi = min(a.min(), p.min()), max(a.max(), p.max())
    pad = 0.05 * (hi - lo or 1)
    ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], "k--", lw=1, label="predicted = actual")
    ax.plot(a, p, "o", color="C0", label="runs" + (f" (R$^2$ = {r2:.3f})" if r2 is not None else ""))
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(f"actual {label}")
    ax.set_ylabel(f"predicted {label}")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out)


def _grouped(ax, x, y, groups, group_label: str, curve=None):
    if groups is None:
        groups = np.zeros(len(x), dtype=object)
        names = [None]
    else:
        groups = np.asarray(groups, dtype=object)
        names = list(dict.fromkeys(groups.tolist()))
    for k, g in enumerate(names):
        sel = groups == g
        order = np.argsort(x[sel])
        label = None if g is None else f"{group_label} {g}"
        ax.plot(x[sel][order], y[sel][order], "o-", color=f"C{k % 10}", lw=1, label=label)
    if curve is not None:
        cx, cy, clabel = curve
        ax.plot(cx, cy, "k--", lw=1, label=clabel)
    if any(n is not None for n in names) or curve is not None:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def rop_vs_wob(wob, rop, out, *, groups=None, group_label: str = "UCS", squared: bool = False,
               curve: Optional[tuple] = None, title: Optional[str] = None) -> Path:
    """ROP against WOB (seed Figure 6.21) or against WOB^2 (Figure 6.25, Maurer's linear law),
    one line per group (e.g. per material strength). WOB in N/m, ROP in m/s, drawn in kN/m and
    m/h; ``curve`` = (wob N/m, rop m/s, label) adds a fitted law."""
    w, r = _arrays(wob, rop)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    xs = (w * KN) ** 2 if squared else w * KN
    if curve is not None:
        cw = np.asarray(curve[0], dtype=float) * KN
        curve = ((cw ** 2 if squared else cw), np.asarray(curve[1], dtype=float) * 3600, curve[2])
    _grouped(ax, xs, r * 3600, groups, group_label, curve)
    ax.set_xlabel("WOB$^2$ ((kN/m)$^2$)" if squared else "WOB (kN/m)")
    ax.set_ylabel("ROP (m/h)")
    ax.set_title(title or ("ROP vs. WOB$^2$" if squared else "ROP vs. WOB"))
    return _save(fig, out)


def rop_vs_ucs(ucs, rop, out, *, groups=None, group_label: str = "WOB", inverse_square: bool = False,
               title: Optional[str] = None) -> Path:
    """ROP against rock strength (seed Figure 6.22) or against UCS^-2 (Figure 6.23), one line per
    group (e.g. per WOB). UCS in Pa, ROP in m/s; drawn in MPa (MPa^-2) and m/h."""
    s, r = _arrays(ucs, rop)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    xs = (s * MPA) ** -2 if inverse_square else s * MPA
    _grouped(ax, xs, r * 3600, groups, group_label)
    ax.set_xlabel("UCS$^{-2}$ (MPa$^{-2}$)" if inverse_square else "UCS (MPa)")
    ax.set_ylabel("ROP (m/h)")
    ax.set_title(title or ("ROP vs. UCS$^{-2}$" if inverse_square else "ROP vs. UCS"))
    return _save(fig, out)


def metric_vs_field(values, metrics: Mapping[str, object], out, *, field_label: str,
                    title: Optional[str] = None) -> Path:
    """Several runs' metrics against the one field they differ in, one panel per metric
    (label with unit -> values in the order of ``values``)."""
    (x,) = _arrays(values)
    if not metrics:
        raise ValueError("no metrics to plot")
    fig, axes = plt.subplots(len(metrics), 1, figsize=(6, 2.4 * len(metrics)), squeeze=False, sharex=True)
    order = np.argsort(x)
    # runs sharing a value differ in another field too: points, not a line through them
    style = "o-" if len(np.unique(x)) == len(x) else "o"
    for ax, (label, y) in zip(axes[:, 0], metrics.items()):
        (y,) = _arrays(y)
        ax.plot(x[order], y[order], style, lw=1)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(field_label)
    axes[0, 0].set_title(title or f"Runs against {field_label}")
    return _save(fig, out)


def particles(x, y, radius, out, *, types=None, bonds: Optional[np.ndarray] = None,
              highlight_type: Optional[int] = None, path: Optional[tuple] = None,
              title: str = "Particles") -> Path:
    """Disks at their true size (m, drawn in mm), coloured by atom type (``highlight_type``, e.g.
    the cutter's, in red); ``bonds`` = (n, 2) row indices of bonded pairs, drawn as lines;
    ``path`` = (x, y) of a trajectory overlaid."""
    x, y, r = _arrays(x, y, radius)
    aspect = max(np.ptp(y), 1e-9) / max(np.ptp(x), 1e-9)
    fig, ax = plt.subplots(figsize=(8, 8 * aspect + 1.0) if aspect < 1 else (8 / aspect + 1.0, 8))
    colors = np.full(len(x), "0.75", dtype=object)
    if types is not None:
        t = np.asarray(types)
        if highlight_type is not None:
            colors[t == highlight_type] = "C3"
    d = 2 * r * MM
    ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=np.column_stack([x, y]) * MM,
                                        offset_transform=ax.transData, facecolors=list(colors),
                                        edgecolors="0.3", linewidths=0.2))
    if bonds is not None and len(bonds):
        b = np.asarray(bonds, dtype=int)
        segs = np.stack([np.column_stack([x[b[:, 0]], y[b[:, 0]]]), np.column_stack([x[b[:, 1]], y[b[:, 1]]])], axis=1)
        ax.add_collection(LineCollection(segs * MM, colors="C0", linewidths=0.4))
    if path is not None:
        ax.plot(np.asarray(path[0]) * MM, np.asarray(path[1]) * MM, "C1-", lw=1, label="cutting edge")
        ax.legend(fontsize=8, loc="lower left")
    ax.set_xlim((x - r).min() * MM, (x + r).max() * MM)
    ax.set_ylim((y - r).min() * MM, (y + r).max() * MM)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title)
    return _save(fig, out)


def crack_map(x, y, modes, out, *, box: Optional[tuple[float, float, float, float]] = None,
              title: str = "Micro-cracks") -> Path:
    """Micro-cracks where they formed (m, drawn in mm): tension red, shear blue, as the seed's
    Figs 6.2, 6.11 and 6.12 draw them; ``modes`` 'tension' / 'shear' (others are left out);
    ``box`` = (x0, y0, x1, y1) of the specimen, outlined."""
    x, y = _arrays(x, y)
    modes = np.asarray(modes)
    fig, ax = plt.subplots(figsize=(4.5, 7))
    for mode, color in (("tension", "C3"), ("shear", "C0")):
        k = modes == mode
        ax.plot(x[k] * MM, y[k] * MM, ".", ms=2.5, color=color, label=f"{mode} ({int(k.sum())})")
    if box is not None:
        x0, y0, x1, y1 = (v * MM for v in box)
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "k-", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title)
    return _save(fig, out)


def speed_against_error(values, metric, run_time_s, rel_error, out, *, field_label: str, metric_label: str,
                        time_label: str = "run time (s)", reference_value=None,
                        title: Optional[str] = None) -> Path:
    """A convergence study (dempipe.study): left, the seed's Figure 5.2 (the metric on the left
    axis, the run time on the right, against the knob); right, speed against error (the metric's
    |relative error| against the most expensive run, in %, over the run time; each point labelled
    with its knob value)."""
    x, m, t, e = _arrays(values, metric, run_time_s, rel_error)
    order = np.argsort(x)
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2))
    fig.subplots_adjust(wspace=0.45)  # room for the twin axis' label between the panels
    left.plot(x[order], m[order], "o-", color="tab:blue", lw=1)
    left.set_xlabel(field_label)
    left.set_ylabel(metric_label, color="tab:blue")
    twin = left.twinx()
    twin.plot(x[order], t[order], "s--", color="tab:red", lw=1)
    twin.set_ylabel(time_label, color="tab:red")
    left.grid(alpha=0.3)
    left.set_title(f"{metric_label} and run time against {field_label}", fontsize=9)
    err = 100 * np.abs(e)
    right.plot(t, err, "o", color="tab:blue")
    for xi, ti, ei in zip(x, t, err):
        mark = " (reference)" if reference_value is not None and xi == reference_value else ""
        right.annotate(f"{xi:g}{mark}", (ti, ei), textcoords="offset points", xytext=(4, 4), fontsize=7)
    right.set_xscale("log")
    right.set_xlabel(time_label)
    right.set_ylabel(f"|error| of {metric_label} (%)")
    right.grid(alpha=0.3)
    right.set_title("Speed against error (error against the most expensive run)", fontsize=9)
    if title:
        fig.suptitle(title)
    return _save(fig, out)


def es_diagram(e, s, out, *, e_ci=None, s_ci=None, fit=None, labels=None, ucs: Optional[float] = None,
               title: str = "E-S diagram (Detournay & Defourny 1992)") -> Path:
    """Specific energy E against drilling strength S (MPa), each run with its 95 % CIs; the
    friction line E = E0 + mu S of ``fit`` (`analysis.es_diagram.EsFit`) and the UCS for scale."""
    e, s = _arrays(e, s)
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    ax.errorbar(s * 1e-6, e * 1e-6, xerr=None if s_ci is None else np.asarray(s_ci) * 1e-6,
                yerr=None if e_ci is None else np.asarray(e_ci) * 1e-6, fmt="o", capsize=3, label="runs")
    for xi, yi, text in zip(s, e, labels or []):
        ax.annotate(text, (xi * 1e-6, yi * 1e-6), textcoords="offset points", xytext=(5, 5), fontsize=8)
    if fit is not None:
        grid = np.linspace(min(0.0, s.min()), s.max() * 1.1, 50)
        ax.plot(grid * 1e-6, (fit.e0 + fit.mu * grid) * 1e-6, "C1-",
                label=f"E = {fit.e0 * 1e-6:.3g} + {fit.mu:.2f} S (R² {fit.r2:.2f})")
        ax.plot([fit.s_min * 1e-6], [fit.epsilon * 1e-6], "C3s", label=f"cutting point: ε ≈ {fit.epsilon * 1e-6:.3g} MPa")
    if ucs is not None:
        ax.axhline(ucs * 1e-6, color="0.4", ls="--", lw=1, label=f"UCS {ucs * 1e-6:.3g} MPa")
    ax.set_xlabel("drilling strength S = Fy / (w d) (MPa)")
    ax.set_ylabel("specific energy E = Fx / (w d) (MPa)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out)
