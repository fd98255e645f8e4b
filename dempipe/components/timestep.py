"""The time step: derived from the smallest mass and the largest stiffness (guide, section 3).

dt = safety * min( sqrt(m_min / k_max), sqrt(I_min / k_rot_max) ), with the disk's mass
m = rho pi r^2 t and moment of inertia I = m r^2 / 2. A disk touching several neighbours
feels several springs at once; the safety factor (default 0.15, guide section 6: stay at or
below 0.2 with breaking bonds and impacts) covers that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .base import THICKNESS


def disk_mass(density: float, radius: float) -> float:
    """Mass of a disk of unit thickness, kg per metre."""
    return density * math.pi * radius * radius * THICKNESS


@dataclass(frozen=True)
class TimeStep:
    dt: float
    notes: tuple[str, ...]


def derive_timestep(safety: float, min_mass: float, stiffnesses: dict[str, float],
                    min_inertia: float = 0.0, rot_stiffnesses: dict[str, float] | None = None
                    ) -> TimeStep:
    """dt from the smallest mass and the largest stiffness; notes say where it came from."""
    kname, kmax = max(stiffnesses.items(), key=lambda kv: kv[1])
    dt_trans = math.sqrt(min_mass / kmax)
    notes = [
        f"time step: dt = {safety:g} x sqrt(m_min / k_max) = {safety:g} x sqrt({min_mass:.4g} kg "
        f"/ {kmax:.4g} N/m ({kname})) = {safety * dt_trans:.4g} s",
    ]
    dt = dt_trans
    rot = {k: v for k, v in (rot_stiffnesses or {}).items() if v > 0}
    if rot and min_inertia > 0:
        rname, rmax = max(rot.items(), key=lambda kv: kv[1])
        dt_rot = math.sqrt(min_inertia / rmax)
        notes.append(
            f"rotation: sqrt(I_min / k_rot_max) = sqrt({min_inertia:.4g} kg m^2 / {rmax:.4g} "
            f"N m/rad ({rname})) = {dt_rot:.4g} s"
        )
        dt = min(dt, dt_rot)
    notes.append(f"used: dt = {safety * dt:.6g} s")
    return TimeStep(safety * dt, tuple(notes))


def bonded_rock_timestep(safety: float, density: float, min_diameter: float, contact, bond: dict,
                         extra: dict[str, float] | None = None) -> TimeStep:
    """dt of a bonded specimen: the smallest disk against the contact, the bond (translation and
    bending) and any extra stiffness of the scene (walls, platens)."""
    r_min = min_diameter / 2
    m_min = disk_mass(density, r_min)
    stiff = {"contact kn": contact.kn, "contact kt": contact.kt, "bond": bond["k_max"], **(extra or {})}
    return derive_timestep(safety, m_min, stiff, min_inertia=0.5 * m_min * r_min ** 2,
                           rot_stiffnesses={"bond bending": bond["k_rot_max"]})
