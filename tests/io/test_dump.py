import pytest

from dempipe.io.dump import read_dump

FRAME = """ITEM: TIMESTEP
{step}
ITEM: NUMBER OF ATOMS
{n}
ITEM: BOX BOUNDS ff ff pp
0 1
0 1
-0.5 0.5
ITEM: ATOMS id type x y
{rows}"""


def test_frames_with_changing_atom_count_sorted_by_id(tmp_path):
    f = tmp_path / "d.lammpstrj"
    f.write_text(FRAME.format(step=0, n=3, rows="3 1 0.3 0\n1 1 0.1 0\n2 2 0.2 0\n")
                 + FRAME.format(step=10, n=2, rows="3 1 0.31 0\n1 1 0.11 0\n"))
    frames = read_dump(f)
    assert [s for s, _ in frames] == [0, 10]
    assert list(frames[0][1]["id"]) == [1, 2, 3] and list(frames[1][1]["id"]) == [1, 3]
    assert frames[1][1]["x"].iloc[1] == 0.31


def test_truncated_frame_is_an_error_naming_the_file(tmp_path):
    f = tmp_path / "d.lammpstrj"
    f.write_text(FRAME.format(step=0, n=3, rows="3 1 0.3 0\n"))
    with pytest.raises(ValueError, match="d.lammpstrj"):
        read_dump(f)
