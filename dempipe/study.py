"""Studies: one scenario run several times into one study folder (issue 6).

``dempipe study convergence SCENARIO --vary FIELD=v1,v2,...`` runs the scenario at each value of
one speed knob (rock.min_diameter, output.dt_safety / loading.dt_safety, rock.width and height,
output.density_scale, cutter.contact_stiffness_factor, ...; any numeric field is accepted) and
writes, in ``<runs>/study-convergence-<scene>-<hash>/``:

* the child run folders (``dempipe.runs.execute``, so each is an ordinary run folder, reused when
  already done), including the specimens they stand on;
* ``convergence.csv``: one row per value: particle count, steps, atom-steps, LAMMPS loop time,
  wall time, atom-steps per second, every numeric metric of the scene and its relative error
  against the most expensive run (`dempipe.analysis.convergence`);
* ``convergence.md``: the same as Markdown (cost table, then metrics x values);
* ``convergence.png``: the seed's Figure 5.2 (a metric and the run time against the knob) beside
  the speed-against-error plot (the metric's error against the run time);
* ``study.json`` (what was asked) and ``status.json`` (running / done / failed) like a run.

Every value is validated (and its decks rendered) before the first run starts. A run that fails
is a row with its reason; the study fails only when no run finishes.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd

from . import runs
from .analysis import convergence as conv
from .errors import InputError, Interrupted, SimulationError
from .io.log import read_log
from .metric_keys import unit_key
from .scenario import parse_override
from .scenes import RunOptions

# bookkeeping, not results: left out of the metric columns
NOT_METRICS = frozenset({"ranks", "wall_time_s", "generation_wall_time_s", "from_cache", "steps",
                         "specimen_disks", "disks", "n_samples"})
# the metric drawn in the figure when none is asked for (seed Figure 5.2: removed material)
PRIMARY_METRIC = {"cutting": "removed_area_total_m2", "ucs": "ucs_Pa", "tension": "tensile_strength_Pa",
                  "specimen": "porosity_2d"}


@dataclass
class StudyResult:
    path: Path
    table: pd.DataFrame
    reference: int
    metric: str
    messages: list


def open_study(options: RunOptions, name: str, key_parts, info: dict) -> Path:
    """A study's folder, named by `name` and a hash of `key_parts` (its runs' digests: the same
    study again is the same folder), with study.json (`info`) and status running."""
    key = hashlib.sha256(json.dumps(key_parts).encode()).hexdigest()[:12]
    folder = Path(options.runs_dir) / f"{name}-{key}"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "study.json").write_text(json.dumps(info, indent=2))
    runs.write_status(folder, "running", ranks=options.ranks)
    return folder


def parse_vary(text: str) -> tuple[str, list[float]]:
    """'rock.min_diameter=6e-4,5e-4' -> ('rock.min_diameter', [6e-4, 5e-4])."""
    if "=" not in text:
        raise InputError(f"--vary {text!r}: expected FIELD=v1,v2,..., e.g. rock.min_diameter=6e-4,5e-4,4e-4")
    name, raw = text.split("=", 1)
    values = []
    for part in raw.split(","):
        path, value = parse_override(f"{name.strip()}={part.strip()}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"--vary {name.strip()}: value {part.strip()!r} is not a number; allowed: numbers")
        values.append(value)
    if len(values) < 2 or len(set(values)) != len(values):
        raise InputError(f"--vary {name.strip()}: {raw!r}: give at least two different values")
    return ".".join(path), values


def run_cost(run_dir: Path, metrics: dict, wall_time_s: float) -> dict:
    """What a run cost, from its own log: particles (the largest atom count of its runs), steps,
    atom-steps (sum over its `run`s of atoms x steps), LAMMPS loop time, and the rate."""
    log_path = run_dir / "log.lammps"
    cost = {"particles": metrics.get("specimen_disks", metrics.get("disks", math.nan)), "steps": math.nan,
            "atom_steps": math.nan, "lammps_time_s": math.nan, "wall_time_s": wall_time_s,
            "atom_steps_per_s": math.nan}
    if not log_path.exists():  # a specimen loaded from the cache ran no deck here: its generation's time
        cost["wall_time_s"] = metrics.get("generation_wall_time_s") or wall_time_s
        return cost
    done = [r for r in read_log(log_path).runs if r.complete and r.steps]
    if done:
        atom_steps = float(sum(r.atoms * r.steps for r in done))
        loop = float(sum(r.loop_time_s for r in done))
        cost.update({"particles": max(r.atoms for r in done) if math.isnan(cost["particles"]) else cost["particles"],
                     "steps": int(sum(r.steps for r in done)), "atom_steps": atom_steps, "lammps_time_s": loop,
                     "atom_steps_per_s": atom_steps / loop if loop > 0 else math.nan})
    return cost


def numeric_metrics(metrics: dict) -> dict:
    return {k: float(v) for k, v in metrics.items()
            if k not in NOT_METRICS and isinstance(v, (int, float)) and not isinstance(v, bool)}


def convergence(ref: str, vary: str, overrides=(), options: RunOptions = RunOptions(),
                metric: Optional[str] = None, replicates: int = 1, jobs: int = 1) -> StudyResult:
    """Run `ref` at each value of one field into a study folder; write the table and figure.

    With `replicates` = N > 1 each value is N runs on rock.seed base..base+N-1 (`dempipe.replicates`,
    `jobs` at a time): its metrics are their pooled means and each `_ci95` the between-replicate
    Student t interval, which covers a chaotic cut's seed-to-seed scatter (one run's batch-means
    interval does not); its cost is the replicates' mean."""
    from . import replicates as reps

    reps.check_counts(replicates, jobs, options.ranks)
    field, values = parse_vary(vary)
    overrides = list(overrides)
    if any(o.split("=", 1)[0].strip() == field for o in overrides):
        raise InputError(f"--set {field}: the field the study varies cannot also be set")
    resolved = [runs.resolve(ref, overrides + [f"{field}={v!r}"], options.templates) for v in values]
    scene = resolved[0].scene.name
    study_dir = open_study(options, f"study-convergence-{scene}",
                           [field, [r.digest for r in resolved]] + ([replicates] if replicates > 1 else []),
                           {"study": "convergence", "scenario": ref, "field": field, "values": values,
                            "set": overrides, "runs": [r.name for r in resolved], "replicates": replicates})
    t_study = time.time()
    rows, messages = [], []
    child = replace(options, runs_dir=study_dir)
    for value, res in zip(values, resolved):
        t0 = time.time()
        row = {field: value, "run": res.name}
        if replicates > 1:
            rows.append(_replicated_level(ref, overrides + [f"{field}={value!r}"], row, replicates, jobs, child,
                                          messages, t0))
            continue
        try:
            run = runs.execute_resolved(res, child)
            messages += run.messages
            m = run.metrics
            wall = json.loads((run.path / runs.STATUS).read_text()).get("wall_time_s", time.time() - t0)
            row.update({"state": "done", **run_cost(run.path, m, wall), **numeric_metrics(m)})
        except Interrupted:
            raise  # stopped from outside: the study stops too
        except SimulationError as exc:
            row.update({"state": "failed", "reason": str(exc), "wall_time_s": time.time() - t0})
            messages.append(f"{field} = {value}: failed: {exc}")
        rows.append(row)
    table = pd.DataFrame(rows)
    for column in conv.COST_COLUMNS:
        if column not in table:
            table[column] = math.nan
    try:
        reference = conv.reference_row(table)
    except ValueError as exc:
        runs.write_status(study_dir, "failed", reason=str(exc), wall_time_s=time.time() - t_study)
        raise SimulationError(f"study {study_dir}: {exc}", run_dir=study_dir) from None
    metric_names = [c for c in table.columns
                    if c not in {field, "run", "state", "reason", "replicates_done", *conv.COST_COLUMNS}
                    and not c.endswith(("_ci95", "_n_eff"))
                    and pd.api.types.is_numeric_dtype(table[c])]
    table = conv.relative_errors(table, metric_names, reference)
    table = conv.distinguishable(table, metric_names, reference)
    table["speedup"] = conv.speedup(table, reference)
    # an old key (--metric ucs) names its metric under the unit rule
    metric = unit_key(metric) if metric else PRIMARY_METRIC.get(scene, metric_names[0] if metric_names else None)
    if metric not in metric_names:
        raise InputError(f"--metric {metric!r}: not a metric of this study; allowed: {', '.join(metric_names)}")
    table.to_csv(study_dir / "convergence.csv", index=False)
    (study_dir / "convergence.md").write_text(
        markdown(table, field, metric_names, reference, replicates, [study_dir / r for r in table["run"]]))
    figure(table, field, metric, reference, study_dir / "convergence.png")
    runs.write_status(study_dir, "done", wall_time_s=time.time() - t_study, reference=table.at[reference, "run"],
                      failed=int((table["state"] != "done").sum()))
    return StudyResult(study_dir, table, reference, metric, messages)


def _replicated_level(ref: str, overrides: list, row: dict, n: int, jobs: int, options: RunOptions,
                      messages: list, t0: float) -> dict:
    """One value of a replicated convergence study: its replicates' pooled metrics (a `_ci95` the
    between-replicate interval) and their mean cost; failed where fewer than two finished."""
    from . import replicates as reps

    try:
        result = reps.run_replicates(ref, overrides, n=n, jobs=jobs, options=options)
    except SimulationError as exc:
        messages.append(f"{overrides[-1]}: failed: {exc}")
        return dict(row, state="failed", reason=str(exc), wall_time_s=time.time() - t0)
    messages += result.messages
    row["run"] = result.path.name
    summary = result.summary
    if summary["replicates_done"] < 2:
        reason = f"{summary['replicates_done']} of {n} replicates finished: no between-replicate interval"
        messages.append(f"{overrides[-1]}: failed: {reason}")
        return dict(row, state="failed", reason=reason, wall_time_s=time.time() - t0)
    costs = [run_cost(result.path / r["run"], r, r["wall_time_s"]) for r in result.rows if r["state"] == "done"]
    row.update({k: float(np.nanmean([c[k] for c in costs])) for k in conv.COST_COLUMNS})
    row.update({"state": "done", "replicates_done": summary["replicates_done"]})
    for name, m in summary["metrics"].items():
        row[name] = m["mean"]
        row[f"{name}_ci95"] = m["ci95"]
    return row


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def markdown(table: pd.DataFrame, field: str, metrics: list[str], reference: int, replicates: int = 1,
             run_dirs=()) -> str:
    """The study as Markdown: what each run cost, then each metric per value with its error."""
    each = (f"Each value is {replicates} replicates (rock.seed base..base+{replicates - 1}): a metric is their pooled "
            f"mean ± the between-replicate 95 % interval (Student t; the table's first part: one run's mean cost)"
            if replicates > 1 else "A metric is value ± its 95 % CI (one run: batch means within it)")
    lines = [provenance(f"study convergence --vary {field}=...", run_dirs), "",
             f"Convergence in `{field}`; reference (the most expensive run): {field} = "
             f"{_fmt(table.at[reference, field])}. {each}; a knob's change is "
             f"an error only where it is beyond the combined CIs of the run and the reference.", "",
             f"| {field} | state | particles | steps | LAMMPS time (s) | wall time (s) | atom-steps/s | speed-up |"
             + (" replicates that finished |" if replicates > 1 else ""),
             "|---|---|---|---|---|---|---|---|" + ("---|" if replicates > 1 else "")]
    for _, r in table.iterrows():
        # the number each pooled value stands on: a value's interval is Student t on these
        done = r.get("replicates_done")
        n = f" {_fmt(int(done)) if isinstance(done, (int, float)) and math.isfinite(done) else '-'} of {replicates} |"
        lines.append(f"| {_fmt(r[field])} | {r['state']} | {_fmt(r['particles'])} | {_fmt(r['steps'])} | "
                     f"{_fmt(r['lammps_time_s'])} | {_fmt(r['wall_time_s'])} | {_fmt(r['atom_steps_per_s'])} | "
                     f"{_fmt(r['speedup'])} |" + (n if replicates > 1 else ""))
    lines += ["", "| metric | " + " | ".join(f"{field} = {_fmt(v)}" for v in table[field]) + " |",
              "|---|" + "---|" * len(table)]
    for name in metrics:
        cells = []
        for i, r in table.iterrows():
            err = r.get(f"{name}_rel_error")
            half = r.get(f"{name}_ci95")
            beyond = r.get(f"{name}_distinguishable")
            cell = _fmt(r[name]) + (f" ± {_fmt(half)}" if isinstance(half, float) and math.isfinite(half) else "")
            if i != reference and isinstance(err, float) and math.isfinite(err):
                mark = "" if not isinstance(beyond, (bool, np.bool_)) else (", beyond the CIs" if beyond else ", within the CIs")
                cell += f" ({100 * err:+.1f} %{mark})"
            cells.append(cell)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    failed = table[table["state"] != "done"]
    for _, r in failed.iterrows():
        lines.append(f"\n{field} = {_fmt(r[field])} failed: {r.get('reason', '')}")
    return "\n".join(lines) + "\n"


def figure(table: pd.DataFrame, field: str, metric: str, reference: int, out: Path) -> Path:
    from . import plots

    done = table[table["state"] == "done"]
    time_column = "lammps_time_s" if done["lammps_time_s"].notna().all() else "wall_time_s"
    return plots.speed_against_error(
        done[field], done[metric], done[time_column], done[f"{metric}_rel_error"], out,
        field_label=field, metric_label=metric, time_label=time_column.replace("_s", " (s)").replace("_", " "),
        reference_value=table.at[reference, field])


def parse_depths(text: str) -> list[float]:
    """'0.5e-3,1e-3,1.5e-3,2e-3' -> depths of cut in m (at least 4, positive, different)."""
    try:
        depths = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise InputError(f"--depths {text!r}: expected depths of cut in m separated by commas, "
                         f"e.g. 5e-4,1e-3,1.5e-3,2e-3") from None
    if len(depths) < 4 or len(set(depths)) != len(depths) or not all(math.isfinite(d) and d > 0 for d in depths):
        raise InputError(f"--depths {text!r}: allowed: at least 4 different positive depths of cut, m "
                         f"(the E-S line needs several points)")
    return sorted(depths)


def es_study(ref: str, depths: list[float], overrides=(), options: RunOptions = RunOptions()) -> StudyResult:
    """Depth-mode cuts of `ref` at each depth of cut: specific energy E = Fx / (w d) and drilling
    strength S = Fy / (w d) with their 95 % CIs (the window means' intervals over d), the friction
    line E = E0 + mu S and the cutting point's epsilon against the rock's UCS (Detournay &
    Defourny 1992; `dempipe.analysis.es_diagram`). Writes es.csv, es.md, es.png in the study folder."""
    from .analysis import es_diagram as es

    overrides = [o for o in overrides if o.split("=", 1)[0].strip() not in ("cutter.control", "cutter.depth")]
    resolved = [runs.resolve(ref, overrides + ["cutter.control=depth", f"cutter.depth={d!r}"], options.templates)
                for d in depths]
    if resolved[0].scene.name != "cutting":
        raise InputError(f"{ref}: the E-S diagram is a study of the cutting scene, not {resolved[0].scene.name}")
    study_dir = open_study(options, "study-es", [r.digest for r in resolved],
                           {"study": "es-diagram", "scenario": ref, "depths": depths, "set": overrides,
                            "runs": [r.name for r in resolved]})
    t_study, rows, messages = time.time(), [], []
    child = replace(options, runs_dir=study_dir)
    for d, res in zip(depths, resolved):
        row = {"depth_m": d, "run": res.name}
        try:
            run = runs.execute_resolved(res, child)
            messages += run.messages
            m = run.metrics
            e, s = es.specific_energy(m["mean_fx_N_per_m"], m["mean_fy_N_per_m"], d)
            row.update({"state": "done", "E_Pa": float(e), "S_Pa": float(s),
                        "E_ci95_Pa": m["mean_fx_N_per_m_ci95"] / d, "S_ci95_Pa": m["mean_fy_N_per_m_ci95"] / d,
                        "mse_x_Pa": m["mse_x_Pa"], "mse_x_Pa_ci95": m["mse_x_Pa_ci95"],
                        "window_m": m["x_end_m"] - m["x_start_m"]})
        except Interrupted:
            raise
        except SimulationError as exc:
            row.update({"state": "failed", "reason": str(exc)})
            messages.append(f"depth {d:g} m: failed: {exc}")
        rows.append(row)
    table = pd.DataFrame(rows)
    done = table[table["state"] == "done"]
    ucs = resolved[0].material.targets.ucs
    fit = es.fit_friction_line(done["E_Pa"], done["S_Pa"]) if len(done) >= 3 else None
    table.to_csv(study_dir / "es.csv", index=False)
    summary = {"fit": None if fit is None else fit.__dict__, "ucs_Pa": ucs,
               "epsilon_over_ucs": None if fit is None or not ucs else fit.epsilon / ucs}
    (study_dir / "es.json").write_text(json.dumps(summary, indent=2))
    (study_dir / "es.md").write_text(es_markdown(table, fit, ucs, [study_dir / r for r in table["run"]]))
    if fit is not None:
        from . import plots
        plots.es_diagram(done["E_Pa"], done["S_Pa"], study_dir / "es.png", e_ci=done["E_ci95_Pa"],
                         s_ci=done["S_ci95_Pa"], fit=fit, ucs=ucs,
                         labels=[f"d = {v * 1e3:g} mm" for v in done["depth_m"]])
        runs.write_status(study_dir, "done", wall_time_s=time.time() - t_study,
                          failed=int((table["state"] != "done").sum()))
    else:
        runs.write_status(study_dir, "failed", reason=f"{len(done)} of {len(table)} cuts finished; the E-S line "
                          f"needs 3", wall_time_s=time.time() - t_study)
        raise SimulationError(f"study {study_dir}: only {len(done)} cuts finished; the E-S line needs 3",
                              run_dir=study_dir)
    return StudyResult(study_dir, table, 0, "E_Pa", messages)


def written_by(command: str, note: str = "") -> str:
    """The opening of every generated file's header: the command that wrote it, the date (UTC) and
    the machine it ran on (a number in the docs is written by the command that measured it).
    `note` goes inside the machine's brackets (ranks, load, how the runs were scheduled)."""
    import datetime
    import os
    import platform

    when = datetime.datetime.now(datetime.timezone.utc)
    return (f"Written by `{command}` on {when:%Y-%m-%d %H:%M} UTC "
            f"({platform.node() or 'vm'}, {os.cpu_count()} cores{note})")


def provenance(what: str, run_dirs=()) -> str:
    """Where a generated table came from (`written_by` of the `dempipe` command line) and the rocks
    its runs stood on (`rocks_line` of `run_dirs`)."""
    import sys

    args = " ".join(sys.argv[1:]) if sys.argv and sys.argv[0].endswith("dempipe") else what
    rocks = rocks_line(run_dirs)
    return written_by(f"dempipe {args}") + "." + (f" {rocks}" if rocks else "")


def rocks_line(run_dirs) -> str:
    """The rocks a generated table stands on, for its header: each rock that the run folders'
    `material.toml` names, with the digest of the micro-parameters it ran with
    (`dempipe.components.material.micro_digest`) and in how many runs; a rock with several digests
    ran on several versions of its file. `dempipe.tools.docs_check` reads the line back and marks the
    table stale once a built-in rock's digest is no longer the shipped file's. A folder without
    `material.toml` (a replicates or sweep folder) stands for the runs its replicates.csv or
    runs.csv lists (not the specimens they were cut from)."""
    import csv
    from collections import Counter

    from .components.material import ROCKS_AS_RUN, load_material, micro_digest

    folders = []
    for d in map(Path, run_dirs):
        listed = [d / name for name in ("replicates.csv", "runs.csv") if (d / name).is_file()]
        if (d / "material.toml").is_file() or not listed:
            folders.append(d)
        else:
            with listed[0].open(newline="") as f:
                folders += [d / row["run"] for row in csv.DictReader(f) if row.get("run")]
    seen: dict[str, Counter] = {}
    for f in (d / "material.toml" for d in folders):
        if f.is_file():
            m = load_material(str(f))
            seen.setdefault(m.name, Counter())[micro_digest(m)] += 1
    if not seen:
        return ""
    parts = [f"`{name}` " + ", ".join(f"`{dig}` in {n} run{'s' if n > 1 else ''}" for dig, n in sorted(c.items()))
             for name, c in sorted(seen.items())]
    return f"{ROCKS_AS_RUN} {'; '.join(parts)}."


def es_markdown(table: pd.DataFrame, fit, ucs, run_dirs=()) -> str:
    lines = [provenance("study es-diagram", run_dirs), "",
             "E-S diagram (Detournay & Defourny 1992): depth-mode cuts, each window's mean force "
             "over the depth of cut, ± 95 % CI (batch means).", "",
             "| depth of cut (mm) | state | E (MPa) | S (MPa) | MSE_x (MPa) | window (mm) |", "|---|---|---|---|---|---|"]
    for _, r in table.iterrows():
        if r["state"] == "done":
            lines.append(f"| {r['depth_m'] * 1e3:g} | done | {r['E_Pa'] * 1e-6:.3g} ± {r['E_ci95_Pa'] * 1e-6:.2g} | "
                         f"{r['S_Pa'] * 1e-6:.3g} ± {r['S_ci95_Pa'] * 1e-6:.2g} | "
                         f"{r['mse_x_Pa'] * 1e-6:.3g} ± {r['mse_x_Pa_ci95'] * 1e-6:.2g} | {r['window_m'] * 1e3:.1f} |")
        else:
            lines.append(f"| {r['depth_m'] * 1e3:g} | failed: {r.get('reason', '')} | | | | |")
    if fit is not None:
        lines += ["", f"Friction line: E = {fit.e0 * 1e-6:.3g} ± {fit.e0_ci95 * 1e-6:.2g} MPa + "
                      f"({fit.mu:.3g} ± {fit.mu_ci95:.2g}) S, R² {fit.r2:.3f}, {fit.n} cuts.",
                  f"Cutting point (the line at the smallest S, {fit.s_min * 1e-6:.3g} MPa): epsilon = "
                  f"{fit.epsilon * 1e-6:.3g} ± {fit.epsilon_ci95 * 1e-6:.2g} MPa"
                  + (f" = {fit.epsilon / ucs:.2f} UCS (UCS target {ucs * 1e-6:.3g} MPa)." if ucs else ".")]
    return "\n".join(lines) + "\n"
