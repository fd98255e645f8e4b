"""The specimen's size and resolution (seed 3.3): a box of polydisperse disks."""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from .base import Strict


class Rock(Strict):
    """Specimen geometry and particle size distribution; lengths in m."""

    width: float = Field(0.02, gt=0, le=10, description="specimen width, m")
    height: float = Field(0.01, gt=0, le=10, description="specimen height, m")
    min_diameter: float = Field(5e-4, gt=0, le=1, description="minimum disk diameter, m")
    diameter_ratio: float = Field(1.66, ge=1, le=10, description="max/min diameter, -")
    size_classes: int = Field(
        8, ge=1, le=16,
        description="number of equally likely diameters from min to max (uniform distribution); "
        "discrete sizes make the bonding window exact per class pair",
    )
    creation_porosity: float = Field(
        0.16, gt=0, lt=0.5, description="2D porosity the disk count aims at, -; PFC aims at 8 % and then shrinks radii, which here moved the minimum diameter by 6 %"
    )
    seed: int = Field(1, ge=1, le=2**30, description="random seed of disk placement")
    periodic_x: bool = Field(
        False, description="specimen scene only: pack and bond in a box periodic in x (vessel walls top and bottom "
        "only), so bonds across the x boundary are made like any other; the tiles of the moving rock window "
        "(docs/moving-window.md, issue 16) are cut from it"
    )
    bonded: bool = Field(
        True, description="false: loose sand, the same packing with no bonds (seed 5.3.1, Ledgerwood's rock with "
        "every bond deleted); its contacts start open, so nothing is released; cut it under a bottom-hole "
        "pressure raised in steps (bottom_hole.ramp_time)")

    @property
    def max_diameter(self) -> float:
        return self.min_diameter * self.diameter_ratio

    @model_validator(mode="after")
    def _specimen_holds_particles(self):
        # A specimen must hold several of its largest disks across its smaller side.
        small = min(self.width, self.height)
        if small < 4 * self.max_diameter:
            raise ValueError(
                f"specimen {self.width} m x {self.height} m is too small for disks up to "
                f"{self.max_diameter:.3g} m: its smaller side must be at least 4 max diameters "
                f"({4 * self.max_diameter:.3g} m)"
            )
        if self.disk_count() > 2_000_000:
            raise ValueError(f"{self.disk_count()} disks: more than the 2,000,000 allowed")
        return self

    def class_diameters(self) -> list[float]:
        """Final diameters of the size classes, evenly spaced from min to max, m."""
        k = self.size_classes
        if k == 1:
            return [self.min_diameter]
        step = (self.max_diameter - self.min_diameter) / (k - 1)
        return [self.min_diameter + i * step for i in range(k)]

    def disk_count(self) -> int:
        """Disks to create so that their final area fills (1 - creation_porosity) of the box."""
        ds = self.class_diameters()
        mean_area = sum(math.pi * d * d / 4 for d in ds) / len(ds)
        return max(len(ds), round((1 - self.creation_porosity) * self.width * self.height / mean_area))

    def mean_radius(self) -> float:
        ds = self.class_diameters()
        return sum(ds) / len(ds) / 2
