"""The chapter 4 design as dempipe runs it, beside the seed's Table 4-1 and Eq. 4.2 (issue 17 item 4):

    python benchmarks/chapter4_doe.py SWEEP_FOLDER [TABLE_4_1.csv] > benchmarks/chapter4-doe.md

SWEEP_FOLDER: a finished `dempipe study sweep chapter4-doe ...` (its runs.csv and study.toml).
Both tables are fitted with the same formula, Eq. 4.2's (`dempipe.analysis.regression.EQ_4_2`), in
the seed's units (MSE in MPa, vertical load in kN per m, vx in m/s, mass in kg in the linear term
and t in the interaction), so each coefficient stands beside the seed's with both 95 % intervals
(t, on each table's residual), and the same terms fitted to the depth of cut. dempipe's fit takes
every finished cut as a row (a replicated design: the residual then holds the seed-to-seed scatter
as pure error, which a fit to the points' means would hide). The seed's trends (4.3: DOC up with
the load and down with vx; MSE up with the load) are read from the fitted coefficients: held (the
interval excludes 0 on the seed's side), not resolved (it holds 0), or reversed; and again on the
first 1, 2, ... replicates of each point, which measures the fewest replicates that resolve each."""
from __future__ import annotations

import argparse
import math
import pathlib
import sys
import tomllib

import pandas as pd

from dempipe.analysis.regression import EQ_4_2, fit_response_surface
from dempipe.study import rocks_line, written_by

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import seed_studies  # noqa: E402  (benchmarks/seed_studies.py: whole_cut, ENTRY)

DOC_FORMULA = EQ_4_2.replace("mse_MPa", "doc_mm")
FORMULAS = (("mse_MPa", EQ_4_2), ("doc_mm", DOC_FORMULA))
TRENDS = [("doc_mm", "vertical_load_kN", +1, "DOC up with the load"),
          ("doc_mm", "vx_m_per_s", -1, "DOC down with vx"),
          ("mse_MPa", "vertical_load_kN", +1, "MSE up with the load")]
MAX_PROJECTED = 10 ** 6  # an estimate of exactly 0: no number of replicates resolves it
# a failed cut's reason, by the words the cutting scene's checks write (scenes/cutting.py)
FAILURES = (("buried", "the cutter was buried"), ("no steady window", "no steady window"),
            ("not steady", "not steady"))


def seed_units(runs: pd.DataFrame) -> pd.DataFrame:
    """The finished cuts in Table 4-1's columns and units, with their point and replicate."""
    done = runs[runs["state"] == "done"]
    return pd.DataFrame({"point": done["point"], "replicate": done["replicate"],
                         "vx_m_per_s": done["vx_m_per_s"], "cutter_mass_t": done["mass_kg_per_m"] / 1e3,
                         "vertical_load_kN": done["wob_N_per_m"] / 1e3, "mse_MPa": done["mse_x_Pa"] / 1e6,
                         "doc_mm": done["mean_doc_m"] * 1e3})


def verdict(fit, term: str, sign: int) -> str:
    c = fit.coefficients.loc[term]
    if c["ci_low"] > 0 or c["ci_high"] < 0:
        return "held" if (c["estimate"] > 0) == (sign > 0) else "reversed"
    return "not resolved"


def failure_kind(reason: str) -> str:
    text = " ".join(str(reason).split())
    return next((kind for kind, words in FAILURES if words in text), "other")


def outcomes_by_level(runs: pd.DataFrame) -> list[str]:
    """Each factor level's cuts by outcome. A buried cut is a censored depth of cut (deeper than the
    cutter's face), not a missing one: the fits see only the finished cuts, so where burials
    gather at one level the finished cuts there understate its depth."""
    kinds = ["done"] + [k for k, _ in FAILURES] + ["other"]
    kind = runs["state"].where(runs["state"] == "done", runs["reason"].map(failure_kind))
    out = ["Every cut's outcome by factor level:", "",
           "| factor | level | cuts | " + " | ".join(kinds) + " |", "|---|---|---|" + "---|" * len(kinds)]
    for factor, scale, unit in (("vx_m_per_s", 1.0, "m/s"), ("mass_kg_per_m", 1e-3, "t/m"),
                                ("wob_N_per_m", 1e-3, "kN/m")):
        for level, grp in kind.groupby(runs[factor]):
            counts = grp.value_counts()
            out.append(f"| {factor} | {level * scale:g} {unit} | {len(grp)} | "
                       + " | ".join(str(int(counts.get(k, 0))) for k in kinds) + " |")
    return out + [""]


def fits_of(rows: pd.DataFrame) -> dict:
    """Each response's fit, or the reason it could not be fitted."""
    out = {}
    for name, formula in FORMULAS:
        try:
            out[name] = fit_response_surface(rows, formula)
        except ValueError as exc:
            out[name] = str(exc)
    return out


def by_replicates(ours: pd.DataFrame, replicates: int) -> list[tuple[int, int, dict]]:
    """(k, cuts, fits) on the first k replicates of every point, k = 1 .. replicates."""
    return [(k, int((ours["replicate"] <= k).sum()), fits_of(ours[ours["replicate"] <= k]))
            for k in range(1, replicates + 1)]


def fewest(series: list[tuple[int, int, dict]], response: str, term: str, sign: int):
    """The fewest replicates from which on the trend keeps the verdict of all of them (held, or
    reversed) at every larger k measured; None where all of them do not resolve it."""
    def said(fit) -> str:
        return "not fitted" if isinstance(fit, str) else verdict(fit, term, sign)

    final = said(series[-1][2][response])
    if final in ("not fitted", "not resolved"):
        return None
    out = None
    for k, _, fits in reversed(series):
        if said(fits[response]) != final:
            break
        out = k
    return out


def _cell(fit, term: str, sign: int) -> str:
    if isinstance(fit, str):
        return "not fitted"
    c = fit.coefficients.loc[term]
    return f"{verdict(fit, term, sign)}: {c['estimate']:.3g} ({c['ci_low']:.3g} to {c['ci_high']:.3g})"


def render(folder: pathlib.Path, table_4_1: pathlib.Path) -> str:
    runs = pd.read_csv(folder / "runs.csv")
    study = tomllib.loads((folder / "study.toml").read_text())
    replicates = int(study.get("replicates", 1))
    ours, seed = seed_units(runs), pd.read_csv(table_4_1)
    n_points = runs["point"].nunique()
    lines = [written_by(f"python benchmarks/chapter4_doe.py {folder} {table_4_1}") + f", from the sweep of `{study.get('scenario')}` with set = {study.get('set', [])}, "
             f"{replicates} replicate(s) a point: {len(ours)} of {len(runs)} cuts finished, on "
             f"{ours['point'].nunique()} of {n_points} points; wall time of every cut summed "
             f"{runs['wall_time_s'].sum() / 3600:.2f} h. {rocks_line(folder / r for r in runs['run'])}".rstrip(), ""]
    failed = runs[runs["state"] != "done"].assign(kind=lambda d: d["reason"].map(failure_kind))
    if len(failed):
        kinds = [k for k, _ in FAILURES] + ["other"]
        lines += ["The points where a cut failed (the reasons: runs.csv):", "",
                  f"| point | vx (m/s) | mass (t/m) | WOB (kN/m) | cuts done | {' | '.join(kinds)} |",
                  "|---|---|---|---|---|" + "---|" * len(kinds)]
        for p, grp in failed.groupby("point"):
            row = runs[runs["point"] == p].iloc[0]
            done = int(((runs["point"] == p) & (runs["state"] == "done")).sum())
            counts = grp["kind"].value_counts()
            lines.append(f"| {p} | {row['vx_m_per_s']:g} | {row['mass_kg_per_m'] / 1e3:g} | "
                         f"{row['wob_N_per_m'] / 1e3:g} | {done} of {replicates} | "
                         + " | ".join(str(int(counts.get(k, 0))) for k in kinds) + " |")
        lines.append("")
    lines += outcomes_by_level(runs)
    mine_all, theirs_all = fits_of(ours), fits_of(seed)
    for name, _ in FORMULAS:
        mine, theirs = mine_all[name], theirs_all[name]
        if isinstance(mine, str):
            lines.append(f"{name}: not fitted on dempipe's cuts: {mine}\n")
            continue
        lines += [f"## `{mine.formula}`", "",
                  f"dempipe: R^2 {mine.r_squared:.3f}, {mine.n_runs} cuts, residual sd {mine.residual_std:.3g}; "
                  f"the seed's Table 4-1: R^2 {theirs.r_squared:.3f}, {theirs.n_runs} points, residual sd "
                  f"{theirs.residual_std:.3g}.", "",
                  "| term | dempipe (95 % CI) | seed, Table 4-1 refitted (95 % CI) | same sign |", "|---|---|---|---|"]
        for term in mine.coefficients.index:
            a, b = mine.coefficients.loc[term], theirs.coefficients.loc[term]
            lines.append(f"| `{term}` | {a['estimate']:.4g} ({a['ci_low']:.3g} to {a['ci_high']:.3g}) | "
                         f"{b['estimate']:.4g} ({b['ci_low']:.3g} to {b['ci_high']:.3g}) | "
                         f"{'yes' if (a['estimate'] > 0) == (b['estimate'] > 0) else 'no'} |")
        lines.append("")
    series = by_replicates(ours, replicates)
    head = " | ".join(f"first {k} ({n} cuts)" for k, n, _ in series)
    lines += ["## The seed's trends, by the replicates they stand on", "",
              "Each cell: the verdict, the term's estimate and its 95 % interval, fitted on the first k "
              "replicates of every point (rock.seed 1 to k; the cuts of them that finished in brackets; the "
              "last column: all of them). The fewest replicates is so in this order of the seeds.", "",
              f"| trend | {head} | fewest replicates that resolve it | the seed's own table |",
              "|---|" + "---|" * len(series) + "---|---|"]
    per_replicate_h = runs["wall_time_s"].sum() / 3600 / replicates
    projections = []
    for response, term, sign, label in TRENDS:
        cells = " | ".join(_cell(fits[response], term, sign) for _, _, fits in series)
        k = fewest(series, response, term, sign)
        theirs = theirs_all[response]
        lines.append(f"| {label} | {cells} | {k if k else f'more than {replicates}'} | "
                     f"{verdict(theirs, term, sign)} |")
        fit = mine_all[response]
        if k is None and not isinstance(fit, str):
            need = projected_replicates(fit, term, replicates)
            projections.append(f"* {label}: none (its estimate is 0)" if need == MAX_PROJECTED else
                               f"* {label}: about {need} replicates a point, {need * per_replicate_h:.1f} h of cuts "
                               f"(this sweep's {per_replicate_h:.2f} h a replicate, summed over its cuts)")
    lines += whole_cut_doc(folder, runs, study)
    if projections:
        lines += ["", "Where the trend is not resolved, the replicates that would resolve it if its estimate held "
                  "(the interval narrows as one over the square root of the cuts, the share that finish as here; "
                  "the t quantile, which falls as cuts are added, is held, so this errs high):",
                  "", *projections]
    return "\n".join(lines) + "\n"


def whole_cut_doc(folder: pathlib.Path, runs: pd.DataFrame, study: dict) -> list[str]:
    """The depth of cut of every cut that was not buried, steady or not: its mean depth over the
    whole cut past the entry (seed_studies.whole_cut, x = ENTRY to the rock's end less the demo's
    margin), fitted with the DOC's formula on every such cut. Where a heavy cutter is still settling
    (or, as the 20 t/m ones do, flying in arcs longer than the rock after a chip's kick), the mean
    over the span is one phase of its motion: the phase is part of the scatter, not a steady depth."""
    if not any(o.startswith("rock.width=") for o in study.get("set", [])):
        return []
    x_hi = seed_studies.cut_end(study)
    rows = []
    for r in runs.itertuples():
        if r.state != "done" and failure_kind(r.reason) == "buried":
            continue  # censored: deeper than the face
        w = seed_studies.whole_cut(folder, r.run, x_hi)
        if w is not None:
            rows.append({"replicate": r.replicate, "vx_m_per_s": r.vx_m_per_s, "cutter_mass_t": r.mass_kg_per_m / 1e3,
                         "vertical_load_kN": r.wob_N_per_m / 1e3, "doc_mm": w["doc_m"] * 1e3})
    out = ["", f"## The depth of cut over every whole cut not buried (x = {1e3 * seed_studies.ENTRY:g} to "
           f"{1e3 * x_hi:g} mm)", "",
           f"Every cut that was not buried, steady or not: {len(rows)} cuts (`whole_cut_doc`: a settling cutter's "
           "mean over the span is one phase of its motion, part of the scatter).", ""]
    if not rows:
        return out + ["No cut's series to read.", ""]
    data = pd.DataFrame(rows)
    try:
        fit = fit_response_surface(data, DOC_FORMULA)
    except ValueError as exc:
        return out + [f"Not fitted: {exc}", ""]
    out += [f"R^2 {fit.r_squared:.3f}, {fit.n_runs} cuts, residual sd {fit.residual_std:.3g} mm.", "",
            "| trend | verdict: estimate (95 % CI) |", "|---|---|"]
    for response, term, sign, label in TRENDS:
        if response == "doc_mm":
            out.append(f"| {label} | {_cell(fit, term, sign)} |")
    return out + [""]


def projected_replicates(fit, term: str, replicates: int) -> int:
    """Replicates a point at which the term's 95 % interval would just exclude 0, were its estimate
    the truth: the half-width scales as 1 / sqrt(cuts), cuts as the replicates."""
    c = fit.coefficients.loc[term]
    half = (c["ci_high"] - c["ci_low"]) / 2
    est = abs(c["estimate"])
    return math.ceil(replicates * (half / est) ** 2 - 1e-9) if est > 0 else MAX_PROJECTED  # 1e-9: round-off


if __name__ == "__main__":
    here = pathlib.Path(__file__).resolve().parents[1]
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", type=pathlib.Path, metavar="STUDY_FOLDER")
    parser.add_argument("table_4_1", nargs="?", type=pathlib.Path, metavar="TABLE_4_1_CSV",
                        default=here.parent / "shared" / "reference" / "table_4_1_cutting_doe.csv")
    args = parser.parse_args()
    sys.stdout.write(render(args.folder, args.table_4_1))
