import os
from pathlib import Path

import pytest

SMALL = ["rock.width=0.02", "rock.height=0.01", "rock.min_diameter=5e-4"]


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory) -> Path:
    """One specimen cache for the whole session: scenes share specimens as users do."""
    path = tmp_path_factory.mktemp("cache")
    os.environ["DEMPIPE_CACHE"] = str(path)
    return path


@pytest.fixture(scope="session")
def small_specimen(tmp_path_factory, cache_dir):
    """The small specimen of the foundation issue, generated once (real LAMMPS)."""
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions

    runs = tmp_path_factory.mktemp("runs")
    return execute("specimen", SMALL, RunOptions(runs_dir=runs, cache_dir=cache_dir))
