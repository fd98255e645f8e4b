"""The plugin's break record reader (files as fix_dem_bond_state.cpp writes them; the engine-made
ones are read in tests/plugin)."""

import pytest

from dempipe.errors import FileFormatError
from dempipe.io.bond_breaks import read_bond_breaks

HEADER = "# time_s x_m y_m mode(1=segment_tension,2=segment_shear,3=joint_deleted) id_a id_b sigma_Pa tau_Pa segment\n"


def test_rows_sorted_by_time_modes_named(tmp_path):
    path = tmp_path / "breaks.txt"
    # two ranks' records, appended rank by rank: not in time order
    path.write_text(HEADER + "2e-06 0.001 0.002 2 5 9 -1e6 2.3e7 3\n1e-06 0.003 0.004 1 1 2 1e7 0 0\n"
                    "3e-06 0.001 0.002 3 5 9 0 0 -1\n")
    df = read_bond_breaks(path)
    assert list(df["mode"]) == ["tension", "shear", "deleted"]
    assert list(df["id_a"]) == [1, 5, 5] and df["id_a"].dtype.kind == "i"
    assert df.attrs["extra"] == "segment" and df["tau_Pa"][1] == 2.3e7


def test_empty_record_and_wrong_file(tmp_path):
    path = tmp_path / "breaks.txt"
    path.write_text(HEADER)
    assert len(read_bond_breaks(path)) == 0
    path.write_text("step x y\n1 2 3\n")
    with pytest.raises(FileFormatError, match="line 1"):
        read_bond_breaks(path)
