"""The cutting scene's container and absorbing boundary (seed 4.2.2, 5.2.3).

Walls on the left, bottom and right, stiffer than the rock by `wall_stiffness_factor` (1.1 in
the seed), with no bond and no friction; the top is free. An absorbing layer of rock along those
walls, denser (x `density_factor`) and strongly damped (local damping `damping`), soaks up the
stress waves the cutter sends out, so they do not reflect back into the study region.
"""

from __future__ import annotations

from pydantic import Field

from .base import Strict


class Container(Strict):
    wall_stiffness_factor: float = Field(1.1, gt=0, le=1000, description="wall kn / rock kn, -")
    local_damping: float = Field(0.5, ge=0, lt=1, description="local (Cundall) damping of the rock, -")


class DampingLayer(Strict):
    enabled: bool = Field(True, description="absorbing layer along the walls")
    thickness: float = Field(0.01, gt=0, le=1, description="layer thickness, m")
    density_factor: float = Field(100.0, ge=1, le=1e6, description="layer density / rock density, -")
    damping: float = Field(0.95, ge=0, lt=1, description="local damping in the layer, -")
