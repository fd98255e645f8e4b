"""The single-cutter cutting scene (seed chapters 4 and 5): a PDC cutter dragged across bonded
rock in a container, in force mode (constant WOB, depth of cut the response) or depth mode
(prescribed depth, vertical force the response). Metrics by `dempipe.analysis.drilling` over
the study region: mean DOC, MSE (Eq. 4.1, and with the total force), ROP (Appendix C), MRR.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Literal, Optional

from pydantic import Field, model_validator

from ..components.base import Strict
from ..components.cleaning import Cleaning
from ..components.container import Container, DampingLayer
from ..components.cutter import Cutter
from ..components.surface_pressure import SurfacePressure
from ..components.timestep import bonded_rock_timestep
from ..components.vibration import CutTable, WobVibration
from ..components.window import Window
from ..errors import InputError, SimulationError
from ..render import render
from . import Prepared
from .specimen import NEEDS, OnSpecimen, SpecimenScenario, SpecimenScene, engine_key, specimen_of
from .._lazy import lazy_attr, lazy_module

# analysis and readers: imported where a run is analysed, not by show/render (issue 19, item 23)
np = lazy_module("numpy")
drilling = lazy_module("dempipe.analysis.drilling")
read_fix_print = lazy_attr("dempipe.io.fix_print", "read_fix_print")


class Study(Strict):
    """The study region (seed 4.2.3) and how the settling of the depth of cut is detected."""

    margin: float = Field(0.03, ge=0, le=1, description="study region ends this far before the right wall, m")
    settle_window: float = Field(0.005, gt=0, le=1, description="running-mean window for the DOC, m")
    settle_tolerance: float = Field(0.1, gt=0, lt=1, description="DOC within this fraction of its later mean, -")
    settle_hold: float = Field(0.02, gt=0, le=1, description="and staying there this far, m")
    force_balance_tolerance: float = Field(
        0.1, gt=0, le=10,
        description="force mode: a steady window's mean Fy equals the WOB within its 95 % CI plus this x WOB, -. "
        "Newton: an imbalance e x WOB over a window of T s changes vy by e WOB T / M; at the demo's "
        "60 kN/m, 2 t/m and 9 ms, e = 0.1 sinks the cutter 12 um over the window, 2 % of a disk")
    require_force_balance: bool = Field(
        True, description="force mode: a window that does not carry the WOB fails the run (true) or is kept with "
        "force_balanced = false and a warning (false: for looking at transients, never for a measurement)")


class Output(Strict):
    series_interval: float = Field(
        2e-6, gt=0, le=1, description="time between series samples, s: the sampling rate 1/interval must stay "
        "well above the frequencies analysed (see docs/scenes/cutting.md, 'Sampling')"
    )
    dump_interval: float = Field(1e-3, ge=0, le=10, description="time between particle dumps, s (0: no dump)")
    dump_format: Literal["binary", "text"] = Field(
        "binary", description="particle dump kind: binary (dump.cutting.bin; ~3 % of a text dump's cost to write, "
        "benchmarks/RESULTS.md; read by dempipe.io.dump and OVITO) or text (dump.cutting.lammpstrj)"
    )

    @property
    def dump_file(self) -> str:
        return "dump.cutting.bin" if self.dump_format == "binary" else "dump.cutting.lammpstrj"
    stop_before_wall: float = Field(0.005, ge=0, le=1, description="the cut ends this far before the right wall, m")
    density_scale: float = Field(
        1.0, ge=1, le=1e6, description="rock density multiplier, -: a speed knob (dt ~ sqrt), changes inertia"
    )
    dt_safety: float = Field(
        0.15, gt=0, le=1, description="time step / the natural time min(sqrt(m_min / k_max), sqrt(I_min / "
        "k_rot_max)), -; above 0.5 (the stability limit, dempipe.components.timestep) it is refused"
    )
    timestep: Optional[float] = Field(
        None, gt=0, le=1e-3, description="time step, s, instead of dt_safety x the natural time; above the "
        "stability limit it is refused unless run.unstable_timestep_ok"
    )
    ke_limit_factor: float = Field(
        100.0, gt=0, description="fail when the rock's kinetic energy exceeds this x the cutter's, -"
    )


class CuttingScenario(SpecimenScenario):
    scene: str = "cutting"
    cutter: Cutter = Cutter()
    container: Container = Container()
    damping_layer: DampingLayer = DampingLayer()
    cleaning: Cleaning = Cleaning()
    bottom_hole: SurfacePressure = SurfacePressure()
    wob_vibration: WobVibration = WobVibration()
    shaking: CutTable = CutTable()
    study: Study = Study()
    output: Output = Output()
    window: Window = Window()

    @model_validator(mode="after")
    def _fits(self):
        # with the moving rock window the rock held is its tiles, and the cut ends at window.cut_length
        w = self.window.tiles * self.rock.width if self.window.enabled else self.rock.width
        end = cut_end(self)
        if self.cutter.length >= w:
            raise ValueError(f"cutter.length = {self.cutter.length} m: the cutter is longer than the specimen ({w} m)")
        layer = self.damping_layer.thickness if self.damping_layer.enabled else 0.0
        if self.damping_layer.enabled and 2 * layer >= min(w, self.rock.height):
            raise ValueError(f"damping_layer.thickness = {layer} m leaves no rock inside the layer")
        if self.window.enabled:
            self._window_fits(layer)
        x0 = max(start_x(self), study_start(self))
        x_end = end - self.study.margin
        if x_end <= x0:
            raise ValueError(
                f"study region is empty: it ends at {x_end:.4g} m ({'window.cut_length' if self.window.enabled else 'rock.width'}"
                f" - study.margin) but the cut starts at {x0:.4g} m; widen the rock or reduce study.margin"
            )
        if end - self.output.stop_before_wall <= x0:
            raise ValueError("output.stop_before_wall: the cut would end before it starts")
        if self.shaking.moves_rock and self.damping_layer.enabled:
            raise ValueError(f"shaking.amplitude = {self.shaking.amplitude:g} m: a shaking table has no absorbing layer "
                             f"(seed 5.2.6: it would damp the motion the table applies); set damping_layer.enabled = false")
        if self.shaking.moves_rock and self.window.enabled:
            raise ValueError(f"shaking.amplitude = {self.shaking.amplitude:g} m with window.enabled: the lab frame's table "
                             f"moves the first tiles' bottom layer, not the tiles added later; allowed with the window: "
                             f"shaking.frame = \"rock\" (the table's motion in its own frame)")
        if self.shaking.enabled and self.shaking.frame == "rock":
            if self.cutter.control != "force":
                raise ValueError(f"shaking.frame = \"rock\": the table's motion is the cutter's WOB oscillation, in force "
                                 f"mode only (cutter.control = \"force\"); allowed in depth mode: shaking.frame = \"lab\"")
            if self.wob_vibration.enabled:
                raise ValueError(f"wob_vibration.amplitude = {self.wob_vibration.amplitude:g} N/m with shaking.frame = "
                                 f"\"rock\": the deck carries one oscillation of the WOB; allowed: 0 (or shaking.frame = \"lab\")")
        if self.wob_vibration.enabled and self.cutter.control != "force":
            raise ValueError(f"wob_vibration.amplitude = {self.wob_vibration.amplitude:g} N/m: the WOB oscillates "
                             f"in force mode only (cutter.control = \"force\"); allowed here: 0")
        if self.cutter.control == "depth" and self.cutter.depth >= self.cutter.height():
            raise ValueError(
                f"cutter.depth = {self.cutter.depth} m buries the cutter: its face is only "
                f"{self.cutter.height():.4g} m high (cutter.length x cos(back_rake_deg)); allowed: less"
            )
        return self

    def _window_fits(self, layer: float) -> None:
        """The window must hold the cut: ahead of the edge the new rock arrives before the cutter
        reaches the front's absorbing layer; behind it, after an advance, the cutter and the back
        layer are still inside (docs/moving-window.md)."""
        win, d = self.window, self.rock.max_diameter
        if self.bottom_hole.pressure > 0 and self.bottom_hole.right_side:
            raise ValueError("bottom_hole.right_side = true with window.enabled: the window's front is rock the "
                             "model cut open, not a face the fluid sees (docs/moving-window.md); allowed with the "
                             "window: false")
        # the rock the front layer covers must be at rest when the next tile makes it bulk again (its
        # disks then become 1/density_factor as heavy): the chip ahead of the edge reaches about a face
        # height (README: chips 5-9 mm ahead of the 8 mm cutter). At 5 mm (layer 3 + 2 mm) the chip
        # was inside the front layer and flew off at 20-80 m/s as the layer moved on (+120-500 J)
        reach = layer + self.cutter.height() + d
        if win.ahead < reach:
            raise ValueError(f"window.ahead = {win.ahead} m: the cut would reach into the front's absorbing layer; "
                             f"allowed: at least damping_layer.thickness + the cutter's face height + one max "
                             f"diameter ({reach:.4g} m)")
        behind = (win.tiles - 1) * self.rock.width - win.ahead
        need = self.cutter.reach_back() + layer + d
        if behind < need:
            raise ValueError(f"window.tiles = {win.tiles} of rock.width = {self.rock.width} m leave {behind:.4g} m "
                             f"behind the cutting edge after an advance (window.ahead = {win.ahead} m before the "
                             f"front); the cutter's reach back and the back layer need {need:.4g} m: more tiles, "
                             f"wider tiles or a smaller window.ahead")
        if win.cut_length <= self.rock.width:
            raise ValueError(f"window.cut_length = {win.cut_length} m: not longer than one tile ({self.rock.width} m)")


def series_columns(sc) -> list[tuple[str, str]]:
    """cutting_series.txt's columns: (the deck's variable, the column's title); the bottom-hole
    pressure's load and wetted length, and the shaking table's position, where the scene has them."""
    cols = [("t", "time"), ("tip_x", "x"), ("tip_y", "y"), ("vx", "vx"), ("vy", "vy"), ("fx", "fx"), ("fy", "fy"),
            ("removed_area", "removed_area"), ("bonds_lost", "bonds_lost"), ("ke", "ke")]
    if sc.bottom_hole.pressure > 0:
        cols += [("bhp_load_x", "pressure_load_x"), ("bhp_load_y", "pressure_load_y"), ("bhp_wetted", "wetted_length")]
    if sc.shaking.moves_rock:
        cols += [("table_dy", "table_y")]
    return cols


def wob_oscillation(sc) -> WobVibration:
    """The WOB's oscillation the deck applies: the scene's own, or a rock-frame table's load on the
    cutter (CutTable.cutter_load; the scene refuses both at once)."""
    if sc.shaking.enabled and sc.shaking.frame == "rock":
        return sc.shaking.cutter_load(sc.cutter.mass)
    return sc.wob_vibration


def cut_end(sc) -> float:
    """Where the rock ends for the cut (the seed's right wall): the specimen's width, or with the
    moving rock window its cut length."""
    return sc.window.cut_length if sc.window.enabled else sc.rock.width


def start_x(sc) -> float:
    """x of the cutting edge at the start: in depth mode just outside the rock's left side (it cuts
    its way in at depth); in force mode on the surface just past the damping layer."""
    if sc.cutter.start_x is not None:
        return sc.cutter.start_x
    d = cutter_disk_diameter(sc)
    if sc.cutter.control == "depth" or sc.cutter.start_depth > 0:
        # the window's first tile is periodic: its disks reach past x = 0 by up to a radius
        return -d - (sc.rock.max_diameter / 2 if sc.window.enabled else 0.0)
    layer = sc.damping_layer.thickness if sc.damping_layer.enabled else 0.0
    return layer + sc.cutter.reach_back() + sc.rock.max_diameter


def study_start(sc) -> float:
    """The study region never starts before the cutter's whole profile is past the absorbing
    layer (or, without one, inside the rock): the entry is a transient, not the cut."""
    layer = sc.damping_layer.thickness if sc.damping_layer.enabled else 0.0
    return layer + sc.cutter.reach_back()


def cutter_disk_diameter(sc) -> float:
    return sc.cutter.particle_diameter or 0.5 * sc.rock.min_diameter


class CuttingScene(OnSpecimen):
    name = "cutting"
    scenario_model = CuttingScenario
    summary = "a PDC cutter dragged across bonded rock (seed chapters 4, 5)"

    def prepare(self, sc, material, templates: Optional[Path]) -> Prepared:
        spec = SpecimenScene().prepare(specimen_of(sc), material, templates)
        sctx = spec.extra["context"]
        cut, rock, out = sc.cutter, sc.rock, sc.output
        kn = material.contact.kn
        kc = cut.contact_stiffness_factor * kn
        kw = sc.container.wall_stiffness_factor * kn
        rho = material.density * out.density_scale
        step = cutting_timestep(sc, material, sctx["bond"])
        d_cut = cutter_disk_diameter(sc)
        x0 = start_x(sc)
        y0 = rock.height - (cut.depth if cut.control == "depth" else cut.start_depth)
        points = cut.profile(x0, y0, spacing=d_cut / 2)
        cx = float(np.mean([p[0] for p in points]))
        cy = float(np.mean([p[1] for p in points]))
        x_stop = cut_end(sc) - out.stop_before_wall
        ramp = cut.entry_ramp(step.dt)
        ramp_distance = sum(v * n * step.dt for v, n in ramp)
        steps = int(math.ceil((x_stop - x0 - ramp_distance) / cut.vx / step.dt))
        series_every = max(1, round(out.series_interval / step.dt))
        duration = (steps + sum(n for _, n in ramp)) * step.dt
        # the depth the cutter is set at: the table's amplitude must stay below it
        set_depth = cut.depth if cut.control == "depth" else (cut.start_depth or rock.min_diameter)
        try:
            sc.shaking.check_cut(step.dt, duration, rock.width, rock.height, set_depth)
            sc.shaking.check_frame(material.targets.young or material.contact.modulus,
                                   material.density * sc.output.density_scale, rock.height)
            vib = wob_oscillation(sc)
            vib.check(step.dt, duration)
        except ValueError as exc:
            raise InputError(str(exc)) from None
        bhp = sc.bottom_hole
        reach = max(0.0, study_start(sc) - x0) / cut.vx  # when the edge reaches the study region, s (about)
        if bhp.pressure > 0 and bhp.ramp_time > 0 and bhp.ramp_time >= reach:
            raise InputError(f"bottom_hole.ramp_time = {bhp.ramp_time:g} s: the pressure would still be rising when the "
                             f"cutter reaches the study region (after ~{reach:.4g} s at {cut.vx:g} m/s); allowed: "
                             f"< {reach:.4g} s")
        layer = sc.damping_layer
        window = window_context(sc, step.dt, x_stop, steps, len(points), sctx)
        rock_end = window["tiles"] * rock.width if window["enabled"] else rock.width
        bhp_cell, bhp_dilate = SurfacePressure.grid(rock.min_diameter)
        if bhp.pressure > 0:
            bhp.require_plugin()
        box = {"xlo": min(-sctx["pad"], x0 - cut.reach_back() - 2 * d_cut),
               "xhi": (window["x_max"] if window["enabled"] else rock.width) + sctx["pad"],
               "ylo": -sctx["pad"], "yhi": rock.height + cut.height() + 2 * d_cut + sctx["pad"]}
        ctx = {
            "rock": rock, "material": material, "contact": sctx["contact"], "neighbor": sctx["neighbor"],
            # the window's deck makes its box and bonds itself (no restart): the specimen's bond model
            "bond": sctx["bond"], "bond_partial": sctx["bond_partial"],
            "comm_cutoff": sctx["comm_cutoff"], "dt": step.dt, "timestep_notes": list(step.notes),
            "thermo_every": sc.run.thermo_every, "specimen_key": engine_key(spec.decks["in.lammps"]),
            "density_scale": out.density_scale, "rock_density": rho,
            "box": box,
            "cutter": {
                "type": sctx["tool_type"], "control": cut.control, "wob": cut.wob, "depth": cut.depth,
                "vx": cut.vx, "mass": cut.mass, "points": points, "diameter": d_cut,
                "disk_mass": cut.mass / len(points), "force_per_disk": -cut.wob / len(points),
                "kn": kc, "kt": kc / material.contact.stiffness_ratio, "friction": cut.friction,
                "edge_offset_x": x0 - cx, "edge_offset_y": y0 - cy, "x_cm0": cx,
                "ramp": [{"vx": v, "steps": n} for v, n in ramp],
                "defer_control": window["enabled"],
            },
            "vibration": {"enabled": vib.enabled, "amplitude": vib.amplitude, "omega": vib.omega,
                          "phase_rad": math.radians(vib.phase_deg)},
            "container": {"kn": kw, "restitution": material.contact.restitution,
                          "local_damping": sc.container.local_damping, "x_lo": 0.0, "x_hi": rock_end,
                          "window": window["enabled"],
                          # a shaking table's side walls stand where the disks end (_shaking.j2)
                          "side_walls": not window["enabled"] and not sc.shaking.moves_rock},
            "shaking": {"enabled": sc.shaking.moves_rock,
                        **sc.shaking.context("rock", kw, material.contact.restitution)},
            "series_columns": series_columns(sc),
            "layer": {"enabled": layer.enabled, "thickness": layer.thickness,
                      "density": rho * layer.density_factor, "damping": layer.damping, "factor": layer.density_factor,
                      "x_lo": layer.thickness, "x_hi": rock_end - layer.thickness},
            "window": window,
            "cleaning": {"enabled": sc.cleaning.enabled, "max_bonds": sc.cleaning.max_bonds,
                         "every": sc.cleaning.every_steps,
                         "x_lo": x0 - cut.reach_back() - d_cut, "x_hi": x0 + sc.cleaning.ahead,
                         "y_lo": rock.height + sc.cleaning.height},
            "bhp": {"pressure": sc.bottom_hole.pressure, "right_side": sc.bottom_hole.right_side,
                    "ramp_time": sc.bottom_hole.ramp_time,
                    # the fluid and the rock share the container, up to the box's first top
                    "x_hi": rock_end, "y_hi": box["yhi"], "cell": bhp_cell, "dilate": bhp_dilate,
                    # the side walls stand where the disks end: gaps beside them are up to a max diameter
                    "seal": rock.max_diameter,
                    "every": SurfacePressure.update_every(bhp_cell, cut.vx, step.dt)},
            "plugin_fix": bhp.pressure > 0,
            "steps": steps, "series_every": series_every,
            "dump_every": max(1, round(out.dump_interval / step.dt)) if out.dump_interval > 0 else 0,
            "dump_file": out.dump_file, "dump_binary": out.dump_format == "binary",
            "ke_limit": out.ke_limit_factor * 0.5 * cut.mass * cut.vx ** 2,
        }
        styles = spec.styles + [("fix", "rigid"), ("fix", "addforce"), ("fix", "move"), ("fix", "halt"),
                                ("fix", "print"), ("command", "change_box"), ("command", "delete_atoms")]
        decks = {"in.lammps": render("cutting.lammps.j2", ctx, templates)}
        needs = NEEDS
        if window["enabled"]:
            decks["window_advance.lammps"] = render("_window_advance.j2", ctx, templates)
            needs = WINDOW_NEEDS
        return Prepared(decks=decks, styles=styles, extra={"context": ctx, "needs": needs})

    def before_run(self, run_dir: Path, sc, restart: Path) -> None:
        if sc.window.enabled:
            write_window_files(run_dir, restart.parent / "specimen.data")

    def end_files(self, prepared: Prepared) -> list[str]:
        return ["cutting_end.json"]

    def analyze(self, run_dir: Path, sc, material, prepared: Prepared) -> dict:
        start = json.loads((run_dir / "cutting_start.json").read_text())
        end = json.loads((run_dir / "cutting_end.json").read_text())
        series = read_series(run_dir)
        st = sc.study
        # a buried cutter is the more specific verdict: checked before any window is looked for
        check_not_buried(series, start["surface_y"], sc.cutter.height())
        try:
            metrics = drilling.drilling_metrics(series, start["surface_y"], cut_end(sc), st.margin,
                                                x_min=study_start(sc), window=st.settle_window, rel_tol=st.settle_tolerance,
                                                hold=st.settle_hold)
        except ValueError as exc:
            raise SimulationError(f"cutting: no drilling metrics: {exc}") from None
        check_cut(metrics)
        if sc.cutter.control == "force":
            window = series[(series["x"] >= metrics["x_start_m"]) & (series["x"] <= metrics["x_end_m"])]
            # the WOB the cutter carried over the window: its mean, an oscillating one's included
            wob = float(np.mean(wob_oscillation(sc).wob(sc.cutter.wob, window["time"])))
            balance = drilling.force_balance(window["fy"], wob, sc.cutter.mass, window["time"],
                                             window["vy"], st.force_balance_tolerance)
            balanced = balance.pop("balanced")
            metrics["force_balanced"] = balanced
            if not balanced and st.require_force_balance:
                raise SimulationError(
                    f"cutting: not steady: over the window x = {metrics['x_start_m'] * 1e3:.2f}-"
                    f"{metrics['x_end_m'] * 1e3:.2f} mm the mean Fy is {balance['fy_over_wob']:.2f} x the WOB "
                    f"(|mean Fy - WOB| = {abs(balance['force_imbalance_N_per_m']):.4g} N/m, allowed "
                    f"{balance['force_balance_bound_N_per_m']:.4g}: its CI plus {st.force_balance_tolerance:g} x WOB); "
                    f"the cutter touched rock in {metrics['contact_fraction']:.0%} of the samples and vy changed by "
                    f"{balance['vy_change_m_per_s']:+.3g} m/s: it is {'falling' if balance['fy_over_wob'] < 1 else 'thrown up'}, "
                    f"not cutting steadily")
            metrics.update(balance)
            if not balanced:
                metrics.setdefault("warnings", []).append(
                    f"not steady: the window's mean Fy is {balance['fy_over_wob']:.2f} x the WOB (allowed: within its "
                    f"CI plus {st.force_balance_tolerance:g} x WOB); kept because study.require_force_balance = false")
        check_not_buried(series, start["surface_y"], sc.cutter.height())
        metrics.update({
            "surface_y_m": start["surface_y"], "steps": end["steps"], "disks_left": end["atoms"],
            "removed_area_total_m2": float(series["removed_area"].iloc[-1]),
            "bonds_lost": int(series["bonds_lost"].iloc[-1]),
            # at full speed: after the entry ramp, if any
            "max_vx_error": float(np.max(np.abs(
                series["vx"][series["time"] >= sc.cutter.entry_ramp_time] / sc.cutter.vx - 1.0))),
        })
        return metrics

    def report_lines(self, sc, metrics: dict) -> list[str]:
        return drilling_summary(metrics, sc.cutter.wob if sc.cutter.control == "force" else None)

    def figures(self, run_dir: Path, sc, material, prepared: Prepared, metrics: dict, out_dir: Path) -> list[Path]:
        from .. import plots
        from ..analysis import spectra
        from ..io.dump import iter_frames

        series = read_series(run_dir)
        surface = metrics["surface_y_m"]
        study = (metrics["x_start_m"], metrics["x_end_m"])
        x = series["x"].to_numpy()
        region = series[(x >= study[0]) & (x <= study[1])]
        t_study = (float(region["time"].iloc[0]), float(region["time"].iloc[-1]))
        out = [plots.cutter_path(series["x"], series["y"], surface, out_dir / "cutter_path.png", study=study,
                                 rock_width=sc.rock.width, title="Cutter path (seed Figure 4.2)"),
               plots.forces(series["time"], series["fx"], series["fy"], out_dir / "forces.png", study_time=t_study,
                            wob=sc.cutter.wob if sc.cutter.control == "force" else None,
                            window_means={k: (metrics[f"mean_{k}_N_per_m"], metrics.get(f"mean_{k}_N_per_m_ci95", 0.0))
                                          for k in ("fx", "fy")})]
        # seed 4.3 (Figures 4.6-4.8, 4.11): spectra over the study region, where the cut is steady
        signals = {"vertical velocity vy (m/s)": region["vy"], "vertical force Fy (N/m)": region["fy"],
                   "horizontal force Fx (N/m)": region["fx"], "edge height y (m)": region["y"]}
        curves = {}
        for label, values in signals.items():
            # resample: a fix print repeats its sample where one `run` of the `every` loop ends and the
            # next begins (a zero time step); dropping the repeat leaves the even grid as it was
            spec = spectra.amplitude_spectrum(region["time"], values, resample=True)
            curves[label] = (spec.frequency_Hz, spec.amplitude)
        out.append(plots.spectra(curves, out_dir / "spectra.png", title="Amplitude spectra over the study region"))
        dump = run_dir / sc.output.dump_file
        if dump.exists():
            last = None
            for _, frame in iter_frames(dump):
                last = frame
            if last is not None and len(last) and "radius" in last:
                tool = prepared.extra["context"]["cutter"]["type"]
                out.append(plots.particles(last["x"], last["y"], last["radius"], out_dir / "last_frame.png",
                                           types=last["type"], highlight_type=tool, path=(series["x"], series["y"]),
                                           title="Last dump frame: rock (grey), cutter (red)"))
        return out


WINDOW_NEEDS = {
    "tile.data": "the moving rock window's tile, seam and sizes: `dempipe run` writes tile.data, window_seam.lammps "
                 "and window_tile.lammps from the periodic specimen (rock.periodic_x) with "
                 "dempipe.scenes.cutting.write_window_files(FOLDER, SPECIMEN_FOLDER / 'specimen.data')",
}


def window_context(sc, dt: float, x_stop: float, steps: int, cutter_disks: int, sctx: dict) -> dict:
    """The moving rock window's numbers for the deck (docs/moving-window.md); {"enabled": False,
    "tiles": 1} without it. The cutter's disks take ids 1 .. cutter_disks (created first), tile k
    the next tile_n from base + k tile_n (tile_n is the tile's, known once the specimen exists:
    window_tile.lammps). A check every window.every_steps lets the edge move at most that many
    steps at full speed, which must stay inside window.ahead's margin over the front layer."""
    win = sc.window
    if not win.enabled:
        return {"enabled": False, "tiles": 1}
    width = sc.rock.width
    layer = sc.damping_layer.thickness if sc.damping_layer.enabled else 0.0
    travel = sc.cutter.vx * win.every_steps * dt
    slack = win.ahead - layer - sc.cutter.height() - sc.rock.max_diameter
    if travel > slack:
        raise InputError(f"window.every_steps = {win.every_steps}: the cutter moves {travel:.4g} m between checks, "
                         f"more than window.ahead leaves before the front's absorbing layer ({slack:.4g} m); "
                         f"allowed: at most {max(1, int(slack / (sc.cutter.vx * dt)))}")
    # the front never passes the cut's end plus `ahead` plus the tile then added, plus one check's travel
    last = int(math.ceil((x_stop + win.ahead + travel) / width)) + 1
    return {"enabled": True, "tiles": win.tiles, "width": width, "ahead": win.ahead, "every": win.every_steps,
            "chunks": steps // win.every_steps, "rest": steps % win.every_steps, "base": cutter_disks,
            "x_max": max(last, win.tiles) * width, "max_bonds_per_disk": sctx["max_bonds_per_disk"],
            "max_special_per_disk": sctx["max_special_per_disk"]}


def write_window_files(run_dir: Path, specimen_data: Path) -> None:
    """The files the window's deck reads (docs/moving-window.md): the tile (tile.data), its seam with
    ids from deck variables (window_seam.lammps) and its sizes (window_tile.lammps)."""
    from ..components import window as wmod
    from ..io.lammps_data import read_data

    tile = wmod.tile_from_specimen(read_data(specimen_data))
    wmod.write_tile_data(tile, run_dir / "tile.data")
    wmod.write_seam_include(tile, run_dir / "window_seam.lammps", "seam_r", "seam_l")
    a = tile.atoms
    r = a["diameter"] / 2
    (run_dir / "window_tile.lammps").write_text(
        f"# dempipe rock window: the tile's sizes (tile.data); its disks reach past its ends by the reaches, m\n"
        f"variable        tile_n equal {tile.n}\n"
        f"variable        tile_left_reach equal {float((a['x'] - r).min())!r}\n"
        f"variable        tile_right_reach equal {float((a['x'] + r).max() - tile.width)!r}\n"
        f"variable        tile_area equal {float(np.sum(np.pi * r ** 2))!r}\n"
        f"variable        tile_bonds equal {len(tile.bonds)}\n"
        f"variable        tile_seam_bonds equal {len(tile.seam)}\n")


def read_series(run_dir: Path):
    """The cutting series, refused when too short or not finite (a run that went wrong)."""
    series = read_fix_print(run_dir / "cutting_series.txt")
    if len(series) < 10 or not np.isfinite(series.to_numpy()).all():
        raise SimulationError("cutting: the series is too short or holds NaN/inf (see cutting_series.txt)")
    return series


def cutting_timestep(sc, material, bond: dict):
    """The cut's time step (dempipe.components.timestep): the smallest rock disk (at the scaled
    density) against every stiffness of the scene: contacts, bonds, walls and the cutter's contact
    (x contact_stiffness_factor); the damping layer only makes its disks heavier. A set
    output.timestep replaces dt_safety; either is refused above the stability limit unless
    run.unstable_timestep_ok."""
    out, kn = sc.output, material.contact.kn
    rho = material.density * out.density_scale
    layer = sc.damping_layer
    notes = (f"damping layer: density x{layer.density_factor:g}: heavier disks, not the smallest mass"
             if layer.enabled else "damping layer: off",
             "cutter: a rigid body far heavier than a disk; its contact stiffness is the one that counts")
    step = bonded_rock_timestep(
        out.dt_safety, rho, sc.rock.min_diameter, material.contact, bond,
        extra={"wall kn": sc.container.wall_stiffness_factor * kn,
               "cutter kn": sc.cutter.contact_stiffness_factor * kn},
        mass_note=f"rock disk d_min {sc.rock.min_diameter:.4g} m at {rho:.6g} kg/m^3 "
                  f"(density x{out.density_scale:g})", extra_notes=notes)
    field = "output.dt_safety"
    if out.timestep is not None:
        step, field = step.with_user_timestep(out.timestep, "output.timestep"), "output.timestep"
    step.check_stable(field, sc.run.unstable_timestep_ok)
    return step


def check_not_buried(series, surface_y: float, face_height: float) -> None:
    """A cutter whose edge went deeper than its face is high had rock over its top: a line of
    disks has no back, so the forces and the depth of cut are no longer a cut's (seed 4.2.2)."""
    deepest = float(surface_y - series["y"].min())
    if deepest >= face_height:
        raise SimulationError(
            f"cutting: the cutter was buried: its edge went {deepest:.4g} m below the surface, deeper than "
            f"its face is high ({face_height:.4g} m); lower cutter.wob or lengthen cutter.length"
        )


def check_cut(m: dict) -> None:
    """A finished cut must have cut: the edge below the surface and in contact with the rock over
    the study region; otherwise (the cutter thrown off, or the rock shattered ahead of it) the
    metrics would be garbage, so the run fails and says why."""
    if not m["mean_doc_m"] > 0:
        raise SimulationError(f"cutting: the cutter rode above the surface in the study region "
                              f"(mean depth of cut {m['mean_doc_m']:.3g} m): no cut to measure")
    if not m["mean_fx_N_per_m"] < 0:
        raise SimulationError(f"cutting: no horizontal cutting force in the study region "
                              f"(mean fx {m['mean_fx_N_per_m']:.3g} N/m): the cutter did not cut")


def drilling_summary(m: dict, wob: Optional[float]) -> list[str]:
    """The lines a driller reads at the end of a cut: each time average with its 95 % CI."""
    def pm(key, scale, unit, digits=3):
        value, half = m[key] * scale, m.get(f"{key}_ci95", float("nan")) * scale
        return f"{value:.{digits}g} ± {half:.{max(1, digits - 1)}g} {unit}"

    window = (f"steady from x = {m['x_start_m'] * 1e3:.1f} to {m['x_end_m'] * 1e3:.1f} mm "
              f"({m['n_samples']} samples, {m.get('ci_batches', 0)} batches; {drilling.STEADY_RULE})")
    lines = [f"  MSE_x      {pm('mse_x_Pa', 1e-6, 'MPa')}",
             f"  MSE_total  {pm('mse_total_Pa', 1e-6, 'MPa')} (|F|); {pm('mse_total_work_Pa', 1e-6, 'MPa')} (work)",
             f"  DOC        {pm('mean_doc_m', 1e3, 'mm')}",
             f"  ROP        {pm('rop_m_per_h', 1.0, 'm/h', 4)}",
             f"  mean Fx    {pm('mean_fx_N_per_m', 1e-3, 'kN/m')}"]
    fy = f"  mean Fy    {pm('mean_fy_N_per_m', 1e-3, 'kN/m')}"
    if wob:
        fy += f" against the WOB {wob * 1e-3:.4g} kN/m ({m['mean_fy_N_per_m'] / wob:.2f} x)"
    lines.append(fy)
    lines.append(f"  {window}")
    if m.get("force_balanced") is False:
        lines.append("  NOT STEADY: the window does not carry the WOB (kept: study.require_force_balance = false)")
    return lines
