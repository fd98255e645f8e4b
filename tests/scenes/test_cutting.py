"""The cutting scene on the real engine, at a small size (25 mm x 6 mm, 0.6 mm disks, ~270)."""

import json

import numpy as np
import pytest

from dempipe.errors import InputError, SimulationError
from dempipe.io.dump import read_dump
from dempipe.io.fix_print import read_fix_print
from dempipe.runs import execute, resolve
from tests.conftest import ROCK
from tests.scenes.conftest import concurrently
from dempipe.scenes import RunOptions

SMALL_CUT = [
    "rock.width=0.025", "rock.height=0.006", "rock.min_diameter=6e-4",
    "cutter.length=0.004", "cutter.mass=2000.0", "cutter.wob=4e4", "cutter.start_depth=0.0",
    "cutter.wear_flat=5e-4", "damping_layer.thickness=0.002",
    "study.margin=0.004", "study.settle_window=0.002", "study.settle_hold=0.003", "study.settle_tolerance=0.5",
    "output.density_scale=100.0", "output.series_interval=1e-5", "output.dump_interval=2e-3", ROCK,
    # the tests' cuts keep the time-step factor their numbers were measured at (the demo uses 0.18)
    "output.dt_safety=0.15",
]


def cut(tmp_path, cache_dir, *extra):
    return execute("cutting-demo", SMALL_CUT + list(extra), RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))


def cut_folder(tmp_path, cache_dir, *extra):
    """A small cut's run folder even when its analysis finds no steady window or a window that does
    not carry the WOB (the run then fails, its files kept): for tests of what the deck does, read
    from its series, not of the steady-state metrics. The small test cuts mostly are not steady:
    25 mm of a coarse rock, the cutter falling through the chips it throws."""
    try:
        return cut(tmp_path, cache_dir, *extra).path
    except SimulationError as exc:
        if "no drilling metrics" not in str(exc) and "not steady" not in str(exc):
            raise
        return exc.run_dir


def tail_mean(series, column, start=0.5):
    part = series[series["time"] >= start * series["time"].iloc[-1]]
    return float(part[column].mean())


@pytest.mark.parametrize("override,field", [
    ("cutter.back_rake_deg=0", "cutter.back_rake_deg"),
    ("cutter.back_rake_deg=90", "cutter.back_rake_deg"),
    ("cutter.length=0.03", "longer than the specimen"),
    ("cutter.wob=-1", "cutter.wob"),
    ("cutter.mass=-5", "cutter.mass"),
    ("study.margin=0.03", "study region is empty"),
])
def test_bad_cutting_input_is_refused_before_anything_runs(tmp_path, override, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        execute("cutting-demo", SMALL_CUT + [override], RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()


def test_deck_holds_only_what_the_scene_uses():
    on = resolve("cutting-demo", SMALL_CUT).prepared.decks["in.lammps"]
    off = resolve("cutting-demo", SMALL_CUT + ["cleaning.enabled=false", "damping_layer.enabled=false",
                                               "cutter.control=depth"]).prepared.decks["in.lammps"]
    assert "delete_atoms" in on and "damp_layer" in on and "addforce" in on
    assert "delete_atoms" not in off and "damp_layer" not in off and "addforce" not in off
    assert "fix             path cutter move linear" in off


@pytest.mark.engine
def test_cutter_keeps_vx_does_not_rotate_and_sinks_in_free_flight(tmp_path, cache_dir):
    # start 4 mm left of the rock at surface height: free flight under the WOB first
    folder = cut_folder(tmp_path, cache_dir, "cutter.start_x=-0.004", "cutter.wob=6e4")
    s = read_fix_print(folder / "cutting_series.txt")
    assert np.max(np.abs(s["vx"] - 1.0)) < 0.01
    free = s[(s["x"] < -0.001) & (s["time"] > 0)]
    a = 6e4 / 2000.0
    assert len(free) > 10
    assert np.allclose(free["vy"], -a * free["time"], rtol=0.01, atol=1e-6)
    assert (free[["fx", "fy"]].abs().to_numpy() < 1e-9).all()
    # never through the walls: the edge stays above the bottom and left of the right wall
    assert s["y"].min() > 0 and s["x"].max() < 0.025
    # no rotation: the cutter's disks keep their shape (first and last dump)
    frames = read_dump(folder / "dump.cutting.bin")
    tool = frames[0][1]["type"].max()
    first, last = (f[f["type"] == tool][["x", "y"]].to_numpy() for _, f in (frames[0], frames[-1]))
    assert np.allclose(last - last.mean(axis=0), first - first.mean(axis=0), atol=1e-8)
    rock = frames[-1][1][frames[-1][1]["type"] != tool]
    assert rock["x"].min() > -1e-4 and rock["x"].max() < 0.025 + 1e-4 and rock["y"].min() > -1e-4


def test_an_entry_ramp_is_in_the_deck_only_when_asked_for_and_only_in_force_mode(tmp_path):
    plain = resolve("cutting-demo", SMALL_CUT).prepared.decks["in.lammps"]
    ramped = resolve("cutting-demo", SMALL_CUT + ["cutter.entry_ramp_time=2e-3"]).prepared.decks["in.lammps"]
    assert "NULL NULL units box" not in plain and plain.count("\nrun ") == 2  # run 0, then the cut
    assert ramped.count("NULL NULL units box") == 20 and ramped.count("\nrun ") == 2 + 19  # each stage, then vx
    with pytest.raises(InputError, match=r"cutter\.entry_ramp_time"):
        execute("cutting-demo", SMALL_CUT + ["cutter.control=depth", "cutter.entry_ramp_time=2e-3"],
                RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()


@pytest.mark.engine
def test_an_entry_ramp_raises_vx_in_equal_steps_and_the_cut_still_ends_at_its_stop(tmp_path, cache_dir):
    ramp = 2e-3
    run = cut(tmp_path, cache_dir, "cutter.start_x=-0.004", "cutter.wob=6e4", f"cutter.entry_ramp_time={ramp}")
    s = read_fix_print(run.path / "cutting_series.txt")
    for k in range(1, 20):  # stage k runs at k/20 of vx, from (k-1) ramp/20 to k ramp/20
        inside = s[(s["time"] > (k - 1 + 0.1) * ramp / 20) & (s["time"] < (k - 0.1) * ramp / 20)]
        assert len(inside) > 0 and np.allclose(inside["vx"], k / 20, rtol=1e-9)
    assert np.allclose(s[s["time"] > ramp]["vx"], 1.0) and run.metrics["max_vx_error"] < 1e-9
    # the cut's length does not change: the ramp's shorter travel is made up at full speed
    sc = resolve("cutting-demo", SMALL_CUT).scenario
    x_stop = sc.rock.width - sc.output.stop_before_wall
    assert s["x"].iloc[-1] == pytest.approx(x_stop, abs=1.5e-5)  # the last sample: 1e-5 s apart at 1 m/s


@pytest.mark.engine
def test_depth_of_cut_grows_with_wob(tmp_path, cache_dir):
    docs = []
    # side by side on the 2 cores, each in its own runs folder (one generates the specimen, the
    # others wait on its cache entry and load it)
    folders = concurrently(*[lambda wob=wob: cut_folder(tmp_path / f"w{wob:g}", cache_dir, f"cutter.wob={wob}")
                             for wob in (1e4, 4e4, 1.6e5)])
    for folder in folders:
        s = read_fix_print(folder / "cutting_series.txt")
        surface = json.loads((folder / "cutting_start.json").read_text())["surface_y"]
        docs.append(surface - tail_mean(s, "y"))
    assert docs[0] < docs[1] < docs[2], docs


@pytest.mark.engine
def test_depth_mode_force_grows_with_depth(tmp_path, cache_dir):
    fy = []
    runs = concurrently(*[lambda depth=depth: cut(tmp_path / f"d{depth:g}", cache_dir, "cutter.control=depth",
                                                  f"cutter.depth={depth}") for depth in (3e-4, 1.2e-3)])
    for run in runs:
        s = read_fix_print(run.path / "cutting_series.txt")
        assert np.allclose(s["vx"], 1.0) and np.ptp(s["y"]) < 1e-12  # the prescribed path
        fy.append(tail_mean(s, "fy", 0.3))
        m = run.metrics
        # by hand from the series: the path is prescribed (vx constant, y fixed), so Eq. 4.1's
        # advance weights are equal and the DOC is the set depth below the surface: MSE_x =
        # mean Fx over the window / DOC. rel 0.02: the window's two end samples' weights
        # (of >= 100 samples), against a factor or a swapped Fx/Fy column
        surface = json.loads((run.path / "cutting_start.json").read_text())["surface_y"]
        win = (s["x"] >= m["x_start_m"]) & (s["x"] <= m["x_end_m"])
        assert win.sum() >= 100
        assert m["mse_x_Pa"] == pytest.approx(abs(s["fx"][win].mean()) / (surface - s["y"].iloc[0]), rel=0.02)
        assert m["mean_doc_m"] == pytest.approx(surface - s["y"].iloc[0], rel=1e-6)
    assert fy[0] < fy[1], fy


@pytest.mark.engine
def test_a_blow_up_fails_with_its_reason(tmp_path, cache_dir):
    with pytest.raises(SimulationError, match="halt"):
        cut(tmp_path, cache_dir, "output.ke_limit_factor=1e-12")
    (folder,) = [p for p in tmp_path.iterdir() if p.name.startswith("cutting-")]
    status = json.loads((folder / "status.json").read_text())
    assert status["state"] == "failed" and "halt" in status["reason"]
    assert not (folder / "metrics.json").exists()


def test_a_cut_that_did_not_cut_is_not_done():
    from dempipe.scenes.cutting import check_cut

    check_cut({"mean_doc_m": 1e-3, "mean_fx_N_per_m": -1e4})
    with pytest.raises(SimulationError, match="above the surface"):
        check_cut({"mean_doc_m": -2e-3, "mean_fx_N_per_m": 0.0})
    with pytest.raises(SimulationError, match="did not cut"):
        check_cut({"mean_doc_m": 1e-3, "mean_fx_N_per_m": 0.0})


@pytest.mark.engine
@pytest.mark.parametrize("max_bonds", [0, 2])
def test_cleaning_removes_only_inside_its_region_and_only_loose_disks(tmp_path, cache_dir, max_bonds):
    run = cut(tmp_path, cache_dir, "cutter.control=depth", "cutter.depth=1.2e-3", f"cleaning.max_bonds={max_bonds}",
              "cleaning.every_steps=200")
    ctx_y = 0.006 + 5e-4  # rock.height + cleaning.height
    log = read_fix_print(run.path / "cleaning_log.txt")
    removed = log[log["removed"] > 0]
    assert len(removed) > 0 and removed["removed"].sum() > 0
    assert (removed["max_bonds"] <= max_bonds).all()
    assert (removed["y_min"] >= ctx_y - 1e-12).all()
    deck = (run.path / "in.lammps").read_text()
    lo, hi = (float(v) for v in deck.split("region          clean block ")[1].split()[:2])
    assert (removed["x_min"] >= lo + removed["region_dx"] - 1e-12).all()
    assert (removed["x_max"] <= hi + removed["region_dx"] + 1e-12).all()
    m = run.metrics
    assert m["removed_area_total_m2"] > 0


@pytest.mark.engine
def test_bottom_hole_pressure_adds_up_to_pressure_times_exposed_length(tmp_path, cache_dir):
    """The load along the surface's normal (the plugin's fix; its own tests are on hand-built
    lattices, tests/plugin/test_surface_pressure.py) on the real specimen as it is cut."""
    p, w, h, depth = 2e6, 0.025, 0.006, 1e-3
    run = cut(tmp_path, cache_dir, "cutter.control=depth", f"cutter.depth={depth}", f"bottom_hole.pressure={p}")
    s = read_fix_print(run.path / "cutting_series.txt")
    first = s.iloc[0]
    # before the cut every column holds rock down to the bottom wall: the vertical load is p x the
    # width exactly (the divergence theorem on the grid)
    assert -first["pressure_load_y"] == pytest.approx(p * w, rel=1e-9)
    # the right side's pressure and the surface's sideways shares push the rock against the left
    # wall (the gap beside it sealed): p x the height of rock there, the specimen's height to within
    # its rough top (a min diameter, 0.6 mm of 6) below, and above it the dilation and a cell (a
    # quarter min diameter each); measured 6.13 mm
    assert p * (h - 6e-4) <= -first["pressure_load_x"] <= p * (h + 3e-4)
    # while the cutter covers part of the top (its wear flat and what the chip shields, ~1 mm of 25,
    # measured -1.5 %) the mean vertical load stays within 5 % of p x the width
    assert abs(-s["pressure_load_y"].mean() - p * w) <= 0.05 * p * w
    # the fluid stays on the surface: the wetted length (the faces' |dx| + |dy|) is at least the
    # top and the right side, and at most the Manhattan length of a surface of semicircular bumps
    # (pi/2 x sqrt 2 its span); a fluid inside the pores would add their perimeters (measured
    # 40-52 mm against the bound's 73)
    span = w + h + 2 * depth
    assert (s["wetted_length"] >= w + h).all() and (s["wetted_length"] <= np.pi / 2 * np.sqrt(2) * span).all()
    assert "bhp" not in resolve("cutting-demo", SMALL_CUT).prepared.decks["in.lammps"]  # 0 = off


def test_particle_dump_is_binary_unless_text_is_asked_for():
    binary = resolve("cutting-demo", SMALL_CUT).prepared.decks["in.lammps"]
    text = resolve("cutting-demo", SMALL_CUT + ["output.dump_format=text"]).prepared.decks["in.lammps"]
    assert "dump.cutting.bin" in binary and "format float" not in binary.split("dump            particles")[1]
    assert "dump.cutting.lammpstrj" in text and "format float %.10g" in text
    with pytest.raises(InputError, match="dump_format"):
        resolve("cutting-demo", SMALL_CUT + ["output.dump_format=xyz"])


# the WOB oscillating (dempipe.components.vibration): a cutter that starts 8 mm left of the rock
# flies free for ~8 ms, 8 periods at 1 kHz, before it touches rock; the cut stops 5 mm into it
VIBRATING = ["cutter.start_depth=1e-3", "cutter.start_x=-0.008", "output.stop_before_wall=0.02",
             "wob_vibration.amplitude=2e4", "wob_vibration.frequency=1000"]


@pytest.mark.parametrize("override,field", [
    ("wob_vibration.frequency=1e7", "shorter than 20 time steps"),
    ("wob_vibration.frequency=1", "longer than the cut"),
    ("cutter.control=depth", "force mode only"),
    ("wob_vibration.amplitude=-1", "wob_vibration.amplitude"),
])
def test_a_wob_oscillation_the_deck_cannot_carry_is_refused_before_anything_runs(tmp_path, override, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        execute("cutting-demo", SMALL_CUT + VIBRATING + [override], RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()


@pytest.mark.engine
def test_an_oscillating_wob_drives_the_free_flying_cutter_by_its_integral(tmp_path, cache_dir):
    """Before first contact M dvy/dt = -WOB(t) exactly (no other vertical force on the rigid body):
    vy follows the WOB's integral (WobVibration.free_flight_vy) within 1 % (the issue's bound) of
    the oscillation's own swing in vy, 2 amplitude / (M w) = 3.2 mm/s, which is 2 % of the fall's:
    a WOB that did not oscillate, or at another frequency or phase, misses it by the whole swing.
    Measured 2026-12-17: 3.3e-10 m/s (velocity Verlet on a force of time: error ~ (w dt)^2)."""
    from dempipe.components.vibration import WobVibration

    s = read_fix_print(cut_folder(tmp_path, cache_dir, *VIBRATING) / "cutting_series.txt")
    free = s[: int(np.argmax((s["fx"] != 0) | (s["fy"] != 0)))]  # up to the first rock force
    assert len(free) >= 100 and free["time"].iloc[-1] - free["time"].iloc[0] > 5e-3  # 5 periods at least
    vib = WobVibration(amplitude=2e4, frequency=1000.0)
    swing = 2 * vib.amplitude / (2000.0 * vib.omega)
    vy, t0 = free["vy"].to_numpy(), free["vy"].iloc[0]
    assert np.max(np.abs(vy - vib.free_flight_vy(4e4, 2000.0, free["time"], vy0=t0))) < 0.01 * swing
    constant = WobVibration().free_flight_vy(4e4, 2000.0, free["time"], vy0=t0)
    assert np.max(np.abs(vy - constant)) == pytest.approx(swing, rel=0.01)
