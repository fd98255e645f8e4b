"""Cuttings cleaning (seed 5.2.4): a region moving with the cutter removes the rock it holds.

The region spans from the back of the cutter to `ahead` metres in front of its edge, from
`height` above the original surface upward; disks in it with at most `max_bonds` bonds left
(0, 1, 2, or "any") are deleted every `every_steps` steps (`run N every M`, no Python between).
"""

from __future__ import annotations

from typing import Literal, Union

from pydantic import Field

from .base import Strict


class Cleaning(Strict):
    enabled: bool = Field(True, description="remove cuttings")
    max_bonds: Union[Literal[0, 1, 2, 3], Literal["any"]] = Field(
        1, description="remove disks with at most this many bonds left: 0, 1, 2, 3 or 'any'"
    )
    ahead: float = Field(0.002, ge=0, le=1, description="region reach ahead of the cutting edge, m")
    height: float = Field(5e-4, ge=0, le=1, description="region bottom above the original surface, m (seed: 0.5 mm)")
    every_steps: int = Field(500, ge=1, le=10_000_000, description="steps between cleanings")
