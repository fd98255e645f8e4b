"""Self-contained HTML reports of run folders (`dempipe report`): one page per run (metrics,
scenario, warnings, figures), or one page comparing several runs (their metrics side by side
and figures against the field they differ in).

Figures are embedded as base64 PNG and the style sheet is inline: the page opens anywhere, with
no network and no files beside it. Every text that comes from a folder is HTML-escaped.
"""

from __future__ import annotations

import base64
import html
import json
import math
import tempfile
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import pandas as pd

from . import plots
from .errors import InputError
from .postprocess import FIGURES, analyze_run, open_run, unfinished
from .runs import METRICS, read_metrics
from .errors import field_help
from .scenes import SCENES

# headline metrics per scene for comparison figures: key -> (label with unit, factor to that unit)
HEADLINES = {
    "cutting": {"mean_doc_m": ("mean DOC (mm)", 1e3), "mse_x_Pa": ("MSE_x (MPa)", 1e-6),
                "mse_total_work_Pa": ("MSE_total, work (MPa)", 1e-6), "rop_m_per_h": ("ROP (m/h)", 1.0)},
    "ucs": {"ucs_Pa": ("UCS (MPa)", 1e-6), "young_fit_Pa": ("E, average modulus (GPa)", 1e-9),
            "poisson_fit": ("Poisson's ratio, average moduli (-)", 1.0)},
    "tension": {"tensile_strength_Pa": ("tensile strength (MPa)", 1e-6),
                "young_tension_fit_Pa": ("E in tension (GPa)", 1e-9)},
    "ccs": {"friction_angle_deg": ("friction angle (deg)", 1.0), "cohesion_Pa": ("cohesion (MPa)", 1e-6)},
    "specimen": {"porosity_2d": ("2D porosity (-)", 1.0), "mean_coordination": ("mean coordination (-)", 1.0)},
}

STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.5em 0; }
td, th { border: 1px solid #ccc; padding: 2px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } td.num { text-align: right; font-family: monospace; }
.warn { background: #fff4d6; border: 1px solid #e0b84a; padding: 0.5em 1em; }
.state { font-family: monospace; } figure { margin: 1em 0; } figcaption { font-size: 0.85em; color: #555; }
img { max-width: 100%; border: 1px solid #ddd; } .scroll { overflow-x: auto; }
"""
# marks the page when an embedded figure failed to decode (the browser test reads it)
CHECK_SCRIPT = """<script>
window.addEventListener('load', function () {
  var broken = Array.prototype.filter.call(document.images, function (i) { return !i.naturalWidth; });
  document.body.setAttribute('data-images', broken.length ? 'broken:' + broken.length : 'ok');
});
</script>"""


@dataclass
class RunReport:
    """What a page shows of one run folder."""

    path: Path
    scene: str
    state: str
    scenario: dict
    material: dict
    metrics: dict
    figures: list[Path]
    warnings: list[str] = field(default_factory=list)


def collect(run_dir, force: bool = False, draw: bool = True) -> RunReport:
    """A run folder's report contents: its metrics.json (computed first, as `dempipe analyze`
    does, when missing) and, with ``draw``, its figures drawn again into figures/ from its files.
    An unfinished folder is refused unless ``force``."""
    run = open_run(run_dir)
    why = unfinished(run)
    if why is not None and not force:
        raise InputError(f"{run.path}: not reported, {why} (--force reports what is there)")
    extra = []
    try:
        metrics = read_metrics(run.path) if (run.path / METRICS).exists() else None
    except ValueError:
        metrics = None  # damaged: refused above unless forced; computed again from the files
    if metrics is None:
        result = analyze_run(run.path, force=force, figures=draw)
        metrics, figures = result.metrics, result.figures
        extra = [w for w in result.warnings if w not in metrics.get("warnings", [])]
    elif not draw:
        figures = []
    else:
        out_dir = run.path / FIGURES
        out_dir.mkdir(exist_ok=True)
        try:
            figures = run.scene.figures(run.path, run.scenario, run.material, run.prepared, metrics, out_dir)
        except (FileNotFoundError, ValueError) as exc:
            figures, extra = [], [f"figures not drawn: {exc}"]
    state = run.status["state"]
    if state == "absent":
        state = "run outside dempipe (no status.json)" + ("" if why is None else f"; {why}")
    elif why is not None:
        state = why
    return RunReport(run.path, run.scene.name, state,
                     tomllib.loads((run.path / "scenario.toml").read_text()),
                     tomllib.loads((run.path / "material.toml").read_text()),
                     metrics, list(figures), list(metrics.get("warnings", [])) + extra)


def flatten(d: dict, prefix: str = "") -> dict:
    """Nested dict -> {"a.b": value}, as `--set` names fields."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _fmt(v) -> str:
    if isinstance(v, bool) or v is None:
        return "—" if v is None else str(v).lower()
    if isinstance(v, float):
        return "NaN" if math.isnan(v) else f"{v:.5g}"
    if isinstance(v, (list, tuple)):
        return ", ".join(_fmt(x) for x in v)
    return str(v)


def _readable(key: str, v) -> str:
    """The value again in engineering units where the key says it is in Pa (every such metric does:
    dempipe.metric_keys)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (isinstance(v, float) and math.isnan(v)):
        return ""
    if key.endswith("_Pa"):
        return f"{v / 1e9:.4g} GPa" if abs(v) >= 1e9 else f"{v / 1e6:.4g} MPa"
    if key.endswith("_m") and abs(v) < 1:
        return f"{v * 1e3:.4g} mm"
    return ""


def _e(text) -> str:
    return html.escape(str(text))


def _table(rows, header) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(
        f'<td class="num">{_e(c)}</td>' if i else f"<td>{_e(c)}</td>" for i, c in enumerate(r)) + "</tr>"
        for r in rows)
    return f'<div class="scroll"><table><tr>{head}</tr>{body}</table></div>'


def _metrics_table(metrics: dict) -> str:
    rows = [(k, _fmt(v), _readable(k, v)) for k, v in sorted(metrics.items())
            if k not in ("warnings", "tests") and not isinstance(v, dict)]
    parts = [_table(rows, ["metric", "value (SI)", "also"])]
    tests = metrics.get("tests")
    if isinstance(tests, list) and tests:  # CCS: one column per test
        keys = sorted({k for t in tests for k, v in t.items() if k != "warnings" and not isinstance(v, (dict, list))})
        parts.append("<p>Per test:</p>" + _table([[k] + [_fmt(t.get(k)) for t in tests] for k in keys],
                                                 ["metric"] + [f"test {i + 1}" for i in range(len(tests))]))
    return "".join(parts)


def _figure(path: Path, caption: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return (f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{_e(caption)}</figcaption></figure>")


def _warnings(warnings: list[str]) -> str:
    if not warnings:
        return ""
    return '<div class="warn"><b>Warnings</b><ul>' + "".join(f"<li>{_e(w)}</li>" for w in warnings) + "</ul></div>"


def _page(title: str, body: str) -> str:
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>'
            f"<style>{STYLE}</style></head><body><h1>{_e(title)}</h1>{body}{CHECK_SCRIPT}</body></html>\n")


def run_page(rep: RunReport) -> str:
    """One run: state, warnings, metrics, scenario summary, figures."""
    sc = flatten(rep.scenario)
    body = [f'<p>Folder <span class="state">{_e(rep.path)}</span><br>State: <span class="state">{_e(rep.state)}'
            f"</span></p>", _warnings(rep.warnings)]
    if rep.scenario.get("summary"):
        body.append(f"<p>Scenario summary (the scenario file's own words; --set overrides may differ): "
                    f"<i>{_e(rep.scenario['summary'])}</i></p>")
    body.append("<h2>Metrics</h2>" + _metrics_table(rep.metrics))
    body.append("<h2>Figures</h2>" + ("".join(_figure(p, p.stem.replace("_", " ")) for p in rep.figures)
                                      or "<p>none</p>"))
    mat = flatten(rep.material)
    body.append(f"<h2>Scenario</h2><p>Scene <b>{_e(rep.scene)}</b>, material <b>{_e(rep.material.get('name'))}</b>"
                f" (calibrated: {_e(_fmt(rep.material.get('calibrated')))}).</p>"
                "<details><summary>every field of the resolved scenario</summary>"
                + _table([(k, _fmt(v)) for k, v in sc.items() if k != "summary"], ["field", "value"])
                + "</details><details><summary>the material</summary>"
                + _table([(k, _fmt(v)) for k, v in mat.items()], ["field", "value"]) + "</details>")
    return _page(f"dempipe report: {rep.scene} run {rep.path.name}", "".join(body))


def varied_fields(reports: list[RunReport]) -> list[str]:
    """Scenario fields (dotted) whose values are not the same in every run, plus `material`
    where the materials' contents differ."""
    flat = [flatten(r.scenario) for r in reports]
    keys = sorted(set().union(*flat) - {"summary"})
    out = [k for k in keys if len({json.dumps(f.get(k)) for f in flat}) > 1]
    if len({json.dumps(r.material, sort_keys=True) for r in reports}) > 1 and "material" not in out:
        out.append("material")
    return out


def comparison_figures(reports: list[RunReport], varied: list[str], out_dir: Path) -> list[tuple[Path, str]]:
    """Headline metrics against each numeric field the runs differ in (same scene only); for
    cuts, ROP against WOB and WOB^2 (Maurer's law, seed 6.5) and against the rock's UCS."""
    scenes = {r.scene for r in reports}
    if len(scenes) != 1:
        return []
    scene = scenes.pop()
    heads = {k: v for k, v in HEADLINES.get(scene, {}).items() if all(k in r.metrics for r in reports)}
    out = []
    for name in varied:
        values = [flatten(r.scenario).get(name) for r in reports]
        if not heads or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            continue
        metrics = {label: [r.metrics[k] * f for r in reports] for k, (label, f) in heads.items()}
        meaning = field_help(SCENES[scene].scenario_model, tuple(name.split("."))).split("; allowed")[0]
        out.append((plots.metric_vs_field(values, metrics, out_dir / f"vs_{name}.png", field_label=name),
                    f"headline metrics against {name}" + (f" ({meaning})" if meaning else "")))
    if scene == "cutting" and all("rop_m_per_s" in r.metrics for r in reports):
        wob = [flatten(r.scenario)["cutter.wob"] for r in reports]
        ucs = [r.material["targets"]["ucs"] for r in reports]
        rop = [r.metrics["rop_m_per_s"] for r in reports]
        strength = [f"{u / 1e6:.3g} MPa" for u in ucs]
        if len(set(wob)) > 1:
            curve = maurer_curve(rop, wob, ucs)
            out.append((plots.rop_vs_wob(wob, rop, out_dir / "rop_wob.png", groups=strength, curve=curve),
                        "ROP against WOB, one line per rock strength (seed Figure 6.21)"))
            out.append((plots.rop_vs_wob(wob, rop, out_dir / "rop_wob2.png", groups=strength, squared=True,
                                         curve=curve), "ROP against WOB squared (seed Figure 6.25)"))
        if len(set(ucs)) > 1:
            out.append((plots.rop_vs_ucs(ucs, rop, out_dir / "rop_ucs.png", groups=[f"{w / 1e3:.3g} kN/m" for w in wob]),
                        "ROP against the rock's target UCS, one line per WOB (seed Figure 6.22)"))
    if scene == "cutting":
        out += response_surface_figures(reports, varied, out_dir)
    return out


# the cut's factors of seed Eq. 4.2 (vertical load, speed, mass, mass x speed), in its units
SURFACE_FACTORS = {"cutter.wob": ("wob_kN_per_m", 1e-3, "WOB (kN/m)"),
                   "cutter.vx": ("vx_m_per_s", 1.0, "horizontal speed $V_x$ (m/s)"),
                   "cutter.mass": ("mass_t_per_m", 1e-3, "cutter mass (t/m)")}


def response_surface_figures(reports: list[RunReport], varied: list[str], out_dir: Path) -> list[tuple[Path, str]]:
    """Seed Figures 4.3 and 4.4b on the runs: MSE_x fitted to the Eq. 4.2 factors that vary
    (analysis.regression; the mass x speed term where both vary), predicted against actual and a
    contour over the first two factors, the others held at their mean. None where the runs are
    too few for the terms plus an error estimate."""
    from .analysis.regression import fit_response_surface

    factors = [f for f in SURFACE_FACTORS if f in varied]
    if len(factors) < 2 or not all("mse_x_Pa" in r.metrics for r in reports):
        return []
    cols = {SURFACE_FACTORS[f][0]: [flatten(r.scenario)[f] * SURFACE_FACTORS[f][1] for r in reports] for f in factors}
    table = pd.DataFrame(dict(cols, mse_x_MPa=[r.metrics["mse_x_Pa"] * 1e-6 for r in reports]))
    terms = list(cols)
    if "cutter.vx" in factors and "cutter.mass" in factors:
        terms.append("mass_t_per_m:vx_m_per_s")
    if len(reports) < len(terms) + 2:
        return []
    fit = fit_response_surface(table, "mse_x_MPa ~ " + " + ".join(terms))
    # Figure 4.4's axes (speed, mass) where both vary
    axes = ["cutter.vx", "cutter.mass"] if {"cutter.vx", "cutter.mass"} <= set(factors) else factors[:2]
    (xc, _, xl), (yc, _, yl) = (SURFACE_FACTORS[f] for f in axes)
    held = {c: float(table[c].mean()) for c in cols if c not in (xc, yc)}
    return [
        (plots.predicted_vs_actual(fit.actual, fit.fitted, out_dir / "mse_predicted.png", label="MSE_x (MPa)",
                                   r2=fit.r_squared, title="Predicted vs. actual MSE_x (seed Figure 4.3)"),
         f"MSE_x fitted as {fit.formula} (R^2 = {fit.r_squared:.3f}, {fit.n_runs} runs)"),
        (plots.response_surface_contour(fit.predict, xc, (table[xc].min(), table[xc].max()), yc,
                                        (table[yc].min(), table[yc].max()), out_dir / "mse_surface.png",
                                        fixed=held, points=table, z_label="MSE_x (MPa)", x_label=xl, y_label=yl,
                                        title="MSE_x response surface (seed Figure 4.4b)"),
         "the fitted MSE_x over two factors, the others at their mean"),
    ]


def maurer_curve(rop, wob, ucs):
    """(WOB grid, ROP, label) of the Maurer fit (analysis.maurer) for runs on one rock; None
    where it cannot be drawn (several rocks, or a ROP that is not positive)."""
    import warnings

    from .analysis.maurer import maurer_fit

    # one rock: b and k are not identifiable (maurer says so); a needs 3 runs for an error estimate
    if len(set(ucs)) != 1 or min(rop) <= 0 or len(set(wob)) < 3:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fit = maurer_fit(rop, wob, ucs[0])
    grid = [min(wob) + (max(wob) - min(wob)) * i / 40 for i in range(41)]
    return grid, fit.predict(grid), f"Maurer fit: ROP ~ WOB^{fit.a:.2f}"


def comparison_page(reports: list[RunReport]) -> str:
    """Several runs: the fields they differ in, their metrics side by side, comparison figures."""
    varied = varied_fields(reports)
    flat = [flatten(r.scenario) for r in reports]
    names = [r.path.name for r in reports]
    body = [f"<p>{len(reports)} runs: " + ", ".join(f'<span class="state">{_e(r.path)}</span> ({_e(r.state)})'
                                                    for r in reports) + "</p>"]
    for r in reports:
        if r.warnings:
            body.append(f"<p>{_e(r.path.name)}:</p>" + _warnings(r.warnings))
    rows = []
    for k in varied:
        rows.append([k] + [_fmt(r.material.get("name") if k == "material" else f.get(k)) for f, r in zip(flat, reports)])
    body.append("<h2>Fields the runs differ in</h2>" + (_table(rows, ["field"] + names) if rows
                                                        else "<p>none: the runs share every field</p>"))
    keys = sorted({k for r in reports for k, v in r.metrics.items()
                   if k not in ("warnings", "tests") and not isinstance(v, (dict, list))})
    body.append("<h2>Metrics</h2>" + _table([[k] + [_fmt(r.metrics.get(k)) for r in reports] for k in keys],
                                            ["metric"] + names))
    with tempfile.TemporaryDirectory() as tmp:
        figs = comparison_figures(reports, varied, Path(tmp))
        body.append("<h2>Comparison figures</h2>" + ("".join(_figure(p, c) for p, c in figs)
                                                     or "<p>none: no numeric field varies among runs of one scene</p>"))
    return _page(f"dempipe report: {len(reports)} runs", "".join(body))


def replicates_page(folder: Path, force: bool = False) -> str:
    """A replicates folder (`dempipe run --replicates N`): each replicate's metrics with their
    within-run 95 % CIs side by side, then the pooled mean with its between-replicate CI."""
    from .replicates import SUMMARY

    study = json.loads((folder / "study.json").read_text())
    try:
        summary = json.loads((folder / SUMMARY).read_text())
    except (OSError, ValueError):
        raise InputError(f"{folder}: no readable {SUMMARY}: the replicates did not finish "
                         f"(run the same command again to resume them)") from None
    reps = [collect(folder / name, force=True, draw=False) for name in study["runs"]]
    names = [f"seed {seed}" for seed in study["seeds"]]
    body = [f"<p>{_e(study['scenario'])}, {len(reps)} replicates differing only in rock.seed; "
            f"{summary['replicates_done']} finished.</p>"]
    failed = [f"replicate {f['replicate']} (rock.seed = {f['seed']}): {f['reason']}" for f in summary["failed"]]
    if failed:
        body.append(_warnings(failed))

    def cell(m: dict, key: str) -> str:
        v, half = m.get(key), m.get(f"{key}_ci95")
        if v is None:
            return "-"
        return _fmt(v) + ("" if half is None else f" ± {_fmt(half)}")

    rows = []
    for key, pooled in summary["metrics"].items():
        half = pooled["ci95"]
        rows.append([key] + [cell(r.metrics, key) if r.state == "done" else _e(r.state) for r in reps]
                    + [f"{_fmt(pooled['mean'])} ± {'-' if half is None else _fmt(half)} (n = {pooled['n']})"])
    body.append("<h2>Replicates and pooled values</h2><p>Each replicate: its value ± its own 95 % CI "
                "(batch means over its steady window). Pooled: the mean over the replicates ± the "
                "Student t 95 % CI of their scatter.</p>"
                + _table(rows, ["metric"] + names + ["pooled"]))
    return _page(f"dempipe report: replicates of {study['scenario']}", "".join(body))


def write_report(run_dirs, out: Optional[Path] = None, force: bool = False) -> Path:
    """One run: its page (default RUN_DIR/report.html); several: one comparison page
    (default ./report.html); a replicates folder: its replicates and pooled values. Returns the
    page's path."""
    from .replicates import is_replicates_folder

    dirs = [Path(d) for d in run_dirs]
    if not dirs:
        raise InputError("report: no run folder given")
    if out is not None and Path(out).is_dir():
        raise InputError(f"--out {out}: is a folder; allowed: a file name, e.g. {Path(out) / 'report.html'}")
    from .sweep import is_sweep_folder

    if len(dirs) == 1 and is_sweep_folder(dirs[0]):
        # a sweep writes its own page as it ends (dempipe.sweep.report_page): shown, or copied to --out
        page = dirs[0] / "report.html"
        if not page.is_file():
            raise InputError(f"{dirs[0]}: no report.html: the sweep did not finish (the same `dempipe study "
                             f"sweep` command again resumes it)")
        if out is None:
            return page
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_bytes(page.read_bytes())
        return Path(out)
    if len(dirs) == 1 and is_replicates_folder(dirs[0]):
        path = Path(out) if out is not None else dirs[0] / "report.html"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(replicates_page(dirs[0], force), encoding="utf-8")
        return path
    # a comparison page shows the runs' metrics, not each run's own figures
    reports = [collect(d, force, draw=len(dirs) == 1) for d in dirs]
    if len(reports) == 1:
        text, default = run_page(reports[0]), dirs[0] / "report.html"
    else:
        text, default = comparison_page(reports), Path("report.html")
    path = Path(out) if out is not None else default
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path
