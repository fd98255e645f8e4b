"""Scenes: a scenario schema, a template, and the Python that runs it.

Adding a scene is a module here with a `Scene` subclass, its template in templates/, and
built-in scenario files in dempipe/scenarios/; then one line in SCENES.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional


@dataclass
class Prepared:
    """A scene rendered for one scenario: its decks (file name -> text) and the styles they use."""

    decks: dict[str, str]
    styles: list[tuple[str, str]]
    main: str = "in.lammps"
    extra: dict = field(default_factory=dict)


@dataclass
class RunOptions:
    ranks: int = 1
    runs_dir: Path = Path("runs")
    force: bool = False
    progress: bool = False
    templates: Optional[Path] = None
    cache_dir: Optional[Path] = None
    # each deck's wall-clock limit, s (None: none): past it LAMMPS is stopped and the run fails
    max_wall_s: Optional[float] = None
    # a time (time.time()) no deck may run past, whatever max_wall_s says: a caller's hard budget
    # over several decks (the calibration's --max-time), which a per-deck limit cannot express
    deadline: Optional[float] = None

    def deck_limit(self) -> Optional[float]:
        """The wall-clock limit for the next deck, s: max_wall_s, cut to what is left before the
        deadline (at least 0.1 s, so a spent deadline stops the deck at once rather than not at all)."""
        if self.deadline is None:
            return self.max_wall_s
        import time

        left = max(self.deadline - time.time(), 0.1)
        return left if self.max_wall_s is None else min(self.max_wall_s, left)


class Scene:
    name: str = ""
    scenario_model: type = None
    summary: str = ""

    def prepare(self, scenario, material, templates: Optional[Path]) -> Prepared:
        raise NotImplementedError

    def depends_on(self, scenario) -> dict:
        """The runs this scene's run stands on, as name -> validated scenario model (a lab test or
        a cut: {"specimen": its specimen's scenario}). `dempipe.runs` runs (or reuses) each first
        and hands the finished runs to `execute` as `inputs`: a scene never starts a run itself,
        so data flows one way (scenario -> deck -> LAMMPS -> files)."""
        return {}

    def stage_inputs(self, run_dir: Path, scenario, inputs: dict) -> list[str]:
        """Write into run_dir the files its deck(s) read from the runs `depends_on` names (`inputs`:
        name -> dempipe.runs.Run), and return their names: what `execute` does before the engine
        starts, and what `dempipe render --inputs` does for a deck the bare `lmp` will run."""
        return []

    def execute(self, run_dir: Path, scenario, material, prepared: Prepared, options: RunOptions,
                inputs: dict) -> dict:
        """Run the deck(s) in run_dir, then `analyze`; add what only the run knows (ranks, time).
        `inputs`: the finished runs named by `depends_on` (name -> dempipe.runs.Run)."""
        raise NotImplementedError

    # Post-processing: everything below reads the run folder's files only, so a folder whose
    # decks the bare `lmp` ran (from `dempipe render`) is analysed the same way (`dempipe analyze`).

    def end_files(self, prepared: Prepared) -> list[str]:
        """Files the decks write last: all present means every deck ran to its end."""
        return []

    def needed_files(self, run_dir: Path, prepared: Prepared, metrics: dict) -> list[str]:
        """The files a done folder must still hold to be reused or analysed: its inputs, each
        deck's log (`in.X.lammps` logs to `log.X.lammps`, `in.lammps` to `log.lammps`) and
        the decks' last files."""
        logs = ["log" + name[2:] for name in prepared.decks if name.startswith("in.")]
        return ["scenario.toml", "material.toml", *prepared.decks, *logs, *self.end_files(prepared)]

    def analyze(self, run_dir: Path, scenario, material, prepared: Prepared) -> dict:
        """The metrics, from the run folder's files (raises SimulationError when they say the run
        did not do what it should)."""
        raise NotImplementedError(f"the {self.name} scene has no analysis from files")

    def report_lines(self, scenario, metrics: dict) -> list[str]:
        """The run's result in a few lines a user reads at a glance (`dempipe run`'s ending);
        empty: every numeric metric is listed instead."""
        return []

    def analysed_here(self, metrics: dict) -> bool:
        """Whether the folder's metrics come from its own files (so `analyze` can compute them
        again); a specimen loaded from the cache holds its cache entry's."""
        return True

    def figures(self, run_dir: Path, scenario, material, prepared: Prepared, metrics: dict,
                out_dir: Path) -> list[Path]:
        """Write the run's PNGs (`dempipe.plots`) into out_dir; returns their paths."""
        return []


def _registry() -> dict[str, Scene]:
    from .ccs import CcsScene
    from .specimen import SpecimenScene
    from .cutting import CuttingScene
    from .shaking import ShakingScene
    from .tension import TensionScene
    from .ucs import UcsScene

    return {s.name: s for s in (SpecimenScene(), UcsScene(), CuttingScene(), TensionScene(), CcsScene(),
                                ShakingScene())}


SCENES: dict[str, Scene] = _registry()
