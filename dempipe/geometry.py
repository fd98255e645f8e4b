"""Pure geometry of disk packings: touching pairs and contact counts (numpy in, numpy out)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def touching_pairs(x: np.ndarray, y: np.ndarray, radius: np.ndarray, extra: float = 0.0) -> np.ndarray:
    """Index pairs (i < j) whose centre distance is at most r_i + r_j + extra, shape (n, 2)."""
    pts = np.column_stack([x, y])
    tree = cKDTree(pts)
    cand = tree.query_pairs(2 * radius.max() + extra, output_type="ndarray")
    if len(cand) == 0:
        return cand.reshape(0, 2)
    i, j = cand[:, 0], cand[:, 1]
    d = np.hypot(x[i] - x[j], y[i] - y[j])
    keep = d <= radius[i] + radius[j] + extra
    out = np.sort(cand[keep], axis=1)
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def contact_counts(n: int, pairs: np.ndarray) -> np.ndarray:
    """Contacts per disk from a pair list."""
    return np.bincount(pairs.ravel(), minlength=n) if len(pairs) else np.zeros(n, dtype=int)


def porosity_2d(radius: np.ndarray, width: float, height: float) -> float:
    """1 - (disk area) / (box area)."""
    return 1.0 - float(np.sum(np.pi * radius ** 2)) / (width * height)
