"""Run folders: ``<runs>/<scene>-<hash>/`` with the resolved scenario, the deck, the log, the
scene's outputs, ``metrics.json`` and ``status.json`` (running / done / failed, with the reason).

The hash covers the resolved scenario, the resolved material and the rendered decks, so a
changed template or default gives a new folder. A folder counts as done only when its status
says done *and* metrics.json exists; a run killed half-way stays `running` with a dead pid
and is never read as done. Before a folder is run again its previous attempt is moved aside
(`<name>.attempt-<time>`), so nothing is lost.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import tomli_w

from . import scenario as scenario_mod
from .components.material import load_material
from .errors import InputError, SimulationError
from .scenes import SCENES, RunOptions

STATUS = "status.json"
METRICS = "metrics.json"


def _drop_none(obj):
    if isinstance(obj, dict):
        return {k: _drop_none(v) for k, v in obj.items() if v is not None}
    return obj


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def read_status(run_dir: Path) -> dict:
    """The folder's status; a 'running' one whose process is gone reads as 'interrupted'."""
    path = Path(run_dir) / STATUS
    if not path.exists():
        return {"state": "absent"}
    status = json.loads(path.read_text())
    if status.get("state") == "running" and not _pid_alive(int(status.get("pid", -1))):
        status = dict(status, state="interrupted", reason="the process running it is gone")
    if status.get("state") == "done" and not (Path(run_dir) / METRICS).exists():
        status = dict(status, state="incomplete", reason="status done but metrics.json missing")
    return status


def write_status(run_dir: Path, state: str, **info) -> None:
    status = {"state": state, "pid": os.getpid(), "time": time.strftime("%Y-%m-%dT%H:%M:%S"), **info}
    tmp = Path(run_dir) / (STATUS + ".tmp")
    tmp.write_text(json.dumps(status, indent=2))
    tmp.replace(Path(run_dir) / STATUS)  # atomic: a reader never sees half a status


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
        return json.loads((self.path / METRICS).read_text())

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
    tdir = templates if templates is not None else (Path(sc.run.templates) if sc.run.templates else None)
    prepared = scene.prepare(sc, material, tdir)
    h = hashlib.sha256()
    h.update(json.dumps({"scenario": sc.model_dump(mode="json"), "material": material.model_dump(mode="json")},
                        sort_keys=True).encode())
    for name in sorted(prepared.decks):
        h.update(name.encode() + b"\0" + prepared.decks[name].encode())
    return Resolved(sc, material, scene, prepared, h.hexdigest()[:12])


def write_inputs(run_dir: Path, res: Resolved) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "scenario.toml").write_text(tomli_w.dumps(_drop_none(res.scenario.model_dump(mode="json"))))
    (run_dir / "material.toml").write_text(tomli_w.dumps(_drop_none(res.material.model_dump(mode="json"))))
    for name, text in res.prepared.decks.items():
        (run_dir / name).write_text(text)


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
    return execute_resolved(resolve(ref, overrides, options.templates), options)


def execute_resolved(res: Resolved, options: RunOptions) -> Run:
    run_dir = Path(options.runs_dir) / res.name
    run = Run(run_dir)
    status = read_status(run_dir)
    if status["state"] == "done" and not options.force:
        run.reused = True
        run.messages.append(f"reusing the finished run {run_dir} (use --force to run it again)")
        return run
    if run_dir.exists():
        aside = run_dir.with_name(f"{run_dir.name}.attempt-{time.strftime('%Y%m%dT%H%M%S')}-{status['state']}")
        run_dir.rename(aside)
        run.messages.append(f"previous attempt ({status['state']}) kept in {aside}")
    write_inputs(run_dir, res)
    write_status(run_dir, "running", ranks=options.ranks)
    t0 = time.time()
    try:
        metrics = res.scene.execute(run_dir, res.scenario, res.material, res.prepared, options)
        _check_metrics(metrics)
    except SimulationError as exc:
        write_status(run_dir, "failed", reason=str(exc), wall_time_s=time.time() - t0)
        exc.run_dir = run_dir
        raise
    except KeyboardInterrupt:
        write_status(run_dir, "failed", reason="interrupted by the user", wall_time_s=time.time() - t0)
        raise
    except Exception as exc:
        write_status(run_dir, "failed", reason=f"internal error: {exc!r}", wall_time_s=time.time() - t0)
        raise
    (run_dir / METRICS).write_text(json.dumps(metrics, indent=2, sort_keys=True))
    write_status(run_dir, "done", wall_time_s=time.time() - t0, ranks=metrics.get("ranks", options.ranks))
    return run
