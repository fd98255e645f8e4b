"""Loose sand (seed 5.3.1; issue 18 item 3) on the real engine: the rock with every bond deleted,
and the bottom-hole pressure raised in steps instead of at once (the seed's stepwise
stabilisation, 5.3.1.1, in dempipe's terms)."""

import json

import pytest

from dempipe.errors import InputError
from dempipe.io.dump import read_dump
from dempipe.io.fix_print import read_fix_print
from dempipe.runs import execute
from dempipe.scenes import RunOptions
from tests.scenes.test_cutting import SMALL_CUT, cut_folder

SMALL_ROCK = [a for a in SMALL_CUT if a.startswith(("rock.", "material="))]
# the cutter 4 mm left of the rock, cutting 5 mm in at 1 mm depth under the seed's 3000 psi (Table
# 5-1): the first 4 ms are the rock alone under the pressure
LOOSE_CUT = ["rock.bonded=false", "cutter.control=depth", "cutter.depth=1e-3", "cutter.start_x=-0.004",
             "output.stop_before_wall=0.02", "output.dump_interval=5e-4", "bottom_hole.pressure=2.07e7"]


@pytest.mark.engine
def test_loose_sand_is_the_same_packing_with_no_bonds_and_nothing_to_release(tmp_path, cache_dir):
    """PFC's specimen keeps its packing's isotropic stress in its contacts, so deleting its bonds
    releases it (Fig. 5.10's explosion). dempipe's specimen shrinks every radius by half the largest
    overlap before bonding, so no contact is loaded: the loose specimen is the bonded one's packing
    (same disks, same porosity) with no bond, and its relaxation outside the vessel moves nothing."""
    opts = RunOptions(runs_dir=tmp_path, cache_dir=cache_dir)
    bonded = execute("specimen", SMALL_ROCK, opts).metrics
    loose = execute("specimen", SMALL_ROCK + ["rock.bonded=false"], opts).metrics
    assert loose["bonds_installed"] == 0 and bonded["bonds_installed"] > 0
    assert loose["disks"] == bonded["disks"] and loose["porosity_2d"] == pytest.approx(bonded["porosity_2d"], rel=1e-12)
    assert loose["residual_isotropic_stress_Pa"] == 0 and loose["kinetic_energy_relax_end_J_per_m"] == 0


# measured 2026-12-18 on this rock under 20.7 MPa along the surface's normal: the kinetic-energy
# peak before the cutter's first touch was 3.44 J/m with the pressure put at once, 0.38 / 0.28 /
# 0.20 J/m raised over 2 / 3 / 5 ms (the bonded rock at once: 0.18). 1 J/m sits between: at once
# fails it. (With the former load, the top disk of each 1.2 mm column: 4.4, 0.41 / 0.32 / 0.22, 0.15.)
RAMPED_PEAK_BOUND = 1.0  # J/m


@pytest.mark.engine
def test_a_pressure_raised_in_steps_does_not_strike_the_loose_rock(tmp_path, cache_dir):
    """20.7 MPa put at once on the loose rock's surface strikes it; raised linearly over 3 ms it
    does not (the bound above), and no disk leaves the rock. Once the pressure stands, the loose
    rock's kinetic energy is about twice the bonded rock's ringing under the same load (measured,
    3.5 ms to the touch, ramp 2 ms: mean 0.027 J/m against 0.013); while it still rises, the grains
    compact (0.04-0.05 J/m)."""
    folder = cut_folder(tmp_path, cache_dir, *LOOSE_CUT, "bottom_hole.ramp_time=0.003")
    s = read_fix_print(folder / "cutting_series.txt")
    before = s[s["time"] < s["time"][(s["fx"] != 0) | (s["fy"] != 0)].iloc[0]]  # up to the cutter's first touch
    assert before["time"].iloc[-1] > 3e-3 and before["ke"].max() < RAMPED_PEAK_BOUND
    start = json.loads((folder / "cutting_start.json").read_text())
    frames = [f for _, f in read_dump(folder / "dump.cutting.bin")]
    cutter_type = frames[0]["type"].max()
    n_rock = int((frames[0]["type"] < cutter_type).sum())
    for f in frames[:6]:  # every 0.5 ms up to 2.5 ms: the rock alone under the pressure
        rock = f["type"] < cutter_type
        assert int(rock.sum()) == n_rock
        # none thrown up past its surface or out past the left wall (a tenth of a disk's width)
        assert f["y"][rock].max() < start["surface_y"] + 6e-5 and f["x"][rock].min() > -6e-5


def test_a_ramp_still_rising_when_the_study_begins_is_refused(tmp_path):
    with pytest.raises(InputError, match=r"bottom_hole\.ramp_time"):
        execute("cutting-demo", SMALL_CUT + LOOSE_CUT + ["bottom_hole.ramp_time=0.05"],
                RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()
