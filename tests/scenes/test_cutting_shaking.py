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


# the table in its own frame: 20 um at 200 Hz (4 periods over the 20 ms cut, under a tenth of the
# test rock's quarter-wave mode, 17.2 kHz at its 100 x density)
ROCK_FRAME = [f"shaking.amplitude={A}", "shaking.frequency=200", "shaking.frame=rock"]


def test_the_table_in_the_rock_s_frame_is_the_cutter_s_wob_oscillation():
    """d'Alembert: in the table's frame every body is pushed by -m y''; the cutter (mass M per
    metre) by M A w^2 sin(w t), so WOB(t) = wob - M A w^2 sin(w t). The deck is the table-less
    one but for that oscillation (the absorbing layer kept: the rock does not move)."""
    from dempipe.components.vibration import WobVibration

    plain = resolve("cutting-demo", SMALL_CUT).prepared.decks["in.lammps"]
    deck = resolve("cutting-demo", SMALL_CUT + ROCK_FRAME).prepared.decks["in.lammps"]
    mass = 2000.0  # SMALL_CUT's cutter.mass
    w = 2 * math.pi * 200
    same_load = resolve("cutting-demo", SMALL_CUT + [f"wob_vibration.amplitude={mass * A * w ** 2!r}",
                                                     "wob_vibration.frequency=200",
                                                     "wob_vibration.phase_deg=180"]).prepared.decks["in.lammps"]
    assert deck == same_load and deck != plain
    line = next(l for l in deck.splitlines() if "wob_per_disk equal" in l)
    amp = float(line.split("+")[1].split("*")[0])
    assert amp == pytest.approx(mass * A * w ** 2, rel=1e-12)  # 3.16 kN/m
    assert "3.141592653589793" in line  # the phase: the cutter is pushed up as the table rises
    vib = WobVibration(amplitude=amp, frequency=200.0, phase_deg=180.0)
    t = np.linspace(0.0, 0.01, 7)
    # the load's own form: wob - M A w^2 sin(w t) = wob + M y_table''(t)
    assert np.allclose(vib.wob(4e4, t), 4e4 + mass * (-A * w ** 2 * np.sin(w * t)), rtol=1e-12)
    assert "wiggle" not in deck and "pin_left" not in deck


@pytest.mark.parametrize("extra, message", [
    (["shaking.amplitude=2e-5"], r"shaking\.amplitude = 2e-05 m: a shaking table has no absorbing layer"),
    (SHAKEN[:2] + ["shaking.frequency=10"], r"shaking\.frequency = 10 Hz: its period 0\.1 s is longer than the cut"),
    # the cutter starts on the surface: the gap is one min diameter (0.6 mm)
    (SHAKEN[:1] + [f"shaking.frequency={F}", "shaking.amplitude=7e-4"], r"shaking\.amplitude = 0\.0007 m: not smaller than the gap"),
    (SHAKEN + ["shaking.pin_width=0.02"], r"shaking\.pin_width = 0\.02 m: two pins cover the whole rock"),
    (SHAKEN + ["window.enabled=true", "rock.width=0.005", "window.cut_length=0.035", "window.ahead=0.007",
               "window.tiles=5"], r"with window\.enabled: the lab frame's table .* shaking\.frame = \"rock\""),
    # the rock frame: force mode only, one WOB oscillation, the rock moving as one body
    (ROCK_FRAME + ["cutter.control=depth", "cutter.depth=5e-4"], r"shaking\.frame = \"rock\": .* force mode only"),
    (ROCK_FRAME + ["wob_vibration.amplitude=1000"], r"wob_vibration\.amplitude = 1000 N/m with shaking\.frame"),
    # the test rock (6 mm high, E 39.14 GPa, density 100 x 2291.7): c / 4H = 17.2 kHz, a tenth 1722 Hz
    (ROCK_FRAME[:1] + ["shaking.frequency=5000", "shaking.frame=rock"], r"no longer moves as one body .* allowed: <= 1722 Hz"),
])
def test_a_bad_table_is_refused_before_anything_runs(tmp_path, extra, message):
    with pytest.raises(InputError, match=message):
        execute("cutting-demo", SMALL_CUT + extra, RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()


def test_no_table_leaves_the_deck_as_it_was():
    deck = resolve("cutting-demo", SMALL_CUT).prepared.decks["in.lammps"]
    assert "fix             integrate rock" in deck and "wall_sides" in deck and "wiggle" not in deck
