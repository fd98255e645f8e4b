"""Reader of `fix print` files whose first line (the `title`) names the columns."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


def read_fix_print(path: str | Path) -> pd.DataFrame:
    """The file's rows as a DataFrame with the title's column names."""
    path = Path(path)
    with open(path) as fh:
        names = fh.readline().lstrip("#").split()
    data = np.loadtxt(path, skiprows=1, comments="#", ndmin=2)
    return pd.DataFrame(data.reshape(-1, len(names)), columns=names)
