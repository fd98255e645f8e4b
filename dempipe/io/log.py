"""Reader of the LAMMPS log (``log.lammps``): each run's thermo table, warnings, version, timings.

    from dempipe.io.log import read_log

    log = read_log("runs/cutting-.../log.lammps")
    log.version                 # "22 Jul 2025 - Update 4"
    log.runs[0].thermo          # DataFrame, the columns of that run's thermo_style (Step, Atoms, ...)
    log.runs[-1].loop_time_s    # "Loop time of ..." (None while the run is going or was cut off)
    log.runs[-1].breakdown      # {"Pair": s, "Neigh": s, "Comm": s, "Output": s, ...}, avg over ranks
    log.thermo                  # all runs' rows in one DataFrame, a `run` column first
    log.warnings, log.errors    # the text of each WARNING / ERROR line, in order
    log.joint_lambda            # dem/flatjoint's `lambda max` reports: joints, mean_lambda, reduced

Every ``run`` (and ``minimize``) prints a thermo header after its "Per MPI rank memory allocation"
line and its rows until "Loop time of"; a later run may use another thermo style, so each run
has its own columns. Rows are the lines with exactly one number per column: the other lines
inside a table (warnings, a `fix print` to the screen) are not rows. A log that ends inside a
run (still running, or killed) gives that run's complete rows and ``complete=False``.
``thermo_style custom`` and ``one`` are read; a run with ``multi`` or ``yaml`` has an empty table.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd

# thermo keywords LAMMPS prints as integers
INTEGER_KEYWORDS = frozenset({"Step", "Elapsed", "Elaplong", "Atoms", "Bonds", "Angles", "Dihedrals",
                              "Impropers", "Nbuild", "Ndanger"})
_LOOP = re.compile(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_VERSION = re.compile(r"^LAMMPS \((.+)\)\s*$")
_WALL = re.compile(r"^Total wall time: (\d+):(\d+):(\d+)")
_SECTION = re.compile(r"^(\w+)\s*\|\s*\S*\s*\|\s*(\S+)\s*\|")  # "Pair | min | avg | max |..."
# dempipe's plugin, as flat joints with `lambda max` are installed (Fig. 3.9)
_LAMBDA = re.compile(r"^dem/flatjoint: lambda max: (\d+) joints installed, mean lambda (\S+), (\d+) reduced")


@dataclass
class Run:
    """One run's thermo table and its "Loop time of" line (seconds, MPI ranks, steps, atoms)."""

    thermo: pd.DataFrame
    loop_time_s: Optional[float] = None
    procs: Optional[int] = None
    steps: Optional[int] = None
    atoms: Optional[int] = None
    line: int = 0  # the log line of the thermo header
    breakdown: dict[str, float] = field(default_factory=dict)  # "MPI task timing breakdown", avg s
    @property
    def complete(self) -> bool:
        return self.loop_time_s is not None


@dataclass
class Log:
    path: Path
    version: Optional[str]
    runs: list[Run] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    wall_time_s: Optional[float] = None
    joint_lambda: list[dict] = field(default_factory=list)

    @property
    def thermo(self) -> pd.DataFrame:
        """All runs' rows in one table (a column missing from a run's style is NaN there)."""
        tables = [r.thermo.assign(run=k) for k, r in enumerate(self.runs)]
        if not tables:
            return pd.DataFrame({"run": []})
        out = pd.concat(tables, ignore_index=True)
        return out[["run"] + [c for c in out.columns if c != "run"]]


def read_log(path: str | Path) -> Log:
    """Read a LAMMPS log (see the module doc)."""
    path = Path(path)
    lines = path.read_text(errors="replace").splitlines()
    log = Log(path, None)
    header: Optional[list[str]] = None
    rows: list[list[str]] = []
    at = 0
    expect_header = False

    def close(loop=None):
        nonlocal header, rows
        if header is not None:
            run = Run(_table(header, rows), line=at)
            if loop:
                run.loop_time_s, run.procs, run.steps, run.atoms = (float(loop[1]), int(loop[2]), int(loop[3]),
                                                                    int(loop[4]))
            log.runs.append(run)
        header, rows = None, []

    for number, text in enumerate(lines, 1):
        if text.startswith("WARNING"):
            log.warnings.append(text.partition(":")[2].strip() or text)
            continue
        if text.startswith("ERROR"):
            log.errors.append(text.partition(":")[2].strip() or text)
            continue
        if m := _LAMBDA.match(text):
            log.joint_lambda.append({"joints": int(m.group(1)), "mean_lambda": float(m.group(2)),
                                     "reduced": int(m.group(3))})
            continue
        if log.version is None and (m := _VERSION.match(text)):
            log.version = m.group(1)
            continue
        if text.startswith("Per MPI rank memory allocation"):
            close()
            expect_header = True
            continue
        if expect_header:
            expect_header = False
            tokens = text.split()
            columnar = tokens and not _numeric(tokens) and not text.startswith(("-", "keywords"))
            header, rows, at = (tokens if columnar else []), [], number  # multi, yaml: no columns
            if columnar:
                continue
        if header is not None:
            if m := _LOOP.match(text):
                close(m)
                continue
            tokens = text.split()
            if header and len(tokens) == len(header) and _numeric(tokens):
                rows.append(tokens)
            continue
        if log.runs and (m := _SECTION.match(text)) and m.group(1) != "Section":
            try:
                log.runs[-1].breakdown[m.group(1)] = float(m.group(2))
            except ValueError:
                pass
            continue
        if m := _WALL.match(text):
            log.wall_time_s = int(m.group(1)) * 3600 + int(m.group(2)) * 60 + int(m.group(3))
    close()
    return log


def _numeric(tokens: list[str]) -> bool:
    try:
        for t in tokens:
            float(t)
        return True
    except ValueError:
        return False


def _table(header: list[str], rows: list[list[str]]) -> pd.DataFrame:
    values = np.array(rows, dtype=float).reshape(len(rows), len(header))
    out = pd.DataFrame(values, columns=header)
    for c in header:
        if c in INTEGER_KEYWORDS and np.isfinite(out[c]).all():
            out[c] = out[c].astype(np.int64)
    return out
