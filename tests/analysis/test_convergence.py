import math

import pandas as pd
import pytest

from dempipe.analysis.convergence import reference_row, relative_errors, speedup


def table():
    return pd.DataFrame({"state": ["done", "done", "failed"], "atom_steps": [1e6, 4e6, math.nan],
                         "wall_time_s": [10.0, 30.0, 50.0], "lammps_time_s": [8.0, 32.0, math.nan],
                         "mse": [12.0, 10.0, math.nan], "zero": [1.0, 0.0, math.nan]})


def test_reference_is_the_most_atom_steps_among_finished_runs():
    assert reference_row(table()) == 1
    with pytest.raises(ValueError, match="no run"):
        reference_row(table().assign(state="failed"))


def test_relative_errors_against_the_reference():
    out = relative_errors(table(), ["mse", "zero"], 1)
    assert out["mse_rel_error"].tolist()[:2] == [pytest.approx(0.2), 0.0]
    assert math.isnan(out["mse_rel_error"][2])
    assert out["zero_rel_error"].isna().all()  # a zero reference has no relative error


def test_speedup_by_loop_time_and_none_for_a_failed_run():
    s = speedup(table(), 1)
    assert s[0] == pytest.approx(4.0) and s[1] == 1.0 and math.isnan(s[2])
