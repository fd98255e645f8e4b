"""The shaking table (seed 5.2.6, Figs 5.8-5.9): the cached specimen on a table that moves
vertically, y(t) = amplitude sin(2 pi frequency t), held by two pins over its top corners, no
cutter and no absorbing layer. Records the mean vertical position of the disks at the surface
(the top layer's middle half) and at the centre; `analysis.vibration.following` reads how each
follows the table (amplitude, lag, spectral peak), and the bonds the shaking broke are counted.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

from ..components.timestep import bonded_rock_timestep
from ..components.vibration import ShakingTable
from ..errors import InputError, SimulationError
from ..render import render
from . import Prepared
from .specimen import NEEDS, OnSpecimen, SpecimenScenario, SpecimenScene, engine_key, specimen_of
from .._lazy import lazy_attr

following = lazy_attr("dempipe.analysis.vibration", "following")
read_fix_print = lazy_attr("dempipe.io.fix_print", "read_fix_print")


class ShakingScenario(SpecimenScenario):
    scene: str = "shaking"
    shaking: ShakingTable = ShakingTable()


class ShakingScene(OnSpecimen):
    name = "shaking"
    scenario_model = ShakingScenario
    summary = "the rock on a vertically shaking table, no cutter (seed 5.2.6)"

    def prepare(self, sc, material, templates: Optional[Path]) -> Prepared:
        spec = SpecimenScene().prepare(specimen_of(sc), material, templates)
        sctx = spec.extra["context"]
        table = sc.shaking
        kw = table.wall_stiffness_factor * material.contact.kn
        step = bonded_rock_timestep(table.dt_safety, material.density, sc.rock.min_diameter, material.contact,
                                    sctx["bond"], extra={"table kn": kw})
        step.check_stable("shaking.dt_safety", sc.run.unstable_timestep_ok)
        try:
            table.check(step.dt, sc.rock.width, sc.rock.height)
        except ValueError as exc:
            raise InputError(str(exc)) from None
        sample_every = max(1, round(1.0 / (table.frequency * table.samples_per_period * step.dt)))
        steps = int(round(table.duration / step.dt / sample_every)) * sample_every
        pad = sc.rock.max_diameter + table.amplitude
        ctx = {
            "rock": sc.rock, "material": material, "contact": sctx["contact"], "neighbor": sctx["neighbor"],
            "comm_cutoff": sctx["comm_cutoff"], "dt": step.dt, "timestep_notes": list(step.notes),
            "thermo_every": sc.run.thermo_every, "specimen_key": engine_key(spec.decks["in.lammps"]),
            "shaking": table.context("all", kw, material.contact.restitution),
            "steps": steps, "sample_every": sample_every,
            "box": {"xlo": -table.pin_width - pad, "xhi": sc.rock.width + table.pin_width + pad,
                    "ylo": -pad, "yhi": sc.rock.height + table.pin_height + pad},
        }
        styles = spec.styles + [("fix", "move"), ("fix", "wall/gran"), ("fix", "wall/gran/region"), ("fix", "print")]
        return Prepared(decks={"in.lammps": render("shaking.lammps.j2", ctx, templates)}, styles=styles,
                        extra={"context": ctx, "needs": NEEDS})

    def end_files(self, prepared: Prepared) -> list[str]:
        return ["shaking_end.json"]

    def analyze(self, run_dir: Path, sc, material, prepared: Prepared) -> dict:
        end = json.loads((run_dir / "shaking_end.json").read_text())
        series = read_fix_print(run_dir / "shaking_series.txt")
        table = sc.shaking
        if len(series) < 8:
            raise SimulationError(f"shaking_series.txt: only {len(series)} samples")
        if not (end["surface_disks"] and end["centre_disks"]):
            raise SimulationError("no disks at the surface or the centre probe (shaking_end.json)")
        t = series["time"].to_numpy()
        metrics = {"table_amplitude_m": table.amplitude, "frequency_Hz": table.frequency,
                   "bonds_broken": end["bonds_broken"], "bonds_initial": end["bonds_initial"],
                   "bonds_broken_fraction": end["bonds_broken"] / max(1, end["bonds_initial"]),
                   "surface_disks": end["surface_disks"], "centre_disks": end["centre_disks"], "steps": end["steps"]}
        for probe in ("surface", "centre"):
            f = following(t, series[f"{probe}_y"].to_numpy(), table.amplitude, table.frequency)
            metrics.update({f"{probe}_amplitude_m": f.amplitude, f"{probe}_amplitude_ratio": f.amplitude_ratio,
                            f"{probe}_phase_lag_deg": f.phase_lag_deg, f"{probe}_peak_frequency_Hz": f.peak_frequency_Hz,
                            f"{probe}_residual_m": f.residual_rms})
        metrics["frequency_resolution_Hz"] = f.frequency_resolution_Hz
        return metrics

    def figures(self, run_dir: Path, sc, material, prepared: Prepared, metrics: dict, out_dir: Path) -> list[Path]:
        from .. import plots

        series = read_fix_print(run_dir / "shaking_series.txt")
        t = series["time"].to_numpy()
        curves = {"table": series["table_y"].to_numpy()}
        for probe in ("surface", "centre"):
            y = series[f"{probe}_y"].to_numpy()
            curves[f"{probe} disks (mean, from their first sample)"] = y - y[0] + curves["table"][0]
        return [plots.displacements(t, curves, out_dir / "displacement.png",
                                    title=f"Shaking table, {sc.shaking.frequency:g} Hz ({material.name})")]
