"""The specimen scene: a bonded synthetic rock generated in a material vessel (seed 3.3).

Created at half size, grown frictionless, isotropic stress servoed to a target, floaters
removed, bonds installed between exactly the touching disks, friction assigned, vessel removed,
relaxed. The result is a binary restart (it keeps the bonds' reference states; a data file
does not) cached under the hash of its deck, so every later scene or test that asks for the
same specimen loads it instead of generating it again.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import time
from pathlib import Path
from typing import Optional

from pydantic import model_validator

from .. import engine, locks
from ..components.base import THICKNESS
from ..components.bonds import BOND_MODELS, BondGeometry
from ..components.neighbor import neighbor_settings
from ..components.packing import Packing, Relax
from ..components.rock import Rock
from ..components.timestep import bonded_rock_timestep, derive_timestep, disk_mass
from ..errors import SimulationError
from ..render import render
from ..scenario import ScenarioBase
from . import Prepared, RunOptions, Scene
from .._lazy import lazy_attr

# analysis and readers: imported where a run is analysed, not by show/render (issue 19, item 23)
read_log = lazy_attr("dempipe.io.log", "read_log")

BASE_STYLES = [
    ("atom", "bpm/sphere"), ("pair", "granular"), ("fix", "wall/gran"), ("fix", "nve/sphere"),
    ("fix", "nve/bpm/sphere"), ("fix", "enforce2d"), ("fix", "viscous"), ("fix", "damping/cundall"),
    ("compute", "stress/atom"), ("compute", "contact/atom"), ("compute", "pair/local"),
    ("compute", "nbond/atom"), ("command", "create_bonds"), ("bond", "zero"),
]


class SpecimenScenario(ScenarioBase):
    scene: str = "specimen"
    rock: Rock = Rock()
    packing: Packing = Packing()
    relax: Relax = Relax()

    @model_validator(mode="after")
    def _periodic_only_here(self):
        # a specimen periodic in x has bonds across its x boundary: a lab test or a cut that reads it
        # in a box fixed in x would see them stretched across the box (the tiles of the moving rock
        # window read it through dempipe.components.window, never as a restart)
        if self.rock.periodic_x and self.scene != "specimen":
            raise ValueError(f"rock.periodic_x = true: only the specimen scene makes a periodic specimen (the moving "
                             f"rock window's tiles, docs/moving-window.md); scene {self.scene!r} needs false")
        return self


NEEDS = {"specimen.restart": "the specimen: `dempipe run specimen` with this scenario's "
         "rock/packing/relax/material prints its folder; copy specimen.restart from it"}


def specimen_of(sc) -> SpecimenScenario:
    """The specimen scenario a lab test or a cut stands on: the same rock, packing, relax, material;
    for a cut with the moving rock window, that rock made periodic in x (its tile)."""
    window = getattr(sc, "window", None)
    rock = sc.rock.model_copy(update={"periodic_x": True}) if window is not None and window.enabled else sc.rock
    return SpecimenScenario(scene="specimen", material=sc.material, rock=rock, packing=sc.packing,
                            relax=sc.relax, run=sc.run)


class OnSpecimen(Scene):
    """A scene that stands on a cached specimen and runs its one deck: the specimen's restart is
    copied into the run folder, `before_run` may check it, the deck runs, and the metrics come
    from the folder's files (`analyze`) plus what only the run knows."""

    def depends_on(self, sc) -> dict:
        return {"specimen": specimen_of(sc)}

    def before_run(self, run_dir: Path, sc, restart: Path) -> None:
        """Checks of the specimen before the deck runs (none by default)."""

    def stage_inputs(self, run_dir: Path, sc, inputs: dict) -> list[str]:
        before = {p.name: p.stat().st_mtime_ns for p in run_dir.iterdir()}
        restart = inputs["specimen"].path / "specimen.restart"
        shutil.copy2(restart, run_dir / "specimen.restart")
        self.before_run(run_dir, sc, restart)  # which may write more (the window's tile, a data file)
        return sorted({"specimen.restart"} | {p.name for p in run_dir.iterdir()
                                              if before.get(p.name) != p.stat().st_mtime_ns})

    def execute(self, run_dir: Path, sc, material, prepared: Prepared, options: RunOptions, inputs: dict) -> dict:
        t0 = time.time()
        spec_metrics = inputs["specimen"].metrics
        self.stage_inputs(run_dir, sc, inputs)
        done = engine.run_deck(run_dir, prepared.main, prepared.styles, options.ranks,
                               progress=options.progress, label=self.name,
                               timeout_s=options.deck_limit())
        metrics = self.analyze(run_dir, sc, material, prepared)
        metrics.update({"ranks": done["ranks"], "wall_time_s": time.time() - t0,
                        "specimen_disks": spec_metrics["disks"]})
        return metrics


def cache_root(options: RunOptions) -> Path:
    if options.cache_dir is not None:
        return Path(options.cache_dir)
    env = os.environ.get("DEMPIPE_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "dempipe"


def packing_reference_kn(material) -> float:
    """The stiffness the packing's soft contact is a fraction of, N/m per metre: the target
    Young's modulus x 1 m where the material has one, else its contact modulus. Packing from the
    targets, not from the micro-parameters, keeps the geometry of a specimen the same while a
    calibration changes the micro-parameters: every trial then tests the same arrangement of
    disks, and the search sees the parameters' effect, not a new packing's scatter."""
    modulus = material.targets.young if material.targets.young is not None else material.contact.modulus
    return modulus * THICKNESS


def specimen_context(rock: Rock, packing: Packing, relax: Relax, material, thermo_every: int) -> dict:
    """Every number the specimen deck needs, derived from the validated sections."""
    diameters = rock.class_diameters()
    n = rock.disk_count()
    k = len(diameters)
    counts = [n // k + (1 if i < n % k else 0) for i in range(k)]
    classes = [
        {"type": i + 1, "diameter": d, "count": c, "seed": rock.seed * 100 + i + 1}
        for i, (d, c) in enumerate(zip(diameters, counts)) if c > 0
    ]
    rho = material.density
    r_mean = rock.mean_radius()
    m_mean = disk_mass(rho, r_mean)
    kn_pack = packing.stiffness_factor * packing_reference_kn(material)
    m_min_half = disk_mass(rho, rock.min_diameter / 4)
    pack_dt = derive_timestep(packing.dt_safety, m_min_half, {"packing contact kn": kn_pack})

    model = BOND_MODELS[material.bond.model]
    bond = model.coefficients(material.bond, BondGeometry(r_mean, m_mean, material.contact.damping_ratio))
    step = bonded_rock_timestep(relax.dt_safety, rho, rock.min_diameter, material.contact, bond)
    d_max = rock.max_diameter
    inset = 0.5 * d_max * 0.5 + 0.05 * rock.min_diameter
    return {
        "rock": rock,
        "material": material,
        "classes": classes,
        "class_pairs": [(a["type"], b["type"]) for i, a in enumerate(classes) for b in classes[i:]],
        "n_disks": sum(counts),
        "tool_type": classes[-1]["type"] + 1,
        "pad": d_max,
        "inset": inset,
        # periodic in x: the box is the specimen's width exactly and disks are created anywhere in it
        "box_x": (0.0, rock.width) if rock.periodic_x else (-d_max, rock.width + d_max),
        "inner_x": (0.0, rock.width) if rock.periodic_x else (inset, rock.width - inset),
        "create_overlap": 0.5 * d_max,
        "neighbor": neighbor_settings(d_max),
        "comm_cutoff": 2.5 * d_max,
        "max_bonds_per_disk": 12,
        # bonds reach across surface gaps up to g_i (material.bond.installation_gap_ratio)
        "installation_gap": material.bond.installation_gap_ratio * rock.min_diameter / 2,
        "max_special_per_disk": 60,
        "thermo_every": thermo_every,
        "pack": {
            "kn": kn_pack,
            "restitution": material.contact.restitution,
            "viscous_gamma": Packing.viscous_gamma(packing.damping_ratio, kn_pack, m_mean),
            "dt": pack_dt.dt,
            "growth_stages": packing.growth_stages,
            "growth_factor": packing.growth_factor(),
            "stage_steps": packing.stage_steps,
            "target_stress": packing.target_stress(material.targets.ucs),
            "stress_tolerance": packing.stress_tolerance,
            "stress_iterations": packing.stress_iterations,
            "servo_gain": packing.servo_gain,
            "floater_passes": packing.floater_passes,
        },
        "vessel": {"kn": kn_pack, "restitution": material.contact.restitution},
        "contact": {
            "kn": material.contact.kn, "kt": material.contact.kt,
            "friction": material.contact.friction, "restitution": material.contact.restitution,
            "tangential_damping": material.contact.tangential_damping,
        },
        "bond": bond,
        "bond_partial": model.partial,
        "relax": {"steps": relax.steps, "local_damping": relax.local_damping},
        "dt": step.dt,
        "timestep_notes": ["packing " + pack_dt.notes[0], *step.notes],
        "timesteps": {"packing.dt_safety": pack_dt, "relax.dt_safety": step},
    }


LOAD_DECK = """# dempipe: load a cached specimen and check it
{header}
read_restart    {restart}
compute         nb all nbond/atom
compute         nbmean all reduce ave c_nb
thermo_style    custom step atoms bonds c_nbmean
run             0 post no
print           \"\"\"{{"disks": $(atoms), "bonds": $(bonds), "mean_coordination": $(c_nbmean)}}\"\"\" file loaded.json screen no
"""


class SpecimenScene(Scene):
    name = "specimen"
    scenario_model = SpecimenScenario
    summary = "bonded synthetic rock in a material vessel (seed 3.3)"

    def styles(self, material) -> list[tuple[str, str]]:
        return BASE_STYLES + list(BOND_MODELS[material.bond.model].styles)

    def prepare(self, scenario, material, templates: Optional[Path]) -> Prepared:
        ctx = specimen_context(scenario.rock, scenario.packing, scenario.relax, material, scenario.run.thermo_every)
        for field, step in ctx["timesteps"].items():
            step.check_stable(field, scenario.run.unstable_timestep_ok)
        deck = render("specimen.lammps.j2", ctx, templates)
        return Prepared(decks={"in.lammps": deck}, styles=self.styles(material), extra={"context": ctx})

    def execute(self, run_dir: Path, scenario, material, prepared: Prepared, options: RunOptions,
                inputs: dict) -> dict:
        t0 = time.time()
        key = engine_key(prepared.decks["in.lammps"])
        cache = cache_root(options) / "specimens" / key
        # one generation per cache entry: a command that needs the same specimen meanwhile (from
        # another run folder) waits, then loads it from the cache
        with locks.holding(cache, f"the specimen cache entry {cache}", announce=options.progress):
            if (cache / "specimen.restart").exists() and (cache / "metrics.json").exists():
                return self._load_cached(run_dir, cache, prepared, options, t0)
            done = engine.run_deck(run_dir, "in.lammps", prepared.styles, options.ranks,
                                   progress=options.progress, label="specimen", timeout_s=options.deck_limit())
            metrics = self.analyze(run_dir, scenario, material, prepared)
            metrics.update({"ranks": done["ranks"], "wall_time_s": time.time() - t0})
            store_in_cache(cache, run_dir, metrics)
        metrics["restart"] = str(run_dir / "specimen.restart")
        return metrics

    def end_files(self, prepared: Prepared) -> list[str]:
        return ["specimen_stats.json"]

    def needed_files(self, run_dir: Path, prepared: Prepared, metrics: dict) -> list[str]:
        # the restart is what the scenes standing on this specimen copy
        kept = ["specimen.restart", "specimen.data"]
        if metrics.get("from_cache", (run_dir / "loaded.json").exists()):
            # loaded from the cache: the loading deck ran, not the generation
            return ["scenario.toml", "material.toml", "in.load.lammps", "log.load.lammps", *kept]
        return super().needed_files(run_dir, prepared, metrics) + kept

    def analysed_here(self, metrics: dict) -> bool:
        return not metrics.get("from_cache")

    def analyze(self, run_dir: Path, scenario, material, prepared: Prepared) -> dict:
        """The generation's statistics (specimen_stats.json, written by the deck). A folder that
        loaded its specimen from the cache has none: the cache entry's metrics.json holds them."""
        stats = run_dir / "specimen_stats.json"
        if not stats.exists():
            raise SimulationError(f"{run_dir}: no specimen_stats.json: this folder loaded its specimen from the "
                                  f"cache (its metrics.json names the entry, whose metrics.json holds the statistics)")
        # the key of the deck that ran (the folder's), not of one rendered again from today's templates
        metrics = dict(json.loads(stats.read_text()), from_cache=False,
                       specimen_key=engine_key((run_dir / "in.lammps").read_text()))
        if (run_dir / "log.lammps").exists():
            # flat joints with lambda max (Fig. 3.9): what the installation's reduction did
            reports = read_log(run_dir / "log.lammps").joint_lambda
            if reports:
                metrics.update(joint_lambda_mean=reports[0]["mean_lambda"],
                               joints_lambda_reduced=reports[0]["reduced"])
        check_specimen(metrics, scenario.rock.bonded)
        return metrics

    def figures(self, run_dir: Path, scenario, material, prepared: Prepared, metrics: dict,
                out_dir: Path) -> list[Path]:
        from .. import plots
        from ..io.lammps_data import read_data

        data = read_data(run_dir / "specimen.data")
        a = data.atoms
        row = {int(i): k for k, i in enumerate(a["id"])}
        bonds = [(row[int(i)], row[int(j)]) for i, j in data.bonds if int(i) in row and int(j) in row]
        return [plots.particles(a["x"], a["y"], a["diameter"] / 2, out_dir / "specimen.png", bonds=bonds,
                                title=f"Specimen: {len(a)} disks, {len(data.bonds)} bonds (blue)")]

    def _load_cached(self, run_dir, cache, prepared, options, t0) -> dict:
        header = "\n".join(l for l in (prepared.decks["in.lammps"].splitlines()) if l.startswith(
            ("units", "dimension", "boundary", "atom_style", "comm_modify", "newton", "plugin")))
        for name in ("specimen.restart", "specimen.data"):
            shutil.copy2(cache / name, run_dir / name)
        (run_dir / "in.load.lammps").write_text(LOAD_DECK.format(header=header, restart="specimen.restart"))
        done = engine.run_deck(run_dir, "in.load.lammps", prepared.styles, options.ranks, log_name="log.load.lammps",
                               timeout_s=options.deck_limit())
        loaded = json.loads((run_dir / "loaded.json").read_text())
        metrics = json.loads((cache / "metrics.json").read_text())
        if loaded["disks"] != metrics["disks"] or loaded["bonds"] != metrics["bonds_after_relax"]:
            raise SimulationError(f"cached specimen {cache} does not match its record: {loaded}")
        metrics.update({"from_cache": True, "cache": str(cache), "ranks": done["ranks"],
                        "generation_wall_time_s": metrics.get("wall_time_s"),
                        "wall_time_s": time.time() - t0, "restart": str(run_dir / "specimen.restart")})
        return metrics


def engine_key(deck: str) -> str:
    import hashlib

    return hashlib.sha256(deck.encode()).hexdigest()[:16]


def check_specimen(m: dict, bonded: bool = True) -> None:
    """A finished specimen must be a specimen: atoms, bonds (none for loose sand), finite numbers."""
    bad = [k for k, v in m.items() if isinstance(v, float) and not math.isfinite(v)]
    if bad:
        raise SimulationError(f"specimen metrics not finite: {', '.join(bad)}")
    if m["disks"] <= 0 or (m["bonds_installed"] <= 0) == bonded:
        raise SimulationError(f"specimen has {m['disks']} disks and {m['bonds_installed']} bonds"
                              + ("" if bonded else " (loose sand: rock.bonded = false makes none)"))


def store_in_cache(cache: Path, run_dir: Path, metrics: dict) -> None:
    """Copy the specimen into the cache atomically (a half-written cache entry is never read)."""
    tmp = cache.parent / f".{cache.name}.{os.getpid()}.tmp"
    tmp.mkdir(parents=True, exist_ok=True)
    for name in ("specimen.restart", "specimen.data", "in.lammps"):
        shutil.copy2(run_dir / name, tmp / name)
    (tmp / "metrics.json").write_text(json.dumps(metrics, indent=2))
    try:
        tmp.rename(cache)
    except OSError:  # another process cached it first
        shutil.rmtree(tmp, ignore_errors=True)
