"""The `dempipe` command: parses, calls the library, prints. Exit codes: 0 done, 2 bad input
(nothing started), 1 the simulation failed."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer

from .errors import InputError, SimulationError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Scenario files -> LAMMPS decks -> runs -> drilling and rock-mechanics numbers.")

SET_HELP = "override a field: --set rock.min_diameter=6e-4 (repeatable)"
TEMPLATES_HELP = "folder searched before the built-in templates"
MAX_WALL_HELP = "each LAMMPS deck's wall-clock limit in seconds: past it the run is stopped and fails"


def _fail(exc: Exception) -> None:
    if isinstance(exc, InputError):
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2)
    if isinstance(exc, SimulationError):
        typer.echo(f"failed: {exc}", err=True)
        if exc.run_dir is not None:
            typer.echo(f"run folder (status failed): {exc.run_dir}", err=True)
        raise typer.Exit(1)
    raise exc


@app.command()
def run(scenario: str = typer.Argument(..., help="built-in scenario name or a scenario file"),
        set_: List[str] = typer.Option([], "--set", help=SET_HELP),
        np: Optional[int] = typer.Option(None, "--np", help="MPI ranks (mpiexec of the mpich wheel; default: the scenario's run.ranks)"),
        runs_dir: Path = typer.Option(Path("runs"), "--runs-dir", help="where run folders go"),
        force: bool = typer.Option(False, "--force", help="run again even if a finished run exists"),
        quiet: bool = typer.Option(False, "--quiet", help="no progress bar, no chatter"),
        templates: Optional[Path] = typer.Option(None, "--templates", help=TEMPLATES_HELP),
        cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="specimen cache (default ~/.cache/dempipe or $DEMPIPE_CACHE)"),
        max_wall: Optional[float] = typer.Option(None, "--max-wall", help=MAX_WALL_HELP),
        replicates: Optional[int] = typer.Option(None, "--replicates", help="run N specimens differing only in rock.seed and pool them (Student t CI)"),
        jobs: int = typer.Option(1, "--jobs", help="replicates run at a time (jobs x --np at most the cores)"),
        oversubscribe: bool = typer.Option(False, "--oversubscribe", help="allow jobs x --np above the cores"),
        no_figures: bool = typer.Option(False, "--no-figures", help="do not draw the run's figures")):
    """Run a scenario; the last line printed is the run folder (or the replicates' summary folder)."""
    from .runs import execute
    from .scenes import RunOptions

    if np is None:
        np = _scenario_ranks(scenario, set_)
    opts = RunOptions(ranks=np, runs_dir=runs_dir, force=force, templates=templates, cache_dir=cache_dir,
                      progress=(not quiet) and sys.stderr.isatty(), max_wall_s=max_wall)
    if replicates is not None:
        _run_replicates(scenario, set_, replicates, jobs, opts, oversubscribe, quiet, no_figures)
        return
    try:
        result = execute(scenario, set_, opts)
    except (InputError, SimulationError) as exc:
        _fail(exc)
    figures = [] if no_figures else _figures(result.path)
    if not quiet:
        for msg in result.messages:
            typer.echo(msg)
        m = result.metrics
        typer.echo(f"done on {m.get('ranks', np)} MPI rank(s) in {m.get('wall_time_s', 0):.1f} s")
        lines = _report_lines(result.path, m)
        if lines:
            for line in lines:
                typer.echo(line)
        else:
            for key in sorted(m):
                if isinstance(m[key], (int, float)) and not isinstance(m[key], bool):
                    typer.echo(f"  {key:32s} {m[key]:.6g}")
        if figures:
            typer.echo(f"  figures: {len(figures)} in {result.path / 'figures'}")
        typer.echo("  all metrics: metrics.json in the run folder")
    typer.echo(str(result.path))


def _scenario_ranks(scenario: str, set_) -> int:
    """The scenario's own run.ranks, used when --np is not given; bad input exits 2 here."""
    from . import scenario as sc

    try:
        return sc.load(scenario, set_).run.ranks
    except InputError as exc:
        _fail(exc)


def _figures(path: Path) -> list:
    """The run's figures, as `dempipe analyze` draws them; a figure that cannot be drawn is a
    warning, not a failed run (the metrics stand)."""
    from .postprocess import draw_figures

    try:
        figures, warnings = draw_figures(path)
    except (InputError, SimulationError) as exc:
        typer.echo(f"warning: figures not drawn: {exc}", err=True)
        return []
    for text in warnings:
        typer.echo(f"warning: {text}", err=True)
    return figures


def _report_lines(path: Path, metrics: dict) -> list:
    from .postprocess import open_run

    run = open_run(path)
    return run.scene.report_lines(run.scenario, metrics)


def _run_replicates(scenario, set_, n, jobs, opts, oversubscribe, quiet, no_figures) -> None:
    from .replicates import run_replicates

    try:
        result = run_replicates(scenario, set_, n, jobs, opts, oversubscribe)
    except (InputError, SimulationError) as exc:
        _fail(exc)
    if not no_figures:
        for row in result.rows:
            if row["state"] == "done":
                _figures(result.path / row["run"])
    if not quiet:
        for msg in result.messages:
            typer.echo(msg)
        typer.echo((result.path / "summary.md").read_text())
    typer.echo(str(result.path))


@app.command()
def render(scenario: str = typer.Argument(..., help="built-in scenario name or a scenario file"),
           out: Path = typer.Option(..., "--out", help="folder for the deck"),
           set_: List[str] = typer.Option([], "--set", help=SET_HELP),
           templates: Optional[Path] = typer.Option(None, "--templates", help=TEMPLATES_HELP),
           inputs: bool = typer.Option(False, "--inputs", help="also run (or reuse from the cache) what the deck "
                                       "stands on, the specimen, and write the files the deck reads into --out"),
           np: int = typer.Option(1, "--np", help="--inputs: MPI ranks for the specimen, if it is not cached"),
           cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="--inputs: specimen cache (default "
                                                    "~/.cache/dempipe or $DEMPIPE_CACHE)")):
    """Write the deck(s) only, runnable by the wheel's bare `lmp -in in.lammps`; with --inputs, also
    the files they read (specimen.restart; a window cut's tile), so the folder runs as it is."""
    from .paths import writable_dir
    from .runs import resolve, run_inputs, write_inputs
    from .scenes import RunOptions

    try:
        res = resolve(scenario, set_, templates)
        out = writable_dir(out, "--out")
        if np < 1:
            raise InputError(f"--np {np}: the MPI ranks must be a whole number of at least 1")
    except InputError as exc:
        _fail(exc)
    write_inputs(out, res)
    if inputs:
        try:
            staged = res.scene.stage_inputs(out, res.scenario, run_inputs(
                res, RunOptions(ranks=np, cache_dir=cache_dir, templates=templates, progress=sys.stderr.isatty())))
        except (InputError, SimulationError) as exc:
            _fail(exc)
        for name in staged:
            typer.echo(f"note: wrote {name}, which the deck reads", err=True)
    else:
        for name, why in res.prepared.extra.get("needs", {}).items():
            typer.echo(f"note: the deck reads {name} from its folder: {why} (or render with --inputs)", err=True)
    for name in res.prepared.decks:
        typer.echo(str(out / name))


@app.command()
def show(scenario: str = typer.Argument(..., help="built-in scenario name or a scenario file"),
         set_: List[str] = typer.Option([], "--set", help=SET_HELP)):
    """Print the resolved scenario, every default filled in (TOML)."""
    from . import scenario as sc
    from .runs import toml_text

    try:
        model = sc.load(scenario, set_)
    except InputError as exc:
        _fail(exc)
    typer.echo(toml_text(model), nl=False)


@app.command()
def calibrate(material: str = typer.Argument(..., help="built-in material name or a material file"),
              resolution: Optional[float] = typer.Option(None, "--resolution", help="minimum disk diameter of the lab specimens, m (default 5e-4)"),
              budget: Optional[int] = typer.Option(None, "--budget", help="simulated tests at most (default 25)"),
              max_time: Optional[float] = typer.Option(None, "--max-time", help="time budget, s: no test starts after it and the one running is stopped"),
              tolerance: Optional[float] = typer.Option(None, "--tolerance", help="relative tolerance on UCS, E, nu, T (default 0.10)"),
              angle_tolerance: Optional[float] = typer.Option(None, "--angle-tolerance", help="friction angle tolerance, degrees (default 5)"),
              step: List[str] = typer.Option([], "--step", help="run only these steps (stiffness, tensile, ucs, friction; repeatable)"),
              flat_joint_fraction: Optional[str] = typer.Option(None, "--flat-joint-fraction", help="flat joint: the UCS/T step trades bonded joints for slit (default) or gapped ones"),
              flat_joint_ucs_knob: Optional[str] = typer.Option(None, "--flat-joint-ucs-knob", help="flat joint: the UCS/T step moves the bonded fraction (default) or the joint friction (joint_friction)"),
              seeds: Optional[int] = typer.Option(None, "--seeds", help="specimens each trial is averaged over (rock.seed 1..N; default 1): each costs one test"),
              jobs: Optional[int] = typer.Option(None, "--jobs", help="averaged specimens run at once (default 1)"),
              out: Optional[Path] = typer.Option(None, "--out", help="also write the calibrated material file here"),
              np: int = typer.Option(1, "--np", help="MPI ranks per test"),
              runs_dir: Path = typer.Option(Path("runs"), "--runs-dir", help="where run folders go"),
              cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="specimen cache")):
    """Fit a material's micro-parameters to its targets by simulated lab tests (seed 6.2, App. F);
    prints every test (Table F-1's columns) and the final table; the last line is the folder."""
    from .calibrate import calibrate as run_calibration, make_plan, summary_markdown, write_material
    from .scenes import RunOptions

    try:
        plan = make_plan(min_diameter=resolution, budget=budget, max_wall_s=max_time, tolerance=tolerance,
                         angle_tolerance_deg=angle_tolerance, steps=tuple(step) or None,
                         flat_joint_fraction=flat_joint_fraction,
                         flat_joint_ucs_knob=flat_joint_ucs_knob, seeds=seeds, jobs=jobs)
        opts = RunOptions(ranks=np, runs_dir=runs_dir, cache_dir=cache_dir)
        result, mat, folder = run_calibration(material, plan, opts, echo=typer.echo)
    except (InputError, SimulationError) as exc:
        _fail(exc)
    typer.echo(summary_markdown(result))
    if out is not None:
        typer.echo(f"calibrated material written to {write_material(mat, out, result)}")
    typer.echo(str(folder))


@app.command()
def scenarios():
    """List the built-in scenarios, one line each."""
    import tomllib

    from .scenario import builtin_scenarios

    for name, path in sorted(builtin_scenarios().items()):
        data = tomllib.loads(path.read_text())
        typer.echo(f"{name:20s} {data.get('scene', '?'):12s} {data.get('summary', '')}")


@app.command()
def analyze(run_dirs: List[Path] = typer.Argument(..., help="run folders (from `dempipe run`, or rendered and run by the bare lmp)"),
            force: bool = typer.Option(False, "--force", help="analyse a failed or unfinished folder anyway"),
            no_figures: bool = typer.Option(False, "--no-figures", help="metrics.json only")):
    """Recompute each folder's metrics.json from its files and write its figures into figures/."""
    from .postprocess import analyze_run

    for run_dir in run_dirs:
        try:
            result = analyze_run(run_dir, force=force, figures=not no_figures)
        except (InputError, SimulationError) as exc:
            _fail(exc)
        for text in result.warnings:
            typer.echo(f"warning: {text}", err=True)
        typer.echo(f"{result.path}: metrics.json and {len(result.figures)} figure(s)")


@app.command()
def report(run_dirs: List[Path] = typer.Argument(..., help="run folders; several give one comparison page"),
           out: Optional[Path] = typer.Option(None, "--out", help="the HTML file (default RUN_DIR/report.html, or ./report.html for several)"),
           force: bool = typer.Option(False, "--force", help="report a failed or unfinished folder anyway")):
    """Write a self-contained HTML page (metrics, scenario, warnings, figures); prints its path."""
    from .report import write_report

    try:
        path = write_report(run_dirs, out, force)
    except (InputError, SimulationError) as exc:
        _fail(exc)
    typer.echo(str(path))


study_app = typer.Typer(no_args_is_help=True, help="Several runs of one scenario into one study folder.")
app.add_typer(study_app, name="study")


@study_app.command("convergence")
def study_convergence(scenario: str = typer.Argument(..., help="built-in scenario name or a scenario file"),
                      vary: str = typer.Option(..., "--vary", help="FIELD=v1,v2,...: the speed knob and its values"),
                      set_: List[str] = typer.Option([], "--set", help=SET_HELP),
                      metric: Optional[str] = typer.Option(None, "--metric", help="the metric drawn (default: the scene's)"),
                      np: int = typer.Option(1, "--np", help="MPI ranks per run"),
                      runs_dir: Path = typer.Option(Path("runs"), "--runs-dir", help="where the study folder goes"),
                      force: bool = typer.Option(False, "--force", help="run again runs already done"),
                      templates: Optional[Path] = typer.Option(None, "--templates", help=TEMPLATES_HELP),
                      cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="specimen cache"),
                      max_wall: Optional[float] = typer.Option(None, "--max-wall", help=MAX_WALL_HELP),
                      replicates: int = typer.Option(1, "--replicates", help="runs per value on successive "
                                                     "rock.seed values, pooled (between-replicate 95 % CIs)"),
                      jobs: int = typer.Option(1, "--jobs", help="replicates run at once (jobs x --np at most the cores)")):
    """Run SCENARIO at each value of one field; table (CSV, Markdown) and figure of speed against
    error; the last line printed is the study folder."""
    from .study import convergence

    opts = _study_options(np, runs_dir, force, templates, cache_dir, max_wall)
    _print_study(lambda: convergence(scenario, vary, set_, opts, metric, replicates, jobs), "convergence.md")


def _study_options(np, runs_dir, force, templates, cache_dir, max_wall):
    from .scenes import RunOptions

    return RunOptions(ranks=np, runs_dir=runs_dir, force=force, templates=templates, cache_dir=cache_dir,
                      max_wall_s=max_wall)


def _print_study(start, table: str) -> None:
    """Run a study; print its messages, its Markdown table and, last, its folder."""
    try:
        result = start()
    except (InputError, SimulationError) as exc:
        _fail(exc)
    for msg in result.messages:
        typer.echo(msg)
    typer.echo((result.path / table).read_text())
    typer.echo(str(result.path))


@study_app.command("es-diagram")
def study_es(scenario: str = typer.Argument(..., help="a cutting scenario (built-in name or file)"),
             depths: str = typer.Option("5e-4,1e-3,1.5e-3,2e-3", "--depths", help="depths of cut, m, comma-separated (at least 4)"),
             set_: List[str] = typer.Option([], "--set", help=SET_HELP),
             np: int = typer.Option(1, "--np", help="MPI ranks per run"),
             runs_dir: Path = typer.Option(Path("runs"), "--runs-dir", help="where the study folder goes"),
             force: bool = typer.Option(False, "--force", help="run again runs already done"),
             templates: Optional[Path] = typer.Option(None, "--templates", help=TEMPLATES_HELP),
             cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="specimen cache"),
             max_wall: Optional[float] = typer.Option(None, "--max-wall", help=MAX_WALL_HELP)):
    """Depth-mode cuts at several depths: the E-S diagram (Detournay & Defourny 1992), its friction
    line and the intrinsic specific energy against the UCS; the last line is the study folder."""
    from .study import es_study, parse_depths

    opts = _study_options(np, runs_dir, force, templates, cache_dir, max_wall)
    _print_study(lambda: es_study(scenario, parse_depths(depths), set_, opts), "es.md")


@study_app.command("sweep")
def study_sweep(study: str = typer.Argument(..., help="a study file (TOML) or a built-in study (chapter4-doe, bhp-study, cleaning-study, table-5-1, maurer-study, window-fj-wob, babatunde-study, babatunde-rocks, maurer-fj-study)"),
                executor: str = typer.Option("local", "--executor", help="local (J runs at a time here) or parsl"),
                parsl_config: Optional[Path] = typer.Option(None, "--parsl-config", help="--executor parsl: a Python file defining `config` (examples/parsl-slurm.py)"),
                jobs: int = typer.Option(1, "--jobs", help="local: runs at a time (jobs x --np at most the cores)"),
                oversubscribe: bool = typer.Option(False, "--oversubscribe", help="allow jobs x --np above the cores"),
                np: int = typer.Option(1, "--np", help="MPI ranks per run"),
                runs_dir: Path = typer.Option(Path("runs"), "--runs-dir", help="where the study folder goes"),
                force: bool = typer.Option(False, "--force", help="run again runs already done"),
                quiet: bool = typer.Option(False, "--quiet", help="no progress, no per-point lines"),
                templates: Optional[Path] = typer.Option(None, "--templates", help=TEMPLATES_HELP),
                cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="specimen cache"),
                max_wall: Optional[float] = typer.Option(None, "--max-wall", help=MAX_WALL_HELP)):
    """Run a designed sweep (full factorial, list or Latin hypercube; replicates per point) into one
    study folder: sweep.csv / sweep.parquet, response surfaces with coefficient CIs, figures and
    report.html. Interrupted, the same command resumes it; the last line is the study folder."""
    from .sweep import run_sweep

    opts = _study_options(np, runs_dir, force, templates, cache_dir, max_wall)
    tty = sys.stderr.isatty() and not quiet

    def echo(text, nl=True):
        if not quiet:
            typer.echo(text, err=True, nl=nl)

    _print_study(lambda: run_sweep(study, opts, executor, jobs, oversubscribe, parsl_config, echo, tty),
                 "surfaces.md")


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    app()
