"""Every shipped rock that tests/materials re-tests, re-tested at once (CI runs a rotating subset of
them: tests/materials/test_builtin_materials.py says which), written as a table:

    python benchmarks/materials_retest.py [OUT] > benchmarks/materials-retest.md

Per rock: `dempipe run ucs --set material=NAME` at the scenes' defaults and, where the re-test
checks the tensile strength, `dempipe run tension`; the properties the re-test holds (the test
module's RETESTS), each against the file's targets with the re-test's tolerance (10 %). OUT (default: a scratch folder) holds the runs."""
from __future__ import annotations

import datetime
import json
import os
import pathlib
import platform
import sys
import tempfile

TOLERANCE = 0.10  # the re-test's (tests/materials/test_builtin_materials.py)


def measure(out: pathlib.Path) -> list[dict]:
    from dempipe.components.material import load_material
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions
    from tests.materials.test_builtin_materials import RETESTS

    opts = RunOptions(runs_dir=out / "runs", cache_dir=out / "cache")
    rows = []
    for name, held in RETESTS.items():
        m = load_material(name)
        runs = {"ucs": execute("ucs", [f"material={name}"], opts)}
        if any(target == "tensile" for target, _ in held):
            runs["tension"] = execute("tension", [f"material={name}"], opts)
        metrics = {k: v for run in runs.values() for k, v in run.metrics.items()}
        got = {target: (metrics[metric], getattr(m.targets, target)) for target, metric in held}
        # the tests' own wall time, from their folders (a reused folder keeps the time it took)
        wall = sum(json.loads((r.path / "status.json").read_text())["wall_time_s"] for r in runs.values())
        rows.append({"name": name, "model": m.bond.model, "got": got, "wall_s": wall})
    return rows


def render(rows: list[dict]) -> str:
    units = {"ucs": ("UCS", 1e-6, "MPa"), "young": ("E", 1e-9, "GPa"), "poisson": ("nu", 1, ""),
             "tensile": ("T", 1e-6, "MPa")}
    lines = [f"Written by `python benchmarks/materials_retest.py` on "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC ({platform.node() or 'vm'}, "
             f"{os.cpu_count()} cores, 1 rank): each rock's re-test of tests/materials at the scenes' "
             f"defaults, against its material file's targets (the re-test's tolerance: "
             f"{100 * TOLERANCE:.0f} %).\n",
             "| rock, property | bond model | measured | target | difference | within tolerance | test wall time (s) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        for i, (key, (value, target)) in enumerate(r["got"].items()):
            label, scale, unit = units[key]
            diff = value / target - 1
            wall = f"{r['wall_s']:.0f}" if i == 0 else ""
            lines.append(f"| `{r['name']}` {label} | {r['model']} | {value * scale:.4g} {unit} | {target * scale:.4g} {unit} "
                         f"| {100 * diff:+.1f} % | {'yes' if abs(diff) <= TOLERANCE else '**no**'} "
                         f"| {wall} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # tests.materials' lists
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(tempfile.mkdtemp(prefix="dempipe-retest-"))
    sys.stdout.write(render(measure(out)))
