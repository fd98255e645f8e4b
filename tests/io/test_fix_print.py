from dempipe.io.fix_print import read_fix_print


def test_columns_named_by_the_title(tmp_path):
    f = tmp_path / "series.txt"
    f.write_text("time axial_strain axial_stress\n0 0 0\n1e-6 2e-5 3.5e5\n")
    df = read_fix_print(f)
    assert list(df.columns) == ["time", "axial_strain", "axial_stress"]
    assert df["axial_stress"].iloc[-1] == 3.5e5 and len(df) == 2


def test_single_row(tmp_path):
    f = tmp_path / "s.txt"
    f.write_text("a b\n1 2\n")
    assert read_fix_print(f).shape == (1, 2)
