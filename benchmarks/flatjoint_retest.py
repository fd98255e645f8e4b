"""The shipped flat-joint rocks re-tested at the scene defaults (issue 15: the flat joint's element
moments), for one dempipe tree (its plugin and its material files):

    python benchmarks/flatjoint_retest.py run TREE OUT [NAME ...]     # writes OUT/results.json
    python benchmarks/flatjoint_retest.py render BEFORE.json AFTER.json > benchmarks/flatjoint-retest.md

Per material: `dempipe run ucs --set material=NAME` (UCS, the full test's E and nu), the same test
with both bond strengths x min(100, 1e11 / the larger) and the strain limit at target UCS / target
E (E and nu as `dempipe calibrate` measures a flat-joint rock's) and `dempipe run tension`. Run it
on the tree before a change and after it (another checkout: `run` imports dempipe from TREE)."""
from __future__ import annotations

import argparse
import datetime
import json
import os
import pathlib
import platform
import sys
import time

NAMES = ["medium-fj", "weak1-fj", "weak2-fj", "strong-fj"]



def pa(metrics: dict, name: str) -> float:
    """A stress metric under the unit rule (`ucs_Pa`), or its old key where TREE's code is older."""
    return metrics[f"{name}_Pa"] if f"{name}_Pa" in metrics else metrics[name]

def run(tree: str, out: pathlib.Path, names: list[str]) -> None:
    import tomllib

    import tomli_w
    sys.path.insert(0, tree)
    import dempipe
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions
    assert dempipe.__file__.startswith(tree), dempipe.__file__
    out.mkdir(parents=True, exist_ok=True)
    opts = RunOptions(runs_dir=out / "runs", cache_dir=out / "cache")
    res = {}
    for name in names or NAMES:
        t0 = time.time()
        data = tomllib.loads((pathlib.Path(tree) / "dempipe" / "materials" / f"{name}.toml").read_text())
        tg, b = data["targets"], data["bond"]
        u = execute("ucs", [f"material={name}"], opts).metrics
        factor = min(100.0, 1e11 / max(b["tensile_strength"], b["shear_strength"]))
        strong = dict(data, name=name + "-strong", bond=dict(b, tensile_strength=b["tensile_strength"] * factor,
                                                            shear_strength=b["shear_strength"] * factor))
        p = out / f"{name}-strong.toml"
        p.write_text(tomli_w.dumps(strong))
        s = execute("ucs", [f"material={p}", f"loading.strain_limit={tg['ucs'] / tg['young']!r}"], opts).metrics
        t = execute("tension", [f"material={name}"], opts).metrics
        res[name] = {"targets": tg, "ucs": pa(u, "ucs"), "young_full": pa(u, "young_fit"), "poisson_full": u["poisson_fit"],
                     "young_strong": pa(s, "young_fit"), "poisson_strong": s["poisson_fit"],
                     "tensile": pa(t, "tensile_strength"), "wall_s": time.time() - t0}
        (out / "results.json").write_text(json.dumps(res, indent=2))


def render(before: dict, after: dict, argv: list[str]) -> str:
    pct = lambda v, t: f"{100 * (v / t - 1):+.1f} %"
    rows = []
    for name in NAMES:
        if name not in before or name not in after:
            continue
        b, a, tg = before[name], after[name], after[name]["targets"]
        rows.append(f"| `{name}` | {tg['ucs'] / 1e6:.4g} | {b['ucs'] / 1e6:.2f} -> {a['ucs'] / 1e6:.2f} "
                    f"({pct(a['ucs'], tg['ucs'])}) | {tg['young'] / 1e9:.4g} | {b['young_strong'] / 1e9:.2f} -> "
                    f"{a['young_strong'] / 1e9:.2f} ({pct(a['young_strong'], tg['young'])}) | {tg['poisson']:.3g} | "
                    f"{b['poisson_strong']:.3f} -> {a['poisson_strong']:.3f} ({pct(a['poisson_strong'], tg['poisson'])}) | "
                    f"{tg['tensile'] / 1e6:.4g} | {b['tensile'] / 1e6:.3f} -> {a['tensile'] / 1e6:.3f} "
                    f"({pct(a['tensile'], tg['tensile'])}) | {a['tensile'] / a['ucs']:.3f} |")
    when = datetime.datetime.fromtimestamp(os.path.getmtime(argv[1]), datetime.timezone.utc)
    head = (f"Written by `python benchmarks/flatjoint_retest.py render {' '.join(argv)}` from two runs of "
            f"`python benchmarks/flatjoint_retest.py run TREE OUT` (before: TREE with commit 25c0dc2's plugin, "
            f"after: with the flat joint's element moments, issue 15; both with 25c0dc2's material files; "
            f"the runs were made by this code from a scratch copy of it), "
            f"{when:%Y-%m-%d %H:%M} UTC ({platform.node() or 'vm'}, {os.cpu_count()} cores, 1 rank).\n\n"
            "E and nu are the strong-bond values (both strengths x min(100, 1e11 / the larger), the strain "
            "limit at target UCS / target E), as `dempipe calibrate` measures a flat-joint rock's; the "
            "percentages are against the material file's targets.\n\n")
    table = ("| material | UCS target (MPa) | before -> after | E target (GPa) | before -> after | nu target | "
             "before -> after | T target (MPa) | before -> after | T/UCS after |\n|---|---|---|---|---|---|---|---|---|---|\n")
    return head + table + "\n".join(rows) + "\n"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    verbs = parser.add_subparsers(dest="verb", required=True)
    run_p = verbs.add_parser("run", help="re-test the flat-joint rocks with TREE's dempipe into OUT/results.json")
    run_p.add_argument("tree", metavar="TREE")
    run_p.add_argument("out", type=pathlib.Path, metavar="OUT")
    run_p.add_argument("names", nargs="*", metavar="NAME")
    render_p = verbs.add_parser("render", help="the table of two runs' results.json, before and after")
    render_p.add_argument("before", metavar="BEFORE.json")
    render_p.add_argument("after", metavar="AFTER.json")
    args = parser.parse_args()
    if args.verb == "run":
        run(args.tree, args.out, args.names)
    else:
        before, after = (json.loads(pathlib.Path(p).read_text()) for p in (args.before, args.after))
        sys.stdout.write(render(before, after, [args.before, args.after]))
