"""Loading platens of the compression test (seed 3.4.1.2-3.4.1.3): two frictionless walls
moving toward each other, the speed ramped up smoothly so no sudden jump loads the specimen,
and the test stopped after the peak or at a strain limit."""

from __future__ import annotations

from pydantic import Field

from .base import Strict


class Loading(Strict):
    platen_speed: float = Field(0.05, gt=0, le=10, description="speed of each platen, m/s (quasi-static: see README)")
    ramp_strain: float = Field(
        2e-4, ge=0, le=0.05, description="axial strain over which the platen speed ramps linearly from 0, -"
    )
    stop_fraction: float = Field(0.8, gt=0, lt=1, description="stop after the peak once stress < this x peak, -")
    strain_limit: float = Field(0.02, gt=0, le=0.5, description="stop at this axial strain at the latest, -")
    wall_stiffness_factor: float = Field(1.1, gt=0, le=1000, description="platen kn / disk kn (seed 4.2.2: 1.1), -")
    local_damping: float = Field(0.7, ge=0, lt=1, description="local (Cundall) damping, -")
    dt_safety: float = Field(0.15, gt=0, le=1, description="time step / sqrt(m_min / k_max), -")
    sample_strain: float = Field(2e-5, gt=0, le=0.01, description="axial strain between series samples, -")
