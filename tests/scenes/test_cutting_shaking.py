"""The shaking table under the cut (seed 5.2.6, 5.3.2: Babatunde's tests vibrate the rock so that
its contact with the cutter vibrates under a constant WOB; issue 18 item 6's scene): the rock's
bottom layer moves with the table, y = A sin(2 pi f t), the side walls stand where the disks end,
two pins hold the top corners, and there is no absorbing layer. Bad tables are refused before
anything runs, naming the field and the limit."""

import math

import numpy as np
import pytest

from dempipe.errors import InputError
from dempipe.io.dump import read_dump
from dempipe.io.fix_print import read_fix_print
from dempipe.runs import execute, resolve
from dempipe.scenes import RunOptions
from tests.scenes.test_cutting import SMALL_CUT, cut_folder

A, F = 2e-5, 1100.0  # 20 um at 1.1 kHz: 22 periods over the tests' 20 ms cut, off the dumps' 2 ms
SHAKEN = ["damping_layer.enabled=false", f"shaking.amplitude={A}", f"shaking.frequency={F}"]


@pytest.mark.engine
def test_the_rock_s_bottom_layer_moves_with_the_table_under_the_cut(tmp_path, cache_dir):
    folder = cut_folder(tmp_path, cache_dir, *SHAKEN)
    deck = (folder / "in.lammps").read_text()
    assert "fix             integrate shaken" in deck and "wall_sides" not in deck and "pin_left" in deck
    series = read_fix_print(folder / "cutting_series.txt")
    # the series' table position is the prescribed motion (LAMMPS prints it with 6 digits)
    assert np.allclose(series["table_y"], A * np.sin(2 * math.pi * F * series["time"]), rtol=0, atol=1e-5 * A)
    frames = list(read_dump(folder / "dump.cutting.bin"))
    _, first = frames[0]
    cutter = first["type"].max()
    rock = first[first["type"] < cutter]
    bottom = rock[(rock["y"] - rock["radius"]) < (rock["y"] - rock["radius"]).min() + 6e-4]  # one max diameter
    assert len(bottom) >= 5
    dt = float(deck.split("timestep        ")[1].split()[0])
    moved = 0
    for step, frame in frames[1:]:
        f = frame.set_index("id").loc[bottom["id"]]
        table = A * math.sin(2 * math.pi * F * dt * step)
        # fix move wiggle sets their positions: the table's motion exactly (round-off), and x unmoved
        assert np.allclose(f["y"].to_numpy() - bottom["y"].to_numpy(), table, rtol=0, atol=1e-12)
        assert np.allclose(f["x"].to_numpy(), bottom["x"].to_numpy(), rtol=0, atol=1e-12)
        moved += abs(table) > 0.5 * A
    assert moved >= 1  # a frame caught the table away from its rest position


@pytest.mark.parametrize("extra, message", [
    (["shaking.amplitude=2e-5"], r"shaking\.amplitude = 2e-05 m: a shaking table has no absorbing layer"),
    (SHAKEN[:2] + ["shaking.frequency=10"], r"shaking\.frequency = 10 Hz: its period 0\.1 s is longer than the cut"),
    # the cutter starts on the surface: the gap is one min diameter (0.6 mm)
    (SHAKEN[:1] + [f"shaking.frequency={F}", "shaking.amplitude=7e-4"], r"shaking\.amplitude = 0\.0007 m: not smaller than the gap"),
    (SHAKEN + ["shaking.pin_width=0.02"], r"shaking\.pin_width = 0\.02 m: two pins cover the whole rock"),
])
def test_a_bad_table_is_refused_before_anything_runs(tmp_path, extra, message):
    with pytest.raises(InputError, match=message):
        execute("cutting-demo", SMALL_CUT + extra, RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()


def test_no_table_leaves_the_deck_as_it_was():
    deck = resolve("cutting-demo", SMALL_CUT).prepared.decks["in.lammps"]
    assert "fix             integrate rock" in deck and "wall_sides" in deck and "wiggle" not in deck
