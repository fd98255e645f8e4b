"""Reader of the LAMMPS log (``log.lammps``): each run's thermo table, warnings, version, timings.

    from dempipe.io.log import read_log

    log = read_log("runs/cutting-.../log.lammps")
    log.version                 # "22 Jul 2025 - Update 4"
    log.runs[0].thermo          # DataFrame, the columns of that run's thermo_style (Step, Atoms, ...)
    log.runs[-1].loop_time_s    # "Loop time of ..." (None while the run is going or was cut off)
    log.runs[-1].breakdown      # {"Pair": s, "Neigh": s, "Comm": s, "Output": s, ...}, avg over ranks
    log.runs[-1].nlocal         # (ave, max, min) atoms a rank owns at the run's end ("Nlocal:")
    log.thermo                  # all runs' rows in one DataFrame, a `run` column first
    log.warnings, log.errors    # the text of each WARNING / ERROR line, in order
    log.joint_lambda            # dem/flatjoint's `lambda max` reports: joints, mean_lambda, reduced

Every ``run`` (and ``minimize``) prints a thermo header after its "Per MPI rank memory allocation"
line ("Memory usage per processor" before 2017; a `Step ...` header followed by a row is found
without either) and its rows until "Loop time of"; a later run may use another thermo style, so
each run has its own columns. ``thermo_style custom`` and ``one`` give the lines with one number
per column as rows: the other lines inside a table (warnings, a `fix print` to the screen) are
not rows, but one that has the header's width and values that all start like numbers without
all being numbers is a damaged row, and is refused. ``multi`` gives a row per "---- Step N -----
CPU = t (sec) ----" block (columns Step, CPU and the block's keywords), ``yaml`` a row per
``  - [...]`` line of its ``data:``. A keyword listed twice comes as ``KinEng``, ``KinEng.1``.
A log that ends inside a run (still running, or killed) gives that run's complete rows and
``complete=False``; a last line without its newline, a multi block not yet followed by another
line, may be cut and are left out. A damaged log, or a finished run whose rows were not
recognised, raises `dempipe.errors.FileFormatError` naming the file and the line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd

from ._files import Lines, floats, garbled, is_number, read_lines, unique_names

# thermo keywords LAMMPS prints as integers
INTEGER_KEYWORDS = frozenset({"Step", "Elapsed", "Elaplong", "Atoms", "Bonds", "Angles", "Dihedrals",
                              "Impropers", "Nbuild", "Ndanger"})
_NLOCAL = re.compile(r"^Nlocal:\s+(\S+) ave\s+(\S+) max\s+(\S+) min")
_LOOP = re.compile(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_MEMORY = ("Per MPI rank memory allocation", "Memory usage per processor")  # since 2017; before
_MBYTES = re.compile(r"=\s*(.*?)\s*Mbytes")
_MULTI = re.compile(r"^-+ Step\s+(\S+) -+ CPU =\s+(\S+) \(sec\) -+\s*$")
_PAIRS = re.compile(r"^\s*(\S+\s*=\s*\S+\s*)+$")
_PAIR = re.compile(r"(\S+)\s*=\s*(\S+)")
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
    memory_mb: Optional[float] = None  # "Per MPI rank memory allocation": the largest rank's, Mbytes
    # "Nlocal:" after the breakdown: the atoms a rank owns at the run's end, (ave, max, min); max /
    # ave is the run's load imbalance in atoms
    nlocal: Optional[tuple[float, float, float]] = None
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
    source = read_lines(path, strict=False)
    # a last line without its newline may be cut inside a number: the log is still being written
    lines = source.complete(partial=True)
    log = Log(source.path, None)
    table: Optional[_Table] = None
    expect_header = False  # after the memory line: the next lines open the run's thermo output
    memory: Optional[float] = None  # the memory line's, for the run whose header follows it

    def close(number: int, loop=None):
        nonlocal table
        if table is not None:
            run = Run(table.frame(source, complete=loop is not None), line=table.line, memory_mb=memory)
            if loop:
                run.loop_time_s, run.procs, run.steps, run.atoms = (float(loop[1]), int(loop[2]), int(loop[3]),
                                                                    int(loop[4]))
            log.runs.append(run)
        elif loop and expect_header:
            raise source.fail(number, "a run whose thermo output is in a form this reader does not know "
                                      "(thermo_style custom, one, multi and yaml are read)")
        table = None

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
        if text.startswith(_MEMORY):
            close(number)
            expect_header = True
            m = _MBYTES.search(text)
            try:  # "(min/avg/max) = 4.3 | 4.3 | 4.3 Mbytes", or one number before 2017
                memory = max(float(v) for v in m.group(1).split("|")) if m else None
            except ValueError:
                memory = None
            continue
        if table is None and (expect_header or _header_at(lines, number - 1)):
            table = _Table.start(text, number)
            if table is not None:
                expect_header = False
                continue
        if m := _LOOP.match(text):
            close(number, m)
            expect_header = False
            continue
        if table is not None:
            table.add(source, text, number)
            continue
        if log.runs and (m := _SECTION.match(text)) and m.group(1) != "Section":
            try:
                log.runs[-1].breakdown[m.group(1)] = float(m.group(2))
            except ValueError:
                pass
            continue
        if log.runs and (m := _NLOCAL.match(text)):
            log.runs[-1].nlocal = (float(m.group(1)), float(m.group(2)), float(m.group(3)))
            continue
        if m := _WALL.match(text):
            log.wall_time_s = int(m.group(1)) * 3600 + int(m.group(2)) * 60 + int(m.group(3))
    close(len(lines))
    return log


def _header_at(lines: list[str], i: int) -> bool:
    """A `Step ...` column header at lines[i] followed by a row (logs before 2017 print no "Per MPI
    rank memory" line before it), or a thermo_style multi block."""
    if _MULTI.match(lines[i]):
        return True
    tokens = lines[i].split()
    if "Step" not in tokens or any(is_number(t) for t in tokens) or i + 1 >= len(lines):
        return False
    after = lines[i + 1].split()
    return len(after) == len(tokens) and all(is_number(t) for t in after)


class _Table:
    """One run's thermo output as it is read: `custom` / `one` columns, `multi` blocks of
    "Key = value" pairs under a "---- Step N ----- CPU = t (sec) ----" line, or `yaml` documents."""

    def __init__(self, style: str, line: int, names: Optional[list[str]] = None):
        self.style, self.line, self.names = style, line, names
        self.rows: list[tuple[int, list[str]]] = []  # (line, tokens)
        self.block: Optional[tuple[int, dict[str, str]]] = None  # multi: the block being read

    @classmethod
    def start(cls, text: str, number: int) -> Optional["_Table"]:
        if m := _MULTI.match(text):
            table = cls("multi", number)
            table.block = (number, {"Step": m.group(1), "CPU": m.group(2)})
            return table
        if text.strip() == "---":
            return cls("yaml", number)
        tokens = text.split()
        if tokens and not any(is_number(t) for t in tokens) and not text.startswith("-"):
            return cls("columns", number, tokens)
        return None

    def add(self, source: Lines, text: str, number: int) -> None:
        if "\ufffd" in text:  # bytes that are not text inside a table: damage, not a message
            raise source.fail(number, "bytes that are not UTF-8 text inside the thermo output: damaged file")
        tokens = text.split()
        if self.style == "columns":
            if len(tokens) == len(self.names):
                if all(is_number(t) for t in tokens):
                    self.rows.append((number, tokens))
                elif garbled(tokens):
                    raise source.fail(number, f"a thermo row with a value that is not a number: {text.strip()[:80]!r}")
        elif self.style == "multi":
            if m := _MULTI.match(text):
                self._end_block(source)
                self.block = (number, {"Step": m.group(1), "CPU": m.group(2)})
            elif self.block is not None and _PAIRS.match(text):
                pairs = _PAIR.findall(text)
                if bad := next((f"{k} = {v}" for k, v in pairs if not is_number(v)), None):
                    raise source.fail(number, f"a thermo_style multi value that is not a number: {bad[:60]!r}")
                self.block[1].update(pairs)
            else:
                self._end_block(source)  # any other line ends the block: it is whole
        elif text.startswith("keywords:"):
            self.names = re.findall(r"'([^']*)'", text)
        elif self.names is not None and text.startswith("  - ["):
            values = [t.strip() for t in text.strip()[3:].rstrip("]").split(",")]
            if not text.rstrip().endswith("]") or values.pop() != "":
                raise source.fail(number, f"a yaml thermo row that is cut off or malformed: {text.strip()[:80]!r}")
            self.rows.append((number, values))

    def _end_block(self, source: Lines) -> None:
        if self.block is None:
            return
        number, pairs = self.block
        self.block = None
        if self.names is None:
            self.names = list(pairs)
        if list(pairs) != self.names:
            raise source.fail(number, f"a thermo_style multi block with keywords {' '.join(pairs)} where the run's "
                                      f"first has {' '.join(self.names)}")
        self.rows.append((number, list(pairs.values())))

    def frame(self, source: Lines, complete: bool) -> pd.DataFrame:
        if complete:
            self._end_block(source)  # else a last block may be cut: dropped as a cut row is
            if not self.rows:  # LAMMPS prints a row at a run's start: its rows were not recognised
                raise source.fail(self.line, "a finished run with no thermo row read (a thermo output in a form "
                                             "this reader does not know)")
        names = unique_names(self.names or [])  # a keyword listed twice: `KinEng`, `KinEng.1`
        out = pd.DataFrame(floats(source, self.rows, names), columns=names)
        for c in names:
            if c in INTEGER_KEYWORDS and np.isfinite(out[c]).all():
                out[c] = out[c].astype(np.int64)
        return out
