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
from pathlib import Path
from typing import Optional

import pandas as pd

from .. import engine
from ..analysis import lab
from ..components.base import THICKNESS
from ..components.platens import Loading
from ..components.timestep import derive_timestep, disk_mass
from ..errors import SimulationError
from ..render import render
from . import Prepared, RunOptions, Scene
from .specimen import SpecimenScenario, engine_key, specimen_context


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

    quiet = RunOptions(ranks=options.ranks, runs_dir=options.runs_dir, force=False, progress=options.progress,
                       templates=options.templates, cache_dir=options.cache_dir)
    run = execute_resolved(resolve_model(specimen_of(sc), options.templates), quiet)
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
        kn = material.contact.kn
        kw = load.wall_stiffness_factor * kn
        r_min = sc.rock.min_diameter / 2
        m_min = disk_mass(material.density, r_min)
        bond = sctx["bond"]
        step = derive_timestep(load.dt_safety, m_min, {"contact kn": kn, "platen kn": kw, "bond": bond["k_max"]},
                               min_inertia=0.5 * m_min * r_min ** 2,
                               rot_stiffnesses={"bond bending": bond["k_rot_max"]})
        h = sc.rock.height
        ramp_time = load.ramp_strain * h / (2 * load.platen_speed) * 2  # ramp over ramp_strain of travel
        strain_per_step = 2 * load.platen_speed * step.dt / h
        sample_every = max(1, round(load.sample_strain / strain_per_step))
        chunk_steps = max(sample_every, 10 * sample_every)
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
        series = read_series(run_dir / "ucs_series.txt")
        if len(series) < 5:
            raise SimulationError(f"ucs: only {len(series)} samples in ucs_series.txt")
        metrics = ucs_metrics(series)
        metrics.update({
            "peak_stress_deck": end["peak_stress"], "bonds_broken": end["bonds_broken"],
            "bonds_initial": end["bonds_initial"], "steps": end["steps"], "ranks": done["ranks"],
            "wall_time_s": time.time() - t0, "specimen_disks": spec_metrics["disks"],
        })
        return metrics


def read_series(path: Path) -> pd.DataFrame:
    """A `fix print` file with a '# title' header into a DataFrame."""
    lines = Path(path).read_text().splitlines()
    names = lines[0].lstrip("#").split()
    rows = [list(map(float, l.split())) for l in lines[1:] if l.strip() and not l.startswith("#")]
    return pd.DataFrame(rows, columns=names)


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
