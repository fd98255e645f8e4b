"""Why the two weak flat-joint rocks are not calibrated (issue 15 item 2: "a material whose targets
are unreachable by its model ... says which target and why"): does their UCS answer the knobs
`dempipe calibrate` moves? Per rock, the shipped file and three changes of it, each on three
specimens (rock.seed 1-3) at the scenes' defaults, a UCS and a tension test each:

    python benchmarks/weak_flatjoint_knobs.py [--work DIR] [NAME ...]   (default: weak1-fj weak2-fj)

writes benchmarks/weak-flatjoint-knobs.md. The changes: both bond strengths x 1.3 (the UCS step's
last move, which a rate-free model's UCS would follow x 1.3), the joints' friction x 1.4 (the
friction step's knob), and 0.08 more of the joints bonded (the flat-joint UCS/T step's knob)."""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "benchmarks" / "weak-flatjoint-knobs.md"
SEEDS = (1, 2, 3)


def variants(name: str) -> dict:
    from dempipe.calibrate import Micro, _with
    from dempipe.components.material import load_material

    mi = Micro.of(load_material(name))
    bonded = min(1 - mi.gapped_fraction, mi.bonded_fraction + 0.08)
    more_bonded = "bonded fraction + 0.08" if bonded > mi.bonded_fraction else \
        "bonded fraction + 0.08 (no slit joint to bond: as shipped)"
    return {"as shipped": mi,
            "bond strengths x 1.3": _with(mi, tensile_strength=mi.tensile_strength * 1.3,
                                          shear_strength=mi.shear_strength * 1.3),
            "joint friction x 1.4": _with(mi, friction=mi.friction * 1.4),
            more_bonded: _with(mi, bonded_fraction=bonded)}


def measure(names: list[str], work: Path, jobs: int) -> dict:
    from dempipe.calibrate import apply
    from dempipe.components.material import load_material
    from dempipe.runs import execute, toml_text
    from dempipe.scenes import RunOptions

    opts = RunOptions(runs_dir=work / "runs", cache_dir=work / "cache")
    tasks = []
    for name in names:
        for i, (label, micro) in enumerate(variants(name).items()):
            path = work / f"{name}-{i}.toml"
            path.write_text(toml_text(apply(load_material(name), micro)))
            tasks += [(name, label, scene, path, seed) for seed in SEEDS for scene in ("ucs", "tension")]

    def one(task):
        name, label, scene, path, seed = task
        run = execute(scene, [f"material={path}", f"rock.seed={seed}"], opts)
        value = run.metrics["ucs_Pa" if scene == "ucs" else "tensile_strength_Pa"]
        print(f"{name} {label}: {scene} seed {seed} {value / 1e6:.3f} MPa", flush=True)
        return (name, label, scene), value

    out: dict = {}
    with ThreadPoolExecutor(jobs) as pool:
        for key, value in pool.map(one, tasks):
            out.setdefault(key, []).append(value)
    return out


def render(names: list[str], got: dict, argv: list[str]) -> str:
    from dempipe.study import written_by  # after __main__ puts the checkout first on sys.path

    from dempipe.components.material import load_material

    lines = [written_by(f"python benchmarks/weak_flatjoint_knobs.py{' ' + ' '.join(argv) if argv else ''}") + ": each row three specimens (rock.seed 1-3) at the scenes' defaults; mean +- the "
             "seeds' sample standard deviation; change: of the mean against the shipped file's.\n",
             "| rock | micro-parameters | UCS (MPa) | UCS change | T (MPa) | T change | UCS/T |", "|---|---|---|---|---|---|---|"]
    for name in names:
        t = load_material(name).targets
        base = {s: statistics.fmean(got[(name, "as shipped", s)]) for s in ("ucs", "tension")}
        for label in variants(name):
            u, tt = got[(name, label, "ucs")], got[(name, label, "tension")]
            mu, mt = statistics.fmean(u), statistics.fmean(tt)
            lines.append(f"| `{name}` | {label} | {mu / 1e6:.2f} +- {statistics.stdev(u) / 1e6:.2f} | {100 * (mu / base['ucs'] - 1):+.0f} % "
                         f"| {mt / 1e6:.3f} +- {statistics.stdev(tt) / 1e6:.3f} | {100 * (mt / base['tension'] - 1):+.0f} % | {mu / mt:.1f} |")
        lines.append(f"| `{name}` | targets | {t.ucs / 1e6:.2f} | | {t.tensile / 1e6:.3f} | | {t.ucs / t.tensile:.1f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    argv = sys.argv[1:]
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rocks", nargs="*", default=["weak1-fj", "weak2-fj"], metavar="ROCK")
    parser.add_argument("--work", type=Path, help="where the runs go (default: a new temporary folder)")
    args = parser.parse_args(argv)
    names, work = args.rocks, args.work or Path(tempfile.mkdtemp(prefix="dempipe-weak-fj-"))
    got = measure(names, work, min(2, os.cpu_count() or 1))
    TABLE.write_text(render(names, got, argv))
    print(f"wrote {TABLE}")
