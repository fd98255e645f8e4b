"""The confined compression scene (seed 3.4.1.3, Appendix B) on the real engine."""

import pytest

from dempipe.analysis import mohr
from dempipe.errors import InputError
from dempipe.io.fix_print import read_fix_print
from dempipe.runs import execute
from dempipe.scenes import RunOptions
from dempipe.scenes.ccs import ccs_metrics


def test_mohr_coulomb_from_the_tests():
    # sigma1 = 10 MPa + 4 sigma3: q = 4, sin(phi) = 3/5; unsorted input is sorted by pressure
    m = ccs_metrics([2e6, 0.0, 1e6], [18e6, 10e6, 14e6])
    assert m["confining_pressures"] == [0.0, 1e6, 2e6] and m["peak_axial_stresses"] == [10e6, 14e6, 18e6]
    assert m["friction_angle_deg"] == pytest.approx(36.8699, abs=1e-3)
    assert m["tangent_friction_angles_deg"] == pytest.approx([36.8699, 36.8699], abs=1e-3)
    assert m["cohesion"] == pytest.approx(10e6 * (1 - 0.6) / (2 * 0.8))
    assert "friction_angle_deg" not in ccs_metrics([1e6], [14e6])  # one pressure: no envelope


@pytest.mark.parametrize("override", ["confinement.pressures=[0.0, -1.0]", "confinement.pressures=[]"])
def test_bad_pressures_are_refused_before_anything_runs(tmp_path, override):
    runs = tmp_path / "runs"
    with pytest.raises(InputError, match="confinement.pressures"):
        execute("ccs", [override], RunOptions(runs_dir=runs, cache_dir=tmp_path / "cache"))
    assert not runs.exists() and not (tmp_path / "cache").exists()


@pytest.mark.engine
def test_confinement_raises_the_strength(small_lab):
    # the session's small CCS run (tests/conftest.py: 5 mm x 10 mm, 0.1 m/s, 0/350/850 psi): the
    # ordering does not need the quasi-static speed, and the run is shared with the plots and
    # analyze tests (its own 10 mm x 20 mm run here cost 39 s)
    run = small_lab["ccs"]
    m = run.metrics
    low, high = m["tests"][:2]
    assert m["confining_pressures_Pa"][:2] == [0.0, 2.413e6]
    assert high["ucs_Pa"] > 1.1 * low["ucs_Pa"] and m["peak_axial_stresses_Pa"][:2] == [low["ucs_Pa"], high["ucs_Pa"]]
    # seated hydrostatically, and the walls held the pressure through the loading
    assert high["seated_axial_stress_Pa"] == pytest.approx(2.413e6, rel=0.03)
    assert high["seated_lateral_stress_Pa"] == pytest.approx(2.413e6, rel=0.03)
    series = read_fix_print(run.path / "ccs_p2_series.txt")
    pre_peak = series[series["axial_stress"].cummax() < high["ucs_Pa"]]
    assert pre_peak["lateral_stress"].mean() == pytest.approx(2.413e6, rel=0.05)
    assert 0 < m["friction_angle_deg"] < 90 and len(m["tangent_friction_angles_deg"]) == 2
    # two circles: the Mohr-Coulomb line through both is their tangent (Appendix B)
    s3, s1 = m["confining_pressures_Pa"][:2], m["peak_axial_stresses_Pa"][:2]
    assert m["tangent_friction_angles_deg"][0] == pytest.approx(mohr.mohr_coulomb_fit(s3, s1).friction_angle_deg)
    assert (run.path / "in.p1.lammps").exists() and (run.path / "log.p2.lammps").exists()
