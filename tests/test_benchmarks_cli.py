"""Every benchmark script reads its arguments (argparse) before it does anything: `--help` prints
its usage and returns, with no run started. A benchmark given `--help` once ran the demo, and
`mutations.py`, stopped, left a mutated source file behind. (An unknown option is then argparse's
exit 2; checking it too would double this test's cost, about 30 CPU seconds.)"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((ROOT / "benchmarks").glob("*.py"))


def test_every_benchmark_prints_its_usage_and_starts_nothing():
    assert len(SCRIPTS) >= 20
    before = set(ROOT.iterdir())
    # all at once: each is an interpreter start and its imports, no run
    procs = {p.name: subprocess.Popen([sys.executable, str(p), "--help"], cwd=ROOT, stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True) for p in SCRIPTS}
    try:
        helped = {name: (*proc.communicate(timeout=300), proc.returncode) for name, proc in procs.items()}
    finally:
        for proc in procs.values():  # one that hangs (a run started) outlives no test
            proc.kill()
    assert {n: (rc, err[-300:]) for n, (out, err, rc) in helped.items() if rc != 0 or "usage:" not in out} == {}
    assert set(ROOT.iterdir()) == before  # nothing written beside the checkout
