"""dem/parallel on a bonded specimen (medium concrete's numbers on the parallel bond): the same
breaks and motion on 1 and 2 MPI ranks, and across a binary restart (per-bond state migrates
with its atoms and is saved with them)."""

import tomllib

import numpy as np
import pytest
import tomli_w

from dempipe import engine
from dempipe.components.material import builtin_materials
from dempipe.runs import execute
from dempipe.scenes import RunOptions
from tests.conftest import SMALL

pytestmark = pytest.mark.engine

STEPS = 1500  # per half; the pull breaks bonds in the second half


@pytest.fixture(scope="module")
def parallel_specimen(tmp_path_factory, cache_dir):
    data = tomllib.loads(builtin_materials()["medium"].read_text())
    data["name"] = "medium-parallel"
    data["bond"]["model"] = "parallel"
    data["bond"]["friction_angle"] = 30.0
    path = tmp_path_factory.mktemp("materials") / "medium-parallel.toml"
    path.write_text(tomli_w.dumps(data))
    return execute("specimen", SMALL + [f'material="{path}"'],
                   RunOptions(runs_dir=tmp_path_factory.mktemp("runs"), cache_dir=cache_dir))


def pull_deck(specimen_deck: str, restart: str, steps: int, save: str = "", rebalance: bool = False) -> str:
    """Grip layers 1 mm thick at top and bottom pulled apart at 0.1 m/s each, the rest free.
    `rebalance` (2 ranks) moves the ranks' boundary from the middle to 30 % of the width half-way,
    so a fifth of the disks, loaded bonds and all, migrate to the other rank."""
    middle = f"run {steps // 2}\nbalance 1.0 x 0.3\nrun {steps - steps // 2}" if rebalance else f"run {steps}"
    lines = specimen_deck.splitlines()
    header = "\n".join(l for l in lines if l.startswith(
        ("units", "dimension", "boundary", "atom_style", "comm_modify", "newton", "plugin")))
    dt = [l.split()[1] for l in lines if l.startswith("timestep")][-1]
    return f"""{header}
read_restart    {restart}
neighbor        1e-4 bin
timestep        {dt}
region          bot block INF INF INF 0.001 -0.5 0.5 units box
region          top block INF INF 0.009 INF -0.5 0.5 units box
group           bot region bot
group           top region top
group           free subtract all bot top
fix             integrate free nve/bpm/sphere disc
fix             plane all enforce2d
fix             up top move linear 0 0.1 0
fix             down bot move linear 0 -0.1 0
thermo          500
thermo_style    custom step bonds ke
{middle}
{f"write_restart {save}" if save else ""}
write_dump      all custom final.txt id x y vx vy modify sort id format float %.17g
print           "$(bonds) $(f_DEMPIPE_PARALLEL_STATE[1]) $(f_DEMPIPE_PARALLEL_STATE[2])" file bonds.txt screen no
"""


def run(folder, deck, ranks):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "in.lammps").write_text(deck)
    engine.run_deck(folder, "in.lammps", [], ranks)
    final = np.loadtxt(folder / "final.txt", skiprows=9)
    bonds, tension, shear = (float(v) for v in (folder / "bonds.txt").read_text().split())
    return final, bonds, tension + shear


def test_same_on_one_and_two_ranks_and_across_a_restart(parallel_specimen, tmp_path):
    spec = parallel_specimen.path
    deck = (spec / "in.lammps").read_text()
    n0 = parallel_specimen.metrics["bonds_after_relax"]
    for name in ("one", "two", "halves"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "specimen.restart").write_bytes((spec / "specimen.restart").read_bytes())
    one, bonds1, broken1 = run(tmp_path / "one", pull_deck(deck, "specimen.restart", 2 * STEPS), 1)
    two, bonds2, broken2 = run(tmp_path / "two", pull_deck(deck, "specimen.restart", 2 * STEPS, rebalance=True), 2)
    run(tmp_path / "halves", pull_deck(deck, "specimen.restart", STEPS, save="half.restart"), 2)
    half, bonds_h, broken_h = run(tmp_path / "halves", pull_deck(deck, "half.restart", STEPS), 1)

    assert 0 < broken1 < n0 / 2 and bonds1 == n0 - broken1  # the pull breaks bonds; both counts agree
    assert (bonds2, broken2) == (bonds1, broken1)
    assert (bonds_h, broken_h) == (bonds1, broken1)
    # round-off (another summation order on 2 ranks or after re-neighbouring) grows through the
    # break cascade: measured 9e-11 m against 4.4e-6 m of grip travel; lost or stale per-bond
    # state would move disks by the travel itself
    for other in (two, half):
        assert np.array_equal(other[:, 0], one[:, 0])
        assert np.max(np.abs(other[:, 1:3] - one[:, 1:3])) < 1e-9
