"""Reader of `fix ave/time` files, in their default header form.

    from dempipe.io.fix_ave_time import read_fix_ave_time

    read_fix_ave_time("ave_scalar.txt")   # mode scalar: columns TimeStep c_a v_b ...
    read_fix_ave_time("ave_vector.txt")   # mode vector: columns TimeStep Row c_a ... (one row per
                                          # vector element per output step, the long form)

LAMMPS writes, for mode scalar, ``# Time-averaged data for fix ID`` and ``# TimeStep c_a v_b``
then one line per output step; for mode vector, ``# TimeStep Number-of-rows`` and
``# Row c_a ...`` then per output step a line ``step nrows`` and nrows lines ``row values``.
A file cut off inside its last line or block raises `dempipe.errors.FileFormatError` naming the
file and line, unless ``partial=True`` (then the complete output steps are returned).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import FileFormatError


def read_fix_ave_time(path: str | Path, partial: bool = False) -> pd.DataFrame:
    """The file's rows as a DataFrame named by its header (see the module doc)."""
    path = Path(path)
    lines = path.read_text(errors="replace").splitlines()
    titles = [line.lstrip("#").split() for line in lines[:3] if line.startswith("#")]
    body = [(k, line.split()) for k, line in enumerate(lines[len(titles):], len(titles) + 1) if line.strip()]
    if len(titles) == 2:
        names = titles[1]
        rows, at = [], None
        for k, tokens in body:
            if len(tokens) != len(names):
                at = k
                break
            rows.append(tokens)
        if at is not None and not (partial and at == body[-1][0]):
            raise FileFormatError(f"{path}: line {at}: {len(tokens)} values where the header names {len(names)} "
                                  f"({' '.join(names)})", path, at)
        return _frame(path, names, rows)
    if len(titles) == 3 and len(titles[1]) == 2:
        names = [titles[1][0]] + titles[2]
        rows, i = [], 0
        while i < len(body):
            k, tokens = body[i]
            bad = len(tokens) != 2
            n = 0 if bad else int(float(tokens[1]))
            block = body[i + 1:i + 1 + n]
            if bad or len(block) < n or any(len(t) != len(names) - 1 for _, t in block):
                if partial and i + 1 + n >= len(body):
                    break
                raise FileFormatError(f"{path}: line {k}: an output step of {n} rows of {' '.join(names[1:])} "
                                      "is cut off or malformed", path, k)
            rows.extend([tokens[0]] + t for _, t in block)
            i += 1 + n
        return _frame(path, names, rows)
    raise FileFormatError(f"{path}: line 1: not a fix ave/time file in its default header form "
                          f"(2 comment lines for mode scalar, 3 for mode vector)", path, 1)


def _frame(path: Path, names: list[str], rows: list[list[str]]) -> pd.DataFrame:
    try:
        values = np.array(rows, dtype=float).reshape(len(rows), len(names))
    except ValueError as err:
        raise FileFormatError(f"{path}: a value is not a number ({err})", path) from None
    out = pd.DataFrame(values, columns=names)
    for c in ("TimeStep", "Row"):
        if c in out:
            out[c] = out[c].astype(np.int64)
    return out
