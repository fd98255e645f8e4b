"""Post-processing of a run folder: the metrics again from its files, and its figures.

A run folder holds the resolved scenario (`scenario.toml`) and material (`material.toml`); with
them the scene's contexts are rebuilt and its `analyze` reads the outputs. This works on a folder
made by `dempipe run` and on one made by `dempipe render` whose decks the bare `lmp` ran (no
status.json): there the decks' last files (`Scene.end_files`) and the logs' ERROR lines say whether
it finished. A failed, interrupted or unfinished folder is refused unless forced.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from . import scenario as scenario_mod
from .components.material import Material
from .errors import InputError, SimulationError
from .metric_keys import with_units
from .runs import METRICS, RUN_FACTS, damage, read_metrics, read_status, reanalyse  # noqa: F401 (RUN_FACTS: re-exported)
from .scenes import SCENES, Prepared, Scene

FIGURES = "figures"
# facts of the run itself, not of its files: kept from the metrics the run wrote


@dataclass
class RunFolder:
    """A run folder with its scenario, material, scene and the scene's rebuilt contexts."""

    path: Path
    scenario: object
    material: Material
    scene: Scene
    prepared: Prepared
    status: dict


@dataclass
class Analysis:
    path: Path
    metrics: dict
    figures: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


def open_run(run_dir) -> RunFolder:
    """Read a run folder's scenario and material and rebuild the scene's contexts (no LAMMPS)."""
    path = Path(run_dir)
    if not path.is_dir():
        raise InputError(f"{path}: not a folder")
    for name in ("scenario.toml", "material.toml"):
        if not (path / name).is_file():
            raise InputError(f"{path}: no {name}; not a run folder (`dempipe run` or `dempipe render` writes one)")
    sc = scenario_mod.load(str(path / "scenario.toml"))
    try:
        material = Material.model_validate(tomllib.loads((path / "material.toml").read_text()))
    except (ValidationError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"{path / 'material.toml'}: not a valid material: {exc}") from None
    scene = SCENES[sc.scene]
    templates = Path(sc.run.templates) if sc.run.templates and Path(sc.run.templates).is_dir() else None
    return RunFolder(path, sc, material, scene, scene.prepare(sc, material, templates), read_status(path))


def unfinished(run: RunFolder) -> str | None:
    """Why the folder is not a finished run, or None when it is."""
    state = run.status["state"]
    if state in ("done", "incomplete", "damaged"):  # incomplete: done, metrics.json since removed
        why = damage(run.path, run.scene, run.prepared, run.status)
        return None if why is None else f"the folder is damaged: {why}"
    if state != "absent":
        return f"status {state}" + (f": {run.status['reason']}" if run.status.get("reason") else "")
    missing = [name for name in run.scene.end_files(run.prepared) if not (run.path / name).exists()]
    errors = [f"{log.name}: {line}" for log in sorted(run.path.glob("log*.lammps"))
              for line in log.read_text(errors="replace").splitlines() if line.startswith("ERROR")]
    if errors:
        return f"LAMMPS stopped with an error ({errors[0]})"
    if missing:
        return f"the deck did not finish: {', '.join(missing)} missing (written at the deck's end)"
    return None


def draw_figures(run_dir) -> tuple[list[Path], list[str]]:
    """Draw a finished run's figures into figures/ from its files and metrics.json (the metrics
    are not recomputed); returns the figures and any warnings."""
    run = open_run(run_dir)
    metrics = read_metrics(run.path)
    out_dir = run.path / FIGURES
    out_dir.mkdir(exist_ok=True)
    try:
        return run.scene.figures(run.path, run.scenario, run.material, run.prepared, metrics, out_dir), []
    except (FileNotFoundError, ValueError, KeyError) as exc:
        return [], [f"figures not drawn: {exc}"]


def analyze_run(run_dir, force: bool = False, figures: bool = True) -> Analysis:
    """Recompute metrics.json from the folder's files and write its figures into figures/.

    Raises InputError for a folder that is not a finished run (unless ``force``) and
    SimulationError when the files say the run went wrong (e.g. a cut that did not cut).
    """
    run = open_run(run_dir)
    warnings = []
    why = unfinished(run)
    if why is not None:
        if not force:
            raise InputError(f"{run.path}: not analysed, {why} (--force analyses what is there)")
        warnings.append(f"analysed with --force although {why}")
    try:
        metrics = reanalyse(run.path, run.scene, run.scenario, run.material, run.prepared, warnings)
    except (FileNotFoundError, ValueError) as exc:
        raise SimulationError(f"{run.path}: cannot analyse: {exc}") from None
    result = Analysis(run.path, metrics, warnings=list(metrics.get("warnings", [])))
    if figures:
        out_dir = run.path / FIGURES
        out_dir.mkdir(exist_ok=True)
        try:
            result.figures = run.scene.figures(run.path, run.scenario, run.material, run.prepared, metrics, out_dir)
        except (FileNotFoundError, ValueError) as exc:
            result.warnings.append(f"figures not drawn: {exc}")
    return result
