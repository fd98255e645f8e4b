"""Why the flat-joint rocks' friction angle stays above its target (issue 15 item 2: "say where it
cannot [reach a target], measured"): which micro-parameter moves a flat-joint rock's Mohr-Coulomb
friction angle, and what it does to the UCS and T beside it. Per rock, the shipped file and two
changes of it on one specimen (rock.seed 1: the friction angle's seed-to-seed scatter is 0.3 deg on
weak1-fj and strong-fj, benchmarks/materials-scatter.md), a confined test at 0 and 2000 psi (the
calibration's pressures), a UCS and a tension test each, at the scenes' defaults:

    python benchmarks/flatjoint_friction_knobs.py [--work DIR] [--jobs J] [NAME ...]
                                                  (default: weak1-fj strong-fj)

writes benchmarks/flatjoint-friction-knobs.md. The changes: the bonded elements' own friction angle
to 0 (the c + sigma tan(phi_b) of their shear strength: PFC's fj_fa, the knob Potyondy 2012 names
for the angle), the joints' friction x 0.6 (what `dempipe calibrate`'s friction step moves; on
weak1-fj it is also the UCS/T knob, calibrate --flat-joint-ucs-knob joint_friction), and the
structure: the installation gap x 0.5 (fewer joints) and 2 elements a joint instead of 4 (less of
the joint's bending resistance that makes the interlocking)."""
from __future__ import annotations

import argparse
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "benchmarks" / "flatjoint-friction-knobs.md"
SEED = 1
TESTS = {"ccs": "friction_angle_deg", "ucs": "ucs_Pa", "tension": "tensile_strength_Pa"}


def variants(name: str) -> dict:
    from dempipe.calibrate import Micro, _with
    from dempipe.components.material import load_material

    m = load_material(name)
    mi = Micro.of(m)
    return {"as shipped": ({}, mi),
            "bond friction angle 0 deg": ({"friction_angle": 0.0}, mi),
            "joint friction x 0.6": ({}, _with(mi, friction=mi.friction * 0.6)),
            "installation gap x 0.5": ({"installation_gap_ratio": m.bond.installation_gap_ratio * 0.5}, mi),
            "2 elements a joint": ({"segments": 2}, mi)}


def material_file(name: str, bond: dict, micro, path: Path) -> Path:
    from dempipe.calibrate import apply
    from dempipe.components.material import load_material
    from dempipe.runs import toml_text

    m = apply(load_material(name), micro)
    m = m.model_copy(update={"bond": m.bond.model_copy(update=bond)})
    path.write_text(toml_text(m))
    return path


def measure(names: list[str], work: Path, jobs: int) -> dict:
    from dempipe.calibrate import CalibrationPlan
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions

    pressures = CalibrationPlan().pressures  # the friction step's confined test, as the calibration runs it
    opts = RunOptions(runs_dir=work / "runs", cache_dir=work / "cache")
    work.mkdir(parents=True, exist_ok=True)
    tasks = []
    for name in names:
        for i, (label, (bond, micro)) in enumerate(variants(name).items()):
            path = material_file(name, bond, micro, work / f"{name}-{i}.toml")
            tasks += [(name, label, scene, path) for scene in TESTS]

    def one(task):
        name, label, scene, path = task
        extra = [f"confinement.pressures=[{', '.join(repr(float(p)) for p in pressures)}]"] if scene == "ccs" else []
        run = execute(scene, [f"material={path}", f"rock.seed={SEED}", *extra], opts)
        value = run.metrics[TESTS[scene]]
        print(f"{name} {label}: {scene} {value:.4g} ({run.metrics.get('wall_time_s', 0):.0f} s)", flush=True)
        return (name, label, scene), (value, run.metrics.get("wall_time_s", float("nan")))

    with ThreadPoolExecutor(jobs) as pool:
        return dict(pool.map(one, tasks))


def render(names: list[str], got: dict, argv: list[str]) -> str:
    from dempipe.study import written_by  # after __main__ puts the checkout first on sys.path

    from dempipe.calibrate import Micro
    from dempipe.components.material import load_material

    lines = [written_by(f"python benchmarks/flatjoint_friction_knobs.py{' ' + ' '.join(argv) if argv else ''}") + f": each row one specimen (rock.seed {SEED}) at the scenes' defaults; phi from "
             f"the confined test at 0 and 2000 psi (Mohr-Coulomb, Appendix B); UCS from the UCS test, T from the "
             f"tension test.\n",
             "| rock | micro-parameters | bond friction angle (deg) | joint friction | installation gap (R_min) | "
             "elements a joint | phi (deg) | UCS (MPa) | T (MPa) | UCS/T | confined test (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        t = load_material(name).targets
        b = load_material(name).bond
        for label, (bond, micro) in variants(name).items():
            (phi, wall), (ucs, _), (ten, _) = (got[(name, label, s)] for s in TESTS)
            lines.append(f"| `{name}` | {label} | {bond.get('friction_angle', b.friction_angle):g} | "
                         f"{micro.friction:.3g} | {bond.get('installation_gap_ratio', b.installation_gap_ratio):g} | "
                         f"{bond.get('segments', b.segments)} | {phi:.1f} | {ucs / 1e6:.2f} | {ten / 1e6:.3f} | "
                         f"{ucs / ten:.1f} | {wall:.0f} |")
        lines.append(f"| `{name}` | targets | | | | | {t.friction_angle:g} | {t.ucs / 1e6:.2f} | {t.tensile / 1e6:.3f} | "
                     f"{t.ucs / t.tensile:.1f} | |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    argv = sys.argv[1:]
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rocks", nargs="*", default=["weak1-fj", "strong-fj"], metavar="ROCK")
    parser.add_argument("--work", type=Path, help="where the runs go (default: a new temporary folder)")
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args(argv)
    work = args.work or Path(tempfile.mkdtemp(prefix="dempipe-fj-phi-"))
    got = measure(args.rocks, work, args.jobs)
    TABLE.write_text(render(args.rocks, got, argv))
    print(f"wrote {TABLE}")
