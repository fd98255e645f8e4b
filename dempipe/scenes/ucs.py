"""The unconfined compression test (seed 3.4.1.3): a cached specimen between two platens.

Stress from the platens' forces over the specimen's initial width (per metre of thickness),
axial strain from the platens' travel, lateral strain from the specimen's extreme disk edges.
E and nu by Appendix A's half-peak point and by a fit over the automatically found linear part
(`dempipe.analysis.lab`).
"""

from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import replace
from pathlib import Path
from typing import Optional

import pandas as pd

from .. import engine
from ..analysis import lab
from ..components.base import THICKNESS
from ..components.platens import Loading
from ..components.timestep import bonded_rock_timestep
from ..errors import SimulationError
from ..io.fix_print import read_fix_print
from ..render import render
from . import Prepared, RunOptions, Scene
from .specimen import SpecimenScenario, engine_key


class UcsScenario(SpecimenScenario):
    scene: str = "ucs"
    loading: Loading = Loading()


def specimen_of(sc) -> SpecimenScenario:
    """The specimen scenario a lab test stands on: the same rock, packing, relax, material."""
    return SpecimenScenario(scene="specimen", material=sc.material, rock=sc.rock, packing=sc.packing,
                            relax=sc.relax, run=sc.run)


def ensure_specimen(sc, options: RunOptions) -> tuple[Path, dict]:
    """The specimen's restart (generated, or loaded from the cache) and its metrics."""
    from ..runs import execute_resolved, resolve_model

    # --force reruns the test, not the specimen it stands on
    run = execute_resolved(resolve_model(specimen_of(sc), options.templates), replace(options, force=False))
    return run.path / "specimen.restart", run.metrics


class UcsScene(Scene):
    name = "ucs"
    scenario_model = UcsScenario
    summary = "unconfined compression between platens (seed 3.4.1.3)"

    def prepare(self, sc, material, templates: Optional[Path]) -> Prepared:
        from .specimen import SpecimenScene

        spec = SpecimenScene().prepare(specimen_of(sc), material, templates)
        sctx = spec.extra["context"]
        load = sc.loading
        kw = load.wall_stiffness_factor * material.contact.kn
        step = bonded_rock_timestep(load.dt_safety, material.density, sc.rock.min_diameter, material.contact,
                                    sctx["bond"], extra={"platen kn": kw})
        h = sc.rock.height
        # both platens move: axial strain rate 2 v / h; the ramp (mean speed v/2) covers ramp_strain
        ramp_time = load.ramp_strain * h / load.platen_speed
        strain_per_step = 2 * load.platen_speed * step.dt / h
        sample_every = max(1, round(load.sample_strain / strain_per_step))
        chunk_steps = 10 * sample_every
        total_steps = (load.strain_limit / strain_per_step) + ramp_time / step.dt
        ctx = {
            "rock": sc.rock, "material": material, "thickness": THICKNESS,
            "contact": sctx["contact"], "skin": sctx["skin"], "comm_cutoff": sctx["comm_cutoff"],
            "dt": step.dt, "timestep_notes": list(step.notes), "thermo_every": sc.run.thermo_every,
            "platens": {"kn": kw, "restitution": material.contact.restitution, "speed": load.platen_speed,
                        "ramp_time": max(ramp_time, step.dt), "strain_limit": load.strain_limit,
                        "stop_fraction": load.stop_fraction, "local_damping": load.local_damping},
            "ramp_strain": load.ramp_strain,
            "sample_every": sample_every, "chunk_steps": chunk_steps,
            "max_chunks": int(math.ceil(total_steps / chunk_steps)) + 1,
            "specimen_key": engine_key(spec.decks["in.lammps"]),
        }
        styles = spec.styles + [("fix", "wall/gran/region"), ("fix", "print")]
        return Prepared(decks={"in.lammps": render("ucs.lammps.j2", ctx, templates)}, styles=styles,
                        extra={"context": ctx, "needs": {
                            "specimen.restart": "the specimen: `dempipe run specimen` with this scenario's "
                            "rock/packing/relax/material prints its folder; copy specimen.restart from it"}})

    def execute(self, run_dir: Path, sc, material, prepared: Prepared, options: RunOptions) -> dict:
        t0 = time.time()
        restart, spec_metrics = ensure_specimen(sc, options)
        shutil.copy2(restart, run_dir / "specimen.restart")
        done = engine.run_deck(run_dir, "in.lammps", prepared.styles, options.ranks,
                               progress=options.progress, label="ucs")
        end = json.loads((run_dir / "ucs_end.json").read_text())
        series = read_fix_print(run_dir / "ucs_series.txt")
        if len(series) < 5:
            raise SimulationError(f"ucs: only {len(series)} samples in ucs_series.txt")
        metrics = ucs_metrics(series)
        metrics.update({
            "bonds_broken": end["bonds_broken"],
            "bonds_initial": end["bonds_initial"], "steps": end["steps"], "ranks": done["ranks"],
            "wall_time_s": time.time() - t0, "specimen_disks": spec_metrics["disks"],
        })
        return metrics


def ucs_metrics(series: pd.DataFrame) -> dict:
    """UCS, E and nu of a compression series (analysis.lab): half-peak and linear-fit values."""
    eps = series["axial_strain"].to_numpy()
    sig = series["axial_stress"].to_numpy()
    lat = series["lateral_strain"].to_numpy()
    half = lab.moduli_at_half_peak(eps, sig, lat)
    fit = lab.moduli_linear_fit(eps, sig, lat)
    return {
        "ucs": lab.peak_strength(sig),
        "young_half_peak": half.E_Pa, "poisson_half_peak": half.nu,
        "young_fit": fit.E_Pa, "poisson_fit": fit.nu,
        "fit_strain_start": fit.strain_start, "fit_strain_end": fit.strain_end, "fit_r2": fit.r2,
    }
