import json
import math
import tomllib
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest

from dempipe.calibrate import (CalibrationPlan, Micro, Unreachable, apply, average_metrics, calibrate, hexagonal_poisson,
                               hexagonal_ratio, make_plan, root_search, summary_markdown)
from dempipe.components.material import Material, load_material
from dempipe.errors import InputError
from dempipe.scenes import RunOptions


def counted(fn):
    calls = []

    def wrapped(x):
        calls.append(x)
        return fn(x)
    return wrapped, calls


def test_root_search_finds_a_power_law_root_in_few_evaluations():
    # a property growing like parameter^0.6 (UCS against cohesion): residual log(value / target)
    target = 48.9
    f, calls = counted(lambda x: 0.6 * x + math.log(7.0) - math.log(target))
    x = root_search(f, 0.0, 1.0, -10, 10, lambda r: abs(math.exp(r) - 1) <= 0.05, xtol=1e-3)
    assert abs(math.exp(f(x)) - 1) <= 0.05
    assert len(calls) <= 5


def test_root_search_stops_at_the_first_evaluation_within_tolerance():
    f, calls = counted(lambda x: x - 1.0)
    assert root_search(f, 0.0, 0.98, -5, 5, lambda r: abs(r) < 0.05, xtol=1e-6) == 0.98
    assert len(calls) == 2


def test_root_search_reports_a_target_out_of_reach_with_the_best_point():
    # a friction angle that saturates at 35 degrees while the target is 59
    f, calls = counted(lambda mu: 35.0 * (1 - math.exp(-3 * mu)) - 59.0)
    with pytest.raises(Unreachable) as exc:
        root_search(f, 0.5, 1.0, 0.05, 2.0, lambda r: abs(r) < 2.5, xtol=0.01)
    best = exc.value.args[0]
    assert best == max(calls)  # the largest friction tried came closest
    assert len(calls) <= 4


def test_root_search_brackets_a_non_linear_monotone_residual():
    f, calls = counted(lambda x: math.tanh(x - 3.0) * 0.2)
    x = root_search(f, 0.0, 0.5, -10, 10, lambda r: abs(r) < 1e-3, xtol=1e-4)
    assert abs(x - 3.0) < 0.01


def test_hexagonal_poisson_and_its_inverse():
    assert hexagonal_poisson(1.0) == 0.0
    assert hexagonal_poisson(2.5) == pytest.approx(1.5 / 8.5)
    for nu in (0.1, 0.2, 0.25, 0.3):
        assert hexagonal_poisson(hexagonal_ratio(nu)) == pytest.approx(nu)


def test_apply_keeps_the_bond_to_contact_ratios():
    base = load_material("medium").model_copy(deep=True)
    base.bond.modulus = 2 * base.contact.modulus
    m = apply(base, Micro(10e9, 4.0, 5e6, 7e6, 0.8), strength_factor=3.0)
    assert m.bond.modulus == pytest.approx(20e9)
    assert m.bond.stiffness_ratio / m.contact.stiffness_ratio == pytest.approx(base.bond.stiffness_ratio / base.contact.stiffness_ratio)
    assert (m.bond.tensile_strength, m.bond.shear_strength, m.contact.friction) == (15e6, 21e6, 0.8)
    assert base.contact.modulus != 10e9  # the base is not changed


@pytest.mark.parametrize("fields, where", [
    ({"pressures": [0.0, -1e6]}, "pressures"),
    ({"steps": ("stiffness", "dance")}, "steps"),
    ({"budget": 0}, "budget"),
    ({"tolerance": 1.5}, "tolerance"),
    ({"friction_bounds": (2.0, 0.5)}, "friction_bounds"),
    ({"seeds": 0}, "seeds"),
    ({"jobs": 0}, "jobs"),
    ({"flat_joint_ucs_knob": "cement"}, "flat_joint_ucs_knob"),
    # the joint friction cannot be the UCS/T knob and the friction angle's in one pass
    ({"flat_joint_ucs_knob": "joint_friction"}, "steps"),
])
def test_bad_plans_are_refused_naming_the_field(fields, where):
    with pytest.raises(InputError, match=where):
        make_plan(**fields)


def test_summary_table_has_target_reached_error():
    out = {"material": "m", "tests": 3, "tests_reused": 0, "wall_time_s": 12.0, "stop": "budget",
           "findings": ["T/UCS reached 0.5"],
           "table": [{"property": "ucs", "target": 48.9e6, "reached": 45e6, "error": 45 / 48.9 - 1, "within": True},
                     {"property": "friction_angle", "target": 59, "reached": 30.0, "error": -29.0, "within": False}]}
    text = summary_markdown(out)
    assert text.startswith("Calibration of `m`: 3 simulated tests (0 reused), 12 s;")  # one specimen: a trial a test
    assert "| ucs (MPa) | 48.9 | 45 | -8.0 % | yes |" in text
    assert "| friction_angle (deg) | 59 | 30 | -29.0 deg | no |" in text


@pytest.mark.engine
def test_stiffness_step_reaches_young_and_poisson_within_a_small_budget(tmp_path, cache_dir):
    """A real calibration at a coarse resolution, the stiffness step alone, three tests at most:
    the material starts with its modulus 40 % too low; E is nearly proportional to the modulus, so
    each rescaling brings the UCS test's E closer (a parallel-bond rock's E is its full UCS test's);
    the third test is the re-test at the modulus rescaled once more. Measured 2026-12-18 on this
    1 mm specimen: E 9.7, 21.5, 25.6 GPa against 25 (the full test is not quite proportional: its
    E/Ec was 0.41 at Ec 23 GPa and 0.36 at 60-70), within the plan's 10 % at the re-test."""
    base = load_material("medium").model_dump(mode="json")
    base["name"] = "soft-start"
    base["contact"]["modulus"] = base["bond"]["modulus"] = 0.6 * base["targets"]["young"]
    base["targets"]["young"] = 25e9
    del base["targets"]["poisson"]
    import tomli_w

    path = tmp_path / "soft-start.toml"
    path.write_text(tomli_w.dumps(base))
    plan = CalibrationPlan(min_diameter=1e-3, budget=3, steps=("stiffness",), rounds=1)
    result, material, folder = calibrate(str(path), plan, RunOptions(runs_dir=tmp_path / "runs", cache_dir=cache_dir),
                                         folder=tmp_path / "cal", echo=lambda s: None)
    assert result["tests"] <= 3
    rows = pd.read_csv(folder / "iterations.csv")
    assert {"Ec_GPa", "krat", "bond_tensile_MPa", "bond_cohesion_MPa", "E_GPa", "nu_percent", "T_MPa",
            "UCS_MPa", "CCS_MPa", "rock_friction_angle_deg"} <= set(rows.columns)
    assert list(rows.step) == ["stiffness", "stiffness", "verify"] and list(rows.test) == ["ucs"] * 3
    errors = list(abs(rows.E_GPa / 25.0 - 1))
    assert errors[0] > 0.2 and errors[0] > errors[1] > errors[2]  # each rescaling closer
    assert errors[2] <= plan.tolerance and result["verified"]
    young = next(r for r in result["table"] if r["property"] == "young")
    assert young["reached"] == pytest.approx(rows.E_GPa.iloc[2] * 1e9)
    saved = Material.model_validate(tomllib.loads((folder / "soft-start.toml").read_text()))
    assert saved.contact.modulus == pytest.approx(material.contact.modulus)
    assert (folder / "summary.md").read_text().count("|") > 10


def test_the_best_complete_retest_is_kept(tmp_path):
    """Rounds may make things worse (noise at small sizes): the material written is the re-test
    with the smallest worst error in tolerances, not simply the last."""
    from dempipe.calibrate import Calibration

    cal = Calibration(load_material("medium"), CalibrationPlan(steps=("stiffness", "ucs")), tmp_path,
                      RunOptions(runs_dir=tmp_path), echo=lambda s: None)
    good, bad = Micro(1e9, 2.0, 1e6, 2e6, 0.5), Micro(2e9, 2.0, 1e6, 2e6, 0.5)
    t = cal.targets
    cal.retests = [(good, {"ucs": t["ucs"] * 1.05, "young": t["young"], "poisson": t["poisson"]}),
                   (bad, {"ucs": t["ucs"] * 1.02, "young": t["young"] * 0.7, "poisson": t["poisson"]})]
    cal.verified = cal.retests[-1]
    cal.micro = bad
    out = cal.summary("rounds done")
    assert cal.kept == good
    assert next(r for r in out["table"] if r["property"] == "young")["reached"] == t["young"]
    assert any("earlier re-test" in f for f in out["findings"])


@pytest.mark.parametrize("args, field", [
    (["medium", "--budget", "0"], "budget"),
    (["medium", "--step", "dance"], "steps"),
    (["no-such-rock"], "material"),
    (["medium-fj", "--flat-joint-fraction", "voids"], "flat_joint_fraction"),
    (["weak1-fj", "--flat-joint-ucs-knob", "joint_friction"], "friction step"),
    (["medium", "--seeds", "21"], "seeds"),
    (["medium", "--seeds", "2", "--jobs", "64"], "--jobs"),
])
def test_calibrate_cli_refuses_bad_input_and_writes_nothing(tmp_path, args, field):
    from tests.test_cli import dempipe

    runs = tmp_path / "runs"
    res = dempipe("calibrate", *args, "--runs-dir", str(runs))
    assert res.returncode == 2 and field in res.stderr
    assert not runs.exists()


def test_the_joint_friction_knob_is_accepted_without_the_friction_step():
    plan = make_plan(flat_joint_ucs_knob="joint_friction", steps=("stiffness", "tensile", "ucs"))
    assert plan.flat_joint_ucs_knob == "joint_friction"


def test_flat_joint_knobs_are_the_joints_friction_and_fractions():
    base = load_material("weak2-fj")
    micro = Micro.of(base)
    assert micro.friction == base.bond.joint_friction and micro.bonded_fraction == base.bond.bonded_fraction
    moved = apply(base, Micro(**dict(micro.__dict__, friction=0.9, bonded_fraction=0.6, gapped_fraction=0.1)))
    assert (moved.bond.joint_friction, moved.bond.bonded_fraction, moved.bond.gapped_fraction) == (0.9, 0.6, 0.1)
    assert moved.contact.friction == base.contact.friction  # the contacts' friction is not the knob
    rock = apply(load_material("medium"), Micro(**dict(Micro.of(load_material("medium")).__dict__, friction=0.9)))
    assert rock.contact.friction == 0.9 and rock.bond.bonded_fraction == 1.0


@pytest.mark.engine  # runs LAMMPS
def test_the_time_budget_stops_the_test_running_when_it_is_spent(tmp_path, cache_dir):
    """--max-time is a hard limit: the test still running when it is spent is stopped (its folder
    failed, named), and the calibration ends with what it had, saying why. The budget covers every
    deck of the test: the first test's specimen (a fresh one) is where it runs out. At 1 mm disks the
    specimen and its test once ended inside the 2 s (a clean CI, 2026-12-24: the budget then ran out
    between tests, "1 tests run", nothing stopped); at 0.5 mm the specimen has 4x the disks and took
    several seconds (the medium's UCS test at this size takes several times the 2 s: the wall-time
    column of benchmarks/materials-scatter.md)."""
    from dempipe.plugin import plugin_path

    plugin_path(quiet=True)  # a first use compiles the plugin (~10 s): not the calibration's time
    plan = CalibrationPlan(min_diameter=5e-4, budget=3, steps=("stiffness",), rounds=1, max_wall_s=2.0)
    result, material, folder = calibrate("medium", plan, RunOptions(runs_dir=tmp_path / "runs", cache_dir=tmp_path / "cache"),
                                         folder=tmp_path / "cal", echo=lambda s: None)
    assert "time budget of 2 s is spent" in result["stop"] and "was stopped" in result["stop"]
    stopped = [json.loads(p.read_text()) for p in (tmp_path / "runs").glob("*/status.json")]
    assert any(s["state"] == "failed" and "wall-clock limit" in s["reason"] for s in stopped)


def test_an_averaged_test_is_the_specimens_mean_with_their_sd():
    """By hand: the mean of 10 and 14 is 12, their sample sd 2 sqrt 2, the mean's interval t sd /
    sqrt 2; lists of one length are
    averaged element by element (a confined test's peaks); a metric one specimen lacks, a flag or
    a non-finite value is not averaged."""
    got = average_metrics([{"ucs_Pa": 10.0, "peaks": [1.0, 3.0], "steady": True, "only_one": 1.0, "e": math.nan},
                           {"ucs_Pa": 14.0, "peaks": [3.0, 5.0], "steady": True, "e": 1.0}])
    # the mean's 95 % half-width: t(0.975, 1) = 12.7062 x 2 sqrt 2 / sqrt 2 = 25.412 (t table to 6 digits)
    assert got == {"ucs_Pa": 12.0, "ucs_Pa_sd": pytest.approx(2 * math.sqrt(2), rel=1e-12),
                   "ucs_Pa_ci95": pytest.approx(2 * 12.7062, rel=1e-5), "peaks": [2.0, 4.0]}
    one = {"ucs_Pa": 10.0, "steady": True}
    assert average_metrics([one]) == one


@pytest.mark.engine
def test_a_test_averaged_over_two_specimens_is_their_mean_and_costs_two(tmp_path, cache_dir):
    """`seeds = 2`: one UCS test of the calibration is the mean of the scene's own runs on
    rock.seed 1 and 2 (run again here, reused from their folders: the same two runs), two tests
    of the budget and one trial; a second ask of it is reused, costing none."""
    from dempipe.calibrate import Calibration
    from dempipe.runs import execute

    plan = CalibrationPlan(min_diameter=1e-3, seeds=2, jobs=2, steps=("ucs",))
    opts = RunOptions(runs_dir=tmp_path / "runs", cache_dir=cache_dir)
    cal = Calibration(load_material("medium"), plan, tmp_path / "cal", opts, echo=lambda s: None)
    m = cal.ucs("ucs", cal.micro)
    assert cal.tests == 2 and cal.trials == 1 and len(m["specimens"]) == 2
    each = [execute("ucs", [f"material={cal._material_file(cal.base)}", "rock.min_diameter=0.001", "rock.width=0.01",
                            "rock.height=0.02", f"rock.seed={s}"], opts) for s in (1, 2)]
    assert all(r.reused for r in each)
    assert {r.path.name for r in each} == set(m["specimens"])
    assert m["ucs_Pa"] == pytest.approx((each[0].metrics["ucs_Pa"] + each[1].metrics["ucs_Pa"]) / 2, rel=1e-12)
    assert each[0].metrics["ucs_Pa"] != each[1].metrics["ucs_Pa"]  # two packings, not one twice
    cal.ucs("ucs", cal.micro)
    assert cal.tests == 2 and cal.reused == 2 and cal.trials == 1


def _analytic_calibration(tmp_path, ucs_of, knob):
    """A Calibration whose UCS and tension tests are closed-form laws of the micro-parameters (the
    UCS/T step's bookkeeping alone; the engine's tests are the ones above and tests/materials)."""
    from dempipe.calibrate import Calibration

    class Analytic(Calibration):
        def ucs(self, step, micro, strong=False):
            return {"ucs_Pa": ucs_of(micro)}

        def tension(self, step, micro):
            return {"tensile_strength_Pa": micro.tensile_strength / 2}

    plan = make_plan(flat_joint_ucs_knob=knob, steps=("tensile", "ucs"), tolerance=0.05)
    cal = Analytic(load_material("weak1-fj"), plan, tmp_path, RunOptions(runs_dir=tmp_path), echo=lambda s: None)
    cal.micro.tensile_strength = 2 * cal.targets["tensile"]  # T on its target
    return cal


def test_the_joint_friction_knob_finds_the_ucs_over_t_then_scales_the_strengths(tmp_path):
    # UCS/T = 20 sqrt(mu_j): the target 10 at mu_j = 0.25, from weak1-fj's 1.61
    cal = _analytic_calibration(tmp_path, lambda m: 10 * m.tensile_strength * math.sqrt(m.friction), "joint_friction")
    u_t, t_t = cal.targets["ucs"], cal.targets["tensile"]
    cal._step_ucs_flat_joint(u_t, t_t)
    u, t = 10 * cal.micro.tensile_strength * math.sqrt(cal.micro.friction), cal.micro.tensile_strength / 2
    aim = cal.plan.aim * cal.plan.tolerance
    assert abs(u / u_t - 1) <= aim and abs(t / t_t - 1) <= aim, (u / u_t, t / t_t)
    assert cal.micro.friction == pytest.approx(0.25, rel=0.1)
    assert any("joint friction was the UCS/T knob" in f for f in cal.findings)


def test_a_ucs_over_t_miss_is_split_between_ucs_and_t(tmp_path):
    # UCS/T stuck 3 % above its target whatever the knob: within twice the aim, so the strengths are
    # scaled to the UCS's target x sqrt(1.03) and each property misses by half (+1.5 %, -1.5 %) where
    # scaling to the UCS alone left T 3 % off, outside the aim of 2.5 %
    cal = _analytic_calibration(tmp_path, lambda m: 5.15 * m.tensile_strength, "bonded_fraction")
    u_t, t_t = cal.targets["ucs"], cal.targets["tensile"]
    cal._step_ucs_flat_joint(u_t, t_t)
    u, t = 5.15 * cal.micro.tensile_strength, cal.micro.tensile_strength / 2
    assert u / u_t - 1 == pytest.approx(math.sqrt(1.03) - 1, abs=0.005)
    assert t / t_t - 1 == pytest.approx(1 / math.sqrt(1.03) - 1, abs=0.005)


def test_a_ucs_over_t_out_of_reach_ends_the_step_with_the_ucs_at_its_share(tmp_path):
    # weak1-fj on ten seeds (2026-12-24): UCS/T 8.29 at the joint friction's bound, target 10. The
    # miss, ln(0.829) = -0.188, is split: UCS aimed at 21.59 x sqrt(0.829) = 19.66 MPa. From T on its
    # target (UCS 8.29 x 2.159 = 17.90 MPa, -9.4 % from the aim) the scaling's first guess, UCS ~
    # s^1.2 on a law linear in s, lands 1.6 % off: within the aim (2.5 %), so one UCS test; a room of
    # zero (the aim less half the miss) kept the search going to its xtol (the real pass spent its
    # budget so, and wrote an untested file)
    calls = []

    def law(m):
        calls.append(m.tensile_strength)
        return 8.29 * m.tensile_strength / 2

    cal = _analytic_calibration(tmp_path, law, "joint_friction")
    u_t, t_t = cal.targets["ucs"], cal.targets["tensile"]
    cal._step_ucs_flat_joint(u_t, t_t)
    u_aim = u_t * math.sqrt(8.29 / 10)
    assert abs(8.29 * cal.micro.tensile_strength / 2 / u_aim - 1) <= cal.plan.aim * cal.plan.tolerance
    assert any("gives UCS/T at best 8.29" in f for f in cal.findings)
    scaling = [s for s in calls if s != calls[0]]
    assert len(scaling) == 1, scaling


def test_a_ucs_pass_without_the_tensile_step_scales_a_flat_joints_strengths_to_the_ucs(tmp_path):
    # `--step ucs` alone on a flat joint: no UCS/T search (a tension test would raise), both
    # strengths x s until the UCS is within the aim. UCS = 1.3 u_t (sigma_c / sigma_0)^1.5: the root
    # s = 1.3^(-1/1.5) = 0.839 is not the search's first guess (it assumes UCS ~ s^1.2), so the
    # root search itself is exercised; the strengths' ratio, and so the joints' UCS/T, is kept
    from dempipe.calibrate import Calibration

    class UcsOnly(Calibration):
        def ucs(self, step, micro, strong=False):
            return {"ucs_Pa": 1.3 * self.targets["ucs"] * (micro.tensile_strength / sigma0) ** 1.5}

        def tension(self, step, micro):
            raise AssertionError("a pass without the tensile step ran a tension test")

    plan = make_plan(steps=("ucs",), tolerance=0.05)
    cal = UcsOnly(load_material("medium-fj"), plan, tmp_path, RunOptions(runs_dir=tmp_path), echo=lambda s: None)
    sigma0, ratio = cal.micro.tensile_strength, cal.micro.shear_strength / cal.micro.tensile_strength
    cal.step_ucs()
    s = cal.micro.tensile_strength / sigma0
    assert abs(1.3 * s ** 1.5 - 1) <= plan.aim * plan.tolerance
    assert s == pytest.approx(1.3 ** (-1 / 1.5), rel=plan.aim * plan.tolerance)  # the aim, in UCS: looser in s
    assert cal.micro.shear_strength / cal.micro.tensile_strength == pytest.approx(ratio, rel=1e-12)  # round-off
    assert any("T not searched" in f for f in cal.findings)


def test_a_change_of_round_off_alone_is_no_change():
    # strong-fj's sigma_c of 2026-12-24: exp(log(x)) differs from x in the last bit, which made a new
    # material file and re-ran a re-test's ten tension tests to the same T
    from dempipe.calibrate import _with

    x = 31227607.999875546
    assert math.exp(math.log(x)) != x  # the round-off this guards against
    m = Micro(6.6e10, 2.55, x, 4.19e8, 1.09, 0.86, 0.0)
    assert _with(m, tensile_strength=math.exp(math.log(x))).tensile_strength == x
    assert _with(m, tensile_strength=x * (1 + 1e-9)).tensile_strength == x * (1 + 1e-9)  # a real change stays


def test_a_strong_bond_test_with_no_break_is_not_run_again_at_strengths_as_high(tmp_path):
    """Its bonds never acted (no joint deleted, no element cracked), nor would they at strengths as
    high, so the same stiffnesses, friction and fractions with such strengths are the same test:
    reused, costing nothing, one row. Lower strengths, another friction or fraction, or a test in
    which an element cracked are run."""
    from dempipe.calibrate import Calibration

    runs = []

    class Counted(Calibration):
        def _run(self, scenario, material, extra, cost):
            runs.append(material.bond.tensile_strength)
            self.tests += cost * self.plan.seeds
            cracked = 0 if material.contact.stiffness_ratio < 3 else 2  # a flat joint's cracks: joints stay
            return {"young_fit_Pa": 4.5e10, "poisson_fit": 0.2, "bonds_broken": 0, "cracks_tensile": cracked,
                    "cracks_shear": 0, "run_dir": str(tmp_path / f"ucs-{len(runs)}"), "reused": False}

    cal = Counted(load_material("strong-fj"), CalibrationPlan(seeds=10, jobs=2), tmp_path,
                  RunOptions(runs_dir=tmp_path), echo=lambda s: None)
    m = replace(Micro.of(cal.base), stiffness_ratio=2.5)
    first = cal.ucs("stiffness", m, strong=True)
    again = cal.ucs("verify", replace(m, tensile_strength=m.tensile_strength * 1.1), strong=True)
    assert len(runs) == 1 and cal.tests == 10 and cal.reused == 10
    assert again["young_fit_Pa"] == first["young_fit_Pa"] and len(cal.rows) == 1
    cal.ucs("verify", replace(m, tensile_strength=m.tensile_strength * 0.9), strong=True)  # weaker: may break
    assert len(runs) == 2
    for other in (replace(m, stiffness_ratio=2.0), replace(m, friction=m.friction * 0.5),
                  replace(m, bonded_fraction=m.bonded_fraction * 0.9)):
        cal.ucs("stiffness", other, strong=True)
    assert len(runs) == 5
    cracked = replace(m, stiffness_ratio=4.0)  # here elements cracked: the strengths acted
    cal.ucs("stiffness", cracked, strong=True)
    cal.ucs("verify", replace(cracked, tensile_strength=m.tensile_strength * 1.1), strong=True)
    assert len(runs) == 7


def test_a_tensile_step_that_starts_on_its_target_leaves_sigma_c_to_the_last_bit(tmp_path):
    # strong-fj's sigma_c of 2026-12-24 (exp(log(x)) != x): the step's first trial is its start point,
    # the test already run there, so the micro-parameters (and the material file) stay as they were
    x = 31227607.999875546

    cal = _analytic_calibration(tmp_path, lambda m: 10 * m.tensile_strength / 2, "bonded_fraction")
    cal.micro.tensile_strength = x
    cal.base.targets.tensile = x / 2  # the analytic tension test gives sigma_c / 2: on target
    cal.step_tensile()
    assert cal.micro.tensile_strength == x


def test_a_re_test_reports_each_mean_with_its_interval_and_whether_the_target_is_inside(tmp_path):
    """Ten specimens' mean is a draw too: the summary, its table and the file's header carry each
    reached value's 95 % half-width from the specimens' own scatter (average_metrics)."""
    from dempipe.calibrate import Calibration, write_material

    t = load_material("medium").targets

    class Averaged(Calibration):
        def ucs(self, step, micro, strong=False):
            return {"ucs_Pa": t.ucs * 1.04, "ucs_Pa_ci95": t.ucs * 0.10, "young_fit_Pa": t.young * 0.9,
                    "young_fit_Pa_ci95": t.young * 0.05, "poisson_fit": t.poisson, "poisson_fit_ci95": 0.03,
                    "young_half_peak_Pa": t.young, "poisson_half_peak": t.poisson}

    cal = Averaged(load_material("medium"), CalibrationPlan(seeds=10, jobs=2, steps=("stiffness", "ucs")), tmp_path,
                   RunOptions(runs_dir=tmp_path), echo=lambda s: None)
    cal.verify()
    out = cal.summary("rounds done")
    rows = {r["property"]: r for r in out["table"]}
    assert rows["ucs"]["ci95"] == pytest.approx(t.ucs * 0.10) and rows["ucs"]["target_in_ci"] is True
    assert rows["young"]["target_in_ci"] is False  # -10 % against +-5 %
    assert rows["tensile"]["ci95"] is None  # not re-tested: no interval
    assert f"| ucs (MPa) | 48.9 | 50.86 | +4.0 % | yes | ± {t.ucs * 0.1 / 1e6:.3g} | yes |" in summary_markdown(out)
    # ten specimens a trial: the tests are specimens, the trials the points tested (none here: a
    # subclass without _run)
    cal.tests, cal.trials = 30, 3
    text = summary_markdown(cal.summary("rounds done"))
    assert "30 simulated tests (0 reused) in 3 trials" in text and "Each trial is the mean of 10 specimens" in text
    path = write_material(cal.calibrated_material(out), tmp_path / "m.toml", out)
    assert "reached 35.23 GPa +- 1.96 (95 % CI of the specimens' mean)" in path.read_text()


def test_a_trial_is_one_kind_of_test_at_one_point_whatever_its_specimens_and_pressures(tmp_path, monkeypatch):
    """The engine stubbed (dempipe.runs' resolve, read_status, execute: what Calibration._run
    calls): a confined set (two pressures) on three specimens is six tests and one trial; asked
    again with every specimen's folder done, it is reused, six tests reused and no trial; with one
    specimen's folder not done, that one is run and the trial counts again."""
    from types import SimpleNamespace

    import dempipe.runs as runs
    from dempipe.calibrate import Calibration

    done: set = set()
    monkeypatch.setattr(runs, "resolve", lambda scenario, o, templates=None: SimpleNamespace(
        name="-".join(o[-1:]), scenario=SimpleNamespace(rock=SimpleNamespace(seed=1))))
    monkeypatch.setattr(runs, "read_status", lambda path: {"state": "done" if Path(path).name in done else "new"})

    def execute(scenario, o, options):
        name = o[-1]
        run = SimpleNamespace(reused=name in done, metrics={"ucs_Pa": 1.0}, path=tmp_path / name)
        done.add(name)
        return run

    monkeypatch.setattr(runs, "execute", execute)
    cal = Calibration(load_material("medium"), CalibrationPlan(seeds=3, jobs=1, budget=100), tmp_path,
                      RunOptions(runs_dir=tmp_path), echo=lambda s: None)
    cal._run("confined", cal.base, [], 2)
    assert (cal.tests, cal.reused, cal.trials) == (6, 0, 1)
    cal._run("confined", cal.base, [], 2)
    assert (cal.tests, cal.reused, cal.trials) == (6, 6, 1)
    done.discard("rock.seed=3")
    cal._run("confined", cal.base, [], 2)
    assert (cal.tests, cal.reused, cal.trials) == (8, 10, 2)
