"""The built-in materials hold calibrated micro-parameters (`dempipe calibrate`, docs/calibration.md):
re-tested from the shipped file at the scenes' defaults (no pinned option), each rock meets the
targets its model reaches, and gives what was measured where its model cannot reach one (issue 15
item 3).

Tolerances. A re-test runs rock.seed 1, the scenes' default: one packing of a 10 mm x 20 mm
specimen, whose strength is one draw of a chaotic fracture. tests/data/materials-scatter.json
(written by `python benchmarks/materials_scatter.py`, which says when, where and how) holds every
re-test on seeds 1-3 of the same file; benchmarks/materials-scatter.md is its table. So:

* a property the rock is calibrated to (held to "target") must lie within the calibration
  tolerance (`CalibrationPlan`'s defaults: 10 %, 5 degrees) plus 2 of its measured seed-to-seed
  standard deviations of the target (a normal draw leaves +- 2 sd once in 22);
* a property the model cannot reach (held "as measured"; the reason is in RETESTS) must lie within
  mean +- 3 sd of the three seeds (tests/scatter.py's rule): it still says whether the rock gives
  what its file's comments promise, and a factor-2 bug in a bond strength leaves the band.
"""

import datetime
import hashlib
import json
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from dempipe.calibrate import CalibrationPlan, Micro, apply, is_flat_joint, strong_bond_test
from dempipe.components.material import builtin_materials, load_material
from dempipe.runs import execute
from dempipe.scenes import RunOptions

SCATTER_FILE = Path(__file__).resolve().parents[1] / "data" / "materials-scatter.json"
PSI = 6894.757
PRESSURES = [0.0, 2000 * PSI]  # the calibration's friction step (CalibrationPlan.pressures)
PLAN = CalibrationPlan()
TOLERANCE, ANGLE_TOLERANCE = PLAN.tolerance, PLAN.angle_tolerance_deg
K_TARGET, K_MEASURED = 2.0, 3.0

# the tests behind each property: (case, metric)
METRIC = {"ucs": ("ucs", "ucs_Pa"), "young": ("ucs", "young_fit_Pa"), "poisson": ("ucs", "poisson_fit"),
          "tensile": ("tension", "tensile_strength_Pa"), "friction_angle": ("ccs", "friction_angle_deg")}
# a flat-joint rock's E and nu are calibrated and re-tested on strong bonds (seed 6.2 steps 1-2)
FLAT_METRIC = METRIC | {"young": ("stiffness", "young_fit_Pa"), "poisson": ("stiffness", "poisson_fit")}

# What each rock's re-test holds, property by property: "target", or "measured" where its model
# cannot reach the target (the reason, measured, is in its file's comments):
# - T on the parallel (and bpm/rotational) bond: the UCS/T ceiling (seed 3.5: "the UCS and tensile
#   strength cannot be tuned separately"); its calibration scaled both strengths to the UCS;
# - the friction angle on the parallel bond: insensitive to the contact friction (phi 31.1 / 31.7 /
#   31.5 deg at mu 0.5 / 1.38 / 2.0 on the medium), so never calibrated;
# - the friction angle on the flat joints: the joint friction that reaches it costs the UCS
#   (strong-fj: 62.7 deg only at joint friction 0.05, UCS 47.6 MPa against 90), and weak1-fj's joint
#   friction is its UCS/T knob (1.61: no slit joint to trade; dempipe calibrate --flat-joint-ucs-knob);
# - T on medium-fj: neither the bonded fraction nor the joint friction reached UCS/T 10 (the findings of
#   its 2026-12-18 03:27 and 2026-12-24 07:04 passes, benchmarks/calibrations/), so its strengths were
#   scaled to the UCS on ten specimens;
# - the UCS on weak1-fj: with no slit joint its UCS/T knob is the joint friction, which at its bound (2.0)
#   gives UCS/T 8.3-9.0 on ten specimens against 10 (the findings of its 2026-12-24 passes), so its UCS is
#   -8.1 % on their mean, T, E and nu within 5 %.
PARALLEL = {"ucs": "target", "young": "target", "poisson": "target", "tensile": "measured",
            "friction_angle": "measured"}
FLAT = {"ucs": "target", "young": "target", "poisson": "target", "tensile": "target", "friction_angle": "measured"}
RETESTS = {"medium": PARALLEL, "weak": PARALLEL, "strong": PARALLEL, "medium-rotational": PARALLEL,
           "carthage": {"ucs": "target"},  # the seed gives chapter 4's rock a UCS alone
           "medium-fj": FLAT | {"tensile": "measured"}, "strong-fj": FLAT,
           "weak1-fj": FLAT | {"ucs": "measured"}, "weak2-fj": FLAT}


def retest_cases(name: str, work: Path) -> dict[str, tuple[str, list[str]]]:
    """The re-tests of one shipped rock at the scenes' defaults: {case: (scenario, overrides)}; a
    flat-joint rock's strong-bond material is written under `work`."""
    from dempipe.runs import toml_text

    m = load_material(name)
    held = RETESTS[name]
    metric = FLAT_METRIC if is_flat_joint(m) else METRIC
    wanted = {metric[p][0] for p in held}
    out = {"ucs": ("ucs", [f"material={name}"])}
    if "stiffness" in wanted:
        factor, extra = strong_bond_test(m, Micro.of(m), PLAN)
        path = work / "materials" / f"{name}-strong.toml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(toml_text(apply(m, Micro.of(m), factor)))
        out["stiffness"] = ("ucs", [f"material={path}", *extra])
    if "tension" in wanted:
        out["tension"] = ("tension", [f"material={name}"])
    if "ccs" in wanted:
        out["ccs"] = ("ccs", [f"material={name}", f"confinement.pressures=[{','.join(repr(p) for p in PRESSURES)}]"])
    return out


def held_metrics(name: str) -> dict[str, tuple[str, str, str]]:
    """{property: (case, metric, held to)} of one rock."""
    metric = FLAT_METRIC if is_flat_joint(load_material(name)) else METRIC
    return {p: (*metric[p], how) for p, how in RETESTS[name].items()}


def material_digest(name: str) -> str:
    return hashlib.sha256(builtin_materials()[name].read_bytes()).hexdigest()


def scatter(name: str) -> dict:
    data = json.loads(SCATTER_FILE.read_text())["rocks"]
    assert name in data and data[name]["material_sha256"] == material_digest(name), (
        f"{name}: tests/data/materials-scatter.json was measured on another version of its file; run "
        f"`python benchmarks/materials_scatter.py {name}`")
    return data[name]["cases"]


def allowed(name: str, prop: str) -> tuple[float, float]:
    """The band the re-test's value must lie in (the module's docstring says why)."""
    case, metric, how = held_metrics(name)[prop]
    q = scatter(name)[case][metric]
    if how == "measured":
        return q["mean"] - K_MEASURED * q["sd"], q["mean"] + K_MEASURED * q["sd"]
    target = getattr(load_material(name).targets, prop)
    half = (ANGLE_TOLERANCE if prop == "friction_angle" else TOLERANCE * target) + K_TARGET * q["sd"]
    return target - half, target + half


# CI runs a rotating subset: one rock's re-test chosen by the day (the date's ordinal modulo 9), so
# every rock is re-tested every nine days, and the demo's rock's UCS test (UCS, E, nu) every time;
# a rock's tests run side by side on the 2 cores (the whole re-test of a parallel-bond rock ~1 min,
# of a flat-joint rock 2.5-4 min, of which its confined test at 2000 psi is 1.5-3 min). In the
# rotation a flat-joint rock's confined test is left out (its friction angle is held as measured,
# never calibrated; the suite must stay under 15 minutes on 2 cores): UCS, strong-bond E and nu,
# and T. `DEMPIPE_MATERIALS=all pytest tests/materials` runs every re-test of every rock, the
# confined ones included; `DEMPIPE_MATERIALS=weak,carthage` picks (whole re-tests);
# `python benchmarks/materials_scatter.py` runs every rock's re-tests on three seeds.
DEMO_ROCK = "medium"
ROTATING = list(RETESTS)


def selected(today: datetime.date | None = None) -> list[str]:
    """The rocks this run re-tests whole (above)."""
    choice = os.environ.get("DEMPIPE_MATERIALS", "rotate").strip()
    if choice == "all":
        return ROTATING
    if choice == "rotate":
        return [ROTATING[(today or datetime.date.today()).toordinal() % len(ROTATING)]]
    names = [n.strip() for n in choice.split(",") if n.strip()]
    unknown = set(names) - set(ROTATING)
    if unknown:
        raise pytest.UsageError(f"DEMPIPE_MATERIALS names {sorted(unknown)}; allowed: all, rotate, or some of "
                                f"{ROTATING}")
    return names


def test_the_rotation_re_tests_every_rock_within_nine_days(monkeypatch):
    monkeypatch.setenv("DEMPIPE_MATERIALS", "rotate")  # the rotation itself, whatever this run picks
    days = [datetime.date(2026, 12, 17) + datetime.timedelta(d) for d in range(len(ROTATING))]
    assert set().union(*(selected(d) for d in days)) == set(RETESTS)


def test_every_shipped_rock_is_re_tested_on_every_target_it_has():
    assert set(RETESTS) == set(builtin_materials())
    for name, held in RETESTS.items():
        t = load_material(name).targets
        assert set(held) == {p for p in METRIC if getattr(t, p) is not None}, name


@pytest.mark.parametrize("name", sorted(RETESTS))
def test_the_scatter_file_was_measured_on_the_shipped_file(name):
    cases = scatter(name)
    for case, metric, _ in held_metrics(name).values():
        assert len(cases[case][metric]["values"]) >= 3  # the three seeds at least


# a rock held to no target at all is one shipped uncalibrated (none since 2026-12-18)
NOT_CALIBRATED = {name for name, held in RETESTS.items() if set(held.values()) == {"measured"}}


@pytest.mark.parametrize("name", sorted(RETESTS))
def test_a_rock_is_marked_calibrated_unless_its_first_comment_says_why_not(name):
    m = load_material(name)
    text = builtin_materials()[name].read_text()
    if name in NOT_CALIBRATED:
        assert not m.calibrated and text.startswith("# NOT CALIBRATED")
    else:
        assert m.calibrated and "NOT CALIBRATED" not in text, f"{name}: run `dempipe calibrate {name}` and ship the result"


@pytest.mark.parametrize("name", sorted(RETESTS))
def test_a_rocks_summary_states_no_number_but_its_targets(name):
    """`dempipe calibrate` copies the base file's one-line summary into the file it writes, so a
    micro-parameter quoted there goes stale at the next calibration (strong-fj's "89.5 % of joints
    bonded" outlived two passes that moved the fraction). A summary may cite the seed (Table 6-1,
    chapter 4) and state a target in its unit; nothing else with a number."""
    import re

    m = load_material(name)
    text = re.sub(r"\b(Table|chapter|section|Fig\.|Figure|Figs)\s+[\d.\-]+", "", m.summary)
    units = {"MPa": (1e6, ("ucs", "tensile")), "GPa": (1e9, ("young",))}
    for number, unit in re.findall(r"(?<![\w.])(\d+(?:\.\d+)?)\s*([A-Za-z%]*)", text):
        assert unit in units, f"{name}: summary {m.summary!r} states {number} {unit}".rstrip()
        scale, props = units[unit]
        targets = [getattr(m.targets, p) for p in props if getattr(m.targets, p) is not None]
        # as written: to the digits printed (48.9 MPa is 4.89e7 Pa to half a unit in the last digit)
        half = 0.5 * 10 ** -len(number.partition(".")[2])
        assert any(abs(t / scale - float(number)) <= half for t in targets), \
            f"{name}: summary {m.summary!r} states {number} {unit}, not a target of the file"


def _check(name: str, runs: dict) -> None:
    off = []
    for prop, (case, metric, how) in held_metrics(name).items():
        if case not in runs:
            continue
        value, (lo, hi) = runs[case].metrics[metric], allowed(name, prop)
        if not lo <= value <= hi:
            off.append(f"{prop} ({how}) {value:.4g} outside [{lo:.4g}, {hi:.4g}]")
    assert not off, f"{name}: " + "; ".join(off)


@pytest.mark.engine
def test_the_demos_rock_meets_ucs_e_nu_every_run(tmp_path, cache_dir):
    """The cutting demo's rock, every run: its UCS test at the defaults (the rest of its re-test
    rotates with the others)."""
    scene, over = retest_cases(DEMO_ROCK, tmp_path)["ucs"]
    _check(DEMO_ROCK, {"ucs": execute(scene, over, RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))})


@pytest.mark.engine
@pytest.mark.parametrize("name", sorted(RETESTS))
def test_a_shipped_rock_re_tested_at_the_defaults_gives_what_its_file_promises(name, tmp_path, cache_dir):
    """UCS, E, nu and, where the rock has them, T (a tension test) and the friction angle (confined
    tests at 0 and 2000 psi), each in its band (the module's docstring)."""
    if name not in selected():
        pytest.skip(f"{name}: not in today's rotating subset {selected()} (DEMPIPE_MATERIALS=all runs it)")
    cases = retest_cases(name, tmp_path)
    if os.environ.get("DEMPIPE_MATERIALS", "rotate").strip() == "rotate" and is_flat_joint(load_material(name)):
        cases.pop("ccs", None)  # the rotation's subset (above)
    # two at a time on the 2 cores, the confined test (the longest) first
    order = sorted(cases, key=lambda c: c != "ccs")
    with ThreadPoolExecutor(min(2, os.cpu_count() or 1)) as pool:
        futures = {c: pool.submit(execute, cases[c][0], cases[c][1],
                                  RunOptions(runs_dir=tmp_path / c, cache_dir=cache_dir)) for c in order}
        runs = {c: f.result() for c, f in futures.items()}
    assert set(runs) == {case for case, _, _ in held_metrics(name).values()} - ({"ccs"} - set(cases))
    _check(name, runs)
