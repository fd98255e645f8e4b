"""The seed's chapter 5 studies as dempipe runs them, beside what the seed reports (issue 18):

    python benchmarks/seed_studies.py bhp-study SWEEP_FOLDER > benchmarks/bhp-study.md
    python benchmarks/seed_studies.py cleaning-study SWEEP_FOLDER > benchmarks/cleaning-study.md
    python benchmarks/seed_studies.py table-5-1 SWEEP_FOLDER [TABLE_5_1.csv] > benchmarks/table-5-1.md
    python benchmarks/seed_studies.py maurer-study SWEEP_FOLDER > benchmarks/maurer-study.md
    python benchmarks/seed_studies.py window-fj-wob SWEEP_FOLDER > benchmarks/window-fj-wob.md
    python benchmarks/seed_studies.py babatunde-study SWEEP_FOLDER > benchmarks/babatunde-study.md
    python benchmarks/seed_studies.py babatunde-rocks SWEEP_FOLDER --figure benchmarks/babatunde-rocks.png > benchmarks/babatunde-rocks.md
    python benchmarks/seed_studies.py maurer-fj-study SWEEP_FOLDER > benchmarks/maurer-fj-study.md

SWEEP_FOLDER: a finished `dempipe study sweep NAME ...` (its sweep.csv, runs.csv and study.toml).
Every level's numbers stand on the replicates that found a steady window (runs.csv, state done):
their mean and the Student t 95 % interval of their scatter, with their count. A ratio between two
levels carries the interval of the two means' standard errors combined (first order), t on the
pooled degrees of freedom. The cleaning study also draws the seed's Figures 5.5 and 5.6 from every
replicate whose deck ran to its end (a cut with no steady window still has its series), beside
the markdown: cleaning-study.png in the folder of the markdown's path given by --figure. The
flat-joint studies through the moving window (window-fj-wob, babatunde-study, babatunde-rocks, maurer-fj-study) also measure every
run's whole cut past its entry, steady or not (`whole_cut`): a flat-joint cut is often intermittent."""
from __future__ import annotations

import argparse
import math
import pathlib
import sys
import tomllib

import numpy as np
import pandas as pd
from scipy import stats

from dempipe.analysis.regression import fit_response_surface
from dempipe.analysis.steady import welch_difference
from dempipe.io.fix_print import read_fix_print
from dempipe.study import rocks_line, written_by

PSI = 6894.757  # Pa


def header(study: str, folder: pathlib.Path, extra: str = "") -> list[str]:
    spec = tomllib.loads((folder / "study.toml").read_text())
    runs = pd.read_csv(folder / "runs.csv")
    done = int((runs["state"] == "done").sum())
    cmd = f"python benchmarks/seed_studies.py {study} {folder}{extra}"
    # the study file that ran (the folder is sweep-NAME-HASH): a subset of a built-in study names itself
    ran = "-".join(folder.name.split("-")[1:-1]) or study
    subset = "" if ran == study else f" (a study file of its own: {spec.get('summary', '')})"
    return [written_by(cmd) + f", from `dempipe study sweep {ran}`{subset} "
            f"(scenario `{spec.get('scenario')}`, set = {spec.get('set', [])}, {spec.get('replicates', 1)} "
            f"replicates a point): {done} of {len(runs)} runs found a steady window; a run took "
            f"{runs['wall_time_s'].mean():.0f} s on average ({runs['wall_time_s'].sum() / 3600:.2f} h of runs in all). "
            f"{rocks_line(folder / r for r in runs['run'])}".rstrip(), ""]


def level(values) -> tuple[float, float, int]:
    """(mean, 95 % half-width, n) of the finite values: Student t on their scatter (nan for n < 2)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    n = len(v)
    if n == 0:
        return math.nan, math.nan, 0
    if n < 2:
        return float(v.mean()), math.nan, 1
    return float(v.mean()), float(stats.t.ppf(0.975, n - 1) * v.std(ddof=1) / math.sqrt(n)), n


def ratio(a: tuple, b: tuple) -> tuple[float, float]:
    """a / b of two levels (mean, half-width, n) and its 95 % half-width (first order)."""
    (ma, ha, na), (mb, hb, nb) = a, b
    if na < 2 or nb < 2 or mb == 0:
        return (ma / mb if mb else math.nan), math.nan
    se_a, se_b = ha / stats.t.ppf(0.975, na - 1), hb / stats.t.ppf(0.975, nb - 1)
    r = ma / mb
    se = abs(r) * math.sqrt((se_a / ma) ** 2 + (se_b / mb) ** 2)
    return r, float(stats.t.ppf(0.975, na + nb - 2) * se)


def fmt(m: float, h: float, n: int, scale: float = 1.0, digits: int = 3) -> str:
    if n == 0:
        return "-"
    text = f"{m * scale:.{digits}g}"
    return f"{text} ± {h * scale:.2g} ({n})" if np.isfinite(h) else f"{text} ({n})"


# the metrics the reports read: a sweep none of whose runs found a window has no such columns
METRICS = ("mrr_m2_per_s", "mean_doc_m", "mse_x_Pa", "mse_total_Pa", "removed_area_m2", "removed_area_total_m2",
           "rop_m_per_s", "rop_m_per_h")


def done_runs(folder: pathlib.Path) -> pd.DataFrame:
    runs = pd.read_csv(folder / "runs.csv")
    for c in METRICS:
        if c not in runs:
            runs[c] = np.nan
    return runs[runs["state"] == "done"]


# ---- bhp-study (seed 5.2.5) -------------------------------------------------------------------

def bhp_study(folder: pathlib.Path) -> str:
    runs = pd.read_csv(folder / "runs.csv")
    done = done_runs(folder)
    lines = header("bhp-study", folder)
    levels = sorted(runs["pressure_Pa"].unique())
    stats_at = {p: {k: level(done[done["pressure_Pa"] == p][k]) for k in ("mrr_m2_per_s", "mean_doc_m", "mse_x_Pa")}
                for p in levels}
    base = stats_at[levels[0]]["mrr_m2_per_s"]
    lines += ["| pressure (MPa) | runs done | MRR (10^-3 m^2/s) | MRR / MRR at 0 | DOC (mm) | MSE_x (MPa) |",
              "|---|---|---|---|---|---|"]
    for p in levels:
        s = stats_at[p]
        r, h = ratio(s["mrr_m2_per_s"], base)
        rel = "1 (the reference)" if p == levels[0] else f"{r:.2f} ± {h:.2f}"
        n_all = int((runs["pressure_Pa"] == p).sum())
        lines.append(f"| {p / 1e6:g} | {s['mrr_m2_per_s'][2]} of {n_all} | {fmt(*s['mrr_m2_per_s'], 1e3)} | "
                     f"{rel} | {fmt(*s['mean_doc_m'], 1e3)} | {fmt(*s['mse_x_Pa'], 1e-6)} |")
    lines += ["", "Each cell: mean ± 95 % half-width (replicates that found a steady window).", ""]
    r, h = ratio(stats_at[levels[-1]]["mrr_m2_per_s"], base)
    lines += [f"**At {levels[-1] / 1e6:g} MPa the MRR is {100 * (1 - r):.0f} ± {100 * h:.0f} % below its value "
              f"at {levels[0] / 1e6:g} MPa** (the seed: about 60 % less at 10 MPa).", ""]
    data = done[["pressure_Pa", "mrr_m2_per_s"]].copy()
    data["mrr"] = data["mrr_m2_per_s"] * 1e3
    fits = []
    for name, formula in (("log", "mrr ~ np.log(1 + pressure_Pa / 1e6)"), ("linear", "mrr ~ I(pressure_Pa / 1e6)")):
        try:
            fits.append((name, fit_response_surface(data, formula)))
        except ValueError as exc:
            lines.append(f"{name} fit: not fitted: {exc}")
    if fits:
        lines += ["Fitted on every replicate that found a window (MRR in 10^-3 m^2/s, p in MPa):", "",
                  "| model | term | estimate (95 % CI) | R^2 | residual sd |", "|---|---|---|---|---|"]
        for name, fit in fits:
            for term in fit.coefficients.index:
                c = fit.coefficients.loc[term]
                lines.append(f"| {name} | `{term}` | {c['estimate']:.4g} ({c['ci_low']:.3g} to {c['ci_high']:.3g}) | "
                             f"{fit.r_squared:.3f} | {fit.residual_std:.3g} |")
        lines.append("")
        top = levels[-1] / 1e6
        for name, fit in fits:
            a, b = fit.coefficients.iloc[0], fit.coefficients.iloc[1]
            x = math.log(1 + top) if name == "log" else top
            if b["ci_high"] < 0:
                verdict = "falls with the pressure (its interval is below 0)"
            elif b["ci_low"] > 0:
                verdict = "rises with the pressure (its interval is above 0)"
            else:
                verdict = "is not resolved (its interval holds 0)"
            lines.append(f"* {name}: the pressure term {verdict}; at {top:g} MPa the fit is "
                         f"{100 * b['estimate'] * x / a['estimate']:+.0f} % (the term's interval: "
                         f"{100 * b['ci_low'] * x / a['estimate']:+.0f} to {100 * b['ci_high'] * x / a['estimate']:+.0f} %) "
                         f"from its intercept; R^2 {fit.r_squared:.3f}.")
    return "\n".join(lines) + "\n"


# ---- cleaning-study (seed 5.2.4, Figures 5.5 and 5.6) -----------------------------------------

def series_of(folder: pathlib.Path, run: str):
    path = folder / run
    if not (path / "cutting_end.json").exists():  # the deck did not run to its end
        return None
    return read_fix_print(path / "cutting_series.txt")


def cleaning_study(folder: pathlib.Path, figure: pathlib.Path) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = pd.read_csv(folder / "runs.csv")
    done = done_runs(folder)
    runs["k"] = runs["max_bonds"].astype(str)
    done = done.assign(k=done["max_bonds"].astype(str))
    order = [k for k in ("0", "1", "2", "3", "any") if k in set(runs["k"])]
    lines = header("cleaning-study", folder, f" --figure {figure}")
    fig, (ax_v, ax_y) = plt.subplots(1, 2, figsize=(10, 4))
    ends, tips = {}, {}
    for k in order:
        curves = [s for s in (series_of(folder, r) for r in runs[runs["k"] == k]["run"]) if s is not None]
        if not curves:
            continue
        t_end = min(s["time"].iloc[-1] for s in curves)
        t = np.linspace(0.0, t_end, 200)
        area = np.array([np.interp(t, s["time"], s["removed_area"]) for s in curves]) * 1e6
        tip = np.array([np.interp(t, s["time"], s["y"]) for s in curves]) * 1e3
        for ax, y in ((ax_v, area), (ax_y, tip)):
            m = y.mean(axis=0)
            h = stats.t.ppf(0.975, len(y) - 1) * y.std(axis=0, ddof=1) / math.sqrt(len(y)) if len(y) > 1 else 0 * m
            line, = ax.plot(t * 1e3, m, label=f"k = {k} ({len(y)})")
            ax.fill_between(t * 1e3, m - h, m + h, color=line.get_color(), alpha=0.2)
        ends[k] = (level(area[:, -1]), t_end)
        tips[k] = level(tip[:, -1])
    ax_v.set(xlabel="time (ms)", ylabel="rock area removed (mm^2)", title="volume cleaned (seed Fig. 5.5)")
    ax_y.set(xlabel="time (ms)", ylabel="cutting edge y (mm)", title="the tip's position (seed Fig. 5.6)")
    for ax in (ax_v, ax_y):
        ax.legend(fontsize=8)
    fig.suptitle("cleaning-study: replicates' mean and 95 % band")
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=110)
    lines += [f"Figures 5.5 and 5.6 as dempipe draws them: `benchmarks/{figure.name}` (written with this file).", "",
              "| k (max bonds) | curves (runs that ran to the end) | area removed by the end of the shortest (mm^2) | "
              "steady windows | DOC (mm) | MSE_x (MPa) | removed area in the window (mm^2) |",
              "|---|---|---|---|---|---|---|"]
    for k in order:
        sel = done[done["k"] == k]
        doc, mse, win = (level(sel[c]) for c in ("mean_doc_m", "mse_x_Pa", "removed_area_m2"))
        (end, t_end) = ends.get(k, ((math.nan, math.nan, 0), math.nan))
        lines.append(f"| {k} | {end[2]} | {fmt(*end)} at {t_end * 1e3:.1f} ms | {doc[2]} of "
                     f"{int((runs['k'] == k).sum())} | {fmt(*doc, 1e3)} | {fmt(*mse, 1e-6)} | {fmt(*win, 1e6)} |")
    lines += ["", "Each cell: mean ± 95 % half-width (count).", "",
              "The seed's findings, level against level (the difference of the means against their combined "
              "95 % half-widths, sqrt(h1^2 + h2^2)):", "",
              "| levels | area removed: difference (mm^2) | | the edge's final height: difference (mm) | |",
              "|---|---|---|---|---|"]
    for a, b in zip(order, order[1:]):
        if a in ends and b in ends:
            da, ha = difference(ends[b][0], ends[a][0])
            dt, ht = difference(tips[b], tips[a])
            lines.append(f"| {a} -> {b} | {da:+.3g} ± {ha:.2g} | {resolved(da, ha)} | {dt:+.3g} ± {ht:.2g} | "
                         f"{resolved(dt, ht)} |")
    lines += ["", "The seed: the more restrictive the cleaning (smaller k), the less volume removed and the less "
              "penetration (a higher edge), with k = 2 and any overlapping at its particle size."]
    return "\n".join(lines) + "\n"


def difference(a: tuple, b: tuple) -> tuple[float, float]:
    """a - b of two levels (mean, half-width, n) and the combined half-width."""
    return a[0] - b[0], math.hypot(a[1], b[1])


def resolved(d: float, h: float) -> str:
    if not np.isfinite(h):
        return "-"
    return ("more" if d > 0 else "less") + " (resolved)" if abs(d) > h else "within the intervals"


# ---- table-5-1 (seed 5.3.1) -------------------------------------------------------------------

def table_5_1(folder: pathlib.Path, reference: pathlib.Path) -> str:
    runs = pd.read_csv(folder / "runs.csv")
    done = done_runs(folder)
    seed = pd.read_csv(reference)
    lines = header("table-5-1", folder, f" {reference}")
    lines += ["| cutter friction | rock | runs done | removed in the window (mm^2) | removed by the end (mm^2) | "
              "MSE_x (MPa) | MSE_total (MPa) | seed: volume removed (mm^2) | seed: MSE_x | seed: MSE_total |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    cells = {}
    for _, s in seed.iterrows():
        bonded = s["particles"] == "cemented"
        sel = done[(np.isclose(done["cutter_friction"], s["cutter_friction"])) & (done["bonded"] == bonded)]
        n_all = int(((np.isclose(runs["cutter_friction"], s["cutter_friction"])) & (runs["bonded"] == bonded)).sum())
        c = {k: level(sel[k]) for k in ("removed_area_m2", "removed_area_total_m2", "mse_x_Pa", "mse_total_Pa")}
        cells[(s["cutter_friction"], bonded)] = (c, s)
        lines.append(f"| {s['cutter_friction']:g} | {s['particles']} | {c['mse_x_Pa'][2]} of {n_all} | "
                     f"{fmt(*c['removed_area_m2'], 1e6)} | {fmt(*c['removed_area_total_m2'], 1e6)} | "
                     f"{fmt(*c['mse_x_Pa'], 1e-6)} | {fmt(*c['mse_total_Pa'], 1e-6)} | "
                     f"{s['volume_removed_m3_per_m'] * 1e6:.0f} | {s['mse_x_Pa'] / 1e6:.2f} | {s['mse_total_Pa'] / 1e6:.2f} |")
    lines += ["", f"Each cell: mean ± 95 % half-width (count). The seed's pressure: "
              f"{seed['confining_pressure_psi'].iloc[0]:g} psi = {seed['confining_pressure_psi'].iloc[0] * PSI / 1e6:.2f} MPa; "
              "its rock and cut length are not the demo's, so its columns compare by ratio:", "",
              "| ratio | dempipe (95 % CI) | seed |", "|---|---|---|"]
    def show(r, h):
        return f"{r:.2f} ± {h:.2f}" if np.isfinite(h) else f"{r:.2f} (a single replicate: no interval)"

    keys = (("mse_x_Pa", "mse_x_Pa"), ("removed_area_m2", "volume_removed_m3_per_m"),
            ("removed_area_total_m2", "volume_removed_m3_per_m"))
    for f in sorted({k[0] for k in cells}, reverse=True):
        if (f, True) in cells and (f, False) in cells:
            (cl, sl), (cb, sb) = cells[(f, False)], cells[(f, True)]
            for key, ref in keys:
                lines.append(f"| loose / cemented, {key}, friction {f:g} | {show(*ratio(cl[key], cb[key]))} | "
                             f"{sl[ref] / sb[ref]:.2f} |")
    for bonded in (True, False):
        if (0.1, bonded) in cells and (0.5, bonded) in cells:
            (c1, s1), (c5, s5) = cells[(0.1, bonded)], cells[(0.5, bonded)]
            for key, ref in keys[1:]:
                lines.append(f"| friction 0.1 / 0.5, {key}, {'cemented' if bonded else 'loose'} | "
                             f"{show(*ratio(c1[key], c5[key]))} | {s1[ref] / s5[ref]:.2f} |")
    failed = runs[runs["state"] != "done"]
    if len(failed):
        lines += ["", "The runs that found no steady window, and why:", ""]
        for (f, bonded), group in failed.groupby(["cutter_friction", "bonded"]):
            why = group["reason"].astype(str).map(lambda r: "buried (the edge deeper than the face is high)"
                                                  if "buried" in r else "no steady window" if "no drilling metrics" in r
                                                  else " ".join(r.split())[:120])
            counts = ", ".join(f"{n} {w}" for w, n in why.value_counts().items())
            lines.append(f"* friction {f:g}, {'cemented' if bonded else 'loose sand'}: {counts}")
    return "\n".join(lines) + "\n"


# ---- maurer-study (seed 6.5; Maurer 1966) ------------------------------------------------------

def maurer_study(folder: pathlib.Path) -> str:
    import warnings

    from dempipe.analysis.maurer import maurer_fit
    from dempipe.components.material import load_material

    runs = pd.read_csv(folder / "runs.csv")
    done = done_runs(folder)
    ucs = {m: load_material(m).targets.ucs for m in runs["material"].unique()}
    lines = header("maurer-study", folder)
    lines += ["| rock | UCS target (MPa) | WOB (kN/m) | WOB / UCS (mm) | runs done | ROP (m/h) | DOC (mm) |",
              "|---|---|---|---|---|---|---|"]
    for (m, w), _ in runs.groupby(["material", "wob_N_per_m"], sort=False):
        sel = done[(done["material"] == m) & (done["wob_N_per_m"] == w)]
        n_all = int(((runs["material"] == m) & (runs["wob_N_per_m"] == w)).sum())
        rop, doc = level(sel["rop_m_per_h"]), level(sel["mean_doc_m"])
        lines.append(f"| {m} | {ucs[m] / 1e6:.3g} | {w / 1e3:.4g} | {w / ucs[m] * 1e3:.3g} | {rop[2]} of {n_all} | "
                     f"{fmt(*rop)} | {fmt(*doc, 1e3)} |")
    lines += ["", "Each cell: mean ± 95 % half-width (count).", ""]
    data = done[done["rop_m_per_s"] > 0]
    fits = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # an exponent a rock alone cannot identify: said below
        try:
            fits.append(("all rocks: a and b", maurer_fit(data["rop_m_per_s"], data["wob_N_per_m"],
                                                           data["material"].map(ucs))))
        except ValueError as exc:
            lines.append(f"all rocks: not fitted: {exc}")
        for m in ucs:
            sel = data[data["material"] == m]
            try:
                fits.append((f"{m} alone: a", maurer_fit(sel["rop_m_per_s"], sel["wob_N_per_m"], ucs[m])))
            except ValueError as exc:
                lines.append(f"{m}: not fitted: {exc}")
    lines += ["ln ROP = ln k + a ln WOB - b ln UCS, least squares on every replicate that found a window "
              "(`dempipe.analysis.maurer.maurer_fit`); Maurer: a = b = 2.", "",
              "| fit | runs | a (95 % CI) | b (95 % CI) | R^2 |", "|---|---|---|---|---|"]
    for name, f in fits:
        b = f"{f.b:.3g} ({f.b_ci[0]:.3g} to {f.b_ci[1]:.3g})" if np.isfinite(f.b) else "- (one UCS)"
        lines.append(f"| {name} | {f.n_points} | {f.a:.3g} ({f.a_ci[0]:.3g} to {f.a_ci[1]:.3g}) | {b} | "
                     f"{f.r_squared:.3f} |")
    lines.append("")
    for name, f in fits[:1]:
        for label, value, ci in (("a (WOB)", f.a, f.a_ci), ("b (UCS)", f.b, f.b_ci)):
            held = "holds 2" if ci[0] <= 2 <= ci[1] else f"excludes 2 ({'below' if ci[1] < 2 else 'above'})"
            lines.append(f"* {label}: {value:.3g}, its interval {held}.")
    return "\n".join(lines) + "\n"


# ---- a whole cut past its entry, steady or not (the flat-joint rocks through the window) ---------

ENTRY = 0.02  # m: two 10 mm tiles, past the demo's 7-14 mm entry transient (cutting-demo.toml)


DEMO_MARGIN = 0.006  # m: cutting-demo's study.margin, the cut's end short of the right wall


def cut_end(study: dict) -> float:
    """Where a study of the demo's cut stops measuring: its window's cut length, or without the
    window its rock's width, less the demo's margin (from the study file's `set`)."""
    sets = dict(o.split("=", 1) for o in study.get("set", []))
    length = sets["window.cut_length"] if sets.get("window.enabled") == "true" else sets["rock.width"]
    return float(length) - DEMO_MARGIN


def whole_cut(folder: pathlib.Path, run: str, x_hi: float):
    """A run's cut from ENTRY to x_hi whether or not it found a steady window (its deck ran to its
    end): the Appendix C ROP from the cutter's depth (batch-means 95 % interval of the mean depth,
    over the span's time), the rock removed per metre of cut (d removed_area / dx, its batch-means
    ratio interval), the contact fraction. None when the deck did not run to its end."""
    import json

    from dempipe.analysis import drilling, steady

    s = series_of(folder, run)
    if s is None:
        return None
    surface = json.loads((folder / run / "cutting_start.json").read_text())["surface_y"]
    reg = s[(s["x"] >= ENTRY) & (s["x"] <= x_hi)]
    if len(reg) < drilling.MIN_WINDOW_SAMPLES:
        return None
    t, x, y = (reg[c].to_numpy(dtype=float) for c in ("time", "x", "y"))
    span = t[-1] - t[0]
    doc = steady.mean_ci(surface - y)
    removed = steady.ratio_ci(np.diff(reg["removed_area"].to_numpy(dtype=float)), np.diff(x))
    return {"rop_m_per_h": drilling.m_per_s_to_m_per_h(drilling.rop_appendix_c(x, y, t, surface)),
            "rop_ci95": drilling.m_per_s_to_m_per_h(doc.half_width / span),
            "doc_m": doc.value, "doc_ci95": doc.half_width,
            "removed_depth_m": removed.value, "removed_ci95": removed.half_width,
            # Appendix C's form on the rock removed instead of the tip's depth (the depth removed over
            # the time): never negative when a chip throws the cutter above the surface
            "rop_removed_m_per_h": drilling.m_per_s_to_m_per_h(removed.value / span),
            "rop_removed_ci95": drilling.m_per_s_to_m_per_h(removed.half_width / span),
            "contact_fraction": float(np.mean(np.hypot(reg["fx"], reg["fy"]) > 0)),
            "above_fraction": float(np.mean(y > surface)),
            # the cut per independent depth sample (span / the batch means' effective count): how far
            # the depth stays correlated, against the settle rule's window and the cut
            "doc_correlation_m": float((x[-1] - x[0]) / doc.n_eff) if doc.n_eff > 0 else math.nan}


def whole_cuts(folder: pathlib.Path):
    """A window study's runs (runs.csv), the end of the span measured (the cut less the demo's
    study.margin) and every run's `whole_cut` over it."""
    x_hi = cut_end(tomllib.loads((folder / "study.toml").read_text()))
    runs = pd.read_csv(folder / "runs.csv")
    return runs, x_hi, {r.run: whole_cut(folder, r.run, x_hi) for r in runs.itertuples()}


# ---- babatunde-study (seed 5.3.2, 6.4: Table 5-2, Figs 5.12-5.17, 6.16-6.17) ---------------------

POWERS = ("low", "medium", "high")


def proportionality(per_mm) -> tuple[str, str]:
    """The seed's finding at one WOB (6.4: up to a WOB the ROP gained is proportional to the amplitude,
    beyond it the powers' order changes) read from each power's gain per mm of amplitude, [(power,
    value, 95 % half-width)]: (kind, text), kind "proportional", "differs" or "not shown"; ("", "")
    when fewer than two powers have a value and an interval."""
    finite = [(n, v, hw) for n, v, hw in per_mm if np.isfinite(v) and np.isfinite(hw)]
    if len(finite) < 2:
        return "", ""
    common = max(v - hw for _, v, hw in finite) <= min(v + hw for _, v, hw in finite)
    up = [n for n, v, hw in finite if v > hw]
    down = [n for n, v, hw in finite if v < -hw]
    if not common:
        return "differs", "differs between powers beyond the intervals (not proportional to A)"
    if up and not down:
        return "proportional", ("is the same for every power within the intervals, and resolved above 0 at "
                + ", ".join(up) + ": consistent with the gain proportional to A (the seed's low-WOB finding)")
    return "not shown", ("overlaps between powers, but "
            + (f"the table slows the cut beyond its interval at {', '.join(down)}" if down else
               "no power's gain is resolved above 0") + ": proportionality not shown")


def babatunde_study(folder: pathlib.Path) -> str:
    """ROP, normalised ROP (ROP / A) and the gain over the table-less cut per WOB, frequency and power,
    every run's whole cut past its entry (`whole_cut`: a flat-joint cut seldom holds a steady window
    through 100 mm); one run a point, so each carries its own batch-means interval, and a gain the
    two runs' intervals combined (independent runs: half-widths in quadrature)."""
    runs, x_hi, cuts = whole_cuts(folder)
    lines = header("babatunde-study", folder)
    lines += [f"ROP in m/h (Appendix C: the cutter's mean depth of cut over the time), over every run's cut from "
              f"{ENTRY * 1e3:.0f} mm to {x_hi * 1e3:.0f} mm whether or not it held a steady window, ± its batch-means 95 % "
              f"half-width; n-ROP = ROP / A (m/h per mm of table amplitude, Babatunde's normalisation); gain = ROP - "
              f"the same WOB's ROP without the table, ± the two intervals in quadrature; gain / A per mm. '-': the "
              f"deck did not run to its end.", ""]

    def rop(sel):
        if len(sel) != 1 or cuts.get(sel.iloc[0]["run"]) is None:
            return math.nan, math.nan
        c = cuts[sel.iloc[0]["run"]]
        return c["rop_m_per_h"], c["rop_ci95"]

    verdicts = []
    for f in sorted(runs.loc[runs["amplitude_m"] > 0, "frequency_Hz"].unique()):
        amps = sorted(runs.loc[(runs["amplitude_m"] > 0) & (runs["frequency_Hz"] == f), "amplitude_m"].unique())
        names = dict(zip(amps, POWERS)) if len(amps) == 3 else {a: f"{a * 1e3:.3g} mm" for a in amps}
        lines += [f"**{f:g} Hz** (amplitudes: " + ", ".join(f"{names[a]} {a * 1e3:.4g} mm" for a in amps) + ")", "",
                  "| WOB (kN/m) | ROP, no table | " + " | ".join(f"{names[a]}: ROP / n-ROP / gain / gain per mm" for a in amps) + " |",
                  "|---|---|" + "---|" * len(amps)]
        for w in sorted(runs["wob_N_per_m"].unique()):
            r0, h0 = rop(runs[(runs["wob_N_per_m"] == w) & (runs["amplitude_m"] == 0)])
            cells, per_mm = [], []
            for a in amps:
                r, h = rop(runs[(runs["wob_N_per_m"] == w) & (runs["frequency_Hz"] == f) & (runs["amplitude_m"] == a)])
                if not np.isfinite(r):
                    cells.append("-")
                    continue
                g, hg = r - r0, math.hypot(h, h0)
                a_mm = a * 1e3
                per_mm.append((names[a], g / a_mm, hg / a_mm))
                cells.append(f"{r:.3g} ± {h:.2g} / {r / a_mm:.3g} / {g:+.3g} ± {hg:.2g} / {g / a_mm:+.3g} ± {hg / a_mm:.2g}"
                             if np.isfinite(g) else f"{r:.3g} ± {h:.2g} / {r / a_mm:.3g} / - / -")
            lines.append(f"| {w / 1e3:g} | " + (f"{r0:.3g} ± {h0:.2g}" if np.isfinite(r0) else "-") + " | " + " | ".join(cells) + " |")
            _, verdict = proportionality(per_mm)
            if verdict:
                verdicts.append(f"* {f:g} Hz, WOB {w / 1e3:g} kN/m: the gain per mm of amplitude " + verdict)
        lines.append("")
    lines += ["Every run's cut (the same span): whether it held a steady window (MSER-5 and the settled-DOC "
              "rule), the share of samples with the cutter touching rock and with its tip above the surface, and the "
              "rock removed per metre of cut (d removed_area / dx, mm, ± its batch-means half-width):", "",
              "| WOB (kN/m) | f (Hz) | A (mm) | steady window | contact | tip above the surface | removed depth (mm) |",
              "|---|---|---|---|---|---|---|"]
    for r in runs.sort_values(["wob_N_per_m", "frequency_Hz", "amplitude_m"]).itertuples():
        c = cuts.get(r.run)
        cell = "-" if c is None else (f"{c['contact_fraction']:.2f} | {c['above_fraction']:.2f} | "
                                      f"{c['removed_depth_m'] * 1e3:.3g} ± {c['removed_ci95'] * 1e3:.2g}")
        lines.append(f"| {r.wob_N_per_m / 1e3:g} | {r.frequency_Hz:g} | {r.amplitude_m * 1e3:.4g} | "
                     f"{'yes' if r.state == 'done' else 'no'} | {cell if c else '- | - | -'} |")
    lines += ["", "What the seed's finding needs (up to a WOB, gain proportional to A; beyond it, the powers' order "
              "changing), point by point:", ""] + (verdicts or ["* no WOB has two powers whose decks ran to their end"])
    return "\n".join(lines) + "\n"


def seed_pattern(kinds: list[str]) -> str:
    """The seed's finding over the WOBs in order (6.4): proportional up to a WOB, the powers' gains
    differing beyond it, each WOB's kind from `proportionality`."""
    n = len(kinds)
    for k in range(1, n):
        if kinds[:k] == ["proportional"] * k and kinds[k:] == ["differs"] * (n - k):
            return "held: proportional to A up to a WOB, differing between powers beyond it"
    if "proportional" not in kinds and "differs" not in kinds:
        return "not shown: no WOB resolves the gains per mm (none proportional, none differing)"
    return "not held in the seed's order (" + ", ".join(k or "-" for k in kinds) + ", by WOB)"


def gain_interval(table: list[float], base: list[float]) -> tuple[float, float]:
    """The table's mean ROP less the base's, and its 95 % half-width from the specimens' scatter:
    Welch's t interval when both stand on two or more specimens; a table on one specimen against a
    base on n carries the base's scatter twice, t(n-1) s sqrt(1 + 1/n) (one specimen measures no
    scatter of its own, so the table's is taken as the base's); nan when the base has one."""
    nt, nb = len(table), len(base)
    if nt == 0 or nb == 0:
        return math.nan, math.nan
    g = float(np.mean(table) - np.mean(base))
    if nb < 2:
        return g, math.nan
    if nt == 1:
        return g, float(stats.t.ppf(0.975, nb - 1) * np.std(base, ddof=1) * math.sqrt(1 + 1 / nb))
    return welch_difference(table, base)


def babatunde_rocks(folder: pathlib.Path, figure: pathlib.Path) -> str:
    """Figs 6.16, 6.19, 6.20: per rock, the table-less base on several specimens (rock.seed) and each
    power on one, every run's whole cut past its entry (`whole_cut`), and the figures: per rock, n-ROP
    and the gain per mm against WOB for each power (the png at `figure`). The base is the seeds' mean ±
    the Student t interval of their scatter; a power's gain over it is `gain_interval`'s."""
    runs, x_hi, cuts = whole_cuts(folder)
    spec = tomllib.loads((folder / "study.toml").read_text())
    sets = dict(o.split("=", 1) for o in spec.get("set", []))
    f = float(sets.get("shaking.frequency", "nan"))
    lines = header("babatunde-rocks", folder, f" --figure {figure}")
    lines += [f"Figures 6.16, 6.19 and 6.20 as dempipe draws them: `benchmarks/{figure.name}` (written with this file; "
              f"top: n-ROP against WOB, the ROP's interval over A (below); bottom: the gain per mm of amplitude, with "
              f"its interval).", ""]
    drawn = {}  # rock -> power -> [(WOB, n-ROP, its half-width, gain per mm, its half-width)]
    lines += [f"ROP in m/h (Appendix C: the cutter's mean depth of cut over the time), over every run's cut from "
              f"{ENTRY * 1e3:.0f} mm to {x_hi * 1e3:.0f} mm whether or not it held a steady window; the table at {f:g} Hz. "
              f"No table: each specimen's ROP ± its batch-means 95 % half-width, then their mean ± the Student t 95 % "
              f"interval of their scatter (n). Each power: ROP ± its batch-means half-width on one specimen, or the "
              f"specimens' mean ± their t interval (n) / n-ROP = ROP / A (m/h per mm, Babatunde's normalisation) / gain "
              f"over the base's mean ± on one specimen t(n-1) s sqrt(1 + 1/n) (s the base specimens' standard "
              f"deviation: one specimen against the mean of n), on several Welch's t interval / gain per mm of "
              f"amplitude. '-': the deck did not run to its end.", ""]

    def rop(run):
        c = cuts.get(run)
        return (c["rop_m_per_h"], c["rop_ci95"]) if c is not None else (math.nan, math.nan)

    # the specimen: the design's rock.seed factor (runs.csv's seed column is the replicates')
    runs = runs.assign(specimen=runs["rock_seed"] if "rock_seed" in runs else runs["seed"])
    summary, gains = [], []  # gains: (gain, its half-width) of every power at every WOB and rock
    for m in dict.fromkeys(runs["material"]):
        mine = runs[runs["material"] == m]
        amps = sorted(mine.loc[mine["amplitude_m"] > 0, "amplitude_m"].unique())
        names = dict(zip(amps, POWERS)) if len(amps) == 3 else {a: f"{a * 1e3:.3g} mm" for a in amps}
        seeds = sorted(mine.loc[mine["amplitude_m"] == 0, "specimen"].unique())
        columns = (["WOB (kN/m)"] + [f"no table, seed {k}" for k in seeds] + ["no table, mean"]
                   + [f"{names[a]}: ROP / n-ROP / gain / gain per mm" for a in amps])
        lines += [f"**{m}** (amplitudes: " + (", ".join(f"{names[a]} {a * 1e3:.4g} mm" for a in amps) or "none") + ")",
                  "", "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
        kinds, verdicts = [], []
        for w in sorted(mine["wob_N_per_m"].unique()):
            at = mine[mine["wob_N_per_m"] == w]
            plain = at[at["amplitude_m"] == 0]
            base = {k: rop(r) for k, r in zip(plain["specimen"], plain["run"])}
            values = [v for v, _ in base.values() if np.isfinite(v)]
            b, hb, nb = level(values)
            cells, per_mm = [], []
            for a in amps:
                table = [rop(run) for run in at.loc[at["amplitude_m"] == a, "run"]]
                table = [(v, h) for v, h in table if np.isfinite(v)]
                if not table:
                    cells.append("-")
                    continue
                # one specimen: its own batch-means interval; several: the t interval of their scatter
                r, h, nt = (table[0][0], table[0][1], 1) if len(table) == 1 else level([v for v, _ in table])
                a_mm = a * 1e3
                g, hg = gain_interval([v for v, _ in table], values)
                per_mm.append((names[a], g / a_mm, hg / a_mm))
                gains.append((g, hg))
                drawn.setdefault(m, {}).setdefault(names[a], []).append((w, r / a_mm, h / a_mm, g / a_mm, hg / a_mm))
                rop_cell = f"{r:.3g} ± {h:.2g}" + (f" ({nt})" if nt > 1 else "")
                cells.append(f"{rop_cell} / {r / a_mm:.3g} / {g:+.3g} ± {hg:.2g} / {g / a_mm:+.3g} ± {hg / a_mm:.2g}"
                             if np.isfinite(g) else f"{rop_cell} / {r / a_mm:.3g} / - / -")
            base_cells = [f"{base[k][0]:.3g} ± {base[k][1]:.2g}" if k in base and np.isfinite(base[k][0]) else "-"
                          for k in seeds]
            lines.append("| " + " | ".join([f"{w / 1e3:g}", *base_cells, fmt(b, hb, nb), *cells]) + " |")
            kind, verdict = proportionality(per_mm)
            kinds.append(kind)
            if verdict:
                verdicts.append(f"* {m}, WOB {w / 1e3:g} kN/m: the gain per mm of amplitude " + verdict)
        lines += [""] + verdicts + [""]
        summary.append(f"* {m}: the seed's finding {seed_pattern(kinds)}.")
    lines += ["Every run's cut (the same span): whether it held a steady window (MSER-5 and the settled-DOC rule), "
              "the share of samples with the cutter touching rock and with its tip above the surface, and the rock "
              "removed per metre of cut (d removed_area / dx, mm, ± its batch-means half-width):", "",
              "| rock | WOB (kN/m) | A (mm) | seed | steady window | contact | tip above the surface | removed depth (mm) |",
              "|---|---|---|---|---|---|---|---|"]
    rocks = list(dict.fromkeys(runs["material"]))
    for r in (runs.sort_values(["wob_N_per_m", "amplitude_m", "specimen"])
              .sort_values("material", key=lambda c: c.map(rocks.index), kind="stable").itertuples()):
        c = cuts.get(r.run)
        cell = ("- | - | -" if c is None else f"{c['contact_fraction']:.2f} | {c['above_fraction']:.2f} | "
                f"{c['removed_depth_m'] * 1e3:.3g} ± {c['removed_ci95'] * 1e3:.2g}")
        lines.append(f"| {r.material} | {r.wob_N_per_m / 1e3:g} | {r.amplitude_m * 1e3:.4g} | {r.specimen} | "
                     f"{'yes' if r.state == 'done' else 'no'} | {cell} |")
    lines += ["", "The seed's finding for each rock (Figs 6.16, 6.19, 6.20: proportional up to a WOB, the powers' "
              "order changing beyond it, 'independent of the rock type'), from the verdicts above in WOB order:", ""]
    lines += summary
    judged = [(g, h) for g, h in gains if np.isfinite(g) and np.isfinite(h)]
    if judged:
        up, down = sum(g > h for g, h in judged), sum(g < -h for g, h in judged)
        lines.append(f"* Over every rock, WOB and power: {up} of {len(judged)} gains resolved above 0 and {down} below "
                     f"(95 % intervals: about {0.05 * len(judged):.1f} of {len(judged)} would fall outside by chance "
                     f"with no effect at all).")
    draw_n_rop(drawn, f, figure)
    return "\n".join(lines) + "\n"


def draw_n_rop(drawn: dict, f: float, figure: pathlib.Path) -> None:
    """n-ROP and the gain per mm of amplitude against WOB, a column per rock (Figs 6.16, 6.19, 6.20)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rocks = list(drawn) or ["no run ran to its end"]
    fig, axes = plt.subplots(2, len(rocks), figsize=(4.2 * len(rocks), 6.5), squeeze=False, sharex=True)
    for j, m in enumerate(rocks):
        top, bottom = axes[0, j], axes[1, j]
        for k, (power, pts) in enumerate(drawn.get(m, {}).items()):
            w, n_rop, hn, g, hg = (np.array(c, dtype=float) for c in zip(*pts))
            off = (k - 1) * 1.5  # kN/m: the powers side by side at each WOB
            top.errorbar(w / 1e3 + off, n_rop, yerr=hn, marker="o", capsize=3, label=power)
            bottom.errorbar(w / 1e3 + off, g, yerr=np.nan_to_num(hg), marker="o", capsize=3, label=power)
        bottom.axhline(0.0, color="0.5", lw=0.8)
        top.set(title=f"{m}, {f:g} Hz", ylabel="n-ROP = ROP / A (m/h per mm)")
        bottom.set(xlabel="WOB (kN/m)", ylabel="gain over no table / A (m/h per mm)")
        top.legend(fontsize=8)
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=110)
    plt.close(fig)


# ---- window-fj-wob (issue 16 item 6: the flat-joint rock on a long windowed cut) ----------------

def pooled_seams(folder: pathlib.Path, run_names, width: float, band: float, force: str):
    """Fx or Fy near the seams (x = k W) against between them, the stretches of every run given
    pooled (one level: one population): dempipe.analysis.seams on the concatenated stretches."""
    from dempipe.analysis.seams import seam_signature

    xs, vs, offset = [], [], 0.0
    seams = []
    for name in run_names:
        s = series_of(folder, name)
        if s is None:
            continue
        x = s["x"].to_numpy()
        k = np.arange(1, int(x[-1] / width) + 1)
        # each run's stretches shifted past the last run's, so that no stretch spans two runs
        xs.append(x + offset)
        vs.append(s[force].to_numpy())
        seams.extend(k * width + offset)
        offset += (k[-1] + 1) * width if len(k) else width
    if len(seams) < 2:
        return None
    return seam_signature(np.concatenate(xs), np.concatenate(vs), seams, band)


def window_fj_wob(folder: pathlib.Path) -> str:
    spec = tomllib.loads((folder / "study.toml").read_text())
    sets = dict(o.split("=", 1) for o in spec.get("set", []))
    width, cut = float(sets["rock.width"]), float(sets["window.cut_length"])
    runs = pd.read_csv(folder / "runs.csv")
    done = done_runs(folder)
    for c in ("contact_fraction", "x_start_m", "x_end_m", "mean_fy_N_per_m", "mean_fx_N_per_m"):
        if c not in done:
            done[c] = np.nan
    lines = header("window-fj-wob", folder)
    lines += [f"medium-fj cut {cut * 1e3:.0f} mm in force mode through a window of {sets['window.tiles']} tiles of "
              f"{width * 1e3:.0f} mm. Steady share: the steady window's length over the cut up to the study "
              f"region's end (x_end). Each cell: the replicates' mean ± 95 % half-width (Student t over the "
              f"replicates that found a window; their count); in brackets, the single run's own batch-means "
              f"half-width where one run stands alone.", "",
              "| WOB (kN/m) | runs done | steady share | contact fraction | DOC (mm) | MSE_x (MPa) | mean Fy (kN/m) | Fy / WOB |",
              "|---|---|---|---|---|---|---|---|"]
    for w in sorted(runs["wob_N_per_m"].unique()):
        sel = done[done["wob_N_per_m"] == w]
        n_all = int((runs["wob_N_per_m"] == w).sum())
        share = level((sel["x_end_m"] - sel["x_start_m"]) / sel["x_end_m"])

        def cell(key, scale):
            m, h, n = level(sel[key])
            if n == 1 and f"{key}_ci95" in sel:
                return f"{m * scale:.3g} [± {float(sel[f'{key}_ci95'].iloc[0]) * scale:.2g}] (1)"
            return fmt(m, h, n, scale)
        fy = level(sel["mean_fy_N_per_m"] / w)
        lines.append(f"| {w / 1e3:g} | {share[2]} of {n_all} | {fmt(*share)} | {fmt(*level(sel['contact_fraction']))} | "
                     f"{cell('mean_doc_m', 1e3)} | {cell('mse_x_Pa', 1e-6)} | {cell('mean_fy_N_per_m', 1e-3)} | {fmt(*fy)} |")
    x_hi = cut - DEMO_MARGIN
    lines += ["", f"Every run's whole cut from {ENTRY * 1e3:.0f} to {x_hi * 1e3:.0f} mm, steady or not (`whole_cut`): the "
              f"Appendix C depth of cut from the cutter's tip and the rock removed per metre of cut (d removed_area / dx), "
              f"each ± its batch-means 95 % half-width, the shares of samples with the cutter touching rock and "
              f"with its tip above the surface (a cutter thrown off the rock), and the length of cut per independent "
              f"depth sample (the span over the batch means' effective count):", "",
              "| WOB (kN/m) | seed | steady window | DOC from the tip (mm) | removed depth (mm) | contact | tip above the surface | DOC correlated over (mm) |",
              "|---|---|---|---|---|---|---|---|"]
    for r in runs.sort_values(["wob_N_per_m", "seed"]).itertuples():
        c = whole_cut(folder, r.run, x_hi)
        if c is None:
            lines.append(f"| {r.wob_N_per_m / 1e3:g} | {r.seed} | {'yes' if r.state == 'done' else 'no'} | - | - | - | - | - |")
            continue
        lines.append(f"| {r.wob_N_per_m / 1e3:g} | {r.seed} | {'yes' if r.state == 'done' else 'no'} | "
                     f"{c['doc_m'] * 1e3:.3g} ± {c['doc_ci95'] * 1e3:.2g} | {c['removed_depth_m'] * 1e3:.3g} ± "
                     f"{c['removed_ci95'] * 1e3:.2g} | {c['contact_fraction']:.2f} | {c['above_fraction']:.2f} | "
                     f"{c['doc_correlation_m'] * 1e3:.3g} |")
    failed = runs[runs["state"] != "done"]
    if len(failed):
        lines += ["", "Runs with no steady window or not finished:", ""]
        lines += [f"* WOB {r.wob_N_per_m / 1e3:g} kN/m, seed {r.seed}: {r.state}: {str(r.reason)[:160]}" for r in failed.itertuples()]
    lines += ["", f"The seams (issue 16 item 2): Fx and Fy while the edge is within a max diameter (1 mm) of a seam "
              f"(x = k x {width * 1e3:.0f} mm) against between the seams, every stretch of the level's runs pooled "
              f"(`dempipe.analysis.seams`, Welch's 95 % interval on the stretches' means; runs whose deck ran to "
              f"its end, with or without a steady window):", "",
              "| WOB (kN/m) | force | near a seam (kN/m) | between (kN/m) | difference | resolved |", "|---|---|---|---|---|---|"]
    for w in sorted(runs["wob_N_per_m"].unique()):
        names = runs[runs["wob_N_per_m"] == w]["run"]
        for force in ("fx", "fy"):
            sig = pooled_seams(folder, names, width, 1e-3, force)
            if sig is None:
                lines.append(f"| {w / 1e3:g} | {force} | - | - | - | - |")
                continue
            lines.append(f"| {w / 1e3:g} | {force} | {sig.near.value / 1e3:.3g} ± {sig.near.half_width / 1e3:.2g} ({sig.near.batches}) | "
                         f"{sig.far.value / 1e3:.3g} ± {sig.far.half_width / 1e3:.2g} ({sig.far.batches}) | "
                         f"{sig.difference / 1e3:+.3g} ± {sig.half_width / 1e3:.2g} | {'yes' if sig.resolved else 'no'} |")
    return "\n".join(lines) + "\n"


# ---- maurer-fj-study (seed 6.5, Figs 6.21-6.25: the flat-joint concretes; Weak1 against Weak2) ------

def maurer_fj_study(folder: pathlib.Path) -> str:
    """ROP per rock and WOB from every run's whole cut past its entry (`whole_cut`), Weak1 against
    Weak2 at each WOB (Fig. 6.24), and Maurer's exponents fitted on the ROP of the rock removed (the
    tip's ROP is negative where a chip throws the cutter above the surface: no logarithm)."""
    import warnings

    from dempipe.analysis.maurer import maurer_fit
    from dempipe.components.material import load_material

    runs, x_hi, cuts = whole_cuts(folder)
    rocks = list(dict.fromkeys(runs["material"]))
    ucs = {m: load_material(m).targets.ucs for m in rocks}
    lines = header("maurer-fj-study", folder)
    lines += [f"Every run's cut from {ENTRY * 1e3:.0f} to {x_hi * 1e3:.0f} mm, steady or not (`whole_cut`), each ± its "
              f"batch-means 95 % half-width: ROP (tip), Appendix C from the cutter's depth of cut; ROP (removed), the "
              f"same form on the rock removed (d removed_area / dx over the time); the shares of samples with the "
              f"cutter touching rock and with its tip above the surface. One run a point; '-': the deck did not run "
              f"to its end.", "",
              "| rock | UCS target (MPa) | WOB (kN/m) | steady window | ROP, tip (m/h) | ROP, removed (m/h) | contact | tip above |",
              "|---|---|---|---|---|---|---|---|"]
    rows = []
    for r in runs.sort_values(["wob_N_per_m"]).sort_values("material", key=lambda c: c.map(rocks.index), kind="stable").itertuples():
        c = cuts.get(r.run)
        if c is None:
            lines.append(f"| {r.material} | {ucs[r.material] / 1e6:.3g} | {r.wob_N_per_m / 1e3:g} | "
                         f"{'yes' if r.state == 'done' else 'no'} | - | - | - | - |")
            continue
        rows.append({"material": r.material, "wob": r.wob_N_per_m, "rop": c["rop_removed_m_per_h"],
                     "h": c["rop_removed_ci95"]})
        lines.append(f"| {r.material} | {ucs[r.material] / 1e6:.3g} | {r.wob_N_per_m / 1e3:g} | "
                     f"{'yes' if r.state == 'done' else 'no'} | {c['rop_m_per_h']:.3g} ± {c['rop_ci95']:.2g} | "
                     f"{c['rop_removed_m_per_h']:.3g} ± {c['rop_removed_ci95']:.2g} | {c['contact_fraction']:.2f} | "
                     f"{c['above_fraction']:.2f} |")
    data = pd.DataFrame(rows, columns=["material", "wob", "rop", "h"])
    if {"weak1-fj", "weak2-fj"} <= set(rocks):
        lines += ["", "Weak1 against Weak2 (Fig. 6.24: the same targets; the seed's Weak2 cut slower), ROP (removed), "
                  "the difference ± the two runs' intervals in quadrature:", "",
                  "| WOB (kN/m) | weak1-fj | weak2-fj | weak2 - weak1 | resolved |", "|---|---|---|---|---|"]
        lower = higher = unresolved = 0
        diffs = []
        for w in sorted(data["wob"].unique()):
            one, two = (data[(data["material"] == m) & (data["wob"] == w)] for m in ("weak1-fj", "weak2-fj"))
            if len(one) != 1 or len(two) != 1:
                lines.append(f"| {w / 1e3:g} | - | - | - | - |")
                continue
            (r1, h1), (r2, h2) = (float(one["rop"].iloc[0]), float(one["h"].iloc[0])), (float(two["rop"].iloc[0]), float(two["h"].iloc[0]))
            d, hd = r2 - r1, math.hypot(h1, h2)
            diffs.append((d, hd))
            resolved = abs(d) > hd
            lower += resolved and d < 0
            higher += resolved and d > 0
            unresolved += not resolved
            lines.append(f"| {w / 1e3:g} | {r1:.3g} ± {h1:.2g} | {r2:.3g} ± {h2:.2g} | {d:+.3g} ± {hd:.2g} | "
                         f"{'yes' if resolved else 'no'} |")
        lines += ["", f"* Weak2 below Weak1 beyond the intervals at {lower} WOB(s), above at {higher}, not resolved at "
                  f"{unresolved}: the seed's finding (Weak2 the slower) "
                  + ("held at every WOB." if lower and not higher and not unresolved else
                     "contradicted." if higher and not lower else "not shown at each WOB alone.")]
        if len(diffs) >= 2:
            # over the WOB range, Fig. 6.24's reading: the mean of the differences, independent runs, so
            # their half-widths combine in quadrature (over the count)
            md = float(np.mean([d for d, _ in diffs]))
            mh = math.sqrt(sum(h * h for _, h in diffs)) / len(diffs)
            lines.append(f"* Over the {len(diffs)} WOBs, weak2 - weak1 on average: {md:+.3g} ± {mh:.2g} m/h: "
                         + ("Weak2 the slower, resolved (the seed's finding held over the range)." if md < -mh else
                            "Weak2 the faster, resolved (the seed's finding contradicted)." if md > mh else
                            "not resolved from 0."))
    lines += ["", "ln ROP = ln k + a ln WOB - b ln UCS on ROP (removed), least squares on every run whose deck ran to its "
              "end (`dempipe.analysis.maurer.maurer_fit`, the UCS each rock's target); Maurer: a = b = 2.", "",
              "| fit | runs | a (95 % CI) | b (95 % CI) | R^2 |", "|---|---|---|---|---|"]
    fits = []
    data = data[data["rop"] > 0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # an exponent a rock alone cannot identify: "- (one UCS)"
        groups = [("all rocks", data)]
        if "weak2-fj" in rocks:
            groups.append(("without weak2-fj (the seed: its micro-structure off the rule)", data[data["material"] != "weak2-fj"]))
        groups += [(f"{m} alone", data[data["material"] == m]) for m in rocks]
        for name, sel in groups:
            try:
                fits.append((name, maurer_fit(sel["rop"], sel["wob"], sel["material"].map(ucs))))
            except ValueError as exc:
                lines.append(f"| {name} | {len(sel)} | not fitted: {exc} | | |")
    for name, f in fits:
        b = f"{f.b:.3g} ({f.b_ci[0]:.3g} to {f.b_ci[1]:.3g})" if np.isfinite(f.b) else "- (one UCS)"
        lines.append(f"| {name} | {f.n_points} | {f.a:.3g} ({f.a_ci[0]:.3g} to {f.a_ci[1]:.3g}) | {b} | {f.r_squared:.3f} |")
    lines.append("")
    for name, f in fits[:1]:
        for label, value, ci in (("a (WOB)", f.a, f.a_ci), ("b (UCS)", f.b, f.b_ci)):
            if np.isfinite(value):
                held = "holds 2" if ci[0] <= 2 <= ci[1] else f"excludes 2 ({'below' if ci[1] < 2 else 'above'})"
                lines.append(f"* {name}, {label}: {value:.3g}, its interval {held}.")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    here = pathlib.Path(__file__).resolve().parent
    studies = {"bhp-study": bhp_study, "cleaning-study": cleaning_study, "table-5-1": table_5_1,
               "maurer-study": maurer_study, "window-fj-wob": window_fj_wob, "babatunde-study": babatunde_study,
               "babatunde-rocks": babatunde_rocks, "maurer-fj-study": maurer_fj_study}
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("study", choices=studies)
    parser.add_argument("folder", type=pathlib.Path, metavar="SWEEP_FOLDER")
    parser.add_argument("table", nargs="?", type=pathlib.Path, metavar="TABLE_5_1.csv",
                        help="table-5-1 only: the seed's Table 5-1 (default: ../shared/reference/table_5_1_loose_sand.csv)")
    parser.add_argument("--figure", type=pathlib.Path, help="cleaning-study and babatunde-rocks: where the figure goes")
    args = parser.parse_args()
    if args.table is not None and args.study != "table-5-1":
        parser.error(f"TABLE_5_1.csv is table-5-1's alone, not {args.study}'s")
    if args.figure is not None and args.study not in ("cleaning-study", "babatunde-rocks"):
        parser.error(f"--figure is for cleaning-study and babatunde-rocks, not {args.study}")
    if args.study in ("cleaning-study", "babatunde-rocks"):
        out = studies[args.study](args.folder, args.figure or here / f"{args.study}.png")
    elif args.study == "table-5-1":
        out = table_5_1(args.folder, args.table or here.parents[1] / "shared" / "reference" / "table_5_1_loose_sand.csv")
    else:
        out = studies[args.study](args.folder)
    sys.stdout.write(out)
