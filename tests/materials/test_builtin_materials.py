"""The built-in materials hold calibrated micro-parameters (`dempipe calibrate`,
docs/calibration.md): re-tested from the shipped file, the medium concrete meets its UCS, E and nu
targets within the calibration tolerance, in the same test `dempipe run ucs` runs."""

import datetime
import os

import pytest

from dempipe.components.material import load_material
from dempipe.runs import execute
from dempipe.scenes import RunOptions
from tests.scenes.conftest import concurrently


@pytest.mark.parametrize("name", ["weak", "medium", "medium-rotational", "strong", "carthage", "medium-fj", "strong-fj"])
def test_builtin_materials_are_calibrated(name):
    assert load_material(name).calibrated, f"{name}: run `dempipe calibrate {name}` and ship the result"


@pytest.mark.parametrize("name", ["weak1-fj", "weak2-fj"])
def test_the_weak_flat_joint_rocks_say_they_are_not_calibrated_for_the_element_moments(name):
    """Off their UCS by 15-19 % since the flat joint's elements carry moments
    (benchmarks/flatjoint-retest.md): shipped marked `calibrated = false`, saying so first."""
    from dempipe.components.material import builtin_materials

    assert not load_material(name).calibrated
    assert builtin_materials()[name].read_text().startswith("# NOT CALIBRATED")


# The re-tests below run a UCS (and for medium-fj a tension) test each, 14-28 s apiece on 2 cores:
# all five cost ~105 s of the suite. CI runs a rotating subset: the demo's rock (medium) every
# time, and one of the others chosen by the day (the date's ordinal modulo 4), so every rock is
# re-tested every four days. `DEMPIPE_MATERIALS=all pytest tests/materials` runs them all;
# `DEMPIPE_MATERIALS=weak,carthage` picks; `python benchmarks/materials_retest.py` runs them all
# and writes benchmarks/materials-retest.md (values against targets).
# What each rock's re-test holds against its material file's targets, as (target, metric) pairs
# (benchmarks/materials_retest.py reads this table): carthage only the seed's UCS (the seed gives
# no E or nu for it); a flat-joint rock's E and nu are calibrated on strong bonds
# (docs/calibration.md), so its re-test holds UCS and T (a tension test).
RETESTS = {name: (("ucs", "ucs_Pa"), ("young", "young_fit_Pa"), ("poisson", "poisson_fit"))
           for name in ("medium", "weak", "strong")}
RETESTS |= {"carthage": (("ucs", "ucs_Pa"),), "medium-fj": (("ucs", "ucs_Pa"), ("tensile", "tensile_strength_Pa"))}
ALWAYS = ["medium"]
ROTATING = [name for name in RETESTS if name not in ALWAYS]  # weak, strong, carthage, medium-fj


def selected(today: datetime.date | None = None) -> list[str]:
    """The rocks this run re-tests (above)."""
    choice = os.environ.get("DEMPIPE_MATERIALS", "rotate").strip()
    if choice == "all":
        return ALWAYS + ROTATING
    if choice == "rotate":
        return ALWAYS + [ROTATING[(today or datetime.date.today()).toordinal() % len(ROTATING)]]
    names = [n.strip() for n in choice.split(",") if n.strip()]
    unknown = set(names) - set(ALWAYS + ROTATING)
    if unknown:
        raise pytest.UsageError(f"DEMPIPE_MATERIALS names {sorted(unknown)}; allowed: all, rotate, or some of "
                                f"{ALWAYS + ROTATING}")
    return names


def needs_retest(name: str) -> None:
    today = selected()
    if name not in today:
        pytest.skip(f"{name}: not in today's rotating subset {today} (DEMPIPE_MATERIALS=all runs it)")


def test_the_rotation_re_tests_every_rock_within_four_days():
    days = [datetime.date(2026, 12, 17) + datetime.timedelta(d) for d in range(len(ROTATING))]
    assert set().union(*(selected(d) for d in days)) == set(ALWAYS + ROTATING)


@pytest.mark.engine
@pytest.mark.parametrize("name", ["weak", "medium", "strong"])
def test_the_parallel_bond_concretes_retested_from_their_files_meet_ucs_e_nu(name, tmp_path, cache_dir):
    """dem/parallel (the seed's parallel bond), calibrated at the scenes' defaults (the UCS test
    `dempipe run ucs` runs, mid-height gauge): re-tested from the shipped file, each meets UCS, E
    and nu within the calibration tolerance, 10 % (each file's comments say what it reached)."""
    needs_retest(name)
    m = load_material(name)
    assert m.bond.model == "parallel"
    got = execute("ucs", [f"material={name}"], RunOptions(runs_dir=tmp_path, cache_dir=cache_dir)).metrics
    assert got["ucs_Pa"] == pytest.approx(m.targets.ucs, rel=0.10)
    assert got["young_fit_Pa"] == pytest.approx(m.targets.young, rel=0.10)
    assert got["poisson_fit"] == pytest.approx(m.targets.poisson, rel=0.10)


@pytest.mark.engine
def test_carthage_retested_meets_the_seeds_ucs(tmp_path, cache_dir):
    """Chapter 4's rock on dem/parallel: UCS 115 MPa (the seed's), within the calibration tolerance."""
    needs_retest("carthage")
    m = load_material("carthage")
    assert m.bond.model == "parallel" and m.targets.ucs == 115e6
    got = execute("ucs", ["material=carthage"], RunOptions(runs_dir=tmp_path, cache_dir=cache_dir)).metrics
    assert got["ucs_Pa"] == pytest.approx(m.targets.ucs, rel=0.10)


@pytest.mark.engine
def test_flat_joint_medium_retested_meets_ucs_and_t_one_tenth_of_it(tmp_path, cache_dir):
    """The flat joint's point: T = UCS / 10 (the parallel bond stops at T/UCS 0.34)."""
    needs_retest("medium-fj")
    m = load_material("medium-fj")
    # side by side on the 2 cores, each in its own runs folder
    ucs, tensile = concurrently(
        lambda: execute("ucs", ["material=medium-fj"], RunOptions(runs_dir=tmp_path / "u", cache_dir=cache_dir)),
        lambda: execute("tension", ["material=medium-fj"], RunOptions(runs_dir=tmp_path / "t", cache_dir=cache_dir)))
    ucs, tensile = ucs.metrics["ucs_Pa"], tensile.metrics["tensile_strength_Pa"]
    assert ucs == pytest.approx(m.targets.ucs, rel=0.10)
    assert tensile == pytest.approx(m.targets.tensile, rel=0.10)
    assert tensile / ucs == pytest.approx(0.1, rel=0.15)
