"""Neighbour lists follow the particle size (guide, section 6).

A granular contact exists for centre distances below r_i + r_j, at most the largest diameter
d_max; a bond is kept in the ghost layer by the communication cutoff (the header). The skin is
0.15 d_max: with `check yes every 1` the list is rebuilt once any disk has moved skin / 2, so a
larger skin means fewer rebuilds but longer lists; 0.15 d_max lets a disk at 1 m/s (the cutter's
speed) travel about 500 steps of a typical 1e-7 s time step between rebuilds. The bin size is half
the nominal neighbour cutoff, (d_max + skin) / 2: LAMMPS's default is half the actual cutoff (seen
here: 0.560 mm for the demo, whose specimen's radii were scaled by 0.98 after packing, against
0.573 mm written), written out so the deck says it and it follows d_max, not the packing.
"""

from __future__ import annotations

SKIN_FRACTION = 0.15  # skin / largest disk diameter


def neighbor_settings(max_diameter: float) -> dict:
    """Skin and bin size (m) for disks up to max_diameter."""
    skin = SKIN_FRACTION * max_diameter
    return {"skin": skin, "binsize": 0.5 * (max_diameter + skin)}
