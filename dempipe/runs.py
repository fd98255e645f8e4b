"""Run folders: ``<runs>/<scene>-<hash>/`` with the resolved scenario, the deck, the log, the
scene's outputs, ``metrics.json`` and ``status.json`` (running / done / failed, with the reason).

The hash covers the resolved scenario, the resolved material and the rendered decks, so a
changed template or default gives a new folder. A folder counts as done only when its status
says done *and* metrics.json exists; a run killed half-way stays `running` with a dead pid
and is never read as done. Before a folder is run again its previous attempt is moved aside
(`<name>.attempt-<time>`), so nothing is lost.

A command owns a run folder while it runs it (a file lock beside it, `dempipe.locks`): a second
command that needs the same folder waits, then reuses the done result; a folder whose owner is
alive is never moved. A done folder is reused only when whole (`damage`): a status.json or
metrics.json that does not parse, or a file its scene needs that is gone, is named, with
`--force` as the way out.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Optional

import tomli_w

from . import locks
from . import scenario as scenario_mod
from .components.material import load_material
from .metric_keys import with_units
from .errors import InputError, Interrupted, SimulationError
from .paths import user_path, writable_dir
from .render import deck_steps
from .scenes import SCENES, RunOptions

STATUS = "status.json"
METRICS = "metrics.json"


def _drop_none(obj):
    if isinstance(obj, dict):
        return {k: _drop_none(v) for k, v in obj.items() if v is not None}
    return obj


def toml_text(model) -> str:
    """A scenario's or material's TOML as a file holds it (unset fields left out); loads back to
    the same model."""
    return tomli_w.dumps(_drop_none(model.model_dump(mode="json")))


def _pid_start(pid: int) -> int | None:
    """When process `pid` started (clock ticks since boot, field 22 of /proc/PID/stat), or None
    where there is no /proc. With the pid it names a process: a pid is reused after its process
    ends (or after a reboot), its start time is not."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return int(stat[stat.rindex(")") + 2:].split()[19])  # after "(comm) ": field 3 onwards
    except (OSError, ValueError, IndexError):
        return None


def _pid_alive(pid: int, start: int | None = None) -> bool:
    """Whether the process that wrote a status lives: its pid exists and, where the status says
    when it started, it started then (so a later process given the same pid is not it)."""
    if pid <= 0:
        return False  # os.kill(-1, 0) would ask about every process
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    if start is not None:
        now = _pid_start(pid)
        return now is None or now == start
    return True


def read_status(run_dir: Path) -> dict:
    """The folder's status; a 'running' one whose process is gone reads as 'interrupted'."""
    path = Path(run_dir) / STATUS
    if not path.exists():
        return {"state": "absent"}
    try:
        status = json.loads(path.read_text())
        if not isinstance(status, dict) or not isinstance(status.get("state"), str):
            raise ValueError("no state in it")
        pid = int(status.get("pid", -1))
        start = status.get("pid_start")
        start = None if start is None else int(start)
    except (ValueError, TypeError, OSError) as exc:  # JSON and UTF-8 errors are ValueErrors
        return {"state": "damaged", "reason": f"{STATUS} is not a status record ({exc})"}
    if status.get("state") == "running" and not _pid_alive(pid, start):
        status = dict(status, state="interrupted", reason="the process running it is gone")
    if status.get("state") == "done" and not (Path(run_dir) / METRICS).exists():
        status = dict(status, state="incomplete", reason="status done but metrics.json missing")
    return status


def write_status(run_dir: Path, state: str, **info) -> None:
    status = {"state": state, "pid": os.getpid(), "pid_start": _pid_start(os.getpid()),
              "time": time.strftime("%Y-%m-%dT%H:%M:%S"), **info}
    text = json.dumps(status, indent=2)
    path, tmp = Path(run_dir) / STATUS, Path(run_dir) / (STATUS + ".tmp")
    try:
        tmp.write_text(text)
        tmp.replace(path)  # atomic: a reader never sees half a status
    except OSError:
        # a full disk: overwrite the old status in place, in the block it already holds, so a
        # failed run still says failed (not half atomic, but better than `running` forever)
        tmp.unlink(missing_ok=True)
        if state != "failed" or not path.exists():
            raise
        data = text.encode()
        if len(data) > 4096:  # stay inside the file's first block
            status["reason"] = str(status.get("reason", ""))[:2000] + " ..."
            data = json.dumps(status).encode()[:4096]
        with open(path, "r+b") as fh:
            fh.write(data)
            fh.truncate(len(data))


@dataclass
class Run:
    """A run folder and what it holds."""

    path: Path
    reused: bool = False
    messages: list[str] = field(default_factory=list)

    @property
    def status(self) -> dict:
        return read_status(self.path)

    @property
    def metrics(self) -> dict:
        return read_metrics(self.path)

    @property
    def scenario(self) -> dict:
        import tomllib

        return tomllib.loads((self.path / "scenario.toml").read_text())


@dataclass
class Resolved:
    scenario: object
    material: object
    scene: object
    prepared: object
    digest: str

    @property
    def name(self) -> str:
        return f"{self.scene.name}-{self.digest}"


def resolve(ref: str, overrides=(), templates: Optional[Path] = None) -> Resolved:
    """Validate, resolve the material and render: every input error surfaces here."""
    return resolve_model(scenario_mod.load(ref, list(overrides)), templates)


def resolve_model(sc, templates: Optional[Path] = None) -> Resolved:
    """Resolve an already validated scenario model (a scene asking for another scene's run)."""
    scene = SCENES[sc.scene]
    material = load_material(sc.material)
    if templates is not None:
        tdir = user_path(templates, "--templates")
    else:
        tdir = user_path(sc.run.templates, "run.templates") if sc.run.templates else None
    try:
        prepared = scene.prepare(sc, material, tdir)
    except ArithmeticError as exc:
        # each value passed its range, but together they divide to zero or infinity
        raise InputError(f"scenario {sc.scene}: its numbers give {type(exc).__name__} ({exc}) while deriving "
                         f"the deck: a value is too small or too large to compute with; set: "
                         f"{_fields_set(sc, like=_STEP_WORDS) or _fields_set(sc) or '(defaults only)'}") from None
    _check_steps(sc, prepared)
    h = hashlib.sha256()
    h.update(json.dumps({"scenario": sc.model_dump(mode="json"), "material": material.model_dump(mode="json")},
                        sort_keys=True).encode())
    for name in sorted(prepared.decks):
        h.update(name.encode() + b"\0" + prepared.decks[name].encode())
    return Resolved(sc, material, scene, prepared, h.hexdigest()[:12])


def _fields_set(model, prefix: str = "", like: tuple = ()) -> str:
    """The fields a scenario file or --set gave, as 'a.b = v' (the suspects of a derived error);
    only those whose name holds one of `like` where any does."""
    out = []
    for name in sorted(model.model_fields_set):
        value = getattr(model, name)
        if hasattr(value, "model_fields_set"):
            sub = _fields_set(value, f"{prefix}{name}.", like)
            if sub:
                out.append(sub)
        elif name not in ("scene", "summary") and (not like or any(w in name for w in like)):
            out.append(f"{prefix}{name} = {value!r}")
    return ", ".join(out)


# fields that set a time step or a number of steps: named first when a deck's steps are refused
_STEP_WORDS = ("dt_safety", "timestep", "steps", "speed", "strain", "interval", "vx")


def _check_steps(sc, prepared) -> None:
    """Refuse a deck that could take more than scenario.MAX_STEPS_PER_DECK steps."""
    for name, deck in prepared.decks.items():
        total, line, text = deck_steps(deck)
        if total > scenario_mod.MAX_STEPS_PER_DECK and not sc.run.long_run_ok:
            raise InputError(
                f"scenario {sc.scene}: deck {name} would take up to {total:.4g} steps (longest: line {line}, "
                f"`{text}`), above the ceiling of {scenario_mod.MAX_STEPS_PER_DECK:.0e} steps per deck "
                f"(it would not end in any sane time). The steps come from the time step (the dt_safety or "
                f"timestep fields) and the durations and step counts; set: "
                f"{_fields_set(sc, like=_STEP_WORDS) or _fields_set(sc) or '(defaults only)'}. "
                f"Allowed: a deck under the ceiling, or run.long_run_ok = true to run it anyway")


def write_inputs(run_dir: Path, res: Resolved) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "scenario.toml").write_text(toml_text(res.scenario))
    (run_dir / "material.toml").write_text(toml_text(res.material))
    for name, text in res.prepared.decks.items():
        (run_dir / name).write_text(text)


def read_metrics(run_dir: Path) -> dict:
    """The folder's metrics.json; ValueError saying what is wrong when it is not a JSON object."""
    path = Path(run_dir) / METRICS
    try:
        metrics = json.loads(path.read_text())
    except (ValueError, OSError) as exc:
        raise ValueError(f"{METRICS} is not valid JSON ({exc})") from None
    if not isinstance(metrics, dict):
        raise ValueError(f"{METRICS} is not a JSON object")
    return with_units(metrics)  # a folder written before the unit rule reads with its keys


def damage(run_dir: Path, scene, prepared, status: Optional[dict] = None) -> Optional[str]:
    """What is damaged in a folder that says it is done, or None when it is whole: status.json
    and metrics.json must parse, and the files its scene needs (`Scene.needed_files`) exist."""
    run_dir = Path(run_dir)
    status = read_status(run_dir) if status is None else status
    if status["state"] == "damaged":
        return status["reason"]
    metrics = {}
    if (run_dir / METRICS).exists():
        try:
            metrics = read_metrics(run_dir)
        except ValueError as exc:
            return str(exc)
    missing = [name for name in scene.needed_files(run_dir, prepared, metrics) if not (run_dir / name).is_file()]
    if missing:
        return f"{', '.join(missing)} {'is' if len(missing) == 1 else 'are'} missing"
    return None


# What turns a finished run's files into its metrics: a change here makes a reused folder's
# metrics.json stale, so a done folder records the digest it was analysed with and is analysed
# again when it differs (cheap: no LAMMPS) before it is reused.
ANALYSIS_CODE = ("analysis", "io", "scenes", "metric_keys.py")
# what the run itself knew and the files do not say: kept across a re-analysis
RUN_FACTS = ("ranks", "wall_time_s", "specimen_disks", "restart")


@functools.lru_cache(maxsize=1)
def analysis_digest() -> str:
    """sha256 (first 16 hex) of the source files in ANALYSIS_CODE."""
    root = Path(__file__).parent
    h = hashlib.sha256()
    for entry in ANALYSIS_CODE:
        path = root / entry
        for f in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]


def reanalyse(run_dir: Path, scene, scenario, material, prepared, warnings=()) -> dict:
    """Recompute a finished folder's metrics.json from its files with the current analysis (the
    run facts of RUN_FACTS kept, `warnings` added) and record the analysis digest in its status;
    returns the metrics. ValueError/FileNotFoundError/SimulationError where the files cannot be
    analysed."""
    run_dir = Path(run_dir)
    metrics = with_units(scene.analyze(run_dir, scenario, material, prepared))
    if (run_dir / METRICS).exists():
        try:
            old = read_metrics(run_dir)
        except ValueError:
            old = {}
        metrics.update({k: old[k] for k in RUN_FACTS if k in old})
    if warnings:
        metrics["warnings"] = list(metrics.get("warnings", [])) + list(warnings)
    _check_metrics(metrics)
    (run_dir / METRICS).write_text(json.dumps(metrics, indent=2, sort_keys=True))
    if read_status(run_dir)["state"] == "done":
        _record_digest(run_dir)
    return metrics


def _rewrite_status(run_dir: Path, status: dict, state: str, **changes) -> None:
    """A folder's status kept as it is (not its writer's pid and time), `changes` over it."""
    info = {k: v for k, v in status.items() if k not in ("state", "pid", "pid_start", "time")}
    write_status(run_dir, state, **dict(info, **changes))


def _record_digest(run_dir: Path) -> None:
    """A done folder's status.json, kept as it is, with the current analysis digest."""
    _rewrite_status(run_dir, read_status(run_dir), "done", analysis=analysis_digest())


def _check_metrics(metrics: dict) -> None:
    def walk(prefix, obj):
        if isinstance(obj, dict):
            for k, v in obj.items():
                yield from walk(f"{prefix}{k}.", v)
        elif isinstance(obj, float) and not math.isfinite(obj):
            yield prefix[:-1]
    bad = list(walk("", metrics))
    if bad:
        raise SimulationError(f"metrics not finite: {', '.join(bad)}")


def execute(ref: str, overrides=(), options: RunOptions = RunOptions()) -> Run:
    """Run a scenario into its run folder (or reuse a done one); raise on failure."""
    if options.ranks < 1:
        raise InputError(f"--np {options.ranks}: the number of MPI ranks must be at least 1")
    if options.max_wall_s is not None and not options.max_wall_s > 0:
        raise InputError(f"--max-wall {options.max_wall_s}: the wall-clock limit must be a positive number of seconds")
    res = resolve(ref, overrides, options.templates)
    # the folders a run writes, checked before LAMMPS starts (a file, read-only, a full disk)
    from .scenes.specimen import cache_root

    options = replace(options, runs_dir=writable_dir(options.runs_dir, "--runs-dir"),
                      cache_dir=writable_dir(cache_root(options), "--cache-dir"))
    return execute_resolved(res, options)


def execute_resolved(res: Resolved, options: RunOptions, rerun_damaged: bool = False) -> Run:
    """Run `res` into its folder, or reuse it when done and whole.

    A damaged done folder is refused (InputError naming the file) unless `options.force` or
    `rerun_damaged` (a scene asking for the specimen it stands on: its --force is not for that
    folder), which move it aside and run it again."""
    run_dir = Path(options.runs_dir) / res.name
    run = Run(run_dir)
    # the folder is ours until we return: a command that needs it meanwhile waits, then reuses it
    with locks.holding(run_dir, f"the run folder {run_dir}", announce=options.progress, messages=run.messages):
        return _execute_owned(res, options, run, rerun_damaged)


def run_inputs(res: Resolved, options: RunOptions) -> dict:
    """The runs `res` stands on (its scene's `depends_on`), each run or reused in its own folder.
    --force reruns the asked-for run, not what it stands on; a damaged input folder is run again."""
    return {name: execute_resolved(resolve_model(sc, options.templates), replace(options, force=False),
                                   rerun_damaged=True)
            for name, sc in res.scene.depends_on(res.scenario).items()}


def _execute_owned(res: Resolved, options: RunOptions, run: Run, rerun_damaged: bool) -> Run:
    run_dir = run.path
    status = read_status(run_dir)
    if status["state"] == "running" and int(status.get("pid", -1)) != os.getpid():
        # alive, and running it without our lock (a dempipe older than the lock): moving the
        # folder away would break that run
        raise InputError(f"{run_dir} is being run by process {status['pid']} (its status.json says running): "
                         f"not touched; wait for it to end. If that process is no dempipe, the status is "
                         f"stale: delete {run_dir / STATUS}")
    if status["state"] in ("done", "damaged"):
        why = damage(run_dir, res.scene, res.prepared, status)
        if why is None and not options.force:
            run.reused = True
            run.messages.append(f"reusing the finished run {run_dir} (use --force to run it again)")
            if status.get("analysis") != analysis_digest():
                _reanalyse_reused(run, res)
            return run
        if why is not None and not (options.force or rerun_damaged):
            raise InputError(f"{run_dir}: the folder is damaged: {why}; --force runs it again "
                             f"(the damaged folder is kept aside)")
        if why is not None:
            status = dict(status, state="damaged")
    if status["state"] == "failed" and not options.force and _decks_ended(run_dir, res):
        _verdict_again(run, res, status)  # raises the verdict, or returns: the analysis now accepts it
    if run_dir.exists():
        stem = f"{run_dir.name}.attempt-{time.strftime('%Y%m%dT%H%M%S')}"
        aside, n = run_dir.with_name(f"{stem}-{status['state']}"), 1
        while aside.exists():  # two attempts within a second
            aside, n = run_dir.with_name(f"{stem}.{n}-{status['state']}"), n + 1
        run_dir.rename(aside)
        run.messages.append(f"previous attempt ({status['state']}) kept in {aside}")
    write_inputs(run_dir, res)
    write_status(run_dir, "running", ranks=options.ranks)
    t0 = time.time()
    try:
        metrics = with_units(res.scene.execute(run_dir, res.scenario, res.material, res.prepared, options,
                                               run_inputs(res, options)))
        _check_metrics(metrics)
        (run_dir / METRICS).write_text(json.dumps(metrics, indent=2, sort_keys=True))
        write_status(run_dir, "done", wall_time_s=time.time() - t0, ranks=metrics.get("ranks", options.ranks),
                     analysis=analysis_digest())
    except OSError as exc:
        # a file that could not be written or read mid-run (a full disk): failed, with the reason
        (run_dir / METRICS).unlink(missing_ok=True)
        reason = f"a file could not be written or read: {exc}"
        write_status(run_dir, "failed", reason=reason, wall_time_s=time.time() - t0)
        raise SimulationError(reason, run_dir=run_dir) from None
    except SimulationError as exc:
        # a verdict when every deck ran to its end (the analysis refused the result), so that the same
        # analysis need not run the decks again; a deck stopped, crashed or timed out is no verdict,
        # nor a run stopped from outside after its decks ended (in its analysis: Interrupted)
        ended = not isinstance(exc, Interrupted) and _decks_ended(run_dir, res)
        verdict = {"verdict": True, "analysis": analysis_digest()} if ended else {}
        write_status(run_dir, "failed", reason=str(exc), wall_time_s=time.time() - t0, **verdict)
        exc.run_dir = run_dir
        raise
    except KeyboardInterrupt:
        write_status(run_dir, "failed", reason="interrupted by the user", wall_time_s=time.time() - t0)
        raise
    except Exception as exc:
        write_status(run_dir, "failed", reason=f"internal error: {exc!r}", wall_time_s=time.time() - t0)
        raise
    return run


def _verdict_again(run: Run, res: Resolved, status: dict) -> None:
    """A failed run whose decks ran to their end: the analysis refused what they wrote (no steady
    window, a cutter above the rock), a result of the deck that a second run would only repeat (the
    runs are deterministic). Its verdict is given again from the folder, as the same analysis gave
    it (`verdict` and the analysis's digest in its status), or from today's analysis of its files
    (a folder failed before verdicts were recorded, or analysed by another dempipe/analysis): a
    resumed sweep or replicates give the row as it was. Returns when today's analysis accepts the
    files: the run is then run again, as any failed run."""
    run_dir = run.path
    note = f"reusing the failed run {run_dir}: its decks ran to their end (use --force to run it again)"
    if status.get("verdict") and status.get("analysis") == analysis_digest():
        run.messages.append(note)
        raise SimulationError(str(status.get("reason", "failed")), run_dir=run_dir, reused=True)
    try:
        res.scene.analyze(run_dir, res.scenario, res.material, res.prepared)
    except SimulationError as exc:
        _rewrite_status(run_dir, status, "failed", reason=str(exc), verdict=True, analysis=analysis_digest())
        run.messages.append(note)
        exc.run_dir, exc.reused = run_dir, True
        raise
    except (OSError, ValueError, KeyError):  # files the analysis cannot read: not a verdict, run it again
        return


def _decks_ended(run_dir: Path, res: Resolved) -> bool:
    """Every deck of the run ran to its end: the files its decks write last exist (a scene with
    none, whose end cannot be told, never has a verdict)."""
    ends = res.scene.end_files(res.prepared)
    return bool(ends) and all((run_dir / name).exists() for name in ends)


def _reanalyse_reused(run: Run, res: Resolved) -> None:
    """A reused folder analysed by other analysis code: its metrics again from its files. Where
    the current analysis refuses the files, the run is failed with the reason (not reused). A
    folder whose metrics are another folder's (a specimen loaded from the cache: the entry's
    statistics, written by the deck that made it) keeps them and takes the digest."""
    metrics = read_metrics(run.path)
    if not res.scene.analysed_here(metrics):
        _record_digest(run.path)
        return
    try:
        reanalyse(run.path, res.scene, res.scenario, res.material, res.prepared)
    except (SimulationError, ValueError, FileNotFoundError) as exc:
        reason = f"re-analysed with the current analysis code: {exc}"
        write_status(run.path, "failed", reason=reason)
        raise SimulationError(reason, run_dir=run.path) from None
    run.messages.append(f"{run.path}: analysed again (the analysis code changed since it ran)")
