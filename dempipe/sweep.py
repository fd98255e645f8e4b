"""Sweeps: a designed set of runs of one scenario, fitted by response surfaces (issue 17).

``dempipe study sweep FILE`` reads a study file (TOML, strict: unknown keys are errors)::

    summary = "tension strength against the grip speed and the time step"
    scenario = "tension"                      # a built-in name, or a file (relative to this file)
    set = ["rock.width=0.005"]                # --set overrides of every point
    replicates = 1                            # runs per point, on rock.seed, +1, ... (replicates.py)

    [factors.grip_speed_m_per_s]              # the key is the table's column (a formula's name)
    field = "loading.grip_speed"              # the scenario field it sets, in the field's SI unit
    levels = [0.02, 0.04]                     # full factorial and list designs
    # range = [0.01, 0.05]                    # latin hypercube: the interval sampled

    [design]
    kind = "full-factorial"                   # or "list" (points = [{...}, ...]) or "latin-hypercube"
                                              # (samples = N, seed = S: scipy.stats.qmc)
    [[surfaces]]
    formula = "tensile_strength ~ grip_speed_m_per_s"   # analysis.regression (patsy notation)
    contour = ["grip_speed_m_per_s", "..."]   # Figure 4.4's two axes (default: the first two factors)

Every point (and replicate) is an ordinary run folder inside ``<runs>/sweep-<name>-<hash>/``: done
folders are reused, so the same command again resumes an interrupted sweep and recomputes
nothing done. The study folder holds ``sweep.csv`` and ``sweep.parquet`` (one row per point:
the factors, state, reason, wall time, run folder(s), every numeric metric and its 95 % CI),
``runs.csv`` (one row per run), ``surfaces.json`` / ``surfaces.md`` (each formula's
coefficients with their CIs, R^2; fitted to the points that finished, or with replicates to every
run that finished: `fitted_rows`), the figures (predicted against actual, seed Figure 4.3; the
contour over two factors, Figure 4.4b) and ``report.html``.

Everything is checked before the first run (the file's schema, each factor's field and every
level against the scenario's ranges, the design, each point resolved, each formula's columns):
an error names the study file's key. A run that fails is a row with its reason and the sweep
goes on; Ctrl-C or SIGTERM stops the sweep, every run going and its MPI ranks.

Executors: ``local`` runs J points at a time in threads, each waiting on its own LAMMPS worker
(as replicates do); ``parsl`` submits each run as a Parsl app to the executors a Parsl config file
describes (``examples/parsl-slurm.py`` for a cluster), each app running the same run folder code.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Callable, Literal, Optional, Union

import tomli_w
from pydantic import Field, ValidationError, field_validator

from . import engine, runs
from .components.base import Strict, Summary
from .errors import InputError, Interrupted, SimulationError
from .paths import read_toml, user_path, writable_dir
from .replicates import MAX_REPLICATES, pool, replicate_seeds
from .scenes import SCENES, RunOptions
from .study import open_study, provenance

TABLE = "sweep.csv"
PARQUET = "sweep.parquet"
RUNS_TABLE = "runs.csv"
SURFACES = "surfaces.json"
# columns of the point table that are not factors or metrics (a factor may not be named so)
BOOKKEEPING = ("point", "state", "reason", "replicates_done", "wall_time_s", "run")
RUN_IDS = ("replicate", "seed")  # runs.csv's own, beside BOOKKEEPING's (run_table)
# far above any sweep this machine or a small cluster runs; a typo in a list or a range of
# samples would otherwise queue years of runs
MAX_POINTS = 5000

# The responses a surface may fit, per scene: the metrics every done run of the scene reports
# (its analysis in dempipe.scenes / dempipe.analysis), each also as <name>_ci95 where it has one.
# A formula is checked against these and the factors before anything runs, since the metrics of
# a run exist only after it.
RESPONSES = {
    "cutting": ("mean_doc_m", "mse_x_Pa", "mse_total_Pa", "mse_total_work_Pa", "rop_m_per_s", "rop_m_per_h",
                "mrr_m2_per_s", "mean_fx_N_per_m", "mean_fy_N_per_m", "removed_area_m2", "removed_area_total_m2",
                "contact_fraction", "fy_over_wob", "duration_s", "cut_distance_m", "bonds_lost", "x_start_m",
                "x_end_m", "force_imbalance_N_per_m"),
    "ucs": ("ucs_Pa", "young_fit_Pa", "young_half_peak_Pa", "poisson_fit", "poisson_half_peak", "bonds_broken",
            "bonds_broken_tensile", "bonds_broken_shear", "fit_r2"),
    "tension": ("tensile_strength_Pa", "young_tension_fit_Pa", "strain_at_peak", "bonds_broken", "bonds_broken_tensile",
                "bonds_broken_shear", "fit_r2"),
    "ccs": ("friction_angle_deg", "cohesion_Pa", "ucs_fit_Pa"),
    "specimen": ("porosity_2d", "mean_coordination", "disks", "bonds_installed", "servo_isotropic_stress_Pa"),
}
RUN_COLUMNS = ("wall_time_s",)  # what each run costs: a formula may model it too

# a level as TOML gives it: a boolean, an integer (rock.seed, size classes), a number, a name
Level = Union[bool, int, float, str]


class Factor(Strict):
    """One factor: the scenario field it sets and its levels (or, for a Latin hypercube, its range)."""

    field: str = Field(description="the scenario field, dotted as in --set (e.g. cutter.vx), in its SI unit")
    levels: Optional[list[Level]] = Field(None, description="the values a full-factorial design crosses")
    range: Optional[list[float]] = Field(None, min_length=2, max_length=2,
                                         description="[low, high]: the interval a Latin hypercube samples")

    @field_validator("levels")
    @classmethod
    def _distinct(cls, v):
        if v is not None and (len(v) == 0 or len({json.dumps(x) for x in v}) != len(v)):
            raise ValueError("give at least one level, each once")
        return v

    @field_validator("range")
    @classmethod
    def _ordered(cls, v):
        if v is not None and not v[0] < v[1]:
            raise ValueError("[low, high] with low < high")
        return v


class Design(Strict):
    kind: Literal["full-factorial", "list", "latin-hypercube"] = Field(
        "full-factorial", description="full-factorial: every combination of the levels (the first factor "
        "varies slowest, as Table 4-1); list: the points given; latin-hypercube: `samples` points in the ranges")
    points: Optional[list[dict[str, Level]]] = Field(None, description="list design: one table per point, "
                                                     "a value for every factor")
    samples: Optional[int] = Field(None, ge=1, le=MAX_POINTS, description="latin hypercube: number of points")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="latin hypercube: scipy.stats.qmc's seed")


class Surface(Strict):
    formula: str = Field(description="response ~ terms over the table's columns (analysis.regression)")
    name: Optional[str] = Field(None, pattern=r"^[A-Za-z][A-Za-z0-9_\-]{0,63}$",
                                description="a name for its files (default surface-1, surface-2, ...)")
    contour: Optional[list[str]] = Field(None, min_length=2, max_length=2,
                                         description="the two factors of its contour (Figure 4.4b)")


class SweepFile(Strict):
    summary: Summary = ""
    scenario: str = Field(description="a built-in scenario name or a scenario file (relative to the study file)")
    set: list[str] = Field([], description="--set overrides applied to every point")
    replicates: int = Field(1, ge=1, le=MAX_REPLICATES, description="runs per point on rock.seed, rock.seed + 1, ...")
    factors: dict[str, Factor] = Field(description="column name -> factor")
    design: Design = Design()
    surfaces: list[Surface] = []


@dataclass
class Task:
    """One run: a point's replicate, resolved (validated and rendered) before anything runs."""

    point: int  # 0-based
    replicate: int
    seed: Optional[int]
    overrides: list
    resolved: runs.Resolved


@dataclass
class Sweep:
    """A study file, checked and resolved: its points and every run they need."""

    source: Path
    spec: SweepFile
    ref: str
    scene: str
    points: list  # [{factor name: value}]
    tasks: list
    templates: Optional[Path] = None

    @property
    def name(self) -> str:
        return self.source.stem


@dataclass
class SweepResult:
    path: Path
    table: object  # pandas DataFrame, one row per point
    surfaces: list
    messages: list = field(default_factory=list)


def builtin_studies() -> dict[str, Path]:
    root = resources.files("dempipe.studies")
    return {p.name[:-5]: Path(str(p)) for p in root.iterdir() if p.name.endswith(".toml")}


def _where(source: Path) -> str:
    return f"study file {source}"


def _toml_value(v) -> str:
    """A level as --set writes it (TOML): 0.5, 2000.0, true, "medium"."""
    return tomli_w.dumps({"v": v}).split("=", 1)[1].strip()


def _field_exists(model, dotted: str) -> bool:
    cls = model
    parts = dotted.split(".")
    for i, part in enumerate(parts):
        fields = getattr(cls, "model_fields", None)
        if fields is None or part not in fields:
            return False
        ann = fields[part].annotation
        cls = next((a for a in getattr(ann, "__args__", (ann,)) if isinstance(a, type)), ann)
        is_section = isinstance(cls, type) and hasattr(cls, "model_fields")
        if i == len(parts) - 1:
            return not is_section  # a factor sets a value, not a whole section
    return False


def load(ref: str, templates: Optional[Path] = None) -> Sweep:
    """Read, check and resolve a study file (a built-in study's name or a path): every point's
    every run is resolved here, so a bad level or combination fails before anything runs."""
    studies = builtin_studies()
    source = studies[ref] if ref in studies else user_path(ref, "study file")
    if not source.is_file():
        raise InputError(f"study file: {ref!r} is neither a built-in study ({', '.join(sorted(studies))}) nor a file")
    from .errors import format_validation_error
    from .scenario import builtin_scenarios

    data = read_toml(source, "study file")
    try:
        spec = SweepFile.model_validate(data)
    except ValidationError as exc:
        raise InputError(format_validation_error(exc, where=_where(source), model=SweepFile)) from None
    where = _where(source)
    scen = spec.scenario
    if scen not in builtin_scenarios():
        path = user_path(scen, "scenario")
        scen = str(path if path.is_absolute() else (source.parent / path).resolve())
    try:
        base = runs.resolve(scen, spec.set, templates)
    except InputError as exc:
        raise InputError(f"{where}: scenario = {spec.scenario!r} with set = {spec.set}: {exc}") from None
    scene = base.scene.name
    model = SCENES[scene].scenario_model
    if not spec.factors:
        raise InputError(f"{where}: factors: none given; allowed: at least one [factors.NAME] with a field")
    set_fields = {o.split("=", 1)[0].strip() for o in spec.set}
    responses = RESPONSES.get(scene, ())
    for name, f in spec.factors.items():
        key = f"factors.{name}"
        if not name.isidentifier() or name in BOOKKEEPING + RUN_IDS or name in responses:
            raise InputError(f"{where}: {key}: {name!r} cannot name a column; allowed: an identifier (letters, "
                             f"digits, _) that is not {', '.join(BOOKKEEPING + RUN_IDS)} nor a metric of the "
                             f"{scene} scene")
        if not _field_exists(model, f.field):
            raise InputError(f"{where}: {key}.field = {f.field!r}: not a field of the {scene} scenario "
                             f"(`dempipe show {spec.scenario}` lists every field)")
        if f.field in set_fields:
            raise InputError(f"{where}: {key}.field = {f.field!r}: also in `set`; a factor's field is set by "
                             f"the design only")
        if f.field == "rock.seed" and spec.replicates > 1:
            raise InputError(f"{where}: {key}.field = 'rock.seed': the replicates vary rock.seed already "
                             f"(replicates = {spec.replicates})")
        # each level on its own against the field's range: the error names the level's key
        for label, values in (("levels", f.levels), ("range", f.range)):
            for i, v in enumerate(values or ()):
                try:
                    runs.resolve(scen, spec.set + [f"{f.field}={_toml_value(v)}"], templates)
                except InputError as exc:
                    raise InputError(f"{where}: {key}.{label}[{i}] = {v!r}: {exc}") from None
    fields = [f.field for f in spec.factors.values()]
    if len(set(fields)) != len(fields):
        raise InputError(f"{where}: factors: two factors set the same field ({', '.join(fields)})")
    points = design_points(spec, where)
    tasks = []
    for p, point in enumerate(points):
        overrides = spec.set + [f"{spec.factors[n].field}={_toml_value(v)}" for n, v in point.items()]
        try:
            first = runs.resolve(scen, overrides, templates)
        except InputError as exc:
            pkey = f"design.points[{p}]" if spec.design.kind == "list" else f"design point {p + 1}"
            raise InputError(f"{where}: {pkey} ({_label(point)}): {exc}") from None
        if spec.replicates == 1:
            tasks.append(Task(p, 0, None, overrides, first))
            continue
        if not hasattr(first.scenario, "rock"):
            raise InputError(f"{where}: replicates = {spec.replicates}: the {scene} scene has no rock.seed")
        for r, (seed, over) in enumerate(replicate_seeds(overrides, int(first.scenario.rock.seed),
                                                          spec.replicates)):
            tasks.append(Task(p, r, seed, over, runs.resolve(scen, over, templates)))
    check_formulas(spec, scene, where)
    return Sweep(source, spec, scen, scene, points, tasks, templates)


def _label(point: dict) -> str:
    return ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in point.items())


def design_points(spec: SweepFile, where: str = "study file") -> list[dict]:
    """The design's points, in order: {factor name: value}."""
    d, factors = spec.design, spec.factors
    names = list(factors)
    if d.kind == "full-factorial":
        for n in names:
            if not factors[n].levels:
                raise InputError(f"{where}: factors.{n}.levels: a full-factorial design needs the levels of "
                                 f"every factor")
        points = [dict(zip(names, combo)) for combo in itertools.product(*(factors[n].levels for n in names))]
    elif d.kind == "list":
        if not d.points:
            raise InputError(f"{where}: design.points: a list design needs at least one point; e.g. "
                             f"points = [{{{names[0]} = ...}}]")
        points = []
        for i, p in enumerate(d.points):
            if set(p) != set(names):
                raise InputError(f"{where}: design.points[{i}] = {p}: needs a value for exactly the factors "
                                 f"{', '.join(names)}")
            points.append({n: p[n] for n in names})
    else:
        if not d.samples or d.samples < 2:
            raise InputError(f"{where}: design.samples = {d.samples}: a latin hypercube needs at least 2 samples")
        for n in names:
            f = factors[n]
            if f.range is None and not f.levels:
                raise InputError(f"{where}: factors.{n}.range: a latin hypercube needs a range (or levels) of "
                                 f"every factor")
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=len(names), seed=d.seed).random(d.samples)
        points = []
        for row in u:
            point = {}
            for j, n in enumerate(names):
                f = factors[n]
                if f.range is not None:
                    lo, hi = f.range
                    # 6 significant digits: a readable table; far finer than any knob's effect
                    point[n] = float(f"{lo + row[j] * (hi - lo):.6g}")
                else:  # discrete levels: the stratum of u picks the level
                    point[n] = f.levels[min(int(row[j] * len(f.levels)), len(f.levels) - 1)]
            points.append(point)
    if not points:
        raise InputError(f"{where}: design: no points")
    if len(points) * spec.replicates > MAX_POINTS:
        raise InputError(f"{where}: design: {len(points)} points x {spec.replicates} replicates = "
                         f"{len(points) * spec.replicates} runs; allowed: at most {MAX_POINTS}")
    return points


def table_columns(spec: SweepFile, scene: str) -> list[str]:
    """The columns a formula may name before anything ran: the factors, the scene's responses (and
    their CIs) and what a run cost."""
    responses = RESPONSES.get(scene, ())
    return [*spec.factors, *responses, *(f"{r}_ci95" for r in responses), *RUN_COLUMNS]


def check_formulas(spec: SweepFile, scene: str, where: str) -> None:
    from .analysis.regression import _check_formula

    columns = table_columns(spec, scene)
    for i, s in enumerate(spec.surfaces):
        key = f"surfaces[{i}].formula"
        if s.formula.count("~") != 1:
            raise InputError(f"{where}: {key} = {s.formula!r}: needs exactly one '~' (response ~ terms)")
        try:
            _check_formula(s.formula, columns)
        except ValueError as exc:
            raise InputError(f"{where}: {key}: {exc}") from None
        response = s.formula.split("~", 1)[0].strip()
        if response in spec.factors:
            raise InputError(f"{where}: {key}: the response {response!r} is a factor; allowed: a metric of the "
                             f"{scene} scene ({', '.join(RESPONSES.get(scene, ()))})")
        for axis in s.contour or ():
            if axis not in spec.factors:
                raise InputError(f"{where}: surfaces[{i}].contour: {axis!r} is not a factor; allowed: "
                                 f"{', '.join(spec.factors)}")


# ---- running -------------------------------------------------------------------------------


def run_one(res: runs.Resolved, options: RunOptions) -> dict:
    """One run into its folder (reused when done): its row, never an exception but a stop."""
    t0 = time.time()
    row = {"run": res.name}
    try:
        run = runs.execute_resolved(res, options)
        status = runs.read_status(run.path)
        row.update({"state": "done", "reused": run.reused, "wall_time_s": status.get("wall_time_s", time.time() - t0),
                    "metrics": _numeric(run.metrics), "messages": run.messages})
    except Interrupted:
        raise  # stopped from outside: the sweep stops too
    except (SimulationError, InputError) as exc:  # InputError: a damaged folder or one run by another
        status = runs.read_status(Path(options.runs_dir) / res.name)
        row.update({"state": "failed", "reused": getattr(exc, "reused", False), "reason": str(exc),
                    "wall_time_s": status.get("wall_time_s", time.time() - t0), "metrics": {}, "messages": []})
    return row


def _numeric(metrics: dict) -> dict:
    from .replicates import _numeric as numeric

    return numeric(metrics)


def parsl_task(ref: str, overrides: list, templates, digest: str, options: RunOptions) -> dict:
    """A run as a Parsl app: resolved again where it runs (a Resolved does not travel), and refused
    when that gives another deck than the one checked here (another dempipe on the node)."""
    from dempipe import runs as runs_mod
    from dempipe import sweep as sweep_mod

    res = runs_mod.resolve(ref, overrides, templates)
    if res.digest != digest:
        return {"run": res.name, "state": "failed", "reused": False, "wall_time_s": 0.0, "metrics": {},
                "messages": [], "reason": f"the worker resolved the run to {res.name}, not {digest}: "
                                          f"another dempipe version where it runs"}
    if threading.current_thread() is not threading.main_thread():
        return sweep_mod.run_one(res, options)
    # Parsl stops its workers by SIGTERM. Outside a deck (the engine has its own handler there) the
    # default action would end the worker at once and leave the folder `running` under a pid that
    # a later process may get; this marks it failed first (runs._execute_owned), then ends the
    # worker as the signal meant.
    got = []

    def stop(signum, frame):
        got.append(signum)
        raise KeyboardInterrupt

    previous = {s: signal.signal(s, stop) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        return sweep_mod.run_one(res, options)
    except KeyboardInterrupt:
        for s, h in previous.items():
            signal.signal(s, h)
        os.kill(os.getpid(), got[0] if got else signal.SIGTERM)
        raise
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


class _Stop(Exception):
    """SIGTERM or SIGHUP during a sweep (Ctrl-C is a KeyboardInterrupt)."""

    def __init__(self, signum):
        super().__init__(f"interrupted by {signal.Signals(signum).name}")


def _raise_stop(signum, frame):
    raise _Stop(signum)


class LocalExecutor:
    """J runs at a time in threads, each waiting on its LAMMPS worker; a stop reaches the main
    thread only, which sets engine.STOP: every running worker and its ranks stop, and are waited for."""

    name = "local"

    def __init__(self, jobs: int):
        self.jobs = jobs

    def start(self, study_dir: Path) -> None:
        pass

    def run(self, sweep: Sweep, options: RunOptions, done: Callable[[Task, dict], None],
            started: Callable[[Task], None]) -> None:
        tasks = list(sweep.tasks)
        engine.run_threads([lambda t=t: run_one(t.resolved, options) for t in tasks], self.jobs,
                           done=lambda i, result: done(tasks[i], result), started=lambda i: started(tasks[i]))

    def close(self) -> None:
        pass


class ParslExecutor:
    """Each run a Parsl python app on the executors of a Parsl config file (a Python file that
    defines `config`, a parsl.config.Config)."""

    name = "parsl"

    def __init__(self, config_file: Path):
        self.config_file = Path(config_file)
        self.dfk = None

    def start(self, study_dir: Path) -> None:
        """Load the config and start Parsl; InputError with Parsl's message when it cannot."""
        import runpy

        try:
            import parsl
        except ImportError:
            raise InputError("--executor parsl: Parsl is not installed (pip install 'dempipe[parsl]')") from None
        path = user_path(self.config_file, "--parsl-config")
        if not path.is_file():
            raise InputError(f"--parsl-config {path}: no such file; allowed: a Python file defining `config`")
        # the interchange and the worker pools are scripts of this Python's parsl: on PATH for them
        bindir = str(Path(sys.executable).parent)
        if bindir not in os.environ.get("PATH", "").split(os.pathsep):
            os.environ["PATH"] = bindir + os.pathsep + os.environ.get("PATH", "")
        try:
            namespace = runpy.run_path(str(path))
        except Exception as exc:  # the user's file: whatever it raises is its message
            raise InputError(f"--parsl-config {path}: {type(exc).__name__}: {exc}") from None
        config = namespace.get("config")
        if not isinstance(config, parsl.config.Config):
            raise InputError(f"--parsl-config {path}: defines no `config` (a parsl.config.Config)")
        if config.run_dir == "runinfo":  # Parsl's default, in the working folder: keep it with the study
            config.run_dir = str(study_dir / "parsl")
        try:
            self.dfk = parsl.load(config)
        except Exception as exc:
            raise InputError(f"--parsl-config {path}: Parsl could not start: {type(exc).__name__}: {exc}") from None

    def run(self, sweep: Sweep, options: RunOptions, done, started) -> None:
        from parsl import python_app

        app = python_app(parsl_task, data_flow_kernel=self.dfk)
        pending = {}
        for t in sweep.tasks:
            pending[app(sweep.ref, t.overrides, sweep.templates, t.resolved.digest, options)] = t
            started(t)  # submitted: Parsl decides when it runs
        while pending:
            finished, _ = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in finished:
                t = pending.pop(fut)
                try:
                    row = fut.result()
                except Exception as exc:  # the app never returned: its worker died, or Parsl failed
                    if _is_parsl_start_failure(exc):
                        raise InputError(f"--parsl-config {self.config_file}: Parsl could not start its "
                                         f"workers: {type(exc).__name__}: {exc}") from None
                    row = {"run": t.resolved.name, "state": "failed", "reused": False, "wall_time_s": math.nan,
                           "metrics": {}, "messages": [], "reason": f"Parsl: {type(exc).__name__}: {exc}"}
                done(t, row)

    def close(self) -> None:
        if self.dfk is not None:
            import parsl

            self.dfk.cleanup()  # stops the worker pools (their process groups): each LAMMPS worker then sees
            parsl.clear()       # its parent's pipe close and stops with its ranks
            self.dfk = None


def _is_parsl_start_failure(exc: Exception) -> bool:
    # BadStateException: the provider's blocks failed to start (Parsl's block error handler)
    return type(exc).__name__ in ("BadStateException", "ConfigurationError")


def make_executor(kind: str, jobs: int, ranks: int, oversubscribe: bool, parsl_config: Optional[Path]):
    if kind == "local":
        if parsl_config is not None:
            raise InputError("--parsl-config: only with --executor parsl")
        if not isinstance(jobs, int) or jobs < 1:
            raise InputError(f"--jobs {jobs}: allowed: an integer of at least 1")
        cores = os.cpu_count() or 1
        if jobs * ranks > cores and not oversubscribe:
            raise InputError(f"--jobs {jobs} x --np {ranks} = {jobs * ranks} MPI ranks on {cores} cores; allowed: "
                             f"at most {cores} (--oversubscribe to run more)")
        return LocalExecutor(jobs)
    if kind == "parsl":
        if parsl_config is None:
            raise InputError("--executor parsl: needs --parsl-config FILE (a Python file defining `config`)")
        return ParslExecutor(parsl_config)
    raise InputError(f"--executor {kind!r}: allowed: local, parsl")


class Progress:
    """Points done / failed / running and an ETA from the rate measured in this sweep, on one
    rewritten line on a terminal; a log line per point otherwise."""

    def __init__(self, sweep: Sweep, started_word: str, echo: Callable[[str], None], tty: bool):
        self.sweep, self.started_word, self.echo, self.tty = sweep, started_word, echo, tty
        self.t0 = time.time()
        self.runs_left = {p: 0 for p in range(len(sweep.points))}
        for t in sweep.tasks:
            self.runs_left[t.point] += 1
        self.runs_of = dict(self.runs_left)
        self.runs_ok = {p: 0 for p in self.runs_left}
        self.running: set = set()
        self.ended = {"done": 0, "partial": 0, "failed": 0}  # points, by the state point_table gives them
        self.measured: list = []  # wall times of runs this sweep ran (reused ones cost nothing)
        self.first_start: Optional[float] = None

    def started(self, task: Task) -> None:
        self.running.add(task.point)
        self.first_start = self.first_start or time.time()
        self._line()

    def finished(self, task: Task, row: dict) -> None:
        p = task.point
        self.runs_left[p] -= 1
        self.runs_ok[p] += row["state"] == "done"
        if not row.get("reused") and math.isfinite(row.get("wall_time_s") or math.nan):
            self.measured.append(row["wall_time_s"])
        if self.runs_left[p] == 0:
            self.running.discard(p)
            ok, of = self.runs_ok[p], self.runs_of[p]
            state = "done" if ok == of else ("failed" if ok == 0 else "partial")
            self.ended[state] += 1
            if not self.tty:
                point = self.sweep.points[p]
                how = "reused" if row.get("reused") else f"{row.get('wall_time_s', math.nan):.1f} s"
                if of > 1:  # replicates: how many of them finished, and the last run's outcome
                    text = f"{state} ({ok} of {of} replicates done; the last: {row['state']}"
                    text += f": {row.get('reason', '')}" if row["state"] != "done" else ""
                    text += ")"
                else:
                    text = state + ("" if state == "done" else f": {row.get('reason', '')}")
                self.echo(f"point {p + 1}/{len(self.sweep.points)} ({_label(point)}): {text} ({how}, "
                          f"{row['run']}); {self._counts()}")
        self._line()

    @property
    def points_ended(self) -> int:
        return sum(self.ended.values())

    def _counts(self) -> str:
        n = len(self.sweep.points)
        e = self.ended
        text = f"{e['done']} done, " + (f"{e['partial']} partial, " if e["partial"] else "")
        text += f"{e['failed']} failed, {len(self.running)} {self.started_word} of {n}"
        left = sum(self.runs_left.values())
        if self.measured and left:
            # the measured throughput (runs ended per second since the first started): it holds
            # whatever runs at a time, J threads here or a cluster's blocks as they come and go
            rate = len(self.measured) / max(time.time() - self.first_start, 1e-9)
            text += f", ETA {_duration(left / rate)} ({3600 * rate:.0f} runs/h measured)"
        return text

    def _line(self) -> None:
        if self.tty:
            self.echo("\r\033[K" + f"sweep {self.sweep.name}: " + self._counts(), nl=False)

    def close(self) -> None:
        if self.tty:
            self.echo("", nl=True)


def _duration(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


def study_key(sweep: Sweep) -> list:
    """What names the study folder: the file's name and the design's runs; not the executor or
    the jobs (another executor resumes the same folder), nor the surfaces (a changed formula is
    fitted again to the runs already done)."""
    return [sweep.name, [t.resolved.digest for t in sweep.tasks]]


def run_sweep(ref: str, options: RunOptions = RunOptions(), executor: str = "local", jobs: int = 1,
              oversubscribe: bool = False, parsl_config: Optional[Path] = None,
              echo: Optional[Callable] = None, tty: bool = False) -> SweepResult:
    """Check and resolve the study file, run every point not done, write the tables, the
    response surfaces, the figures and the report."""
    if options.ranks < 1:
        raise InputError(f"--np {options.ranks}: the number of MPI ranks must be at least 1")
    if options.max_wall_s is not None and not options.max_wall_s > 0:
        raise InputError(f"--max-wall {options.max_wall_s}: the wall-clock limit must be a positive number of seconds")
    ex = make_executor(executor, jobs, options.ranks, oversubscribe, parsl_config)
    sweep = load(ref, options.templates)
    from .scenes.specimen import cache_root

    # absolute: a Parsl worker runs elsewhere (another folder, another node)
    options = replace(options, cache_dir=writable_dir(cache_root(options), "--cache-dir").resolve(),
                      templates=None if options.templates is None else Path(options.templates).resolve())
    made = [p for p in [user_path(options.runs_dir, "--runs-dir")] if not p.exists()]
    runs_dir = writable_dir(options.runs_dir, "--runs-dir").resolve()
    import hashlib

    key = hashlib.sha256(json.dumps(study_key(sweep)).encode()).hexdigest()[:12]
    name = f"sweep-{sweep.name}"
    study_dir = runs_dir / f"{name}-{key}"
    if not study_dir.exists():
        made.insert(0, study_dir)

    def unmake() -> None:
        """Bad input found after the folders were made (Parsl cannot start): nothing ran, nothing stays."""
        import shutil

        for p in made:
            shutil.rmtree(p, ignore_errors=True)

    try:
        ex.start(study_dir)
    except InputError:
        unmake()
        raise
    echo = echo or (lambda text, nl=True: None)
    info = {"study": "sweep", "file": str(sweep.source), "scenario": sweep.spec.scenario, "set": sweep.spec.set,
            "factors": {n: f.model_dump(mode="json") for n, f in sweep.spec.factors.items()},
            "design": sweep.spec.design.model_dump(mode="json"), "points": sweep.points,
            "replicates": sweep.spec.replicates, "runs": [t.resolved.name for t in sweep.tasks]}
    try:
        study_dir = open_study(replace(options, runs_dir=runs_dir), name, study_key(sweep), info)
    except BaseException:
        ex.close()
        raise
    (study_dir / "study.toml").write_text(sweep.source.read_text())  # the file as it was, beside its results
    if not options.force:
        adopted = adopt_finished_runs(study_dir, runs_dir, [t.resolved for t in sweep.tasks])
        if adopted:
            echo(f"{len(adopted)} finished run(s) copied from other study folders under {runs_dir} (the same "
                 f"run folder name is the same run)")
    child = replace(options, runs_dir=study_dir, progress=False)
    rows: dict = {}
    progress = Progress(sweep, "running" if isinstance(ex, LocalExecutor) else "submitted", echo, tty)
    t_study = time.time()

    def finished(task: Task, row: dict) -> None:
        rows[(task.point, task.replicate)] = row
        progress.finished(task, row)

    on_main = threading.current_thread() is threading.main_thread()
    previous = {s: signal.signal(s, _raise_stop) for s in (signal.SIGTERM, signal.SIGHUP)} if on_main else {}
    try:
        ex.run(sweep, child, finished, progress.started)
    except (KeyboardInterrupt, _Stop, Interrupted) as exc:
        progress.close()
        ex.close()
        why = str(exc) if isinstance(exc, (_Stop, Interrupted)) else "interrupted by the user"
        runs.write_status(study_dir, "failed", reason=f"{why}; the same command again resumes it",
                          wall_time_s=time.time() - t_study, points_done=progress.points_ended)
        raise Interrupted(f"sweep {study_dir}: {why} after {progress.points_ended} of {len(sweep.points)} points; "
                          f"the same command again resumes it", run_dir=study_dir) from None
    except InputError:  # Parsl's workers could not start: no run began
        progress.close()
        ex.close()
        unmake()
        raise
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
    progress.close()
    ex.close()
    messages = [m for r in rows.values() for m in r.get("messages", [])]
    run_rows = run_table(sweep, rows)
    table = point_table(sweep, rows)
    write_tables(study_dir, table, run_rows)
    fit_rows = fitted_rows(sweep, table, run_rows)
    surfaces = fit_surfaces(sweep, fit_rows)
    write_surfaces(study_dir, surfaces, sweep)
    figures = draw_figures(study_dir, sweep, fit_rows, surfaces, messages)
    (study_dir / "report.html").write_text(report_page(sweep, table, surfaces, figures, study_dir), encoding="utf-8")
    done = int((table["state"] != "failed").sum())
    if done == 0:
        runs.write_status(study_dir, "failed", reason="no point finished", wall_time_s=time.time() - t_study)
        raise SimulationError(f"sweep {study_dir}: no point finished (reasons in {TABLE})", run_dir=study_dir)
    runs.write_status(study_dir, "done", wall_time_s=time.time() - t_study, points=len(sweep.points),
                      failed=len(sweep.points) - done)
    for s in surfaces:
        if s.get("error"):
            messages.append(f"surface {s['name']}: not fitted: {s['error']}")
    return SweepResult(study_dir, table, surfaces, messages)


def adopt_finished_runs(study_dir: Path, runs_dir: Path, resolved: list) -> list[str]:
    """Copy into `study_dir` each run it lacks that another study folder under `runs_dir` holds
    finished: done, or failed with every deck run to its end (a verdict the analysis gives again).
    A run folder is named by its content, so the same name is the same run: babatunde-rocks shares
    maurer-fj-study's low-power cuts, and a study whose other runs changed (a recalibrated rock)
    keeps those that did not. Copies, not links (a reanalysis rewrites a folder's files in place),
    each under the source's lock (a source another command holds is skipped, not waited for) and
    moved in whole; the names adopted are returned."""
    import shutil

    from . import locks

    others = [p for p in sorted(runs_dir.iterdir()) if p.is_dir() and p != study_dir and is_sweep_folder(p)]
    adopted = []
    for res in {r.name: r for r in resolved}.values():
        target = study_dir / res.name
        if target.exists():
            continue
        for other in others:
            source = other / res.name
            if not source.is_dir():
                continue
            tmp = study_dir / f".adopting-{res.name}"
            with locks.holding_if_free(source) as free:
                if not free:
                    continue  # another command is running it now: not finished, and not to wait for
                state = runs.read_status(source)["state"]
                if not (state == "done" or (state == "failed" and runs._decks_ended(source, res))):
                    continue
                shutil.rmtree(tmp, ignore_errors=True)
                shutil.copytree(source, tmp, symlinks=True)
            with locks.holding(target, f"the run folder {target}"):
                if target.exists():  # another command made it meanwhile: it stands
                    shutil.rmtree(tmp)
                else:
                    os.replace(tmp, target)
                    adopted.append(res.name)
            break
    return adopted


# ---- tables (pure: rows in, DataFrames out) ---------------------------------------------------


def run_table(sweep: Sweep, rows: dict):
    """One row per run: point, replicate, seed, factors, state, reason, wall time, folder, metrics."""
    import pandas as pd

    out = []
    for t in sweep.tasks:
        r = rows.get((t.point, t.replicate), {"state": "not run", "run": t.resolved.name, "metrics": {}})
        out.append({"point": t.point + 1, "replicate": t.replicate + 1, "seed": t.seed, **sweep.points[t.point],
                    "state": r["state"], "reason": r.get("reason", ""), "wall_time_s": r.get("wall_time_s", math.nan),
                    "run": r["run"], **r.get("metrics", {})})
    table = pd.DataFrame(out)
    fixed = ["point", "replicate", "seed", *sweep.spec.factors, "state", "reason", "wall_time_s", "run"]
    return table[fixed + sorted(c for c in table.columns if c not in fixed)]


def point_table(sweep: Sweep, rows: dict):
    """One row per point: its factors, state (done, partial: some replicates failed, failed),
    the reasons, the replicates done, the summed wall time, its run folder(s) and each metric with
    its 95 % CI: the run's own (batch means) for one replicate, the Student t interval of the
    replicates' scatter for several (replicates.pool)."""
    import pandas as pd

    out = []
    for p, point in enumerate(sweep.points):
        prow = [rows.get((t.point, t.replicate), {"state": "not run", "run": t.resolved.name, "metrics": {}})
                for t in sweep.tasks if t.point == p]
        ok = [r for r in prow if r["state"] == "done"]
        state = "done" if len(ok) == len(prow) else ("failed" if not ok else "partial")
        reason = "; ".join(r.get("reason", r["state"]) for r in prow if r["state"] != "done")
        row = {"point": p + 1, **point, "state": state, "reason": reason, "replicates_done": len(ok),
               "wall_time_s": float(sum(r.get("wall_time_s") or 0.0 for r in prow)),
               "run": " ".join(r["run"] for r in prow)}
        if len(prow) == 1:
            row.update({k: v for k, v in prow[0].get("metrics", {}).items() if not k.endswith("_n_eff")})
        elif ok:
            pooled = pool([{"replicate": i, "seed": None, "run": r["run"], "state": "done", **r["metrics"]}
                           for i, r in enumerate(ok)])
            for name, m in pooled["metrics"].items():
                row[name], row[f"{name}_ci95"] = m["mean"], m["ci95"]
        out.append(row)
    table = pd.DataFrame(out)
    fixed = ["point", *sweep.spec.factors, *BOOKKEEPING[1:]]
    return table[fixed + sorted(c for c in table.columns if c not in fixed)]


def write_tables(study_dir: Path, table, run_rows) -> None:
    table.to_csv(study_dir / TABLE, index=False)
    run_rows.to_csv(study_dir / RUNS_TABLE, index=False)
    write_parquet(table, study_dir / PARQUET)


def write_parquet(table, path: Path) -> None:
    """By polars (a dependency already): pandas' own writer needs pyarrow. Built column by column
    from lists, which needs no pyarrow either; read back with polars.read_parquet."""
    import polars as pl

    columns = {}
    for c in table.columns:
        values = table[c].tolist()
        if table[c].dtype == object:
            values = [None if (isinstance(v, float) and math.isnan(v)) else v for v in values]
            values = [v if v is None or isinstance(v, str) else str(v) for v in values]
        columns[str(c)] = values
    pl.DataFrame(columns, strict=False).write_parquet(path)


# ---- response surfaces -----------------------------------------------------------------------


def fitted_rows(sweep: Sweep, table, run_rows):
    """The rows the surfaces are fitted to: with replicates, every run that finished (a replicated
    design's seed-to-seed scatter is then the fit's pure error, which the points' means would hide,
    and a point with fewer runs done weighs less); with one run a point, the points that finished."""
    if sweep.spec.replicates > 1:
        return run_rows[run_rows["state"] == "done"]
    return table[table["state"] != "failed"]


def fit_surfaces(sweep: Sweep, usable) -> list[dict]:
    """Each formula fitted to the rows that finished (`fitted_rows`; analysis.regression); a surface
    that cannot be fitted (too few rows, a response missing) is a record with the reason, not a
    failure."""
    from .analysis.regression import fit_response_surface

    out = []
    rows_are = "runs" if sweep.spec.replicates > 1 else "points"
    for i, s in enumerate(sweep.spec.surfaces):
        name = s.name or f"surface-{i + 1}"
        rec = {"name": name, "formula": s.formula, "contour": list(s.contour or _default_axes(sweep, s.formula))}
        response = s.formula.split("~", 1)[0].strip()
        if response not in usable:
            rec["error"] = f"no finished point has {response!r}"
        else:
            data = usable[usable[response].notna()]
            try:
                fit = fit_response_surface(data, s.formula)
            except ValueError as exc:
                rec["error"] = str(exc)
            else:
                rec.update({"response": fit.response, "r_squared": fit.r_squared, "r_squared_adj": fit.r_squared_adj,
                            "n_points": fit.n_runs, "rows_are": rows_are, "residual_std": fit.residual_std, "confidence": fit.confidence,
                            "coefficients": {term: {k: float(v) for k, v in row.items()}
                                             for term, row in fit.coefficients.iterrows()},
                            "fit": fit})
        out.append(rec)
    return out


def _default_axes(sweep: Sweep, formula: str) -> list[str]:
    """The first two numeric factors the formula names (Figure 4.4's speed and mass in chapter 4)."""
    rhs = formula.split("~", 1)[1]
    import re

    named = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", rhs))
    numeric = [n for n in sweep.spec.factors if n in named
               and all(isinstance(p[n], (int, float)) for p in sweep.points)]
    return numeric[:2]


def write_surfaces(study_dir: Path, surfaces: list, sweep: Sweep) -> None:
    from .replicates import _finite

    records = [{k: v for k, v in s.items() if k != "fit"} for s in surfaces]
    (study_dir / SURFACES).write_text(json.dumps(_finite(records), indent=2))
    lines = [provenance(f"study sweep {sweep.source}"), ""]
    for s in surfaces:
        lines.append(f"## {s['name']}: `{s['formula']}`\n")
        if s.get("error"):
            lines.append(f"not fitted: {s['error']}\n")
            continue
        lines += [f"R^2 {s['r_squared']:.4f} (adjusted {s['r_squared_adj']:.4f}), {s['n_points']} {s['rows_are']}, residual "
                  f"standard deviation {s['residual_std']:.4g}; coefficients with their {100 * s['confidence']:.0f} % "
                  f"CIs (t):", "", "| term | estimate | std. error | CI low | CI high | p |", "|---|---|---|---|---|---|"]
        for term, c in s["coefficients"].items():
            lines.append(f"| {term} | {c['estimate']:.5g} | {c['std_error']:.3g} | {c['ci_low']:.5g} | "
                         f"{c['ci_high']:.5g} | {c['p_value']:.3g} |")
        lines.append("")
    (study_dir / "surfaces.md").write_text("\n".join(lines) + "\n")


def draw_figures(study_dir: Path, sweep: Sweep, usable, surfaces: list, messages: list) -> list[tuple[Path, str]]:
    """Per fitted surface: predicted against actual (seed Figure 4.3) and, over two numeric factors
    with the others held at their mean (or first level), the contour (Figure 4.4b). A figure that
    cannot be drawn is a message: the table and the fits stand."""
    out_dir = study_dir / "figures"
    out_dir.mkdir(exist_ok=True)
    figs = []
    for s in surfaces:
        if s.get("fit") is None:
            continue
        try:
            figs += _surface_figures(sweep, usable, s, out_dir)
        except (ValueError, TypeError, KeyError) as exc:
            messages.append(f"surface {s['name']}: figures not drawn: {exc}")
    return figs


def _surface_figures(sweep: Sweep, usable, s: dict, out_dir: Path) -> list[tuple[Path, str]]:
    from . import plots

    figs = []
    fit = s["fit"]
    figs.append((plots.predicted_vs_actual(fit.actual, fit.fitted, out_dir / f"{s['name']}-predicted.png",
                                           label=fit.response, r2=fit.r_squared,
                                           title=f"Predicted vs. actual {fit.response} (seed Figure 4.3)"),
                 f"{s['name']}: {s['formula']}, R^2 = {fit.r_squared:.3f}, {fit.n_runs} {s['rows_are']}"))
    axes = s["contour"]
    if len(axes) == 2 and all(usable[a].nunique() > 1 for a in axes):
        x, y = axes
        held = {}
        for n in sweep.spec.factors:
            if n not in axes:
                col = usable[n]
                held[n] = float(col.mean()) if col.dtype.kind in "fi" else col.iloc[0]
        figs.append((plots.response_surface_contour(
            fit.predict, x, (float(usable[x].min()), float(usable[x].max())), y,
            (float(usable[y].min()), float(usable[y].max())), out_dir / f"{s['name']}-contour.png", fixed=held,
            points=usable, z_label=fit.response, x_label=x, y_label=y,
            title=f"{fit.response} response surface (seed Figure 4.4b)"),
            f"{s['name']}: the fitted {fit.response} over {x} and {y}"
            + (f", {', '.join(f'{k} = {v:.4g}' if isinstance(v, float) else f'{k} = {v}' for k, v in held.items())}"
               if held else "")))
    return figs


def report_page(sweep: Sweep, table, surfaces: list, figures: list, study_dir: Path) -> str:
    """The sweep as one self-contained HTML page (report.py's page, tables and embedded figures)."""
    from .report import _e, _figure, _fmt, _page, _table, _warnings

    spec = sweep.spec
    responses = [c for c in RESPONSES.get(sweep.scene, ()) if c in table.columns]
    body = [f"<p>{_e(spec.summary)}</p>" if spec.summary else "",
            f'<p>Study file <span class="state">{_e(sweep.source)}</span>; scenario <b>{_e(spec.scenario)}</b> '
            f"with {_e(' '.join('--set ' + o for o in spec.set) or 'no overrides')}; design {_e(spec.design.kind)}, "
            f"{len(sweep.points)} points x {spec.replicates} replicate(s); folder "
            f'<span class="state">{_e(study_dir)}</span>.</p>']
    failed = [f"point {r['point']}: {r['reason']}" for _, r in table.iterrows() if r["state"] != "done"]
    body.append(_warnings(failed))
    def levels(name, f):
        if f.levels:
            return _fmt(f.levels)
        if f.range:
            return f"{_fmt(f.range[0])} to {_fmt(f.range[1])}"
        # a list design may name no levels: the values its points take
        return _fmt(list(dict.fromkeys(p[name] for p in sweep.points)))

    body.append("<h2>Factors</h2>" + _table(
        [(n, f.field, levels(n, f)) for n, f in spec.factors.items()], ["column", "scenario field", "levels / range"]))

    def cell(r, c):
        v = r.get(c)
        half = r.get(f"{c}_ci95")
        text = _fmt(v)
        if isinstance(half, float) and math.isfinite(half):
            text += f" ± {_fmt(half)}"
        return text

    cols = [*spec.factors, "state", *responses, "wall_time_s", "run"]
    body.append("<h2>Points</h2><p>Each metric ± its 95 % CI (one replicate: the run's batch means; several: "
                "the Student t interval of the replicates). Every column: sweep.csv / sweep.parquet.</p>"
                + _table([[cell(r, c) if c in responses else _fmt(r.get(c)) for c in cols]
                          for _, r in table.iterrows()], cols))
    for s in surfaces:
        body.append(f"<h2>Response surface {_e(s['name'])}</h2><p><code>{_e(s['formula'])}</code></p>")
        if s.get("error"):
            body.append(f"<p>not fitted: {_e(s['error'])}</p>")
            continue
        body.append(f"<p>R² {s['r_squared']:.4f} (adjusted {s['r_squared_adj']:.4f}), {s['n_points']} {s['rows_are']}.</p>"
                    + _table([(t, _fmt(c["estimate"]), _fmt(c["std_error"]), f"{_fmt(c['ci_low'])} to "
                               f"{_fmt(c['ci_high'])}", _fmt(c["p_value"])) for t, c in s["coefficients"].items()],
                             ["term", "estimate", "std. error", f"{100 * s['confidence']:.0f} % CI", "p"]))
    body.append("<h2>Figures</h2>" + ("".join(_figure(p, c) for p, c in figures) or "<p>none</p>"))
    return _page(f"dempipe sweep: {sweep.name}", "".join(body))


def is_sweep_folder(path: Path) -> bool:
    try:
        return json.loads((Path(path) / "study.json").read_text()).get("study") == "sweep"
    except (OSError, ValueError):
        return False
