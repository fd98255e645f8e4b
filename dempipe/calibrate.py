"""Automatic calibration of a material's micro-parameters to its target macro-properties
(seed 3.5.3, 6.2 and Appendix F).

The seed tunes by hand, in this order, going back and forth (40 tests for the medium concrete,
Table F-1):

1. stiffness: E and nu from a UCS test (a flat-joint rock's with bonds far too strong to break, seed
   6.2 steps 1-2);
2. tensile strength T from a direct tension test, by the bond tensile strength sigma_c;
3. UCS from a UCS test, by the bond shear strength (cohesion) tau_c;
4. the friction angle from confined tests (Mohr-Coulomb fit, Appendix B), by the contact
   friction mu.

On a flat-joint material (bond model `flatjoint`, seed 6.2's own list) two knobs differ, because
its specimens fail in compression by tensile segment cracks and the bond cohesion barely acts
(docs/flat-joint.md): step 3 searches the slit fraction (1 - bonded - gapped) for the
target UCS / T and then scales both bond strengths to the UCS; step 4 searches the flat joints'
own friction (`joint_friction`); a rock with no slit joint to trade (weak1-fj: bonded and gapped joints)
takes the joint friction as its UCS/T knob instead (`flat_joint_ucs_knob`), and its friction angle is
then not searched. E and nu are matched, and re-tested, with strong bonds, as the
seed's steps 1-2 say: a flat-joint specimen with slit joints dilates from its first cracks, so
the full test's fitted nu measures that, not an elastic constant (both are reported).

Here each step is a one-dimensional root search by scipy's Brent method (`scipy.optimize.brentq`)
once a bracket is found, and the steps repeat in rounds until every target is within tolerance
of a full re-test or the budget of simulated tests is spent. Three exact properties of the
model save tests:

* at a fixed stiffness ratio, every stiffness scales E (exactly with strong bonds; in a full
  test, whose bonds break at the same stresses, nearly): after each stiffness test the modulus
  is rescaled by E_target / E (the contact and bond moduli together, as the seed's Ec = Eb);
* nu depends on kn/ks alone; the first guess of kn/ks comes from the hexagonal-lattice relation
  nu = (R - 1) / (3 R + 1), R = kn/ks (exact for a regular 2D packing; the random packing
  departs from it, which the search then corrects);
* with sigma_c and tau_c both multiplied by s, a rate-free model's UCS and T would be multiplied
  by s; the real tests are not quite rate-free (the UCS grew as s^1.2-1.25 from s = 1 to ~5 on
  the weak and medium concretes), so s is searched, with s^1.2 as the first guess. This is the way out when no
  tau_c reaches the target UCS at the measured T (the parallel bond's UCS/T ceiling, seed 3.5:
  "the UCS and tensile strength cannot be tuned separately"): both strengths go to the UCS and
  the T/UCS reached is reported as a finding.

Moduli E and nu are the average moduli over stress bands of the first peak (`analysis.lab.moduli_average`). Every specimen is packed
from the targets, not the micro-parameters (`scenes.specimen.packing_reference_kn`), so all
trials test one arrangement of disks (with `seeds` = N, the same N arrangements, each test their
mean: one packing's fracture is chaotic, and a search on it fits that packing). Pure bookkeeping lives here; the tests run through
`dempipe.runs.execute` like any other run, reused when a trial repeats.
"""

from __future__ import annotations

import json
import math
import time
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Literal, Optional

import pandas as pd
from pydantic import Field, ValidationError
from scipy.optimize import brentq

from .components.base import Strict
from .components.material import Material, load_material
from .errors import InputError, WallClockLimit
from .scenes import RunOptions

PSI = 6894.757


class CalibrationPlan(Strict):
    """What a calibration tests on and how hard it tries (all SI)."""

    min_diameter: float = Field(5e-4, gt=1e-5, le=0.05, description="resolution: minimum disk diameter of the lab specimens, m")
    width: float = Field(0.01, gt=0, le=1, description="lab specimen width, m")
    height: float = Field(0.02, gt=0, le=2, description="lab specimen height, m")
    tolerance: float = Field(0.10, gt=0, lt=1, description="relative tolerance on UCS, E, nu and T, -")
    angle_tolerance_deg: float = Field(5.0, gt=0, le=45, description="tolerance on the friction angle, degrees")
    aim: float = Field(0.5, gt=0, le=1, description="each search stops within aim x tolerance, leaving room for the re-test, -")
    budget: int = Field(25, ge=1, le=1000, description="simulated tests at most (a confined test counts one per pressure, an averaged test one per specimen)")
    seeds: int = Field(1, ge=1, le=20, description="specimens (rock.seed = the scenario's seed, +1, ...) each trial is averaged over, one test of the budget each: a smoother search where one packing's fracture is chaotic, at seeds x the cost, -")
    jobs: int = Field(1, ge=1, le=64, description="averaged specimens run at once (one LAMMPS process each), -")
    rounds: int = Field(3, ge=1, le=20, description="passes through the steps at most")
    max_wall_s: Optional[float] = Field(None, gt=0, description="the time budget, s (none: no limit): no test starts after it, and the test running then is stopped")
    pressures: list[float] = Field([0.0, 2000 * PSI], min_length=2, description="confining pressures of the friction step, Pa")
    strong_factor: float = Field(100.0, ge=2, le=1e6, description="bond strengths x this in the stiffness step (no bond breaks), -")
    stiffness_strain: float = Field(1.0, gt=0, le=20, description="stiffness-step strain limit / (target UCS / target E), -")
    stiffness_ratio_bounds: tuple[float, float] = Field((1.0, 20.0), description="kn/ks searched within, -")
    shear_ratio_bounds: tuple[float, float] = Field((0.25, 20.0), description="tau_c / sigma_c searched within, -")
    friction_bounds: tuple[float, float] = Field((0.05, 2.0), description="contact (flat joint: joint) friction searched within, -")
    bonded_bounds: tuple[float, float] = Field(
        (0.3, 1.0), description="flat joint: bonded fraction searched within, -")
    flat_joint_fraction: Literal["slit", "gapped"] = Field(
        "slit", description="flat joint: the unbonded kind the UCS/T search trades bonded joints for "
                            "(the other kind's fraction stays as in the material)")
    flat_joint_ucs_knob: Literal["bonded_fraction", "joint_friction"] = Field(
        "bonded_fraction", description="flat joint: what the UCS/T search moves: the bonded fraction (trading bonded "
                                       "joints for `flat_joint_fraction`'s kind), or the joints' own friction (a rock "
                                       "with no slit joint to trade: weak1-fj; its friction step is then not run)")
    steps: tuple[str, ...] = Field(("stiffness", "tensile", "ucs", "friction"), description="steps to run, in the seed's order")

    def model_post_init(self, __context) -> None:
        bad = [s for s in self.steps if s not in STEPS]
        if bad:
            raise ValueError(f"steps: unknown {bad}; allowed: {list(STEPS)}")
        if any(p < 0 for p in self.pressures):
            raise ValueError(f"pressures: {self.pressures} holds a negative pressure; allowed >= 0 Pa")
        if self.flat_joint_ucs_knob == "joint_friction" and {"ucs", "friction"} <= set(self.steps):
            raise ValueError("steps: with flat_joint_ucs_knob = joint_friction the UCS step searches the joint friction, "
                             "which the friction step would then move again; run the steps without friction "
                             "(e.g. --step stiffness --step tensile --step ucs)")
        for name in ("stiffness_ratio_bounds", "shear_ratio_bounds", "friction_bounds", "bonded_bounds"):
            lo, hi = getattr(self, name)
            if not 0 < lo < hi:
                raise ValueError(f"{name}: {(lo, hi)} must be 0 < low < high")


# each step and the targets it searches for, in the seed's order
STEP_TARGETS = {"stiffness": ("young", "poisson"), "tensile": ("tensile",), "ucs": ("ucs",),
                "friction": ("friction_angle",)}
STEPS = tuple(STEP_TARGETS)


@dataclass
class Micro:
    """The micro-parameters a calibration moves (seed Table F-1's orange columns)."""

    modulus: float  # Pa, contact modulus Ec; the bond modulus keeps its ratio to it
    stiffness_ratio: float  # kn/ks of the contact; the bond's keeps its ratio to it
    tensile_strength: float  # Pa, bond sigma_c
    shear_strength: float  # Pa, bond tau_c
    friction: float  # contact mu (flat joint: the joints' mu)
    bonded_fraction: float = 1.0  # flat joint: phi_B
    gapped_fraction: float = 0.0  # flat joint: phi_G (slit: the rest)

    @classmethod
    def of(cls, m: Material) -> "Micro":
        flat = is_flat_joint(m)
        return cls(m.contact.modulus, m.contact.stiffness_ratio, m.bond.tensile_strength,
                   m.bond.shear_strength, m.bond.joint_friction if flat else m.contact.friction,
                   m.bond.bonded_fraction, m.bond.gapped_fraction)


def strong_bond_test(base: Material, micro: Micro, plan: CalibrationPlan) -> tuple[float, list[str]]:
    """The stiffness test of seed 6.2 steps 1-2: the bond strengths' factor (plan.strong_factor,
    within what a material file allows, 1e11 Pa) and the UCS scene's overrides (a strain limit of
    plan.stiffness_strain x the target UCS / E, so the test ends in the elastic range)."""
    factor = min(plan.strong_factor, 1e11 / max(micro.tensile_strength, micro.shear_strength))
    peak_strain = base.targets.ucs / (base.targets.young or base.contact.modulus)
    return factor, [f"loading.strain_limit={plan.stiffness_strain * peak_strain!r}"]


def is_flat_joint(m: Material) -> bool:
    return m.bond.model == "flatjoint"


def apply(base: Material, micro: Micro, strength_factor: float = 1.0) -> Material:
    """The base material with these micro-parameters (bond modulus and kn/ks keep their ratios
    to the contact's, as in the base)."""
    m = base.model_copy(deep=True)
    em = base.bond.modulus / base.contact.modulus
    rm = base.bond.stiffness_ratio / base.contact.stiffness_ratio
    m.contact.modulus = micro.modulus
    m.bond.modulus = micro.modulus * em
    m.contact.stiffness_ratio = micro.stiffness_ratio
    m.bond.stiffness_ratio = micro.stiffness_ratio * rm
    m.bond.tensile_strength = micro.tensile_strength * strength_factor
    m.bond.shear_strength = micro.shear_strength * strength_factor
    if is_flat_joint(base):
        m.bond.joint_friction = micro.friction
        m.bond.bonded_fraction = micro.bonded_fraction
        m.bond.gapped_fraction = micro.gapped_fraction
    else:
        m.contact.friction = micro.friction
    return m


def hexagonal_poisson(ratio: float) -> float:
    """nu of a regular hexagonal 2D packing with contact kn/ks = ratio: (R - 1) / (3 R + 1)."""
    return (ratio - 1.0) / (3.0 * ratio + 1.0)


def hexagonal_ratio(nu: float) -> float:
    """kn/ks giving nu in a hexagonal packing (inverse of `hexagonal_poisson`; nu < 1/3)."""
    nu = min(max(nu, -0.99), 0.333)
    return (1.0 + nu) / (1.0 - 3.0 * nu)


class Unreachable(Exception):
    """The target lies outside what the parameter can give within its bounds."""


class _Found(Exception):
    def __init__(self, x):
        self.x = x


def root_search(residual: Callable[[float], float], x0: float, x1: float, lo: float, hi: float,
                within: Callable[[float], bool], xtol: float, known: Optional[dict] = None) -> float:
    """x with residual(x) ~ 0 on [lo, hi]: returns at the first evaluation that is `within`;
    brackets the root from x0 and x1 by secant extrapolation (clipped to the bounds), then
    scipy's Brent method. Raises Unreachable (with the best x) when the residual keeps its sign
    up to a bound or stops shrinking. Evaluations are memoised (brentq re-asks its end points);
    `known` holds residuals already measured, {x: residual}."""
    memo: dict[float, float] = dict(known or {})

    def f(x: float) -> float:
        if x not in memo:
            memo[x] = residual(x)
        if within(memo[x]):
            raise _Found(x)
        return memo[x]

    def best() -> float:
        return min(memo, key=lambda x: abs(memo[x]))

    clip = lambda x: min(max(x, lo), hi)
    try:
        a, fa = clip(x0), f(clip(x0))
        b = clip(x1)
        if b == a:
            raise Unreachable(best())
        fb = f(b)
        while fa * fb > 0:
            if abs(fb) >= abs(fa) or fb == fa:
                raise Unreachable(best())
            c = clip(b - fb * (b - a) / (fb - fa))
            if c == b:
                raise Unreachable(best())
            a, fa, b, fb = b, fb, c, f(c)
        return brentq(f, min(a, b), max(a, b), xtol=xtol, maxiter=50)
    except _Found as hit:
        return hit.x


@dataclass
class Calibration:
    """One calibration: the plan, the state of the micro-parameters, and every test it ran."""

    base: Material
    plan: CalibrationPlan
    folder: Path
    options: RunOptions
    echo: Callable[[str], None] = print
    micro: Micro = None
    rows: list[dict] = field(default_factory=list)
    tests: int = 0  # simulated tests run: one per specimen, and per pressure of a confined test
    reused: int = 0
    trials: int = 0  # tests of one kind (UCS, strong-bond UCS, tension, a confined set) at one point of
    # micro-parameters, each on plan.seeds specimens; wholly reused ones not
    findings: list[str] = field(default_factory=list)
    reached: dict = field(default_factory=dict)
    t_unreachable: bool = False
    verified: Optional[tuple] = None  # (micro, reached) of the last complete re-test
    retests: list = field(default_factory=list)  # every complete re-test, in order
    _unbroken: dict = field(default_factory=dict, repr=False)  # strong-bond tests with no break, by stiffness
    t0: float = field(default_factory=time.time)

    @property
    def flat(self) -> bool:
        return is_flat_joint(self.base)

    def __post_init__(self):
        self.micro = self.micro or Micro.of(self.base)
        (self.folder / "trials").mkdir(parents=True, exist_ok=True)

    # -- targets -------------------------------------------------------------------------------
    @property
    def targets(self) -> dict:
        t = self.base.targets
        return {k: v for k, v in {"young": t.young, "poisson": t.poisson, "tensile": t.tensile,
                                  "ucs": t.ucs, "friction_angle": t.friction_angle}.items() if v is not None}

    def error(self, key: str, value: float) -> float:
        """Relative error (angle: difference in degrees)."""
        target = self.targets[key]
        return value - target if key == "friction_angle" else value / target - 1.0

    def within(self, key: str, value: float, fraction: float = 1.0) -> bool:
        tol = self.plan.angle_tolerance_deg if key == "friction_angle" else self.plan.tolerance
        return value is not None and math.isfinite(value) and abs(self.error(key, value)) <= fraction * tol

    # -- running tests ---------------------------------------------------------------------------
    def _material_file(self, material: Material) -> Path:
        import hashlib

        from .runs import toml_text

        text = toml_text(material)
        path = self.folder / "trials" / f"{material.name}-{hashlib.sha256(text.encode()).hexdigest()[:10]}.toml"
        path.write_text(text)
        return path

    def _run(self, scenario: str, material: Material, extra: list[str], cost: int) -> dict:
        """One test; with `plan.seeds` > 1, the mean over that many specimens (one packing each),
        `plan.jobs` at a time, with the specimens' standard deviation of each averaged metric."""
        from concurrent.futures import ThreadPoolExecutor

        from .runs import execute, read_status, resolve

        overrides = [f"material={self._material_file(material)}", f"rock.min_diameter={self.plan.min_diameter!r}",
                     f"rock.width={self.plan.width!r}", f"rock.height={self.plan.height!r}", *extra]
        if self.plan.seeds > 1:
            base = int(resolve(scenario, overrides, self.options.templates).scenario.rock.seed)
            sets = [overrides + [f"rock.seed={base + i}"] for i in range(self.plan.seeds)]
        else:
            sets = [overrides]
        resolved = [resolve(scenario, o, self.options.templates) for o in sets]
        new = sum(read_status(Path(self.options.runs_dir) / r.name)["state"] != "done" or self.options.force
                  for r in resolved)
        if new and self.tests + cost * new > self.plan.budget:
            raise BudgetSpent(f"the budget of {self.plan.budget} tests is spent ({self.tests} run)")
        if new and self.plan.max_wall_s is not None and time.time() - self.t0 > self.plan.max_wall_s:
            raise BudgetSpent(f"the time budget of {self.plan.max_wall_s:.0f} s is spent ({self.tests} tests run)")
        # the time budget is a hard limit: the test running when it is spent is stopped, whichever
        # of its decks (specimen, test) is running then
        options, deadline = self.options, None
        if self.plan.max_wall_s is not None:
            deadline = self.t0 + self.plan.max_wall_s
            options = replace(options, deadline=deadline)

        def one(o: list[str]):
            try:
                return execute(scenario, o, options)
            except WallClockLimit as exc:
                if deadline is None or time.time() < deadline - 0.5:
                    raise  # the deck's own --max-wall stopped it, not the budget
                raise BudgetSpent(f"the time budget of {self.plan.max_wall_s:.0f} s is spent: the test in "
                                  f"{exc.run_dir} was stopped ({self.tests} tests run)") from exc

        with ThreadPoolExecutor(min(self.plan.jobs, len(sets))) as pool:
            runs = [f.result() for f in [pool.submit(one, o) for o in sets]]
        for run in runs:
            if run.reused:
                self.reused += cost
            else:
                self.tests += cost
        reused = all(run.reused for run in runs)
        self.trials += not reused
        out = dict(average_metrics([r.metrics for r in runs]), run_dir=str(runs[0].path), reused=reused)
        if len(runs) > 1:
            out["specimens"] = [r.path.name for r in runs]
        return out

    def _record(self, step: str, test: str, micro: Micro, factor: float, m: dict) -> None:
        if m.get("reused") and any(r["run"] == Path(m["run_dir"]).name for r in self.rows):
            return  # a test asked for again (a search revisiting a point) is one row
        row = {
            "order": len(self.rows) + 1, "step": step, "test": test,
            "min_particle_size_mm": self.plan.min_diameter * 1e3,
            "Ec_GPa": micro.modulus / 1e9, "krat": micro.stiffness_ratio,
            "bond_tensile_MPa": micro.tensile_strength * factor / 1e6,
            "bond_cohesion_MPa": micro.shear_strength * factor / 1e6, "friction": micro.friction,
            "bonded_ratio": micro.bonded_fraction if self.flat else None,
            "gapped_ratio": micro.gapped_fraction if self.flat else None,
            "E_GPa": _get(m, "young_fit_Pa", 1e-9), "nu_percent": _get(m, "poisson_fit", 100.0),
            "T_MPa": _get(m, "tensile_strength_Pa", 1e-6), "T_sd_MPa": _get(m, "tensile_strength_Pa_sd", 1e-6),
            "UCS_MPa": _get(m, "ucs_Pa", 1e-6) if factor == 1.0 else None,  # strong bonds: no strength
            "UCS_sd_MPa": _get(m, "ucs_Pa_sd", 1e-6) if factor == 1.0 else None, "specimens": self.plan.seeds,
            "CCS_MPa": (max(m["peak_axial_stresses_Pa"]) / 1e6) if "peak_axial_stresses_Pa" in m else None,
            "rock_friction_angle_deg": m.get("friction_angle_deg"),
            "tests_so_far": self.tests, "elapsed_s": time.time() - self.t0, "run": Path(m["run_dir"]).name,
        }
        self.rows.append(row)
        self.echo(_format_row(row))
        self._save_table()

    def ucs(self, step: str, micro: Micro, strong: bool = False) -> dict:
        factor, extra = strong_bond_test(self.base, micro, self.plan) if strong else (1.0, [])
        if strong:
            # a strong-bond test in which no bond broke (no joint deleted, no element cracked) is a
            # function of the stiffnesses, the friction and the joints' fractions alone: the bond
            # strengths never acted, and would not at any strengths as high. A test at the same ones
            # with strengths at least as high (a re-test after the strength steps) is that one again
            # (strong-fj's pass of 2026-12-24 17:15 re-ran ten specimens so, to the last digit of E
            # and nu)
            key = (micro.modulus, micro.stiffness_ratio, micro.friction, micro.bonded_fraction,
                   micro.gapped_fraction)
            strengths = (micro.tensile_strength * factor, micro.shear_strength * factor)
            hit = self._unbroken.get(key)
            if hit is not None and not self.options.force and all(a >= b for a, b in zip(strengths, hit[1])):
                m = dict(hit[0], reused=True)
                self.reused += self.plan.seeds
                self._record(step, "ucs-strong", micro, factor, m)
                return m
        m = self._run("ucs", apply(self.base, micro, factor), extra, 1)
        if strong and all(m.get(k, 1) == 0 for k in ("bonds_broken", "cracks_tensile", "cracks_shear")):
            self._unbroken[key] = (m, strengths)
        self._record(step, "ucs-strong" if strong else "ucs", micro, factor, m)
        return m

    def tension(self, step: str, micro: Micro) -> dict:
        m = self._run("tension", apply(self.base, micro), [], 1)
        self._record(step, "tension", micro, 1.0, m)
        return m

    def ccs(self, step: str, micro: Micro) -> dict:
        p = ",".join(repr(float(x)) for x in self.plan.pressures)
        m = self._run("ccs", apply(self.base, micro), [f"confinement.pressures=[{p}]"], len(self.plan.pressures))
        self._record(step, "ccs", micro, 1.0, m)
        return m

    # -- the steps -------------------------------------------------------------------------------
    def step_stiffness(self) -> None:
        """E and nu: root search on log(kn/ks) for nu; the modulus follows E after every test (E is
        proportional to it at fixed kn/ks). A flat-joint rock's E and nu are its strong-bond
        values (seed 6.2 steps 1-2), tested with bonds far too strong to break. Any other rock's
        targets are its full UCS test's E and nu, and that is the test searched on: a strong-bond
        proxy aimed by the strong/full ratio of the last re-test did not converge, the ratio
        moving with the parameters (weak, 2026-12-18, on the average moduli: E full/strong 0.93
        at kn/ks 6.1, 0.85 at 7.7; 24 tests on three specimens ended at E -7.9 %, nu -9.8 %)."""
        tg = self.targets
        if "young" not in tg and "poisson" not in tg:
            return
        nu_t = tg.get("poisson")
        state = {}

        def e_aim() -> float:
            return tg.get("young", 0.0)

        def test(micro: Micro) -> dict:
            m = self.ucs("stiffness", micro, strong=self.flat)
            state.update(nu=m["poisson_fit"], e_ok=(not e_aim()) or
                         abs(m["young_fit_Pa"] / e_aim() - 1) <= self.plan.aim * self.plan.tolerance)
            if e_aim():
                micro.modulus *= e_aim() / m["young_fit_Pa"]
            self.micro = micro
            return m

        def residual(log_r: float) -> float:
            m = test(_with(self.micro, stiffness_ratio=math.exp(log_r)))
            return (m["poisson_fit"] - nu_t) if nu_t is not None else 0.0

        lo, hi = (math.log(b) for b in self.plan.stiffness_ratio_bounds)
        x0 = math.log(self.micro.stiffness_ratio)
        nu_ok = lambda r: nu_t is None or abs(r) <= self.plan.aim * self.plan.tolerance * nu_t
        x = x0
        r0 = residual(x0)
        if not nu_ok(r0):
            guess = hexagonal_ratio(nu_t) / hexagonal_ratio(state["nu"]) * self.micro.stiffness_ratio
            try:
                x = root_search(residual, x0, math.log(guess), lo, hi, lambda r: nu_ok(r) and state["e_ok"], xtol=0.01,
                                known={x0: r0})
            except Unreachable as exc:
                x = exc.args[0]
                self.findings.append(f"nu: kn/ks within {self.plan.stiffness_ratio_bounds} gives nu "
                                     f"{state['nu']:.3f} at best, target {nu_t}")
        if abs(math.log(self.micro.stiffness_ratio) - x) > 1e-12 or not state["e_ok"]:
            test(_with(self.micro, stiffness_ratio=math.exp(x)))  # the kept kn/ks at the rescaled modulus

    def step_tensile(self) -> None:
        """T by the bond tensile strength (seed 6.2 step 3): root search on log(sigma_c)."""
        if "tensile" not in self.targets or self.t_unreachable:
            return
        t_t = self.targets["tensile"]

        def residual(log_s: float) -> float:
            micro = _with(self.micro, tensile_strength=math.exp(log_s))
            m = self.tension("tensile", micro)
            self.micro = micro
            self.reached["tensile"] = m["tensile_strength_Pa"]
            return math.log(m["tensile_strength_Pa"] / t_t)

        start = self.micro.tensile_strength
        x0 = math.log(start)
        lo, hi = x0 - math.log(100.0), x0 + math.log(100.0)
        ok = lambda r: abs(math.exp(r) - 1) <= self.plan.aim * self.plan.tolerance
        r0 = residual(x0)
        if ok(r0):
            return
        try:
            x = root_search(residual, x0, x0 - r0, lo, hi, ok, xtol=0.005, known={x0: r0})
        except Unreachable as exc:
            x = exc.args[0]
            self.findings.append(f"T: sigma_c within x100 of its start does not reach {t_t:.4g} Pa")
        self.micro.tensile_strength = _snap(math.exp(x), start)

    def step_ucs(self) -> None:
        """UCS by the bond cohesion (seed 6.2 step 4): root search on log(tau_c / sigma_c); where
        no ratio within its bounds reaches the UCS, both strengths are scaled together to it (a
        root search on the log of the common factor, whose first guess is exact proportionality)
        and the T/UCS ratio reached is a finding. A flat joint: the UCS/T step
        (`_step_ucs_flat_joint`) where the pass searches T too; otherwise both strengths scaled to
        the UCS, the UCS/T the joints give kept (a finding says so)."""
        u_t = self.targets["ucs"]
        ok = lambda r: abs(math.exp(r) - 1) <= self.plan.aim * self.plan.tolerance
        if self.flat and "tensile" in self.targets and "tensile" in self.plan.steps:
            return self._step_ucs_flat_joint(u_t, self.targets["tensile"])
        if self.flat:
            # a pass that does not search T (`--step ucs`): both strengths scaled to the UCS, the
            # UCS/T the joints give kept (the knobs' reach was measured by an earlier pass)
            r0 = math.log(self.ucs("ucs", self.micro)["ucs_Pa"] / u_t)
            if not ok(r0):
                self.micro = self._scale_strengths_to_ucs(self.micro, r0, u_t, ok)
            if "tensile" in self.targets:
                self.findings.append("UCS: both bond strengths scaled to the UCS, T not searched (no tensile step): "
                                     "the UCS/T the joints give kept")
            return
        last = {}

        def residual(log_q: float) -> float:
            micro = _with(self.micro, shear_strength=self.micro.tensile_strength * math.exp(log_q))
            m = self.ucs("ucs", micro)
            self.micro = micro
            last.update(m)
            return math.log(m["ucs_Pa"] / u_t)

        lo, hi = (math.log(b) for b in self.plan.shear_ratio_bounds)
        x0 = math.log(self.micro.shear_strength / self.micro.tensile_strength)
        x0 = min(max(x0, lo), hi)
        r0 = residual(x0)
        if ok(r0):
            return
        try:
            # UCS grows more slowly than tau_c: guess an exponent 1/2
            root_search(residual, x0, x0 - 2.0 * r0, lo, hi, ok, xtol=0.01, known={x0: r0})
        except Unreachable as exc:
            best = exc.args[0]
            base = _with(self.micro, shear_strength=self.micro.tensile_strength * math.exp(best))
            r_best = math.log(self.ucs("ucs", base)["ucs_Pa"] / u_t)  # reused: the best ratio was tested

            self.micro = self._scale_strengths_to_ucs(base, r_best, u_t, ok)
            k = self.micro.tensile_strength / base.tensile_strength
            self.findings.append(
                f"UCS: tau_c/sigma_c within {self.plan.shear_ratio_bounds} does not reach UCS {u_t:.4g} Pa at the "
                f"calibrated T; both bond strengths scaled x{k:.3g} to the UCS and T given up (the parallel "
                "bond's UCS/T ceiling, seed 3.5)")
            self.t_unreachable = True

    def _scale_strengths_to_ucs(self, base: Micro, r_base: float, u_t: float, ok) -> Micro:
        """Both bond strengths x s until the UCS is met (first guess UCS ~ s^1.2, measured on the
        weak and medium concretes; the search corrects it)."""
        def scaled(log_s: float) -> float:
            k = math.exp(log_s)
            micro = _with(base, tensile_strength=base.tensile_strength * k, shear_strength=base.shear_strength * k)
            m = self.ucs("ucs", micro)
            self.micro = micro
            return math.log(m["ucs_Pa"] / u_t)

        try:
            log_s = root_search(scaled, 0.0, -r_base / 1.2, math.log(0.01), math.log(1000.0), ok, xtol=0.005,
                                known={0.0: r_base})
        except Unreachable as exc:
            log_s = exc.args[0]
        k = math.exp(log_s)
        return _with(base, tensile_strength=base.tensile_strength * k, shear_strength=base.shear_strength * k)

    def _step_ucs_flat_joint(self, u_t: float, t_t: float) -> None:
        """Flat joint: UCS / T by one knob, then both strengths scaled together (which keeps UCS/T).

        The knob (`flat_joint_ucs_knob`): the bonded fraction, trading bonded joints for slit ones
        (or gapped ones: `flat_joint_fraction`; the other kind's fraction stays), first guess a unit
        slope in log ratio per 0.2 of phi_B; or, for a rock with no slit joint to trade, the joints'
        own friction, a search on log(mu_j): the friction resists the sliding the compressive failure
        needs and barely touches the tension test's opening (weak1-fj, three specimens each: mu_j
        0.85 -> 1.36 -> 1.78 gave UCS 14.3 -> 17.8 -> 22.7 MPa at T 2.13 MPa throughout, so the
        first guess takes UCS/T ~ mu_j^0.5; the search corrects it). Each trial is a UCS and a
        tension test. A ratio r off its target splits evenly between UCS and T when the strengths
        are scaled (UCS aimed at its target x sqrt(r)): the search stops within twice the single
        aim, each property then within the aim (this halves the trials where the ratio is noisy)."""
        aim = self.plan.aim * self.plan.tolerance
        ok_ratio = lambda r: abs(r) <= 2 * math.log1p(aim)
        last = {}
        if self.plan.flat_joint_ucs_knob == "joint_friction":
            lo, hi = (math.log(b) for b in self.plan.friction_bounds)
            x0 = math.log(self.micro.friction)
            knob = lambda x: {"friction": math.exp(x)}
            guess = lambda x, r: x - r / 0.5
            xtol, what = 0.01, f"joint friction within {self.plan.friction_bounds}"
        else:
            slit = 1.0 - self.micro.bonded_fraction - self.micro.gapped_fraction
            fixed = self.micro.gapped_fraction if self.plan.flat_joint_fraction == "slit" else slit
            lo, hi = self.plan.bonded_bounds[0], min(self.plan.bonded_bounds[1], 1.0 - fixed)
            x0 = self.micro.bonded_fraction

            def knob(b: float) -> dict:
                gapped = fixed if self.plan.flat_joint_fraction == "slit" else max(0.0, 1.0 - b - fixed)
                return {"bonded_fraction": b, "gapped_fraction": gapped}
            guess = lambda b, r: b + 0.2 * r  # more slit joints, higher UCS / T
            xtol, what = 0.005, f"bonded fraction within ({lo}, {hi})"

        def ratio_residual(x: float) -> float:
            micro = _with(self.micro, **knob(x))
            u = self.ucs("ucs", micro)["ucs_Pa"]
            t = self.tension("ucs", micro)["tensile_strength_Pa"]
            self.micro = micro
            last.update(ucs=u, tensile=t)
            return math.log((u / t) / (u_t / t_t))

        x0 = min(max(x0, lo), hi)
        x, r = x0, ratio_residual(x0)
        if not ok_ratio(r):
            try:
                x = root_search(ratio_residual, x0, guess(x0, r), lo, hi, ok_ratio, xtol=xtol, known={x0: r})
            except Unreachable as exc:
                x = exc.args[0]
                self.findings.append(f"UCS/T: {what} gives UCS/T at best "
                                     f"{last['ucs'] / last['tensile']:.2f}, target {u_t / t_t:.2f}")
            r = ratio_residual(x)  # reused: tested in the search
        base = _with(self.micro, **knob(x))
        u_aim = u_t * math.exp(r / 2)
        # UCS within this of u_aim keeps both UCS (r/2 + it) and T (-r/2 + it) within the aim; at least
        # half the aim, or a ratio near its bound leaves the noisy scaling search no room to stop in.
        # A ratio out of reach misses both by r/2 whatever the scaling does (its finding says so):
        # the UCS gets the whole aim, so the step ends and the re-test runs
        reach = math.log1p(aim)
        room = max(reach - abs(r) / 2, reach / 2) if ok_ratio(r) else reach
        ok_split = lambda q: abs(q) <= room
        r_base = math.log(self.ucs("ucs", base)["ucs_Pa"] / u_aim)  # reused
        self.micro = base if ok_split(r_base) else self._scale_strengths_to_ucs(base, r_base, u_aim, ok_split)
        if self.plan.flat_joint_ucs_knob == "joint_friction":
            self.findings.append("the joint friction was the UCS/T knob, so the friction angle (its knob too) is not searched")

    def step_friction(self) -> None:
        """Friction angle by the contact friction (seed 6.2 step 5; flat joint: the joints' own
        friction): confined tests at the plan's pressures, Mohr-Coulomb fit; root search on mu."""
        if "friction_angle" not in self.targets:
            return
        phi_t = self.targets["friction_angle"]

        def residual(mu: float) -> float:
            micro = _with(self.micro, friction=mu)
            m = self.ccs("friction", micro)
            self.micro = micro
            self.reached["friction_angle"] = m["friction_angle_deg"]
            return m["friction_angle_deg"] - phi_t

        lo, hi = self.plan.friction_bounds
        x0 = min(max(self.micro.friction, lo), hi)
        ok = lambda r: abs(r) <= self.plan.aim * self.plan.angle_tolerance_deg
        r0 = residual(x0)
        if ok(r0):
            return
        phi = r0 + phi_t
        guess = x0 * math.tan(math.radians(phi_t)) / math.tan(math.radians(max(phi, 1.0)))
        try:
            mu = root_search(residual, x0, guess, lo, hi, ok, xtol=0.01, known={x0: r0})
        except Unreachable as exc:
            mu = exc.args[0]
            self.findings.append(f"friction angle: {'joint' if self.flat else 'contact'} friction within "
                                 f"{self.plan.friction_bounds} gives "
                                 f"at best {self.reached.get('friction_angle', float('nan')):.1f} deg, target {phi_t}")
        self.micro.friction = mu

    # -- verification and the loop -----------------------------------------------------------------
    def verify(self) -> dict:
        """A full re-test of every target with the current micro-parameters (reused where the
        same test already ran): UCS test (UCS, E, nu), tension test (T), confined tests (angle)."""
        m = self.ucs("verify", self.micro)
        got = {"ucs": m["ucs_Pa"], "young": m["young_fit_Pa"], "poisson": m["poisson_fit"],
               "young_half_peak": m["young_half_peak_Pa"], "poisson_half_peak": m["poisson_half_peak"]}
        if self.flat and ("young" in self.targets or "poisson" in self.targets):
            # seed 6.2 steps 1-2: E and nu of a flat-joint rock are its strong-bond values
            strong = self.ucs("verify", self.micro, strong=True)
            got.update({"young_full_test": got["young"], "poisson_full_test": got["poisson"],
                        "young": strong["young_fit_Pa"], "poisson": strong["poisson_fit"]})
        source = {"ucs": (m, "ucs_Pa"), "young": (strong if "young_full_test" in got else m, "young_fit_Pa"),
                  "poisson": (strong if "poisson_full_test" in got else m, "poisson_fit")}
        if "tensile" in self.targets and "tensile" in self.plan.steps:
            t = self.tension("verify", self.micro)
            got["tensile"], source["tensile"] = t["tensile_strength_Pa"], (t, "tensile_strength_Pa")
        if "friction_angle" in self.targets and "friction" in self.plan.steps:
            c = self.ccs("verify", self.micro)
            got["friction_angle"], source["friction_angle"] = c["friction_angle_deg"], (c, "friction_angle_deg")
        # a mean of N specimens is a draw too: its 95 % interval, from the specimens' own scatter
        got.update({f"{k}_ci95": metrics[f"{key}_ci95"] for k, (metrics, key) in source.items()
                    if f"{key}_ci95" in metrics})
        self.reached = got
        self.verified = (_with(self.micro), dict(got))
        self.retests.append(self.verified)
        return got

    def run(self) -> dict:
        steps = {"stiffness": self.step_stiffness, "tensile": self.step_tensile,
                 "ucs": self.step_ucs, "friction": self.step_friction}
        stop = "rounds done"
        try:
            for rnd in range(self.plan.rounds):
                for name in self.plan.steps:
                    off = [k for k in STEP_TARGETS[name] if k in self.targets and not self.within(k, self.reached.get(k))]
                    if rnd == 0 or off:
                        steps[name]()
                got = self.verify()
                checked = self._checked()
                if all(self.within(k, got.get(k)) for k in checked):
                    stop = ("every target within tolerance" if set(checked) >= set(self.targets) else
                            f"every target its steps search ({', '.join(checked)}) within tolerance")
                    stop += " but T (given up: see findings)" if self.t_unreachable else ""
                    break
        except BudgetSpent as exc:
            stop = str(exc)
        return self.summary(stop)

    def _searched(self) -> list[str]:
        """The targets the plan's steps search for."""
        return [k for s in self.plan.steps for k in STEP_TARGETS[s] if k in self.targets]

    def _checked(self) -> list[str]:
        """The targets a calibration must meet to stop: T is dropped once given up."""
        out = self._searched()
        if self.t_unreachable:
            out = [k for k in out if k != "tensile"]
        return out

    def score(self, reached: dict) -> float:
        """Worst error of a re-test over the targets the calibration must meet, in tolerances."""
        worst = 0.0
        for key in self._checked():
            got = reached.get(key)
            if got is None or not math.isfinite(got):
                return math.inf
            tol = self.plan.angle_tolerance_deg if key == "friction_angle" else self.plan.tolerance
            worst = max(worst, abs(self.error(key, got)) / tol)
        return worst

    def summary(self, stop: str) -> dict:
        """The table of the best complete re-test (the smallest worst error in tolerances; the
        last one on a tie): the material written is the one it tested. Changes made after it
        (a later round, cut short by the budget, or a worse one) are reported and dropped."""
        if self.verified is not None:
            micro, reached = min(reversed(self.retests), key=lambda r: self.score(r[1]))
            if micro != self.verified[0]:
                self.findings.append("an earlier re-test was better than the last: the material written is the earlier one")
            elif micro != self.micro:
                self.findings.append("the budget ran out after the last re-test: the changes since are dropped")
        else:
            micro, reached = self.micro, {}
            self.findings.append("no complete re-test within the budget: the material written is untested")
        self.kept = micro
        rows = []
        for key in ("ucs", "young", "poisson", "tensile", "friction_angle"):
            if key not in self.targets:
                continue
            got = reached.get(key)
            ci = reached.get(f"{key}_ci95")
            rows.append({"property": key, "target": self.targets[key], "reached": got,
                         "ci95": ci, "target_in_ci": None if ci is None else bool(abs(got - self.targets[key]) <= ci),
                         "error": None if got is None else self.error(key, got),
                         "within": bool(self.within(key, got)), "searched": key in self._searched()})
        if "tensile" in reached and reached.get("ucs"):
            ratio = reached["tensile"] / reached["ucs"]
            self.findings.append(f"T/UCS reached {ratio:.3f}" + (
                f" (target {self.targets['tensile'] / self.targets['ucs']:.3f})" if "tensile" in self.targets else ""))
        self.findings = list(dict.fromkeys(self.findings))  # a finding met again in a later round is one
        out = {"material": self.base.name, "stop": stop, "tests": self.tests, "tests_reused": self.reused,
               "trials": self.trials, "wall_time_s": time.time() - self.t0, "table": rows, "findings": self.findings,
               "micro": micro.__dict__, "plan": self.plan.model_dump(mode="json"),
               "half_peak": {k: reached[k] for k in ("young_half_peak", "poisson_half_peak") if k in reached},
               "full_test": {k: reached[k] for k in ("young_full_test", "poisson_full_test") if k in reached},
               "verified": self.verified is not None}
        (self.folder / "summary.json").write_text(json.dumps(out, indent=2))
        (self.folder / "summary.md").write_text(summary_markdown(out))
        return out

    def _save_table(self) -> None:
        df = pd.DataFrame(self.rows)
        df.to_csv(self.folder / "iterations.csv", index=False)

    def calibrated_material(self, result: dict) -> Material:
        """The base material with the kept micro-parameters; calibrated once a re-test ran."""
        m = apply(self.base, self.kept)
        m.calibrated = bool(result["verified"])
        return m


class BudgetSpent(Exception):
    pass


def average_metrics(per_specimen: list[dict]) -> dict:
    """The specimens' mean of every numeric metric they all report (element by element for
    lists of one length, as a confined test's peaks), `<key>_sd`, the sample standard
    deviation, and `<key>_ci95`, the mean's Student-t 95 % half-width (analysis.steady.student_ci),
    for each scalar; one specimen's metrics are returned as they are."""
    import statistics

    from .analysis.steady import student_ci

    if len(per_specimen) == 1:
        return dict(per_specimen[0])
    out: dict = {}
    for key in per_specimen[0]:
        values = [m.get(key) for m in per_specimen]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values):
            out[key] = statistics.fmean(values)
            out[f"{key}_sd"] = statistics.stdev(values)
            out[f"{key}_ci95"] = student_ci(values).half_width
        elif all(isinstance(v, list) and len(v) == len(values[0]) and all(isinstance(x, (int, float)) for x in v)
                 for v in values):
            out[key] = [statistics.fmean(col) for col in zip(*values)]
    return out


def _with(micro: Micro, **changes) -> Micro:
    """The micro-parameters with these changed; a change of round-off alone is none, so that a
    search's first trial at its start point is the test already run there (exp(log(x)) is not x
    to the last bit, and a new bit is a new material file: strong-fj's pass of 2026-12-24 17:15
    re-ran its re-test's ten tension tests so, to the same T)."""
    d = dict(micro.__dict__)
    d.update({k: _snap(v, d[k]) for k, v in changes.items()})
    return Micro(**d)


def _snap(value, old):
    """`old` where `value` differs from it by round-off alone (1e-12 relative), else `value`."""
    if isinstance(value, float) and isinstance(old, float) and abs(value - old) <= 1e-12 * abs(old):
        return old
    return value


def _get(m: dict, key: str, scale: float):
    v = m.get(key)
    return None if v is None else v * scale


UNITS = {"ucs": (1e-6, "MPa"), "young": (1e-9, "GPa"), "poisson": (1.0, "-"), "tensile": (1e-6, "MPa"),
         "friction_angle": (1.0, "deg")}


def summary_markdown(out: dict) -> str:
    """The table the tool prints and saves: target, reached, error, runs, wall time."""
    lines = [f"Calibration of `{out['material']}`: {out['tests']} simulated tests "
             f"({out['tests_reused']} reused){_in_trials(out)}, {out['wall_time_s']:.0f} s; stopped: {out['stop']}.{_averaged(out)}", "",
             "| property | target | reached | error | within | 95 % CI of the mean | target in the CI |",
             "|---|---|---|---|---|---|---|"]
    for r in out["table"]:
        s, unit = UNITS[r["property"]]
        got = "-" if r["reached"] is None else f"{r['reached'] * s:.4g}"
        if r["error"] is None:
            err = "-"
        elif r["property"] == "friction_angle":
            err = f"{r['error']:+.1f} deg"
        else:
            err = f"{100 * r['error']:+.1f} %"
        within = "yes" if r["within"] else ("no" if r.get("searched", True) else "no (step not run)")
        ci = "-" if r.get("ci95") is None else f"± {r['ci95'] * s:.3g}"
        inside = "-" if r.get("target_in_ci") is None else ("yes" if r["target_in_ci"] else "no")
        lines.append(f"| {r['property']} ({unit}) | {r['target'] * s:.4g} | {got} | {err} | {within} | {ci} | {inside} |")
    full = out.get("full_test") or {}
    if full:
        lines.append(f"\nE and nu above are strong-bond values (flat joint, seed 6.2 steps 1-2); the full UCS "
                     f"test's average moduli gave E {full['young_full_test'] / 1e9:.4g} GPa, nu {full['poisson_full_test']:.3g}.")
    for f in out["findings"]:
        lines.append(f"\nFinding: {f}")
    return "\n".join(lines) + "\n"


def _averaged(out: dict) -> str:
    n = (out.get("plan") or {}).get("seeds", 1)
    return (f" Each trial is the mean of {n} specimens (rock.seed 1-{n}), a simulated test each (a confined one, one "
            f"per pressure); reached values are those means." if n > 1 else "")


def _in_trials(out: dict) -> str:
    """' in N trials' where a trial is more than one test (an averaged or a confined one)."""
    trials = out.get("trials")
    return f" in {trials} trials" if trials is not None and trials != out["tests"] else ""


def _format_row(row: dict) -> str:
    def f(v, fmt):
        return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)

    return (f"{row['order']:3d} {row['step']:9s} {row['test']:10s} Ec {f(row['Ec_GPa'], '7.3f')} GPa  krat {f(row['krat'], '5.2f')}"
            f"  sigma_c {f(row['bond_tensile_MPa'], '8.3f')}  tau_c {f(row['bond_cohesion_MPa'], '8.3f')} MPa  mu {f(row['friction'], '4.2f')}"
            f" | E {f(row['E_GPa'], '6.2f')} GPa  nu {f(row['nu_percent'], '5.1f')} %  T {f(row['T_MPa'], '6.2f')}"
            f"  UCS {f(row['UCS_MPa'], '6.2f')} MPa  phi {f(row['rock_friction_angle_deg'], '5.1f')}  [{row['tests_so_far']} tests,"
            f" {row['elapsed_s']:.0f} s]")


def write_material(material: Material, path: Path, result: dict) -> Path:
    """The calibrated material file, headed by what the calibration reached."""
    head = [f"# {material.name}: calibrated by `dempipe calibrate` ({result['tests']} simulated tests{_in_trials(result)}, "
            f"{result['wall_time_s']:.0f} s) at min_diameter {result['plan']['min_diameter']} m, "
            f"specimen {result['plan']['width']} m x {result['plan']['height']} m; stopped: {result['stop']}.{_averaged(result)}"]
    for r in result["table"]:
        s, unit = UNITS[r["property"]]
        if r["reached"] is None:
            head.append(f"# {r['property']}: target {r['target'] * s:.4g} {unit}, not tested by this calibration (its step not run)")
        else:
            ci = "" if r.get("ci95") is None else f" +- {r['ci95'] * s:.3g} (95 % CI of the specimens' mean)"
            head.append(f"# {r['property']}: target {r['target'] * s:.4g} {unit}, reached {r['reached'] * s:.4g} {unit}{ci}")
    full = result.get("full_test") or {}
    if full:
        head.append(f"# (E and nu with strong bonds, seed 6.2 steps 1-2; the full UCS test's average moduli: "
                    f"E {full['young_full_test'] / 1e9:.4g} GPa, nu {full['poisson_full_test']:.3g})")
    for f in result["findings"]:
        head.append("# finding: " + f)
    from .runs import toml_text

    text = "\n".join(head) + "\n" + toml_text(material)
    Material.model_validate(tomllib.loads(text))  # what we write must load
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def calibrate(material_ref: str, plan: CalibrationPlan, options: RunOptions, folder: Optional[Path] = None,
              echo: Callable[[str], None] = print) -> tuple[dict, Material, Path]:
    """Calibrate a material; returns the summary, the calibrated material and the folder holding
    iterations.csv, summary.md/json and the calibrated material file."""
    from .replicates import check_counts

    check_counts(plan.seeds, plan.jobs, options.ranks, False)  # J x ranks <= cores, J <= seeds
    base = load_material(material_ref)
    t = base.targets
    needs = {"stiffness": t.young is not None or t.poisson is not None, "tensile": t.tensile is not None,
             "ucs": True, "friction": t.friction_angle is not None}
    skipped = [s for s in plan.steps if not needs[s]]
    if skipped:  # a material without a target keeps that micro-parameter as it is (Carthage: stiffness)
        echo(f"no target for step(s) {', '.join(skipped)}: their micro-parameters are kept")
        plan = plan.model_copy(update={"steps": tuple(s for s in plan.steps if needs[s])})
    if folder is None:
        folder = Path(options.runs_dir) / f"calibrate-{base.name}-{time.strftime('%Y%m%dT%H%M%S')}"
    cal = Calibration(base, plan, Path(folder), options, echo=echo)
    echo(f"calibrating {base.name} at min_diameter {plan.min_diameter} m, budget {plan.budget} tests; folder {folder}")
    result = cal.run()
    material = cal.calibrated_material(result)
    write_material(material, Path(folder) / f"{base.name}.toml", result)
    return result, material, Path(folder)


def make_plan(**fields) -> CalibrationPlan:
    """A validated plan; InputError naming the field on bad input."""
    try:
        return CalibrationPlan(**{k: v for k, v in fields.items() if v is not None})
    except ValidationError as exc:
        from .errors import format_validation_error

        raise InputError(format_validation_error(exc, where="calibrate")) from None
