"""Confining pressures of the confined compression test (seed 3.4.1.3, Appendix B): one test
per pressure on the same specimen, side walls servo-controlled as the platens' seating is
(`dempipe.components.platens.Loading`: servo_gain, servo_every, max_wall_speed)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from .base import Strict

PSI = 6894.757293168  # Pa per psi: the seed's pressures are in psi

Pressure = Annotated[float, Field(ge=0, le=1e10, description="confining pressure, Pa")]


class Confinement(Strict):
    pressures: list[Pressure] = Field(
        [0.0, 350 * PSI], min_length=1, max_length=20,
        description="confining pressures, one test each on the same specimen, Pa (each >= 0; "
        "the seed's 0, 350, 850, 1200, 2000 psi are 0, 2.413e6, 5.861e6, 8.274e6, 1.379e7 Pa)",
    )
