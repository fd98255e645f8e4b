"""benchmarks/chapter4_doe.py on hand-built cuts: the fit takes every finished cut as a row, the
trends' verdicts, and the fewest replicates that resolve each (issue 17 item 4). The responses
are built so that each verdict is known without a fit: a response that depends on the load only
through (x^2 - 2/3) (x the load coded -1, 0, 1) is orthogonal, over the full 3 x 3 x 3 design, to
every term of Eq. 4.2, so its load coefficient is exactly 0 and its interval holds 0."""

import importlib.util
import itertools
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tomli_w

ROOT = Path(__file__).parent.parent
spec = importlib.util.spec_from_file_location("chapter4_doe", ROOT / "benchmarks" / "chapter4_doe.py")
doe = importlib.util.module_from_spec(spec)
spec.loader.exec_module(doe)
TABLE_4_1 = ROOT.parent / "shared" / "reference" / "table_4_1_cutting_doe.csv"


def cuts(replicate: int, mse_slope: float) -> list[dict]:
    """27 finished cuts: DOC = 2 + 0.05 load - vx (+ a small orthogonal wobble: a residual to fit),
    MSE = 30 + mse_slope (load - 60 kN/m) + 2 (x^2 - 2/3)."""
    rows = []
    for p, (vx, mass, wob) in enumerate(itertools.product([0.5, 1.0, 1.5], [2e3, 11e3, 20e3], [48e3, 60e3, 72e3])):
        x = (wob - 60e3) / 12e3
        wobble = x * x - 2.0 / 3.0
        rows.append({"point": p + 1, "replicate": replicate, "seed": replicate, "vx_m_per_s": vx,
                     "mass_kg_per_m": mass, "wob_N_per_m": wob, "state": "done", "reason": "", "wall_time_s": 60.0,
                     "run": f"cutting-{p}-{replicate}",
                     "mean_doc_m": (2.0 + 0.05 * wob / 1e3 - vx + 0.01 * wobble) / 1e3,
                     "mse_x_Pa": (30.0 + mse_slope * (wob - 60e3) / 1e3 + 2.0 * wobble) * 1e6})
    return rows


def test_fewest_replicates_is_where_the_trend_stays_resolved():
    flat = doe.fits_of(doe.seed_units(pd.DataFrame(cuts(1, 0.0))))
    sloped = doe.fits_of(doe.seed_units(pd.DataFrame(cuts(1, 0.5))))
    term, sign = "vertical_load_kN", +1
    # the hand-built verdicts first: exactly 0 (holds 0), and a slope the wobble cannot hide
    assert flat["mse_MPa"].coefficients.loc[term, "estimate"] == pytest.approx(0.0, abs=1e-9)  # round-off of 0
    assert doe.verdict(flat["mse_MPa"], term, sign) == "not resolved"
    assert doe.verdict(sloped["mse_MPa"], term, sign) == "held"
    assert doe.verdict(flat["doc_mm"], "vx_m_per_s", -1) == "held"
    series = lambda *fits: [(k + 1, 27 * (k + 1), f) for k, f in enumerate(fits)]
    assert doe.fewest(series(flat, sloped, sloped), "mse_MPa", term, sign) == 2
    assert doe.fewest(series(sloped, flat, sloped), "mse_MPa", term, sign) == 3  # must stay resolved
    assert doe.fewest(series(sloped, flat), "mse_MPa", term, sign) is None
    assert doe.fewest(series(flat, flat), "doc_mm", "vx_m_per_s", -1) == 1
    # a trend reversed on the first replicates and held on all of them is held from where it turns
    assert doe.verdict(sloped["mse_MPa"], term, -1) == "reversed"
    assert doe.fewest(series(sloped, sloped, sloped), "mse_MPa", term, -1) == 1  # reversed throughout
    reversed_then_held = [(1, 27, sloped), (2, 54, doe.fits_of(doe.seed_units(pd.DataFrame(cuts(1, -0.5)))))]
    assert doe.verdict(reversed_then_held[1][2]["mse_MPa"], term, -1) == "held"
    assert doe.fewest(reversed_then_held, "mse_MPa", term, -1) == 2


def test_the_report_fits_every_cut_and_counts_the_failures(tmp_path):
    rows = cuts(1, 0.0) + cuts(2, 0.5) + cuts(3, 0.5)
    reasons = {1: "cutting: the cutter was buried: its edge went 0.008 m below the surface",
               2: "cutting: no drilling metrics: no steady window: MSER-5 finds depth of cut still in its warm-up",
               3: "cutting: not steady: over the window the mean Fy is 3.11 x the WOB"}
    for r in rows:  # point 5 fails in each replicate, each time for another reason
        if r["point"] == 5:
            r.update(state="failed", reason=reasons[r["replicate"]], mean_doc_m=None, mse_x_Pa=None)
    pd.DataFrame(rows).to_csv(tmp_path / "runs.csv", index=False)
    (tmp_path / "study.toml").write_text(tomli_w.dumps({"scenario": "cutting-demo", "replicates": 3}))
    # without point 5 (the middle load) the design stays symmetric in the load, so the first
    # replicate's load term is still 0 and its interval holds it
    text = doe.render(tmp_path, TABLE_4_1)
    assert "3 replicate(s) a point: 78 of 81 cuts finished, on 26 of 27 points" in text
    assert "| 5 | 0.5 | 11 | 60 | 0 of 3 | 1 | 1 | 1 | 0 |" in text  # buried, no window, not steady, other
    # the outcomes by level: vx 0.5 m/s holds point 5's three failures, one of each kind
    assert "| vx_m_per_s | 0.5 m/s | 27 | 24 | 1 | 1 | 1 | 0 |" in text
    assert "| vx_m_per_s | 1 m/s | 27 | 27 | 0 | 0 | 0 | 0 |" in text
    assert "dempipe: R^2" in text and ", 78 cuts," in text  # every finished cut a row, not 26 point means
    trend = next(line for line in text.splitlines() if line.startswith("| MSE up with the load |"))
    # first replicate alone: slope 0; the first two and three: the sloped cuts tip it
    cells = [c.strip() for c in trend.strip("|").split("|")]
    assert cells[1].startswith("not resolved") and cells[2].startswith("held") and cells[3].startswith("held")
    assert cells[4] == "2" and cells[5] == "held"  # the seed's own table holds it


def test_the_projected_replicates_narrow_the_interval_to_the_estimate():
    """Estimate 0.1, half-width 0.3 on 4 replicates: the half-width must shrink 3x, so 9 x 4 = 36."""
    class Fit:
        coefficients = pd.DataFrame({"estimate": [0.1], "ci_low": [-0.2], "ci_high": [0.4]}, index=["x"])
    assert doe.projected_replicates(Fit, "x", 4) == 36


def test_the_whole_cut_section_spans_the_rock_and_leaves_the_buried_out(tmp_path):
    """The span ends at the rock's width less the demo's 6 mm margin; a buried cut is not read
    (censored) though its series is there: of two cuts 4 mm deep, one is counted, too few to fit."""
    import json

    runs = pd.DataFrame(cuts(1, 0.0)[:2]).assign(state=["failed", "done"],
                                                  reason=["cutting: the cutter was buried: its edge", ""])
    x = np.linspace(0.0, 0.045, 451)
    series = pd.DataFrame({"time": x / 0.5, "x": x, "y": 0.008 - 0.004, "vx": 0.5, "vy": 0.0, "fx": -1e5,
                           "fy": 6e4, "removed_area": 0.004 * x, "bonds_lost": 0, "ke": 0.0})
    for run in runs["run"]:
        (tmp_path / run).mkdir()
        series.to_csv(tmp_path / run / "cutting_series.txt", sep=" ", index=False)
        (tmp_path / run / "cutting_start.json").write_text(json.dumps({"surface_y": 0.008}))
        (tmp_path / run / "cutting_end.json").write_text("{}")
    lines = doe.whole_cut_doc(tmp_path, runs, {"set": ["rock.width=0.045"]})
    assert lines[1] == "## The depth of cut over every whole cut not buried (x = 20 to 39 mm)"
    assert ": 1 cuts" in lines[3] and lines[-2].startswith("Not fitted")
    assert doe.whole_cut_doc(tmp_path, runs, {}) == []  # a sweep that does not set the width: no span, no section


def test_a_probe_s_cut_ends_at_its_rock_or_its_window_s_cut_less_the_margin():
    spec = importlib.util.spec_from_file_location("chapter4_probes", ROOT / "benchmarks" / "chapter4_probes.py")
    probes = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probes)
    cut_end = probes.seed_studies.cut_end  # the one the probes, the DOE report and the window studies read
    assert cut_end({"set": ["rock.width=0.06"]}) == pytest.approx(0.054, abs=1e-15)  # round-off only
    window = {"set": ["rock.width=0.01", "window.enabled=true", "window.cut_length=0.15"]}
    assert cut_end(window) == pytest.approx(0.144, abs=1e-15)


@pytest.mark.engine  # loading a study renders its decks, of a plugin rock (the demo's medium)
def test_every_probe_file_loads_as_a_study_of_the_demo_s_cut():
    from dempipe import sweep

    paths = sorted((ROOT / "benchmarks" / "chapter4-probes").glob("*.toml"))
    assert len(paths) == 3
    for path in paths:
        assert sweep.load(str(path)).scene == "cutting"
