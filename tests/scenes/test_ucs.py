"""The UCS scene on the real engine (10 mm x 20 mm, 0.5 mm disks, medium concrete)."""

import math

import pytest

from dempipe.runs import execute
from dempipe.scenes import RunOptions
from dempipe.io.fix_print import read_fix_print

pytestmark = pytest.mark.engine


def test_ucs_gives_a_peak_and_moduli(tmp_path, cache_dir):
    run = execute("ucs", [], RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
    m = run.metrics
    series = read_fix_print(run.path / "ucs_series.txt")
    assert m["ucs"] == pytest.approx(series["axial_stress"].max())
    assert 1e6 < m["ucs"] < 1e9
    assert 1e9 < m["young_fit"] < 2e11 and 1e9 < m["young_half_peak"] < 2e11
    assert 0 < m["poisson_half_peak"] < 0.5
    assert m["bonds_broken"] > 0
    # stopped after the peak: the last stress is below the peak
    assert series["axial_stress"].iloc[-1] < m["ucs"]
    # the specimen came from the specimen scene (a run folder beside this one)
    assert any(p.name.startswith("specimen-") for p in tmp_path.iterdir())
    assert math.isfinite(m["fit_r2"])
