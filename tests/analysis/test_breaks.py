"""Break modes from bond records (analysis.breaks), on synthetic records with known answers."""

import numpy as np
import pandas as pd
import pytest

from dempipe.analysis.breaks import BondStrength, break_counts, break_ratios, find_breaks, plugin_break_counts, rotation_angles
from dempipe.io.dump import read_dump

S = BondStrength(normal_force=1000.0, shear_force=2000.0, bending_torque=1.0, bending_stiffness=100.0)


def disks(theta):
    ids = np.arange(1, len(theta) + 1)
    return pd.DataFrame({"id": ids, "x": ids * 1e-3, "y": 0.0,
                         "quatw": np.cos(np.asarray(theta) / 2), "quatk": np.sin(np.asarray(theta) / 2)})


def bonds(rows):
    return pd.DataFrame(rows, columns=["id1", "id2", "dx", "dy", "fx", "fy"])


def test_ratios_of_pure_loads():
    # disk 1 right of disk 2: a force on 1 pointing at 2 is tension; along y it is shear
    b = bonds([(1, 2, 1e-3, 0.0, -500.0, 0.0), (1, 2, 1e-3, 0.0, 0.0, 1000.0), (1, 2, 1e-3, 0.0, 300.0, 0.0)])
    r = break_ratios(b, pd.Series([0.0, 0.0], index=[1, 2]), S)
    assert r["normal_ratio"].tolist() == pytest.approx([0.5, 0.0, -0.3])
    assert r["shear_ratio"].tolist() == pytest.approx([0.0, 0.5, 0.0])
    assert r["criterion"].tolist() == pytest.approx([0.5, 0.5, 0.0])  # compression lowers B, never below 0


def test_bending_from_relative_rotation():
    theta = rotation_angles(disks([0.004, -0.002]))
    assert theta.to_numpy() == pytest.approx([0.004, -0.002])
    r = break_ratios(bonds([(1, 2, 1e-3, 0.0, 0.0, 0.0)]), theta, S)
    assert r["bending_ratio"].iloc[0] == pytest.approx(100.0 * 0.006 / 1.0)


def test_vanished_bonds_are_found_and_classified():
    t0 = disks([0.0, 0.0, 0.0, 0.0])
    rec0 = bonds([(1, 2, 1e-3, 0, -900.0, 0), (2, 3, 1e-3, 0, 0, 1900.0), (3, 4, 1e-3, 0, 10.0, 0)])
    rec1 = rec0.iloc[[2]]  # bonds 1-2 (tension) and 2-3 (shear) broke
    rec2 = rec0.iloc[[]]   # bond 3-4 broke while barely loaded at its last record
    out = find_breaks([(0, rec0), (10, rec1), (20, rec2)], [(0, t0), (10, t0), (20, t0)], S)
    modes = dict(zip(zip(out["id1"], out["id2"]), out["mode"]))
    assert modes == {(1, 2): "tensile", (2, 3): "shear", (3, 4): "unresolved"}
    assert out.loc[out["id1"] == 3, "step_after"].item() == 20
    assert out.loc[out["id1"] == 1, "x"].item() == pytest.approx(1.5e-3)
    assert break_counts(out) == {"bonds_broken_tensile": 1, "bonds_broken_shear": 1, "bonds_broken_unresolved": 1,
                                 "break_criterion_at_record_median": pytest.approx(0.9)}


def test_bending_counts_as_tensile():
    # PFC's parallel bond: bending puts the bond's edge in tension
    t1 = disks([0.004, -0.004])
    rec0 = bonds([(1, 2, 1e-3, 0, 0.0, 400.0)])
    out = find_breaks([(0, rec0), (5, rec0), (10, rec0.iloc[[]])], [(0, disks([0, 0])), (5, t1), (10, t1)], S)
    assert out["bending_ratio"].item() == pytest.approx(0.8) and out["mode"].item() == "tensile"


def test_dump_reader(tmp_path):
    f = tmp_path / "d.txt"
    f.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n2\nITEM: BOX BOUNDS ff ff pp\n0 1\n0 1\n-0.5 0.5\n"
                 "ITEM: ENTRIES id1 id2 fx\n1 2 0.5\n2 3 -1\n"
                 "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ENTRIES\n0\nITEM: BOX BOUNDS ff ff pp\n0 1\n0 1\n-0.5 0.5\n"
                 "ITEM: ENTRIES id1 id2 fx\n")
    (s0, a), (s1, b) = read_dump(f)
    assert (s0, s1) == (0, 10) and list(a.columns) == ["id1", "id2", "fx"]
    assert a["fx"].tolist() == [0.5, -1.0] and len(b) == 0


def plugin_record(modes, extra):
    df = pd.DataFrame({"time_s": np.arange(len(modes), dtype=float), "mode": modes})
    df.attrs["extra"] = extra
    return df


def test_plugin_counts_flat_joint_segments_and_deleted_joints():
    # a flat joint's segments break one by one; only deleted joints leave the bond count
    rec = plugin_record(["tension", "tension", "shear", "tension", "deleted"], "segment")
    got = plugin_break_counts(rec, bonds_broken=1)
    assert (got["cracks_tensile"], got["cracks_shear"], got["joints_deleted"]) == (3, 1, 1)
    assert got["bonds_broken_unrecorded"] == 0 and got["break_modes"] == "flat-joint segments"


def test_plugin_counts_parallel_bonds_one_break_each():
    rec = plugin_record(["tension", "shear", "shear"], "sigma_n_Pa")
    got = plugin_break_counts(rec, bonds_broken=4)  # one broke after the record was written
    assert (got["cracks_tensile"], got["cracks_shear"], got["joints_deleted"]) == (1, 2, 0)
    assert got["bonds_broken_unrecorded"] == 1 and got["break_modes"] == "parallel bonds"
