"""What a cutting measurement costs: the demo's wall time cold (its specimen generated) and warm
(specimen cached), on 1 and 2 MPI ranks, side by side in one run; and the cost of the steady-state
statistics themselves on a 100,000-sample series (MSER-5 and the batch-means intervals; target
< 1 s). Writes benchmarks/measurement.md (date, machine, command) and prints it.

Usage: python benchmarks/measurement.py [--skip-demo]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.signal import lfilter

from dempipe.analysis import steady
from dempipe.study import written_by


def statistics_cost() -> list[str]:
    rng = np.random.default_rng(0)
    y = lfilter([1.0], [1.0, -0.9], rng.normal(size=100_000))
    t0 = time.perf_counter()
    d = steady.mser_truncation(y)
    t1 = time.perf_counter()
    iv = steady.ratio_ci(np.abs(y[d:]), np.ones(y.size - d))
    t2 = time.perf_counter()
    return ["| step | time (s) |", "|---|---|", f"| MSER-5 truncation (100,000 samples) | {t1 - t0:.4f} |",
            f"| batch-means ratio CI (100,000 samples) | {t2 - t1:.4f} |",
            f"| both | {t2 - t0:.4f} (target < 1 s) |", "", f"(n_eff of the AR(1) series: {iv.n_eff:.0f})"]


def demo(ranks: int, cache: Path, runs: Path) -> tuple[float, dict]:
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "dempipe.cli", "run", "cutting-demo", "--np", str(ranks),
                          "--runs-dir", str(runs), "--force", "--quiet"],
                         capture_output=True, text=True, env=dict(os.environ, DEMPIPE_CACHE=str(cache)))
    wall = time.perf_counter() - t0
    folder = Path(res.stdout.strip().splitlines()[-1]) if res.returncode == 0 else None
    if folder:
        return wall, json.loads((folder / "metrics.json").read_text())
    # a failed run names its folder last; its status says why
    last = res.stderr.strip().splitlines()[-1] if res.stderr.strip() else "no output"
    failed = Path(last.rsplit(": ", 1)[-1]) / "status.json"
    reason = json.loads(failed.read_text()).get("reason", last) if failed.exists() else last
    return wall, {"error": " ".join(str(reason).split())[:300]}


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--skip-demo", action="store_true", help="the statistics' cost alone")
    skip_demo = parser.parse_args(argv).skip_demo
    lines = ["# Measurement cost", "", written_by(f"python benchmarks/measurement.py {' '.join(argv)}",
                                                  f", {platform.machine()}, Python {platform.python_version()}"),
             "", "## Statistics", ""]
    lines += statistics_cost()
    if not skip_demo:
        lines += ["", "## The demo (`dempipe run cutting-demo`), wall time of the whole command", "",
                  "| ranks | specimen | wall (s) | MSE_x (MPa) | DOC (mm) | mean Fy / WOB |", "|---|---|---|---|---|---|"]
        work = Path(tempfile.mkdtemp(prefix="dempipe-measure-"))
        # the plugin is built once per installation, not per specimen: "cold" is the specimen
        # generated, with the plugin already built (it is copied into each fresh cache)
        from dempipe.plugin import plugin_path
        built = plugin_path(root=work / "plugin-cache").parent.parent
        for ranks in (1, 2):
            cache = work / f"cache-{ranks}"
            shutil.copytree(built, cache / "plugin")
            for kind in ("cold", "warm"):
                wall, m = demo(ranks, cache, work / "runs")
                if "error" in m:
                    lines.append(f"| {ranks} | {kind} | {wall:.1f} | failed: {m['error']} | | |")
                    continue
                lines.append(f"| {ranks} | {kind} | {wall:.1f} | {m['mse_x_Pa'] * 1e-6:.3g} ± {m['mse_x_Pa_ci95'] * 1e-6:.2g} | "
                             f"{m['mean_doc_m'] * 1e3:.3g} ± {m['mean_doc_m_ci95'] * 1e3:.2g} | {m.get('fy_over_wob', float('nan')):.2f} |")
        from dempipe.study import rocks_line
        lines += ["", rocks_line(sorted((work / "runs").glob("cutting-*")))]
    text = "\n".join(lines) + "\n"
    (Path(__file__).parent / "measurement.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main(sys.argv[1:])
