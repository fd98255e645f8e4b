"""Bottom-hole pressure (seed 5.2.5): a pressure on the rock's exposed surface that follows the
surface as it is cut (6.8 MPa on the top and the right side in chapter 4).

The surface is found in the deck every step, with no Python between runs: the rock is split into
columns of width ~ one max diameter; the highest disk of each column carries p x (column width)
downward. With `right_side`, rows of the same height split the rock and the rightmost disk of
each row carries p x (row height) toward -x. Columns tile the specimen's width exactly, so the
total load is p x (exposed length) whenever every column holds rock. The load is vertical on the
top and horizontal on the side: the groove's own walls get no sideways pressure (a simplification).
"""

from __future__ import annotations

import math

from pydantic import Field

from .base import Strict


class SurfacePressure(Strict):
    pressure: float = Field(0.0, ge=0, le=1e9, description="bottom-hole pressure on the exposed surface, Pa (0: off)")
    right_side: bool = Field(True, description="also on the right side (seed chapter 4)")
    ramp_time: float = Field(0.0, ge=0, le=10, description="the pressure rises linearly from 0 over this time, s "
                             "(0: applied at once); a loose rock needs one (seed 5.3.1.1, docs/scenes/loose-sand.md)")

    @staticmethod
    def tiling(length: float, max_diameter: float) -> tuple[int, float]:
        """Number of bins and their size, m: bins ~ one max diameter that tile `length` exactly."""
        n = max(1, math.ceil(length / max_diameter))
        return n, length / n
