"""Grips of the direct tension test (seed 3.4.1.4, 6.4.6): a layer of disks of thickness t_T at
each end of the specimen, picked by centre, moved apart at a ramped constant speed; the axial
load is the total unbalanced force on the grip disks."""

from __future__ import annotations

from pydantic import Field

from .base import Strict


class Pulling(Strict):
    grip_thickness: float = Field(
        1.5e-3, gt=0, le=5, description="t_T: grip layer thickness at each end, disks picked by centre, m "
        "(seed 6.4.6: too thin for the disk size gives a broken grip layer and a low strength)"
    )
    grip_speed: float = Field(0.02, gt=0, le=10, description="speed of each grip, m/s")
    ramp_strain: float = Field(
        2e-5, ge=0, le=0.05, description="axial strain over which the grip speed ramps linearly from 0, -"
    )
    stop_fraction: float = Field(0.5, gt=0, lt=1, description="stop after the peak once stress < this x peak, -")
    strain_limit: float = Field(0.005, gt=0, le=0.5, description="stop at this axial strain at the latest, -")
    local_damping: float = Field(0.7, ge=0, lt=1, description="local (Cundall) damping, -")
    dt_safety: float = Field(0.15, gt=0, le=1, description="time step / sqrt(m_min / k_max), -")
    sample_strain: float = Field(2e-6, gt=0, le=0.01, description="axial strain between series samples, -")

    def gauge_length(self, height: float) -> float:
        """Grip separation at the start: the specimen height less both grip layers, m."""
        return height - 2 * self.grip_thickness
