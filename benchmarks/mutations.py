"""Mutation testing by hand (issue 20): plausible bugs put into the code one at a time, the tests
that should catch each run against it, and the result written to tests/MUTATIONS.md (with date,
machine and command). A mutation that no test catches is a hole in the suite: the table says so.

Each mutation replaces one exact piece of source text (it must occur once); the file is restored
from a copy afterwards, whatever happens. Run from the repository with an editable install (the
tests must import the mutated checkout): python benchmarks/mutations.py
"""

from __future__ import annotations

import argparse
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from dempipe.study import written_by

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "tests" / "MUTATIONS.md"

# (what the bug is, file, text, replacement, the tests that should catch it)
MUTATIONS = [
    ("MSE_x from the vertical force instead of the horizontal (a swapped column)",
     "dempipe/analysis/drilling.py", '        "mse_x_Pa": mse_x(fx, doc, x),', '        "mse_x_Pa": mse_x(fy, doc, x),',
     "tests/analysis/test_drilling.py"),
    ("MSE_x work without the sign of the reaction (a wrong sign)",
     "dempipe/analysis/drilling.py", "    work_j = -np.sum(force_n[1:] * np.diff(x))",
     "    work_j = np.sum(force_n[1:] * np.diff(x))", "tests/analysis/test_drilling.py"),
    ("Mohr-Coulomb cohesion twice too large (a factor 2)",
     "dempipe/analysis/mohr.py", "    cohesion = ucs * (1.0 - sin_phi) / (2.0 * np.cos(phi))",
     "    cohesion = ucs * (1.0 - sin_phi) / np.cos(phi)", "tests/analysis/test_mohr.py"),
    ("a rotational bond's critical force from twice its area (a factor 2 in a strength)",
     "dempipe/components/bonds.py", '        "fcr": bond.tensile_strength * area,',
     '        "fcr": 2 * bond.tensile_strength * area,', "tests/components/test_components.py"),
    ("batch-means interval with the normal quantile in place of Student's t on B - 1 dof",
     "dempipe/analysis/steady.py", "    half = float(stats.t.ppf(0.5 + level / 2, n_b - 1) * sd / np.sqrt(n_b))",
     "    half = float(stats.norm.ppf(0.5 + level / 2) * sd / np.sqrt(n_b))", "tests/analysis/test_steady.py"),
    ("the ratio's delta-method residual without the ratio (the denominator's scatter ignored)",
     "dempipe/analysis/steady.py", "        z = (aj - r * bj) / bj.mean()",
     "        z = aj / bj.mean()", "tests/analysis/test_steady.py tests/analysis/test_drilling.py"),
]


def run_tests(tests: str) -> tuple[bool, str]:
    """(caught, the first failing test or why none failed)."""
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *tests.split()],
                         capture_output=True, text=True, cwd=REPO)
    failed = [line.split(" ")[1] for line in res.stdout.splitlines() if line.startswith("FAILED ")]
    return res.returncode != 0, (failed[0].split(" - ")[0] if failed else res.stdout.strip().splitlines()[-1])


def main() -> None:
    # A mutation is written into the checkout itself (the tests import it); a stop by SIGTERM or
    # SIGHUP (a timeout, a closed terminal) must still run the `finally` that restores the file.
    def stop(signum, frame):
        raise SystemExit(f"stopped by signal {signum}: the mutated file is restored")

    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, stop)
    rows = []
    for what, rel, old, new, tests in MUTATIONS:
        path = REPO / rel
        text = path.read_text()
        if text.count(old) != 1:
            raise SystemExit(f"{rel}: the mutation's text occurs {text.count(old)} times, not once: {old!r}")
        backup = Path(tempfile.mkdtemp()) / path.name
        shutil.copy2(path, backup)
        try:
            path.write_text(text.replace(old, new))
            caught, by = run_tests(tests)
        finally:
            shutil.copy2(backup, path)
        rows.append((what, rel, caught, by))
        print(("caught" if caught else "MISSED"), "|", what, "|", by, flush=True)
    # the unmutated code passes the same tests (else "caught" would mean nothing)
    clean, why = run_tests(" ".join(sorted({t for m in MUTATIONS for t in m[4].split()})))
    lines = [
        "# Deliberate mutations and the tests that caught them",
        "",
        written_by("python benchmarks/mutations.py", f", {platform.machine()}, Python {platform.python_version()}")
        + ". Each row is one plausible bug put",
        "into the source, the named tests run against it, the file restored. The unmutated code passes",
        f"the same tests: {'yes' if not clean else 'NO: ' + why}.",
        "",
        "| mutation | file | caught | by |",
        "|---|---|---|---|",
        *[f"| {w} | `{r}` | {'yes' if c else '**no**'} | `{b}` |" for w, r, c, b in rows],
        "",
    ]
    OUT.write_text("\n".join(lines))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    main()
