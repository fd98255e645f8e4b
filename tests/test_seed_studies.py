"""The seed's chapter 5 and 6 studies built in (issue 18 item 8): each runs end to end through
`dempipe study sweep` at a tiny grade (the tests' 25 mm x 6 mm cut, the design's first and last
points, one replicate), and benchmarks/seed_studies.py renders its report from
the sweep's folder. What they measure at the demo's grade: benchmarks/<study>.md and
docs/studies/chapter-5.md."""

import importlib.util
import math
import tomllib
from pathlib import Path

import pytest
import tomli_w

import pandas as pd

from dempipe import sweep
from dempipe.errors import SimulationError
from dempipe.scenes import RunOptions
from tests.conftest import ROCK
from tests.scenes.test_cutting import SMALL_CUT

ROOT = Path(__file__).parent.parent
STUDIES = ["bhp-study", "cleaning-study", "table-5-1", "maurer-study", "window-fj-wob", "babatunde-study",
           "babatunde-rocks", "maurer-fj-study"]
# the tiny cut enters from the side at 1 mm: the rock then lies ahead of the cutter's entry long
# enough for table-5-1's 3 ms pressure ramp to end before the study region (6 mm at 1 m/s)
TINY = SMALL_CUT + ["cutter.start_depth=1e-3"]


def report_module():
    spec = importlib.util.spec_from_file_location("seed_studies", ROOT / "benchmarks" / "seed_studies.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tiny(name: str, folder: Path) -> Path:
    """The built-in study at the tiny grade: its scenario and its design's first and last points
    (a list design), the tests' cut, one replicate."""
    data = tomllib.loads(sweep.builtin_studies()[name].read_text())
    points = sweep.load(name).points
    fields = {f["field"] for f in data["factors"].values()}
    # the tiny grade's values win, but for the fields the design sets (maurer-study's material)
    data["set"] = data.get("set", []) + [o for o in TINY if o.split("=", 1)[0] not in fields]
    if "window.enabled=true" in data["set"]:  # the window test's 35 mm cut, 5 tiles of 5 mm (later values win)
        from tests.scenes.test_window_cut import WINDOW

        # on the study's own flat-joint rock (the one test of a flat-joint rock through the window), with
        # the flat-joint force-mode test's 8 mm cutter (tests/plugin/test_scenes_on_flatjoint.py: the 4 mm
        # one rode above this rock's surface at 45 kN/m), so the window's ahead: 2 mm of layer + its 7.5 mm
        # face + 1 mm
        data["set"] = [o for o in data["set"] if o != ROCK] + WINDOW + ["cutter.length=8e-3", "window.ahead=0.011"]
    data["replicates"] = 1
    data["design"] = {"kind": "list", "points": [points[0], points[-1]]}
    for f in data["factors"].values():
        f.pop("levels", None)
    path = folder / f"{name}.toml"
    path.write_text(tomli_w.dumps(data))
    return path


@pytest.mark.engine
@pytest.mark.parametrize("name", STUDIES)
def test_the_seed_studies_run_end_to_end_at_a_tiny_grade(tmp_path, cache_dir, name):
    try:
        folder = sweep.run_sweep(str(tiny(name, tmp_path)), RunOptions(runs_dir=tmp_path / "runs", cache_dir=cache_dir),
                                 jobs=2).path
    except SimulationError as exc:  # no point found a steady window: the tables and report are written
        assert "no point finished" in str(exc)
        folder = exc.run_dir
    table = pd.read_csv(folder / "sweep.csv", dtype={"reason": object})  # all-empty reasons would read as float
    assert len(table) == 2
    # every point ran its deck: a failure here may only be the tiny cut's verdict on what it measured
    # (no steady window; on medium-fj through the tiny window, a cutter thrown above the surface)
    for reason in table["reason"].fillna(""):
        assert reason == "" or any(v in reason for v in ("no drilling metrics", "not steady", "rode above the surface")), reason
    assert (folder / "report.html").exists() and (folder / "runs.csv").exists()
    module = report_module()
    if name == "bhp-study":
        text = module.bhp_study(folder)
    elif name == "cleaning-study":
        text = module.cleaning_study(folder, tmp_path / "fig" / "cleaning-study.png")
        assert (tmp_path / "fig" / "cleaning-study.png").stat().st_size > 0
    elif name == "maurer-study":
        text = module.maurer_study(folder)
    elif name == "window-fj-wob":
        text = module.window_fj_wob(folder)
    elif name == "babatunde-study":
        text = module.babatunde_study(folder)
    elif name == "babatunde-rocks":
        text = module.babatunde_rocks(folder, tmp_path / "fig" / "babatunde-rocks.png")
        assert (tmp_path / "fig" / "babatunde-rocks.png").stat().st_size > 0
    elif name == "maurer-fj-study":
        text = module.maurer_fj_study(folder)
    else:
        text = module.table_5_1(folder, ROOT.parent / "shared" / "reference" / "table_5_1_loose_sand.csv")
    assert text.startswith("Written by `python benchmarks/seed_studies.py") and "| " in text


@pytest.mark.engine  # resolves decks of a plugin rock (the demo's medium)
def test_the_built_in_studies_are_the_seed_s_levels():
    bhp = sweep.load("bhp-study")
    assert [p["pressure_Pa"] for p in bhp.points] == [0.0, 1e6, 2.5e6, 5e6, 7.5e6, 1e7]  # 0-10 MPa, 5.2.5
    cleaning = sweep.load("cleaning-study")
    assert [p["max_bonds"] for p in cleaning.points] == [0, 1, 2, 3, "any"]  # Figs 5.5, 5.6
    t51 = sweep.load("table-5-1")
    assert {(p["cutter_friction"], p["bonded"]) for p in t51.points} == {(0.5, True), (0.5, False), (0.1, True),
                                                                         (0.1, False)}
    # 3000 psi, Table 5-1's pressure, on every run
    assert all("bottom_hole.pressure=2.0684e7" in t.overrides for t in t51.tasks)
    maurer = sweep.load("maurer-study")
    # four WOB levels a rock, at the same WOB / UCS steps on every rock (the UCS targets, Table 6-1)
    ucs = {"weak": 21.59e6, "medium": 48.9e6, "strong": 90e6}
    steps = {}
    for p in maurer.points:
        steps.setdefault(p["material"], []).append(p["wob_N_per_m"] / ucs[p["material"]])
    assert set(steps) == set(ucs) and all(len(v) == 4 for v in steps.values())
    for v in steps.values():  # the levels are rounded to 100 N/m: 0.5 % of the weak rock's lowest
        assert v == pytest.approx(steps["medium"], rel=5e-3)
    babatunde = sweep.load("babatunde-study")
    # Table 5-2: 45, 55, 65 Hz x three powers, each at every WOB, and every WOB without a table
    wobs = sorted({p["wob_N_per_m"] for p in babatunde.points})
    assert len(wobs) >= 4 and wobs[-1] / wobs[0] == pytest.approx(129 / 45, rel=0.01)  # Table 5-2's span
    for p in babatunde.points:  # the power mapping: A = 0.225 mm sqrt(P / 4) (45 Hz / f)^1.5, P = 1, 2, 4
        if p["amplitude_m"] > 0:
            assert any(p["amplitude_m"] == pytest.approx(2.25e-4 * math.sqrt(q / 4) * (45 / p["frequency_Hz"]) ** 1.5,
                                                         rel=5e-4) for q in (1, 2, 4)), p
    assert len(babatunde.points) == len(wobs) * (1 + 3 * 3)
    assert all("shaking.frame=rock" in t.overrides for t in babatunde.tasks)
    window = sweep.load("window-fj-wob")
    # issue 16 item 6: >= 4 WOB levels, a cut >= 150 mm, on medium-fj, through the window
    assert len(window.points) >= 4 and all("window.enabled=true" in t.overrides for t in window.tasks)
    assert all("window.cut_length=0.15" in t.overrides and "material=medium-fj" in t.overrides for t in window.tasks)
    fj = sweep.load("maurer-fj-study")
    # issue 18 item 7: the four flat-joint concretes at >= 4 WOB levels, the same levels on every rock (the
    # seed's ROP against UCS^-2 at each WOB), through the window at babatunde-study's 45 Hz low power
    levels = {}
    for p in fj.points:
        levels.setdefault(p["material"], []).append(p["wob_N_per_m"])
    assert set(levels) == {"strong-fj", "medium-fj", "weak1-fj", "weak2-fj"}
    assert all(v == levels["medium-fj"] for v in levels.values()) and len(levels["medium-fj"]) >= 4
    low = min(p["amplitude_m"] for p in babatunde.points if p["amplitude_m"] > 0 and p["frequency_Hz"] == 45.0)
    assert all("window.enabled=true" in t.overrides and f"shaking.amplitude={low}" in t.overrides for t in fj.tasks)
    rocks = sweep.load("babatunde-rocks")
    # Figs 6.16, 6.19, 6.20: babatunde-study's 45 Hz column on the strong, medium and Weak1 concretes, the
    # table-less base on three specimens, each power on the specimen babatunde-study's ran on
    column = {(p["wob_N_per_m"], p["amplitude_m"]) for p in babatunde.points if p["frequency_Hz"] == 45.0}
    assert set(babatunde.spec.set) - {"material=medium-fj"} <= set(rocks.spec.set)  # the rock is a factor here
    assert "shaking.frequency=45.0" in rocks.spec.set
    for m in ("strong-fj", "medium-fj", "weak1-fj"):
        mine = [p for p in rocks.points if p["material"] == m]
        assert {(p["wob_N_per_m"], p["amplitude_m"]) for p in mine} == column
        assert sorted(p["rock_seed"] for p in mine if p["amplitude_m"] == 0) == sorted([1, 2, 3] * len(wobs))
        # each power on seed 1; at the top WOB, where every rock cuts, on the three specimens too
        top = max(wobs)
        assert all(p["rock_seed"] == 1 for p in mine if p["amplitude_m"] > 0 and p["wob_N_per_m"] < top)
        assert sorted(p["rock_seed"] for p in mine if p["amplitude_m"] > 0 and p["wob_N_per_m"] == top) == [1, 1, 1, 2, 2, 2, 3, 3, 3]
    # the same scenario, the same run folder: babatunde-study's 45 Hz medium-fj runs are this study's
    shared = {t.resolved.name for t in babatunde.tasks} & {t.resolved.name for t in rocks.tasks}
    assert len(shared) == len(column)


def test_the_sweep_command_s_help_names_every_built_in_study():
    text = (ROOT / "dempipe" / "cli.py").read_text()
    line = next(l for l in text.splitlines() if "def study_sweep(" in l)
    for name in sweep.builtin_studies():
        assert name in line, name


def test_a_whole_cut_reads_a_hand_built_cut(tmp_path):
    """`whole_cut` on a series built by hand (400 samples over 20-60 mm at 1 m/s): the tip 1 mm deep
    for the first 300 samples, 0.5 mm above the surface (no contact) for the last 100, the rock
    removed at 1 mm per metre of cut throughout. Hand values: mean depth (300 x 1 - 100 x 0.5) / 400 =
    0.625 mm, the removed depth 1 mm, the ROPs those depths over the 40 ms span, contact 0.75, above
    0.25; the trapezoid across the one step in depth moves the tip's ROP by < 0.5 %, the 1 % bound."""
    import json

    import numpy as np

    module = report_module()
    run = tmp_path / "cutting-hand"
    run.mkdir()
    surface, n = 0.03, 400
    x = np.linspace(0.02, 0.06, n)
    depth = np.where(np.arange(n) < 300, 1e-3, -0.5e-3)
    touching = (depth > 0).astype(float)
    rows = "\n".join(f"{xi} {xi} {surface - d} {-5e4 * c} {6e4 * c} {1e-3 * (xi - 0.02)}"
                     for xi, d, c in zip(x, depth, touching))
    (run / "cutting_series.txt").write_text("# time x y fx fy removed_area\n" + rows + "\n")
    (run / "cutting_start.json").write_text(json.dumps({"surface_y": surface}))
    (run / "cutting_end.json").write_text("{}")
    cut = module.whole_cut(tmp_path, run.name, 0.06)
    span = x[-1] - x[0]
    assert cut["doc_m"] == pytest.approx(0.625e-3, rel=1e-9)
    assert cut["removed_depth_m"] == pytest.approx(1e-3, rel=1e-9)
    assert cut["rop_removed_m_per_h"] == pytest.approx(1e-3 / span * 3600, rel=1e-9)
    assert cut["rop_m_per_h"] == pytest.approx(0.625e-3 / span * 3600, rel=1e-2)
    assert cut["contact_fraction"] == pytest.approx(0.75) and cut["above_fraction"] == pytest.approx(0.25)


def test_the_seed_s_vibration_finding_is_read_from_the_gains_per_mm():
    """proportionality and seed_pattern on hand-made gains per mm (power, value, 95 % half-width)."""
    module = report_module()
    kind, _ = module.proportionality([("low", 100.0, 50.0), ("medium", 120.0, 50.0), ("high", 90.0, 50.0)])
    assert kind == "proportional"  # one common value (70-140), every one above its interval
    kind, _ = module.proportionality([("low", 100.0, 10.0), ("medium", 300.0, 10.0)])
    assert kind == "differs"  # 90-110 and 290-310 share nothing
    kind, text = module.proportionality([("low", -100.0, 50.0), ("high", -80.0, 50.0)])
    assert kind == "not shown" and "slows the cut" in text
    assert module.proportionality([("low", 1.0, 1.0)]) == ("", "")  # one power: nothing to compare
    # a base on one specimen has no scatter to give a gain an interval: nothing is read from it
    assert module.proportionality([("low", 100.0, math.nan), ("high", 300.0, math.nan)]) == ("", "")
    assert module.seed_pattern(["proportional", "proportional", "differs"]).startswith("held")
    assert module.seed_pattern(["differs", "proportional"]).startswith("not held")
    assert module.seed_pattern(["proportional", "proportional"]).startswith("not held")  # never beyond a WOB
    assert module.seed_pattern(["not shown", ""]).startswith("not shown")


def test_a_gain_over_the_table_less_base_carries_both_scatters():
    """gain_interval on hand values: one table specimen against three base ones, t(2) s sqrt(1 + 1/3);
    two against three, Welch (its degrees of freedom by Welch-Satterthwaite, worked by hand)."""
    from scipy import stats

    module = report_module()
    g, h = module.gain_interval([1.0], [0.0, 2.0, 4.0])  # base mean 2, s = 2
    assert g == -1.0 and h == pytest.approx(stats.t.ppf(0.975, 2) * 2.0 * math.sqrt(4 / 3), rel=1e-12)
    g, h = module.gain_interval([1.0, 3.0], [0.0, 2.0, 4.0])  # s_t^2 / 2 = 1, s_b^2 / 3 = 4/3
    df = (7 / 3) ** 2 / (1 / 1 + (4 / 3) ** 2 / 2)
    assert g == 0.0 and h == pytest.approx(stats.t.ppf(0.975, df) * math.sqrt(7 / 3), rel=1e-12)
    assert math.isnan(module.gain_interval([1.0], [2.0])[1])  # a base on one specimen: no scatter to carry
