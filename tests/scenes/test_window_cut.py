"""The moving rock window in the cutting scene (issue 16; docs/moving-window.md): a small cut on
the real engine over a window of 5 tiles, each the test rock's periodic specimen of 5 mm x 6 mm at
0.6 mm disks, 30 mm of cut over a 25 mm window; and the window's inputs refused before anything
runs."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from dempipe.analysis.seams import seam_signature
from dempipe.errors import InputError
from dempipe.io.fix_print import read_fix_print
from dempipe.runs import execute, resolve
from dempipe.scenes import RunOptions
from tests.scenes.test_cutting import SMALL_CUT, cut_folder

TILE = 0.005
TILES = 5
AHEAD = 0.007  # the test cut's absorbing layer (2 mm) + its face height (3.76 mm) + one max diameter (1 mm)
WINDOW = [f"rock.width={TILE}", "window.enabled=true", f"window.tiles={TILES}", "window.cut_length=0.035",
          f"window.ahead={AHEAD}"]


@pytest.mark.parametrize("override,message", [
    ("window.ahead=0.005", r"window\.ahead = 0\.005 m: the cut would reach into the front's absorbing layer"),
    ("window.tiles=2", r"window\.tiles = 2 .* leave"),
    ("window.cut_length=0.004", r"window\.cut_length = 0\.004 m: not longer than one tile"),
    ("bottom_hole.pressure=1e6", r"bottom_hole\.right_side = true with window\.enabled"),
    ("window.every_steps=100000", r"window\.every_steps = 100000: the cutter moves"),
])
def test_a_window_that_cannot_hold_the_cut_is_refused_before_anything_runs(tmp_path, override, message):
    with pytest.raises(InputError, match=message):
        execute("cutting-demo", SMALL_CUT + WINDOW + [override], RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()


def test_the_window_off_renders_no_window():
    deck = resolve("cutting-demo", SMALL_CUT).prepared
    assert "window_" not in deck.decks["in.lammps"] and list(deck.decks) == ["in.lammps"]
    on = resolve("cutting-demo", SMALL_CUT + WINDOW).prepared
    assert "read_restart" not in on.decks["in.lammps"] and "window_advance.lammps" in on.decks


@pytest.mark.engine
def test_a_cut_longer_than_its_window(tmp_path, cache_dir):
    folder = cut_folder(tmp_path, cache_dir, *WINDOW)
    res = resolve("cutting-demo", SMALL_CUT + WINDOW)
    ctx = res.prepared.extra["context"]
    base, width = ctx["window"]["base"], ctx["window"]["width"]
    n = int(open(folder / "window_tile.lammps").read().split("tile_n equal")[1].split()[0])
    log = pd.read_csv(folder / "window_log.txt", sep=r"\s+")
    series = read_fix_print(folder / "cutting_series.txt")
    assert (folder / "cutting_end.json").exists()
    # advances: tile `next` arrives when the edge passes next x width - ahead, within one check's travel
    travel = ctx["cutter"]["vx"] * ctx["window"]["every"] * ctx["dt"]
    thresholds = [(TILES + k) * width - AHEAD for k in range(len(log))]
    assert len(log) == sum(t < series["x"].iloc[-1] - travel for t in thresholds) >= 2
    for (_, row), t in zip(log.iterrows(), thresholds):
        assert t <= row["tip_x"] <= t + travel + 1e-12
    assert list(log["next"]) == [TILES + 1 + k for k in range(len(log))]
    assert list(log["back"]) == [1 + k for k in range(len(log))]
    # the cost bound: never more rock than the window's tiles
    assert (log["atoms"] <= base + TILES * n).all()
    # nothing the window adds or deletes is counted as cut or lost: the removed area and the bonds lost
    # only grow (cleaning removes, bonds break), also across the advances
    assert (np.diff(series["removed_area"]) >= -1e-12 * TILE * 0.006).all()
    assert (np.diff(series["bonds_lost"]) >= 0).all()
    end = pd.read_json(folder / "cutting_end.json", typ="series")
    assert end["atoms"] <= base + TILES * n
    # no seam signature (issue 16 item 2): Fx and Fy while the edge is within a max diameter of a seam
    # (x = k W) equal those between the seams within Welch's 95 % interval over the stretches'
    # means (dempipe.analysis.seams). At this size the intervals are wide: on the four replicates
    # of benchmarks/window-equivalence.md (5 mm tiles, 2 mm deep) every |difference| was at most
    # 0.89 of its half-width (+-58 to +-352 kN/m), so this holds a seam to about a cut's own scatter;
    # the long flat-joint cuts (benchmarks/window-fj-wob.md) measure it more finely. The run is
    # deterministic: its outcome changes only with the code.
    seams = np.arange(1, int(series["x"].iloc[-1] / width) + 1) * width
    for force in ("fx", "fy"):
        sig = seam_signature(series["x"], series[force], seams, 1e-3)
        assert not sig.resolved, (force, sig)
    # `dempipe render --inputs` (a bare `lmp`'s folder, docs/cluster.md) stages the very decks and
    # files this run had: the specimen from the cache, the tile, its seam and sizes
    out = tmp_path / "rendered"
    res = subprocess.run([sys.executable, "-m", "dempipe.cli", "render", "cutting-demo", "--out", str(out),
                          "--inputs", "--cache-dir", str(cache_dir), *sum((["--set", s] for s in SMALL_CUT + WINDOW), [])],
                         capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    staged = ("specimen.restart", "tile.data", "window_seam.lammps", "window_tile.lammps")
    for name in staged:
        assert f"wrote {name}" in res.stderr
    for name in (*staged, "in.lammps", "window_advance.lammps"):
        assert (out / name).read_bytes() == (folder / name).read_bytes(), name


@pytest.mark.engine
def test_the_bottom_hole_pressure_follows_the_window(tmp_path, cache_dir):
    """The pressure's grid spans the window's side walls and is made again at each advance: the
    vertical load stays p x the window's width (not the cut's length), and before the cut it is
    that exactly (every column holds rock down to the bottom wall)."""
    p = 2e6
    folder = cut_folder(tmp_path, cache_dir, *WINDOW, f"bottom_hole.pressure={p}", "bottom_hole.right_side=false")
    tile = open(folder / "window_tile.lammps").read()
    reach = {k: float(tile.split(f"{k} equal")[1].split()[0]) for k in ("tile_left_reach", "tile_right_reach")}
    span = TILES * TILE + reach["tile_right_reach"] - reach["tile_left_reach"]
    series = read_fix_print(folder / "cutting_series.txt")
    log = pd.read_csv(folder / "window_log.txt", sep=r"\s+")
    assert len(log) >= 2  # the window advanced
    assert -series["pressure_load_y"].iloc[0] == pytest.approx(p * span, rel=1e-9)
    # after the last advance the grid is the new window's: the cutter covers ~1 mm of it and the
    # chips shield some more (measured -1.5 % on the fixed specimen's cut): within 5 %
    after = series[series["x"] > log["tip_x"].iloc[-1]]
    assert len(after) > 10
    assert abs(-after["pressure_load_y"].mean() - p * span) <= 0.05 * p * span
    # before the cut, between two closed walls, the sideways load is p x the difference of the rock's
    # heights at the two walls (the gaps beside them sealed): under one max diameter (1 mm here)
    assert abs(series["pressure_load_x"].iloc[0]) < p * 1e-3


@pytest.mark.engine
def test_a_window_cut_on_two_ranks(tmp_path, cache_dir):
    """The window on 2 MPI ranks in force mode (issue 16 item 7): the rigid cutter made again at each
    advance before the domains' `fix balance` (LAMMPS refuses a rigid fix after a fix that changes
    the domains), the domains cut to the rock: the box spans the whole cut, so without balancing one
    rank would own most of the disks (max / ave 1.58 on this cut, measured while building it)."""
    from dempipe.io.log import read_log
    from dempipe.errors import SimulationError

    try:
        folder = execute("cutting-demo", SMALL_CUT + WINDOW,
                         RunOptions(ranks=2, runs_dir=tmp_path, cache_dir=cache_dir)).path
    except SimulationError as exc:  # no steady window in 35 mm of this coarse rock is not this test's concern
        assert "no drilling metrics" in str(exc) or "not steady" in str(exc), exc
        folder = exc.run_dir
    assert (folder / "cutting_end.json").exists()
    assert len(pd.read_csv(folder / "window_log.txt", sep=r"\s+")) >= 2  # it advanced, twice at least
    chunks = [r for r in read_log(folder / "log.lammps").runs if r.complete and r.steps > 0 and r.procs == 2]
    imbalance = np.mean([r.nlocal[1] / r.nlocal[0] for r in chunks])
    # `fix balance` re-cuts the domains when max / ave passes 1.1 (its threshold), at each window check
    assert len(chunks) > 100 and imbalance <= 1.1, imbalance
