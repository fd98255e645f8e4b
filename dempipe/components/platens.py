"""Loading platens of the compression tests (seed 3.4.1.2-3.4.1.3): two frictionless walls
moving toward each other, the speed ramped up smoothly so no sudden jump loads the specimen,
and the test stopped after the peak or at a strain limit. Optionally a seating phase first
(seed 3.4.1.3): the platens servo to an initial axial stress and hold still there. Every
servo-controlled wall (platens while seating, a confined test's side walls) moves as PFC's
servo does: by servo_gain x (its force error per contact) / wall kn per update, at most
max_wall_speed."""

from __future__ import annotations

from pydantic import Field

from .base import Strict


class Loading(Strict):
    platen_speed: float = Field(
        0.025, gt=0, le=10, description="speed of each platen, m/s (quasi-static at 0.025 on the 10 mm x 20 mm "
        "specimen: halving it changed the UCS by 0.03 %, doubling it by +16 %; see docs/scenes/lab-tests.md)"
    )
    ramp_strain: float = Field(
        2e-4, ge=0, le=0.05, description="axial strain over which the platen speed ramps linearly from 0, -"
    )
    stop_fraction: float = Field(0.8, gt=0, lt=1, description="stop after the peak once stress < this x peak, -")
    strain_limit: float = Field(0.02, gt=0, le=0.5, description="stop at this axial strain at the latest, -")
    wall_stiffness_factor: float = Field(1.1, gt=0, le=1000, description="platen kn / disk kn (seed 4.2.2: 1.1), -")
    local_damping: float = Field(0.7, ge=0, lt=1, description="local (Cundall) damping, -")
    gauge_band: float = Field(
        0.5, gt=0, le=1,
        description="height of the lateral strain gauge's band, centred on the specimen, / specimen height, - "
                    "(0.5: the middle half, like PFC's gauge balls at mid-height; 1: the full height, "
                    "which reads the platens' crumbling corners too)")
    dt_safety: float = Field(0.15, gt=0, le=1, description="time step / sqrt(m_min / k_max), -")
    sample_strain: float = Field(5e-6, gt=0, le=0.01, description="axial strain between series samples, - (5e-6: ~250 samples to a 48.9 MPa / 39 GPa peak, enough for the average moduli's stress bands)")
    seat_stress: float = Field(
        0.0, ge=0, le=1e10, description="seating: axial stress above the confining pressure the platens servo to "
        "before loading, Pa (0: a UCS test loads from first contact); strains count from the seated state"
    )
    seat_tolerance: float = Field(
        0.02, gt=0, lt=1, description="seated once every servoed stress is within this fraction of its target, -"
    )
    seat_chunks: int = Field(40, ge=1, le=10_000, description="seating gives up after this many loop chunks")
    servo_gain: float = Field(0.5, gt=0, le=1, description="fraction of a wall's force error closed per update, -")
    servo_every: int = Field(1, ge=1, le=1000, description="steps between servo updates")
    max_wall_speed: float = Field(0.05, gt=0, le=10, description="speed limit of a servo-controlled wall, m/s")

    def servo(self, kn: float, dt: float) -> dict:
        """fix controller constants: dx = -alpha tau e per update (tau = servo_every dt, e = force
        error per contact) closes servo_gain of the error; e is clipped so no update moves a wall
        more than max_wall_speed tau."""
        tau = self.servo_every * dt
        return {"every": self.servo_every, "alpha": self.servo_gain / (kn * tau),
                "clip": self.max_wall_speed * tau * kn / self.servo_gain}
