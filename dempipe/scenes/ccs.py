"""The confined compression test (seed 3.4.1.3, Appendix B): the UCS deck plus two side walls
servo-controlled to a confining pressure, one test per pressure on the same cached specimen.

Each test under a pressure seats first (`_seating.j2`): platens and walls servo to a hydrostatic
state at the pressure (plus `loading.seat_stress` axially), within `loading.seat_tolerance`; then
the platens load as in the UCS test while the walls keep the pressure x the current height. At
zero pressure there are no side walls, as PFC removes them (the test is the UCS test).
sigma1 = the peak axial stress, sigma3 = the pressure;
friction angles from successive Mohr circles (Appendix B) and one Mohr-Coulomb fit over all
pressures (`dempipe.analysis.mohr`). One deck per pressure, `in.p<k>.lammps`, in one folder.
"""

from __future__ import annotations

import json
import math
import shutil
import time
from pathlib import Path
from typing import Optional

from .. import engine
from ..components.break_record import break_files
from ..components.confinement import Confinement
from ..render import render
from . import Prepared, RunOptions, Scene
from .specimen import NEEDS, specimen_of
from .ucs import UcsScenario, compression_context, compression_metrics, set_seating, stress_strain_figure
from .._lazy import lazy_attr, lazy_module

# analysis and readers: imported where a run is analysed, not by show/render (issue 19, item 23)
mohr = lazy_module("dempipe.analysis.mohr")
read_fix_print = lazy_attr("dempipe.io.fix_print", "read_fix_print")


class CcsScenario(UcsScenario):
    scene: str = "ccs"
    confinement: Confinement = Confinement()


def label_of(k: int) -> str:
    return f"p{k + 1}"


class CcsScene(Scene):
    name = "ccs"
    scenario_model = CcsScenario
    summary = "confined compression at several pressures, Mohr-Coulomb fit (seed 3.4.1.3, App. B)"

    def prepare(self, sc, material, templates: Optional[Path]) -> Prepared:
        base, styles = compression_context(sc, material, templates)
        pressures = sc.confinement.pressures
        decks, contexts = {}, []
        for k, p in enumerate(pressures):
            name = label_of(k)
            ctx = dict(base, test_number=k + 1, test_count=len(pressures),
                       series_file=f"ccs_{name}_series.txt", end_file=f"ccs_{name}_end.json",
                       breaks=dict(base["breaks"], **break_files(f"ccs_{name}_")) if base["breaks"] else None)
            ctx["confinement"] = {"pressure": p, "kn": base["platens"]["kn"],
                                  "restitution": material.contact.restitution}
            # a hydrostatic start (plus any seat_stress); no side walls and no seating at zero pressure
            set_seating(ctx, sc.loading, p + sc.loading.seat_stress, p if p > 0 else None)
            decks[f"in.{name}.lammps"] = render("ccs.lammps.j2", ctx, templates)
            contexts.append(ctx)
        return Prepared(decks=decks, styles=styles, main=f"in.{label_of(0)}.lammps",
                        extra={"contexts": contexts, "needs": NEEDS})

    def depends_on(self, sc) -> dict:
        return {"specimen": specimen_of(sc)}

    def stage_inputs(self, run_dir: Path, sc, inputs: dict) -> list[str]:
        shutil.copy2(inputs["specimen"].path / "specimen.restart", run_dir / "specimen.restart")
        return ["specimen.restart"]

    def execute(self, run_dir: Path, sc, material, prepared: Prepared, options: RunOptions, inputs: dict) -> dict:
        t0 = time.time()
        spec_metrics = inputs["specimen"].metrics
        self.stage_inputs(run_dir, sc, inputs)
        for k, ctx in enumerate(prepared.extra["contexts"]):
            name = label_of(k)
            done = engine.run_deck(run_dir, f"in.{name}.lammps", prepared.styles, options.ranks,
                                   log_name=f"log.{name}.lammps", progress=options.progress, label=f"ccs {name}",
                                   timeout_s=options.deck_limit())
        metrics = self.analyze(run_dir, sc, material, prepared)
        metrics.update({"ranks": done["ranks"], "wall_time_s": time.time() - t0,
                        "specimen_disks": spec_metrics["disks"]})
        return metrics

    def end_files(self, prepared: Prepared) -> list[str]:
        return [ctx["end_file"] for ctx in prepared.extra["contexts"]]

    def analyze(self, run_dir: Path, sc, material, prepared: Prepared) -> dict:
        tests = []
        for ctx in prepared.extra["contexts"]:
            m = compression_metrics(run_dir, ctx)
            m.update(confinement_metrics(run_dir, ctx))
            tests.append(m)
        metrics = ccs_metrics([t["confining_pressure"] for t in tests], [t["ucs"] for t in tests])
        metrics["tests"] = tests
        return metrics

    def figures(self, run_dir: Path, sc, material, prepared: Prepared, metrics: dict, out_dir: Path) -> list[Path]:
        from .. import plots

        curves, out = [], []
        for k, ctx in enumerate(prepared.extra["contexts"]):
            series = read_fix_print(run_dir / ctx["series_file"])
            p = ctx["confinement"]["pressure"]
            curves.append((f"{label_of(k)}: {p / 1e6:.3g} MPa", series["axial_strain"], series["axial_stress"]))
            out.append(stress_strain_figure(series, out_dir / f"stress_strain_{label_of(k)}.png",
                                            f"CCS test {label_of(k)} at {p / 1e6:.3g} MPa: stress-strain"))
        out.insert(0, plots.stress_strain_family(curves, out_dir / "stress_strain_all.png"))
        s3, s1 = metrics["confining_pressures_Pa"], metrics["peak_axial_stresses_Pa"]
        if len(set(s3)) >= 2:
            out.insert(1, plots.mohr_circles(s3, s1, out_dir / "mohr_circles.png", fit=mohr.mohr_coulomb_fit(s3, s1),
                                             tangents=mohr.tangent_lines(s3, s1),
                                             title="Mohr circles at failure (Appendix B)"))
        return out


def confinement_metrics(run_dir: Path, ctx: dict) -> dict:
    """The pressure asked for and held: seated, and the lateral stress over the loading."""
    end = json.loads((run_dir / ctx["end_file"]).read_text())
    lateral = read_fix_print(run_dir / ctx["series_file"])["lateral_stress"]
    out = {k: end[k] for k in ("confining_pressure", "seated_lateral_stress")}
    out.update({"lateral_stress_mean": float(lateral.mean()), "lateral_stress_std": float(lateral.std())})
    return out


def ccs_metrics(pressures, peaks) -> dict:
    """sigma1 per sigma3, tangent friction angles of successive circles and the Mohr-Coulomb fit
    (analysis.mohr); angles NaN (where no tangent exists) are written as null."""
    order = sorted(range(len(pressures)), key=lambda k: pressures[k])
    s3 = [float(pressures[k]) for k in order]
    s1 = [float(peaks[k]) for k in order]
    out = {"confining_pressures": s3, "peak_axial_stresses": s1}
    if len(set(s3)) >= 2:
        angles = mohr.tangent_friction_angles(s3, s1)
        out["tangent_friction_angles_deg"] = [None if math.isnan(a) else float(a) for a in angles]
        fit = mohr.mohr_coulomb_fit(s3, s1)
        out.update({"friction_angle_deg": fit.friction_angle_deg, "cohesion": fit.cohesion_Pa,
                    "ucs_fit": fit.ucs_fit_Pa, "mohr_coulomb_q": fit.q, "mohr_coulomb_r2": fit.r2})
    return out
