"""benchmarks/ucs_peaks.py's reading of a curve that dilates apart and climbs (issue 15 item 4),
on a built curve with hand values."""

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

spec = importlib.util.spec_from_file_location("ucs_peaks", Path(__file__).parent.parent / "benchmarks" / "ucs_peaks.py")
ucs_peaks = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ucs_peaks)


def test_a_curve_that_comes_apart_and_climbs_is_read_three_ways():
    """Straight at 30 GPa to 30 MPa at strain 0.001, flat to 0.0016 while the lateral strain runs
    from -0.00025 to -0.00625 (its magnitude passes the axial strain at 0.00108), then straight to
    60 MPa at 0.0026: the UCS 60 MPa, no 10 % fall so the first peak is the same sample, 30 MPa
    before the dilation, and the lateral / axial ratio at the UCS 0.01625 / 0.0026 = 6.25."""
    eps = np.linspace(0.0, 0.0026, 2601)
    sig = np.where(eps <= 0.001, 30e9 * eps, 30e6)
    sig = np.where(eps > 0.0016, 30e6 + 30e9 * (eps - 0.0016), sig)
    lat = -0.25 * np.minimum(eps, 0.001) - np.where(eps > 0.001, 10 * (eps - 0.001), 0.0)
    r = ucs_peaks.readings(pd.DataFrame({"axial_strain": eps, "axial_stress": sig, "lateral_strain": lat}))
    # rel 1e-12, 1e-9: round-off of the built curve's arithmetic
    assert r["ucs"] == pytest.approx(60e6, rel=1e-12) and r["first"] == r["ucs"]
    assert r["dilation"] == pytest.approx(30e6, rel=1e-12)
    assert r["lat_ratio"] == pytest.approx(0.01625 / 0.0026, rel=1e-9)
    # a curve that never dilates past its initial area: its highest stress
    assert ucs_peaks.before_dilation(eps, sig, -0.25 * eps) == 2600
    # one gauge sample past the axial strain is noise, not the specimen coming apart
    blip = -0.25 * eps
    blip[500] = -1.0
    assert ucs_peaks.before_dilation(eps, sig, blip) == 2600
