"""Reader of LAMMPS data files written by `write_data` for atom_style bpm/sphere."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd


@dataclass
class DataFile:
    """Atoms (DataFrame sorted by id: id, type, mol, diameter, x, y, mass) and bonds (id1, id2)."""

    atoms: pd.DataFrame
    bonds: np.ndarray
    box: tuple[float, float, float, float]


def read_data(path: str | Path, thickness: float = 1.0) -> DataFile:
    """Read a bpm/sphere data file. The density column written by LAMMPS is mass over the
    3D sphere volume; the 2D disk mass is recovered as density * 4/3 pi r^3."""
    path = Path(path)
    lines = path.read_text().splitlines()
    box = [0.0, 0.0, 0.0, 0.0]
    sections: dict[str, list[str]] = {}
    current = None
    for number, line in enumerate(lines, 1):
        text = line.split("#")[0].strip()
        if not text:
            continue
        if text.endswith("xlo xhi"):
            box[0], box[1] = map(float, text.split()[:2])
        elif text.endswith("ylo yhi"):
            box[2], box[3] = map(float, text.split()[:2])
        elif text in ("Atoms", "Bonds", "Velocities", "Masses"):
            current = text
            sections[current] = []
        elif current is not None and text[0].isalpha():
            current = None
        elif current is not None:
            sections[current].append(text)
    if "Atoms" not in sections:
        raise ValueError(f"{path}: no Atoms section")
    arr = np.array([row.split()[:7] for row in sections["Atoms"]], dtype=float)
    atoms = pd.DataFrame({
        "id": arr[:, 0].astype(np.int64), "mol": arr[:, 1].astype(np.int64), "type": arr[:, 2].astype(np.int64),
        "diameter": arr[:, 3], "x": arr[:, 5], "y": arr[:, 6],
    })
    r = arr[:, 3] / 2
    atoms["mass"] = arr[:, 4] * 4.0 / 3.0 * math.pi * r ** 3 * thickness
    atoms = atoms.sort_values("id").reset_index(drop=True)
    bonds = np.array([row.split()[2:4] for row in sections.get("Bonds", [])], dtype=np.int64).reshape(-1, 2)
    return DataFile(atoms, bonds, tuple(box))
