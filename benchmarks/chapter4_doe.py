"""The chapter 4 design as dempipe runs it, beside the seed's Table 4-1 and Eq. 4.2 (issue 17 item 4):

    python benchmarks/chapter4_doe.py SWEEP_FOLDER [TABLE_4_1.csv] > benchmarks/chapter4-doe.md

SWEEP_FOLDER: a finished `dempipe study sweep chapter4-doe ...` (its sweep.csv and study.toml).
Both tables are fitted with the same formula, Eq. 4.2's (`dempipe.analysis.regression.EQ_4_2`), in
the seed's units (MSE in MPa, vertical load in kN per m, vx in m/s, mass in kg in the linear term
and t in the interaction), so each coefficient stands beside the seed's with both 95 % intervals
(t, on each table's residual), and the same terms fitted to the depth of cut. The seed's trends
(4.3: DOC up with the load and down with vx; MSE up with the load) are read from the fitted
coefficients: held (the interval excludes 0 on the seed's side), not resolved (it holds 0), or
reversed."""
from __future__ import annotations

import datetime
import os
import pathlib
import platform
import sys
import tomllib

import pandas as pd

from dempipe.analysis.regression import EQ_4_2, fit_response_surface

DOC_FORMULA = EQ_4_2.replace("mse_MPa", "doc_mm")
TRENDS = [("doc_mm", "vertical_load_kN", +1, "DOC up with the load"),
          ("doc_mm", "vx_m_per_s", -1, "DOC down with vx"),
          ("mse_MPa", "vertical_load_kN", +1, "MSE up with the load")]


def seed_units(sweep: pd.DataFrame) -> pd.DataFrame:
    """The sweep's finished points in Table 4-1's columns and units."""
    done = sweep[sweep["state"] == "done"]
    return pd.DataFrame({"vx_m_per_s": done["vx_m_per_s"], "cutter_mass_t": done["mass_kg_per_m"] / 1e3,
                         "vertical_load_kN": done["wob_N_per_m"] / 1e3, "mse_MPa": done["mse_x_Pa"] / 1e6,
                         "doc_mm": done["mean_doc_m"] * 1e3})


def verdict(fit, term: str, sign: int) -> str:
    c = fit.coefficients.loc[term]
    if c["ci_low"] > 0 or c["ci_high"] < 0:
        return "held" if (c["estimate"] > 0) == (sign > 0) else "reversed"
    return "not resolved (the interval holds 0)"


def render(folder: pathlib.Path, table_4_1: pathlib.Path) -> str:
    sweep = pd.read_csv(folder / "sweep.csv")
    study = tomllib.loads((folder / "study.toml").read_text())
    ours, seed = seed_units(sweep), pd.read_csv(table_4_1)
    failed = sweep[sweep["state"] != "done"]
    lines = [f"Written by `python benchmarks/chapter4_doe.py {folder} {table_4_1}` on "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC ({platform.node() or 'vm'}, "
             f"{os.cpu_count()} cores), from the sweep of `{study.get('scenario')}` with set = {study.get('set', [])}, "
             f"{study.get('replicates', 1)} replicate(s) a point: {len(ours)} of {len(sweep)} points finished.", ""]
    for _, row in failed.iterrows():
        lines.append(f"* point {row['point']} (vx {row['vx_m_per_s']:g} m/s, {row['mass_kg_per_m'] / 1e3:g} t/m, "
                     f"{row['wob_N_per_m'] / 1e3:g} kN/m) failed: {' '.join(str(row['reason']).split())[:200]}")
    if len(failed):
        lines.append("")
    fits = {}
    for name, formula in (("mse_MPa", EQ_4_2), ("doc_mm", DOC_FORMULA)):
        try:
            fits[name] = (fit_response_surface(ours, formula), fit_response_surface(seed, formula))
        except ValueError as exc:
            lines.append(f"{name}: not fitted on dempipe's points: {exc}\n")
    for name, (mine, theirs) in fits.items():
        lines += [f"## `{mine.formula}`", "",
                  f"dempipe: R^2 {mine.r_squared:.3f}, {mine.n_runs} points, residual sd {mine.residual_std:.3g}; "
                  f"the seed's Table 4-1: R^2 {theirs.r_squared:.3f}, {theirs.n_runs} points, residual sd "
                  f"{theirs.residual_std:.3g}.", "",
                  "| term | dempipe (95 % CI) | seed, Table 4-1 refitted (95 % CI) | same sign |", "|---|---|---|---|"]
        for term in mine.coefficients.index:
            a, b = mine.coefficients.loc[term], theirs.coefficients.loc[term]
            lines.append(f"| `{term}` | {a['estimate']:.4g} ({a['ci_low']:.3g} to {a['ci_high']:.3g}) | "
                         f"{b['estimate']:.4g} ({b['ci_low']:.3g} to {b['ci_high']:.3g}) | "
                         f"{'yes' if (a['estimate'] > 0) == (b['estimate'] > 0) else 'no'} |")
        lines.append("")
    lines += ["## The seed's trends", "", "| trend | dempipe | the seed's own table |", "|---|---|---|"]
    for response, term, sign, label in TRENDS:
        if response in fits:
            mine, theirs = fits[response]
            lines.append(f"| {label} | {verdict(mine, term, sign)} | {verdict(theirs, term, sign)} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    here = pathlib.Path(__file__).resolve().parents[1]
    ref = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else here.parent / "shared" / "reference" / "table_4_1_cutting_doe.csv"
    sys.stdout.write(render(pathlib.Path(sys.argv[1]), ref))
