"""Does a windowed cut see its tiles' seams? (issue 16 item 2; docs/moving-window.md)

The moving window's rock is copies of one periodic specimen side by side, the seams at x = k W.
If a seam were weaker or stiffer than the bulk (missing or pre-stressed bonds), the cutter's forces
would differ while its edge passes one. This compares a force (or any series) sampled while the
edge is within `band` of a seam against the same series elsewhere.

Each pass of the edge through a seam's band is one contiguous stretch of the cut, and so is each
stretch between two bands: the stretches' means are the samples (one per stretch, nearly
independent where a stretch is longer than the force's correlation length, a chip), and each
side's mean carries Student's t interval over its stretches (`steady.student_ci`); the difference
carries Welch's. Pure: arrays in, numbers out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .steady import Interval, student_ci, welch_difference

__all__ = ["SeamSignature", "seam_signature"]


@dataclass(frozen=True)
class SeamSignature:
    near: Interval  # the mean over the stretches within `band` of a seam
    far: Interval  # over the stretches between the bands
    difference: float  # near - far
    half_width: float  # Welch's 95 % half-width of the difference

    @property
    def resolved(self) -> bool:
        """A seam signature: the difference is beyond its interval."""
        return abs(self.difference) > self.half_width


def seam_signature(x, values, seams, band: float, level: float = 0.95) -> SeamSignature:
    """The series `values` (sampled at edge positions `x`) near the `seams` (x of each) against
    elsewhere, stretch by stretch; only the stretches between the first seam's band and the last
    one's count as far (the cut before the first seam is the entry's)."""
    x, v = np.asarray(x, dtype=float), np.asarray(values, dtype=float)
    seams = np.sort(np.asarray(seams, dtype=float))
    if band <= 0 or len(seams) < 2 or np.any(np.diff(seams) <= 2 * band):
        raise ValueError(f"seams {seams} with band {band}: need two seams or more, more than 2 x band apart")
    near = [v[np.abs(x - s) <= band] for s in seams]
    far = [v[(x > a + band) & (x < b - band)] for a, b in zip(seams[:-1], seams[1:])]
    near_means = [s.mean() for s in near if s.size]
    far_means = [s.mean() for s in far if s.size]
    n, f = student_ci(near_means, level), student_ci(far_means, level)
    _, half = welch_difference(near_means, far_means, level)
    return SeamSignature(n, f, n.value - f.value, half)
