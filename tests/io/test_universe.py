import numpy as np
import pytest

from dempipe.errors import FileFormatError
from dempipe.io.dump import read_dump
from dempipe.io.universe import as_universe

mda = pytest.importorskip("MDAnalysis")


@pytest.mark.engine
def test_universe_of_the_constant_frames(lammps_outputs, tmp_path):
    # the first three frames (before delete_atoms) have one atom set
    frames = read_dump(lammps_outputs.binary)
    text = lammps_outputs.text.read_text()
    cut = text.index("ITEM: TIME\n0.15")
    (tmp_path / "before.txt").write_text(text[:cut])
    u = as_universe(tmp_path / "before.txt")
    assert u.atoms.n_atoms == 192 and u.trajectory.n_frames == 3
    u.trajectory[2]
    a = frames[2].atoms
    assert np.allclose(u.atoms.positions[:, :2], a[["x", "y"]], atol=1e-5)
    assert np.allclose(u.atoms.velocities[:, :2], a[["vx", "vy"]], rtol=1e-6)
    assert np.array_equal(u.atoms.ids, a["id"]) and u.trajectory.dt == pytest.approx(0.05)
    with pytest.raises(FileFormatError, match=f"frame at step 150 has {len(frames[3].atoms)} atoms where step 0 has 192"):
        as_universe(lammps_outputs.binary)
