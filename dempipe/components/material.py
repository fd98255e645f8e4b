"""The rock material: density, the linear contact and the bond (seed 3.2, Table 3-1, Table 6-1).

A material file (TOML) holds the micro-parameters that go into LAMMPS and, optionally, the
macro-properties they are meant to produce (`targets`). The built-ins live in
`dempipe/materials/`; a path to any other file works the same way.

How PFC's micro-parameters map to LAMMPS (disks are cylinders of thickness t = 1 m):

* Contact (pair_style granular, `hooke` + `linear_history`): PFC's linear model gives
  kn = E_c * A / L with A = 2 r t and L = 2 r, so kn = E_c * t, the same for every pair
  (N/m per metre of thickness). kt = kn / (kn/ks). Friction mu is the Coulomb limit (Eq. 3.3).
  Contact viscous damping is a critical-damping ratio zeta; LAMMPS's `coeff_restitution`
  damping takes a restitution coefficient e = exp(-pi zeta / sqrt(1 - zeta^2)).
* Bonds: see `dempipe.components.bonds` (the bond model is the material's choice).
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Literal, Optional

from pydantic import Field, ValidationError

from ..errors import InputError
from ..paths import read_toml, user_path
from .base import THICKNESS, Name, Strict, Summary
from .bonds import BOND_MODELS


class Contact(Strict):
    """Linear contact between disks (seed 3.2.1, 3.2.2)."""

    modulus: float = Field(gt=0, le=1e13, description="effective contact modulus E_c, Pa")
    stiffness_ratio: float = Field(2.5, gt=0, le=100, description="kn/ks, -")
    friction: float = Field(0.5, ge=0, le=10, description="Coulomb friction coefficient mu, -")
    damping_ratio: float = Field(
        0.2, ge=0, lt=1, description="contact viscous damping, fraction of critical, -"
    )

    @property
    def kn(self) -> float:
        """Normal stiffness, N/m per metre of thickness: kn = E_c * t."""
        return self.modulus * THICKNESS

    @property
    def kt(self) -> float:
        """Shear stiffness, N/m per metre of thickness."""
        return self.kn / self.stiffness_ratio

    @property
    def restitution(self) -> float:
        """Restitution coefficient equivalent to `damping_ratio` for a linear spring-dashpot."""
        return restitution_from_damping_ratio(self.damping_ratio)

    @property
    def tangential_damping(self) -> float:
        """Shear dashpot as a fraction of the normal one (LAMMPS linear_history's x_t), -."""
        return 1.0


class Bond(Strict):
    """Parallel-bond micro-parameters (seed 3.2.3.2); `model` picks the LAMMPS bond style."""

    model: Name = Field("spring", description=f"bond model: one of {sorted(BOND_MODELS)}")
    modulus: float = Field(gt=0, le=1e13, description="bond modulus E_b, Pa")
    stiffness_ratio: float = Field(2.5, gt=0, le=100, description="bond kn/ks, -")
    radius_multiplier: float = Field(1.0, gt=0, le=1, description="lambda: bond radius / min(r1, r2), -")
    radius_multiplier_mode: Literal["fixed", "maximum"] = Field(
        "fixed", description="seed Table 3-1: lambda is every flat joint's (`fixed`) or the most one gets "
                             "(`maximum`: reduced at installation so no two facets of a disk overlap, Fig. 3.9; "
                             "`flatjoint` only)")
    tensile_strength: float = Field(gt=0, le=1e11, description="bond tensile strength sigma_c, Pa")
    shear_strength: float = Field(gt=0, le=1e11, description="bond shear strength (cohesion) tau_c, Pa")
    friction_angle: float = Field(
        0.0, ge=0, lt=90,
        description="bond friction angle phi, degrees: shear strength c + sigma_n tan(phi) (`parallel`, `flatjoint`)")
    # the flat joint's own parameters (seed Table 3-1); the strengths above are per segment
    segments: int = Field(4, ge=1, le=16, description="flat-joint segments N per interface (`flatjoint` only)")
    gap: float = Field(0.0, ge=0, le=1e-2, description="initial gap g of gapped flat joints, m (`flatjoint` only)")
    bonded_fraction: float = Field(
        1.0, ge=0, le=1, description="phi_B: fraction of flat joints bonded at installation (`flatjoint` only)")
    gapped_fraction: float = Field(
        0.0, ge=0, le=1, description="phi_G: fraction gapped; slit = 1 - phi_B - phi_G (`flatjoint` only)")
    joint_friction: float = Field(
        0.5, ge=0, le=10, description="mu of unbonded flat-joint segments, - (`flatjoint` only)")
    joint_seed: int = Field(1, ge=1, le=2**31 - 1, description="seed of the bonded/gapped/slit draw (`flatjoint` only)")
    installation_gap_ratio: float = Field(
        0.0, ge=0, le=1,
        description="g_i / R_min: bonds are installed between disks whose surfaces are at most g_i apart "
                    "(0: only between touching disks). PFC's installation gap; it raises the bond "
                    "coordination number (Potyondy 2012), and with it the flat joint's UCS / T")

    def model_post_init(self, __context) -> None:
        if self.model not in BOND_MODELS:
            raise ValueError(f"unknown bond model {self.model!r}; allowed: {sorted(BOND_MODELS)}")
        if self.radius_multiplier_mode == "maximum" and self.model != "flatjoint":
            raise ValueError(f"radius_multiplier_mode = 'maximum' is the flat joint's (Table 3-1); bond model "
                             f"{self.model!r} takes 'fixed'")
        if self.bonded_fraction + self.gapped_fraction > 1 + 1e-12:
            raise ValueError(f"bonded_fraction + gapped_fraction = {self.bonded_fraction + self.gapped_fraction:g}; "
                             "allowed: <= 1 (the rest is slit)")


class Targets(Strict):
    """Macro-properties the micro-parameters are meant to give (Table 6-1); SI units."""

    ucs: float = Field(gt=0, le=1e10, description="uniaxial compressive strength, Pa")
    young: Optional[float] = Field(None, gt=0, description="Young's modulus E, Pa")
    poisson: Optional[float] = Field(None, gt=-1, lt=0.5, description="Poisson's ratio, -")
    tensile: Optional[float] = Field(None, gt=0, description="direct tensile strength T, Pa")
    friction_angle: Optional[float] = Field(None, gt=0, lt=90, description="friction angle, degrees")


class Material(Strict):
    """A synthetic rock: what goes into the deck and what it should reproduce."""

    name: Name
    summary: Summary = ""
    calibrated: bool = Field(False, description="true once `dempipe calibrate` has fitted it")
    density: float = Field(gt=0, le=30000, description="particle density, kg/m^3")
    contact: Contact
    bond: Bond
    targets: Targets


# what goes into a deck: the name, summary, calibration flag and targets change no run
MICRO_FIELDS = ("density", "contact", "bond")
# how a generated file's header names the rocks its runs stood on (study.rocks_line writes it,
# dempipe.tools.docs_check reads it)
ROCKS_AS_RUN = "Rocks as run (each rock's micro-parameter digest):"


def micro_digest(material: Material) -> str:
    """The first 12 hex digits of the sha256 of the material's micro-parameters (`MICRO_FIELDS`, as
    canonical JSON): equal for two materials exactly when they make the same decks, whatever their
    comments, summaries or targets. A generated file records it for every rock its runs stood on, so
    that a rock file's change marks the numbers measured on its old version stale
    (dempipe.tools.docs_check)."""
    import hashlib
    import json

    data = material.model_dump(mode="json", include=set(MICRO_FIELDS))
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:12]


def restitution_from_damping_ratio(zeta: float) -> float:
    """e = exp(-pi zeta / sqrt(1 - zeta^2)), the linear spring-dashpot's restitution."""
    if zeta <= 0:
        return 1.0
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


def builtin_materials() -> dict[str, Path]:
    """Names of the built-in material files and their paths."""
    root = resources.files("dempipe.materials")
    return {p.name[:-5]: Path(str(p)) for p in root.iterdir() if p.name.endswith(".toml")}


def load_material(ref: str) -> Material:
    """A built-in material by name, or a material file by path; InputError if bad."""
    builtins = builtin_materials()
    if ref in builtins:
        path = builtins[ref]
    else:
        path = user_path(ref, "material")
        if not path.is_file():
            raise InputError(
                f"material: {ref!r} is neither a built-in ({', '.join(sorted(builtins))}) "
                "nor a readable material file"
            )
    data = read_toml(path, "material file")
    try:
        return Material.model_validate(data)
    except ValidationError as exc:
        from ..errors import format_validation_error

        raise InputError(format_validation_error(exc, where=f"material file {path}")) from None
