"""The plugin's bond styles on a bonded specimen (medium concrete's numbers on the parallel bond;
the flat joint put on the same specimen after loading it): the same breaks and motion on 1 and
2 MPI ranks, and across a binary restart (per-bond state migrates with its atoms and is saved
with them)."""

import tomllib

import numpy as np
import pytest
import tomli_w

from dempipe import engine
from dempipe.runs import execute
from dempipe.scenes import RunOptions
from tests.conftest import TEST_ROCK
from tests.conftest import SMALL

pytestmark = pytest.mark.engine

STEPS = 1500  # per half; the pull breaks bonds in the second half


@pytest.fixture(scope="module")
def parallel_specimen(tmp_path_factory, cache_dir):
    data = tomllib.loads(TEST_ROCK.read_text())
    data["name"] = "medium-parallel"
    data["bond"]["model"] = "parallel"
    data["bond"]["friction_angle"] = 30.0
    path = tmp_path_factory.mktemp("materials") / "medium-parallel.toml"
    path.write_text(tomli_w.dumps(data))
    return execute("specimen", SMALL + [f'material="{path}"'],
                   RunOptions(runs_dir=tmp_path_factory.mktemp("runs"), cache_dir=cache_dir))


# the flat joint on the parallel specimen: medium's stiffness per area, weaker segments so they break;
# 3 segments, not the default 4, and lambda reduced per joint (Fig. 3.9: ghost disks' facet limits
# come from their own ranks), so the restart must carry both settings
FLATJOINT = """special_bonds   lj 0 1 1 coul 1 1 1
bond_style      dem/flatjoint segments 3 lambda max
bond_coeff      1 6.4e13 2.6e13 1.0 0.5 1e-6 0.6 0.2 3 5e6 2e7 30"""
STATE = {"parallel": "DEMPIPE_PARALLEL_STATE", "flatjoint": "DEMPIPE_FLATJOINT_STATE"}


def pull_deck(specimen_deck: str, restart: str, steps: int, save: str = "", rebalance: bool = False,
              bond: str = "", state: str = STATE["parallel"]) -> str:
    """Grip layers 1 mm thick at top and bottom pulled apart at 0.1 m/s each, the rest free.
    `rebalance` (2 ranks) moves the ranks' boundary from the middle to 30 % of the width half-way,
    between runs, so a fifth of the disks, loaded bonds and all, migrate to the other rank; then
    `fix balance` moves it back as the next run sets up (imbalance 1.002 after), so they migrate
    again inside a run, through LAMMPS's irregular communication."""
    middle = (f"run {steps // 2}\nbalance 1.0 x 0.3\nfix rebalance all balance 200 1.0 shift x 20 1.0\n"
              f"run {steps - steps // 2}") if rebalance else f"run {steps}"
    lines = specimen_deck.splitlines()
    header = "\n".join(l for l in lines if l.startswith(
        ("units", "dimension", "boundary", "atom_style", "comm_modify", "newton", "plugin")))
    dt = [l.split()[1] for l in lines if l.startswith("timestep")][-1]
    return f"""{header}
read_restart    {restart}
{bond}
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
print           "$(bonds) $(f_{state}[1]) $(f_{state}[2])" file bonds.txt screen no
"""


def run(folder, deck, ranks):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "in.lammps").write_text(deck)
    engine.run_deck(folder, "in.lammps", [], ranks)
    final = np.loadtxt(folder / "final.txt", skiprows=9)
    bonds, tension, shear = (float(v) for v in (folder / "bonds.txt").read_text().split())
    return final, bonds, tension + shear


@pytest.mark.parametrize("model", ["parallel", "flatjoint"])
def test_same_on_one_and_two_ranks_and_across_a_restart(parallel_specimen, tmp_path, model):
    spec = parallel_specimen.path
    deck = (spec / "in.lammps").read_text()
    n0 = parallel_specimen.metrics["bonds_after_relax"]
    kw = {"bond": FLATJOINT if model == "flatjoint" else "", "state": STATE[model]}
    for name in ("one", "two", "halves"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "specimen.restart").write_bytes((spec / "specimen.restart").read_bytes())
    one, bonds1, broken1 = run(tmp_path / "one", pull_deck(deck, "specimen.restart", 2 * STEPS, **kw), 1)
    two, bonds2, broken2 = run(tmp_path / "two", pull_deck(deck, "specimen.restart", 2 * STEPS, rebalance=True,
                                                           **kw), 2)
    run(tmp_path / "halves", pull_deck(deck, "specimen.restart", STEPS, save="half.restart", **kw), 2)
    # the second half carries on from the restart: bond style, coefficients and state from it
    half, bonds_h, broken_h = run(tmp_path / "halves", pull_deck(deck, "half.restart", STEPS,
                                                                 state=STATE[model]), 1)

    if model == "parallel":  # the pull breaks bonds; both counts agree
        assert 0 < broken1 < n0 / 2 and bonds1 == n0 - broken1
    else:  # segments break (tension + shear); joints stay unless moved past their diameter
        assert broken1 > 0 and bonds1 == n0
    assert (bonds2, broken2) == (bonds1, broken1)
    assert (bonds_h, broken_h) == (bonds1, broken1)
    # round-off (another summation order on 2 ranks or after re-neighbouring) grows through the
    # break cascade: measured 9e-11 m against 4.4e-6 m of grip travel; lost or stale per-bond
    # state would move disks by the travel itself
    for other in (two, half):
        assert np.array_equal(other[:, 0], one[:, 0])
        assert np.max(np.abs(other[:, 1:3] - one[:, 1:3])) < 1e-9
