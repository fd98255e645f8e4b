import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import tomli_w

from dempipe.runs import execute
from dempipe.scenes import RunOptions

from tests.conftest import ROCK, TEST_ROCK

LAB_ROCK = ["rock.width=0.01", "rock.height=0.02", ROCK]  # the lab tests' 10 mm x 20 mm specimen, test rock


@pytest.fixture(scope="session")
def lab_specimen(tmp_path_factory, cache_dir):
    """The lab tests' specimen (test rock), generated once into the session cache."""
    return execute("specimen", LAB_ROCK, RunOptions(runs_dir=tmp_path_factory.mktemp("runs"), cache_dir=cache_dir))


@pytest.fixture(scope="session")
def stronger_material(tmp_path_factory, cache_dir) -> Path:
    """The test rock with both bond strengths doubled, as a material file; its lab
    specimen is generated once into the session cache."""
    data = tomllib.loads(TEST_ROCK.read_text())
    data["name"] = "medium-strong-bonds"
    data["bond"]["tensile_strength"] *= 2
    data["bond"]["shear_strength"] *= 2
    path = tmp_path_factory.mktemp("materials") / "medium-strong-bonds.toml"
    path.write_text(tomli_w.dumps(data))
    execute("specimen", LAB_ROCK + [f'material="{path}"'],
            RunOptions(runs_dir=tmp_path_factory.mktemp("runs"), cache_dir=cache_dir))
    return path


def concurrently(*calls):
    """Run the calls (each a LAMMPS child process) side by side on the test machine's 2 cores."""
    with ThreadPoolExecutor(len(calls)) as pool:
        return [f.result() for f in [pool.submit(c) for c in calls]]
