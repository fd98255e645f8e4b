"""Reader of the break record of dempipe's plugin bond styles (`bond_style dem/parallel record FILE`,
`dem/flatjoint ... record FILE`): one row per break, rank 0 appends each run's breaks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import FileFormatError

# the plugin writes these nine columns (fix_dem_bond_state.cpp); the last is the mean normal
# stress (dem/parallel) or the segment index (dem/flatjoint)
COLUMNS = ["time_s", "x_m", "y_m", "mode", "id_a", "id_b", "sigma_Pa", "tau_Pa", "extra"]
MODES = {1: "tension", 2: "shear", 3: "deleted"}


def read_bond_breaks(path: str | Path) -> pd.DataFrame:
    """The breaks, sorted by time; `mode` as 'tension', 'shear' or 'deleted' (a flat joint moved
    past its diameter). The header line names what `extra` holds."""
    path = Path(path)
    with open(path) as fh:
        header = fh.readline()
    if not header.startswith("# time_s"):
        raise FileFormatError(f"{path}: line 1 is not a dempipe break record header", path=path, line=1)
    rows = [line for line in path.read_text().splitlines()[1:] if line.strip() and not line.startswith("#")]
    data = np.loadtxt(rows, ndmin=2) if rows else np.empty((0, len(COLUMNS)))
    if data.size and data.shape[1] != len(COLUMNS):
        raise FileFormatError(f"{path}: {data.shape[1]} columns, expected {len(COLUMNS)}", path=path)
    df = pd.DataFrame(data.reshape(-1, len(COLUMNS)), columns=COLUMNS)
    for col in ("id_a", "id_b"):
        df[col] = df[col].astype(np.int64)
    df["mode"] = df["mode"].astype(int).map(MODES)
    df.attrs["extra"] = header.split()[-1]
    return df.sort_values("time_s", kind="stable").reset_index(drop=True)
