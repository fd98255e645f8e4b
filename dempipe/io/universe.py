"""A dump as an MDAnalysis `Universe`, for users who want MDAnalysis's analyses.

    from dempipe.io.universe import as_universe

    u = as_universe("dump.specimen.lammpstrj")   # text, gzipped or binary: read by dempipe.io.dump
    u.atoms.positions, u.atoms.velocities, u.atoms.forces, u.atoms.radii, u.trajectory.n_frames

Needs MDAnalysis (``pip install 'dempipe[mdanalysis]'``) and a constant set of atoms: a dump
whose frames lose particles (cleaning, lost atoms) is refused, since a Universe has one atom
count; use `dempipe.io.dump.read_dump` for those. The frames are read by dempipe's reader (so
binary dumps work too) and handed to MDAnalysis's in-memory trajectory. MDAnalysis keeps
float32 and reads numbers as Angstrom and ps: dempipe's SI values pass through unchanged (m, m/s,
N), and ``u.trajectory.dt`` is the dump's time between frames in s where it has ``dump_modify
time yes``, else its time steps between frames. 2D dumps without ``z``, ``vz``, ``fz`` get zeros.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import FileFormatError
from .dump import read_dump


def as_universe(path: str | Path):
    """An MDAnalysis Universe of the dump's frames (see the module doc)."""
    try:
        import MDAnalysis as mda  # noqa: PLC0415 - an optional dependency
        from MDAnalysis.coordinates.memory import MemoryReader  # noqa: PLC0415
    except ImportError:
        raise ImportError("as_universe needs MDAnalysis: pip install 'dempipe[mdanalysis]'") from None
    path = Path(path)
    frames = read_dump(path)
    if not frames:
        raise FileFormatError(f"{path}: the dump has no frame", path)
    first = frames[0].atoms
    if "id" not in first or not {"x", "y"} <= set(first.columns):
        raise FileFormatError(f"{path}: a Universe needs the columns id, x, y; the dump has "
                              f"{' '.join(first.columns)}", path)
    ids = first["id"].to_numpy()
    for f in frames[1:]:
        if len(f.atoms) != len(ids) or not np.array_equal(f.atoms["id"].to_numpy(), ids):
            raise FileFormatError(f"{path}: frame at step {f.timestep} has {len(f.atoms)} atoms where step "
                                  f"{frames[0].timestep} has {len(ids)} (or other ids): an MDAnalysis Universe "
                                  "needs a constant atom set; read the dump with dempipe.io.dump.read_dump",
                                  path)

    def stack(names):
        if not any(n in first for n in names):
            return None
        return np.stack([np.column_stack([f.atoms[n].to_numpy() if n in f.atoms else np.zeros(len(ids))
                                          for n in names]) for f in frames]).astype(np.float32)

    positions = stack(("x", "y", "z"))
    dims = np.array([list(f.box[:, 1] - f.box[:, 0]) + [90.0, 90.0, 90.0] for f in frames], dtype=np.float32)
    if len(frames) > 1 and frames[0].time is not None and frames[1].time is not None:
        dt = frames[1].time - frames[0].time
    else:
        dt = float(frames[1].timestep - frames[0].timestep) if len(frames) > 1 else 1.0
    u = mda.Universe.empty(len(ids), trajectory=False)
    u.load_new(positions, format=MemoryReader, order="fac", dimensions=dims, dt=dt,
               velocities=stack(("vx", "vy", "vz")), forces=stack(("fx", "fy", "fz")))
    u.add_TopologyAttr("ids", ids)
    if "type" in first:
        u.add_TopologyAttr("types", first["type"].astype(str).to_numpy())
    if "radius" in first:
        u.add_TopologyAttr("radii", first["radius"].to_numpy())
    return u
