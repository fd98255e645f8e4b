"""The unconfined compression test (seed 3.4.1.3): a cached specimen between two platens.

Stress from the platens' forces over the specimen's initial width (per metre of thickness),
axial strain from the platens' travel, lateral strain from the mean x of the disks in a layer
one max diameter thick at each side (chosen at the start). E and nu by Appendix A's half-peak
point and by a fit over the automatically found linear part (`dempipe.analysis.lab`); bond
breaks split into tensile and shear where the bond model allows (`dempipe.analysis.breaks`).
`loading.seat_stress` > 0 seats the platens first (seed 3.4.1.3), strains counted from there.

Quasi-static (seed 3.4.1.2), measured on the 10 mm x 20 mm medium specimen: 0.05 m/s per platen
gave a UCS 16 % above 0.025 m/s, and 0.0125 m/s gave 0.03 % below it; 0.025 m/s is the default.
"""

from __future__ import annotations

import gzip
import json
import math
import shutil
import sys
from pathlib import Path
from typing import Optional


from ..components.base import THICKNESS
from ..components.break_record import break_record_context
from ..components.platens import Loading
from ..components.timestep import bonded_rock_timestep
from ..errors import SimulationError
from ..render import render
from . import Prepared
from .specimen import NEEDS, OnSpecimen, SpecimenScenario, engine_key, specimen_of
from .._lazy import lazy_attr, lazy_module

# analysis and readers: imported where a run is analysed, not by show/render (issue 19, item 23)
pd = lazy_module("pandas")
lab = lazy_module("dempipe.analysis.lab")
break_counts = lazy_attr("dempipe.analysis.breaks", "break_counts")
find_breaks = lazy_attr("dempipe.analysis.breaks", "find_breaks")
plugin_break_counts = lazy_attr("dempipe.analysis.breaks", "plugin_break_counts")
read_bond_breaks = lazy_attr("dempipe.io.bond_breaks", "read_bond_breaks")
read_dump = lazy_attr("dempipe.io.dump", "read_dump")
read_fix_print = lazy_attr("dempipe.io.fix_print", "read_fix_print")

class UcsScenario(SpecimenScenario):
    scene: str = "ucs"
    loading: Loading = Loading()


def lab_context(sc, material, templates, load, extra_stiffness: dict, gauge_length: float,
                speed: float) -> tuple[dict, Prepared]:
    """What every lab deck on the cached specimen needs: its key, the contact, dt, the sampling.

    Both ends move at `speed`: strain rate 2 v / gauge_length; the ramp (mean speed v/2) covers
    load.ramp_strain; series samples every load.sample_strain, the loop checks every 5 samples.
    """
    from .specimen import SpecimenScene

    spec = SpecimenScene().prepare(specimen_of(sc), material, templates)
    sctx = spec.extra["context"]
    step = bonded_rock_timestep(load.dt_safety, material.density, sc.rock.min_diameter, material.contact,
                                sctx["bond"], extra=extra_stiffness)
    step.check_stable("loading.dt_safety", sc.run.unstable_timestep_ok)
    ramp_time = load.ramp_strain * gauge_length / speed
    strain_per_step = 2 * speed * step.dt / gauge_length
    # even, so the break record (every sample_every / 2 steps) falls on every chunk's last step
    sample_every = 2 * max(1, round(load.sample_strain / strain_per_step / 2))
    chunk_steps = 5 * sample_every
    total_steps = (load.strain_limit / strain_per_step) + ramp_time / step.dt
    ctx = {
        "rock": sc.rock, "material": material, "thickness": THICKNESS,
        "contact": sctx["contact"], "neighbor": sctx["neighbor"], "comm_cutoff": sctx["comm_cutoff"],
        "dt": step.dt, "timestep_notes": list(step.notes), "thermo_every": sc.run.thermo_every,
        "ramp_time": max(ramp_time, step.dt), "ramp_strain": load.ramp_strain,
        "sample_every": sample_every, "chunk_steps": chunk_steps,
        "max_chunks": int(math.ceil(total_steps / chunk_steps)) + 1,
        "specimen_key": engine_key(spec.decks["in.lammps"]),
        # bond records twice per sample: a cascade loads a bond within a few hundred steps
        "bond": sctx["bond"], "breaks": break_record_context(material, sctx["bond"], max(1, sample_every // 2)),
    }
    return ctx, spec


def compression_context(sc, material, templates) -> tuple[dict, list]:
    """The context of a compression deck (ucs.lammps.j2) and the styles it uses."""
    load = sc.loading
    kw = load.wall_stiffness_factor * material.contact.kn
    ctx, spec = lab_context(sc, material, templates, load, {"platen kn": kw}, sc.rock.height, load.platen_speed)
    ctx.update({
        "platens": {"kn": kw, "restitution": material.contact.restitution, "speed": load.platen_speed,
                    "ramp_time": ctx["ramp_time"], "strain_limit": load.strain_limit, "start_time": 0.0,
                    "stop_fraction": load.stop_fraction, "local_damping": load.local_damping},
        # the lateral gauge reads a band about mid-height: disks at the platens' corners crumble
        # off first and would move a full-height layer's mean (flat joint: nu > 1)
        "gauge": {"layer": sc.rock.max_diameter, "ylo": 0.5 * (1 - load.gauge_band) * sc.rock.height,
                  "yhi": 0.5 * (1 + load.gauge_band) * sc.rock.height},
        "servo": load.servo(kw, ctx["dt"]),
        "series_file": "ucs_series.txt", "end_file": "ucs_end.json", "escape_margin": 0.5 * sc.rock.max_diameter,
    })
    set_seating(ctx, load, load.seat_stress, None)
    styles = spec.styles + [("fix", "wall/gran/region"), ("fix", "print"), ("fix", "controller"),
                            ("compute", "bond/local"), ("compute", "property/local"), ("compute", "property/atom"),
                            ("dump", "local")]
    return ctx, styles


def set_seating(ctx: dict, load: Loading, axial_stress: float, lateral_stress: Optional[float]) -> None:
    """Seat the platens at axial_stress (and side walls at lateral_stress) before loading; none
    when both are zero. The platens then hold until the deck sets load_start (_seating.j2)."""
    if axial_stress <= 0 and not lateral_stress:
        ctx["seating"] = None
        ctx["platens"] = dict(ctx["platens"], start_time=0.0)
        return
    target = max(axial_stress, lateral_stress or 0.0)
    ctx["seating"] = {"axial_stress": axial_stress, "lateral_stress": lateral_stress,
                      "tolerance": load.seat_tolerance * target, "chunks": load.seat_chunks}
    ctx["platens"] = dict(ctx["platens"], start_time=1e30)


class UcsScene(OnSpecimen):
    name = "ucs"
    scenario_model = UcsScenario
    summary = "unconfined compression between platens (seed 3.4.1.3)"

    def prepare(self, sc, material, templates: Optional[Path]) -> Prepared:
        ctx, styles = compression_context(sc, material, templates)
        return Prepared(decks={"in.lammps": render("ucs.lammps.j2", ctx, templates)}, styles=styles,
                        extra={"context": ctx, "needs": NEEDS})

    def end_files(self, prepared: Prepared) -> list[str]:
        return [prepared.extra["context"]["end_file"]]

    def analyze(self, run_dir: Path, sc, material, prepared: Prepared) -> dict:
        return compression_metrics(run_dir, prepared.extra["context"])

    def figures(self, run_dir: Path, sc, material, prepared: Prepared, metrics: dict, out_dir: Path) -> list[Path]:
        ctx = prepared.extra["context"]
        series = read_fix_print(run_dir / ctx["series_file"])
        out = [stress_strain_figure(series, out_dir / "stress_strain.png", "UCS test: stress-strain (Appendix A)")]
        if ctx["breaks"] and ctx["breaks"]["plugin"]:
            from .. import plots

            record = read_bond_breaks(run_dir / ctx["breaks"]["record_file"])
            out.append(plots.crack_map(record["x_m"], record["y_m"], record["mode"], out_dir / "cracks.png",
                                       box=(0.0, 0.0, sc.rock.width, sc.rock.height),
                                       title=f"UCS test: micro-cracks ({material.name})"))
        return out


def stress_strain_figure(series: pd.DataFrame, out: Path, title: str) -> Path:
    """A compression series' stress-strain curve with both E of `ucs_metrics` (half-peak secant, average modulus)."""
    from .. import plots

    eps, sig, lat = (series[c].to_numpy() for c in ("axial_strain", "axial_stress", "lateral_strain"))
    return plots.stress_strain(eps, sig, out, lateral_strain=lat, half_peak=lab.moduli_at_half_peak(eps, sig, lat),
                               fit=lab.moduli_average(eps, sig, lat), title=title)


def compression_metrics(run_dir: Path, ctx: dict) -> dict:
    """Metrics of one compression deck's outputs (series, end record, break record)."""
    end = json.loads((run_dir / ctx["end_file"]).read_text())
    series = read_fix_print(run_dir / ctx["series_file"])
    if len(series) < 5:
        raise SimulationError(f"{ctx['series_file']}: only {len(series)} samples")
    metrics = ucs_metrics(series)
    metrics.update({k: end[k] for k in ("bonds_broken", "bonds_initial", "steps", "gauge_left_disks",
                                         "gauge_right_disks", "seat_steps", "seated_axial_stress", "disks_escaped")})
    if not end["seated"]:
        text = f"{ctx['end_file']}: seating did not reach its targets within loading.seat_chunks; loaded anyway"
        print(f"warning: {text}", file=sys.stderr)
        metrics.setdefault("warnings", []).append(text)
    metrics.update(record_breaks(run_dir, ctx["breaks"], end["bonds_broken"]))
    return metrics


def record_breaks(run_dir: Path, breaks: Optional[dict], bonds_broken: int) -> dict:
    """Split the broken bonds by mode from the break record (analysis.breaks); writes
    bond_breaks.csv and compresses the two record files (kept: nothing is thrown away)."""
    if breaks is None:
        return {"break_modes": "not split: bpm/spring breaks on |strain| alone (analysis.breaks)"}
    if breaks["plugin"]:
        return plugin_break_counts(read_bond_breaks(run_dir / breaks["record_file"]), bonds_broken)
    bond_file, disk_file = run_dir / breaks["bond_file"], run_dir / breaks["disk_file"]
    # analysed again (`dempipe analyze`): the records are already compressed
    bond_in, disk_in = (p if p.exists() else p.with_name(p.name + ".gz") for p in (bond_file, disk_file))
    found = find_breaks(read_dump(bond_in), read_dump(disk_in), breaks["strength"])
    found.to_csv(run_dir / breaks["breaks_file"], index=False)
    for path in (bond_file, disk_file):
        if not path.exists():
            continue
        with open(path, "rb") as src, gzip.open(str(path) + ".gz", "wb") as dst:
            shutil.copyfileobj(src, dst)
        path.unlink()
    counts = break_counts(found)
    # breaks after the last record (none when runs end on a record step) are not split
    counts["bonds_broken_unrecorded"] = int(bonds_broken) - len(found)
    return counts


def ucs_metrics(series: pd.DataFrame) -> dict:
    """UCS, E and nu of a compression series (analysis.lab): the half-peak secant (Appendix A's
    point B) and, as `young_fit`/`poisson_fit`, the average moduli over stress bands of the first
    peak (ISRM / ASTM D7012; Appendix A's lines AB and CD by a rule): the values calibrations use."""
    eps = series["axial_strain"].to_numpy()
    sig = series["axial_stress"].to_numpy()
    lat = series["lateral_strain"].to_numpy()
    half = lab.moduli_at_half_peak(eps, sig, lat)
    fit = lab.moduli_average(eps, sig, lat)
    metrics = {
        "ucs": lab.peak_strength(sig),
        "young_half_peak": half.E_Pa, "poisson_half_peak": half.nu,
        "young_fit": fit.E_Pa, "poisson_fit": fit.nu,
        "fit_strain_start": fit.strain_start, "fit_strain_end": fit.strain_end, "fit_r2": fit.r2,
    }
    post_peak = lab.post_peak_strain(eps, sig)
    if math.isfinite(post_peak):  # absent where the stress never fell to 0.8 x peak (a strong-bond test)
        metrics["post_peak_strain"] = post_peak
    return metrics
