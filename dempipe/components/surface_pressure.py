"""Bottom-hole pressure (seed 5.2.5): a fluid pressure on the rock's exposed surface, along the
surface's local normal, that follows the surface as it is cut (6.8 MPa on the top and the right
side in chapter 4).

PFC finds the surface as a chain of contacting surface balls and loads each along the chain's
normal. dempipe's plugin fix `dem/surface/pressure` (dempipe/plugin/src) finds it on a grid:
every `every` steps the rock's disks, each dilated by `dilate` (so the narrow gaps between
neighbours seal, as the chain's contacts do), are rasterized on cells of `cell`; the fluid is
every uncovered cell reachable from the open top (and right side) of the container; every face
between a rock cell and the fluid carries p x face length, from the fluid into the rock, on the
disk that covers that cell most. Summed, the load on any body is p times its wetted boundary's
projection in each direction (a discrete divergence theorem): the groove's walls get their
sideways share, a closed chip none net, an enclosed pore none. The cutter keeps the fluid out
and carries no load; so do the closed side walls, within a max diameter of which nothing up to
the rock's height there is fluid (the walls stand where the disks end: the gaps beside them are
up to a radius wide and would otherwise fill).
"""

from __future__ import annotations

import math

from pydantic import Field

from .base import Strict

# the grid's cell and the disks' dilation, in min diameters. A quarter diameter resolves the
# surface to a fraction of the smallest grain, and seals gaps up to half a min diameter between
# neighbours (a relaxed packing's neighbours touch or nearly: its pores stay dry); measured on the
# stepped-surface test: a riser's load within 1 % of p x its height (tests/plugin/test_surface_pressure.py)
CELL_PER_DMIN = 0.25
DILATE_PER_DMIN = 0.25
# the surface is found again before the cutter has moved a quarter cell: its loads then lag the
# moving groove by less than the grid's own resolution
MOVE_PER_UPDATE_CELLS = 0.25


class SurfacePressure(Strict):
    pressure: float = Field(0.0, ge=0, le=1e9, description="bottom-hole pressure on the exposed surface, Pa (0: off)")
    right_side: bool = Field(True, description="the right side is open to the fluid too (seed chapter 4; "
                             "false with the moving window)")
    ramp_time: float = Field(0.0, ge=0, le=10, description="the pressure rises linearly from 0 over this time, s "
                             "(0: applied at once); a loose rock needs one (seed 5.3.1.1, docs/scenes/loose-sand.md)")

    def require_plugin(self) -> None:
        """The fix is dempipe's plugin's: refused before anything runs where it cannot be built."""
        from ..plugin import PluginUnavailable, plugin_path

        try:
            plugin_path()
        except PluginUnavailable as exc:
            raise PluginUnavailable(f"bottom_hole.pressure = {self.pressure:g} Pa: the pressure along the surface's "
                                    f"normal is dempipe's plugin fix dem/surface/pressure, which cannot be built "
                                    f"here ({exc}); allowed without it: 0") from None

    @staticmethod
    def grid(min_diameter: float) -> tuple[float, float]:
        """The plugin fix's cell size and dilation, m."""
        return CELL_PER_DMIN * min_diameter, DILATE_PER_DMIN * min_diameter

    @staticmethod
    def update_every(cell: float, speed: float, dt: float) -> int:
        """Steps between surface updates: the cutter (at `speed`, m/s) moves a quarter cell."""
        return max(1, math.floor(MOVE_PER_UPDATE_CELLS * cell / (speed * dt)))
