"""`fix dem/surface/pressure` (the bottom-hole pressure along the surface's normal, seed 5.2.5) on
hand-built square lattices of touching disks, against hand values: the summed load is p times the
wetted boundary's projection in each direction; a closed chip and an enclosed pore carry none net;
an obstacle keeps the fluid out; the loads are the same on 1 and 2 MPI ranks."""

import numpy as np
import pytest

from dempipe import engine
from dempipe.engine import open_lammps

pytestmark = pytest.mark.engine

R = 0.5e-3  # disk radius: the lattice's pitch is 2R, rows and columns touch
W = 20e-3   # the container's width: 20 columns, touching both side walls
P = 1.0e6   # Pa
R_TOOL = 0.25e-3  # the obstacle's disks
CELL, DILATE = R / 2, R / 2  # the cutting scene's quarter min diameter (components/surface_pressure.py)


def lattice(columns_height, skip=()):
    """Disks on a square lattice of pitch 2R: column i (x = R + 2R i) holds rows up to
    columns_height[i] (a count); (i, j) in `skip` left out."""
    return [(R + 2 * R * i, R + 2 * R * j) for i, n in enumerate(columns_height) for j in range(n)
            if (i, j) not in skip]


def deck(plugin, rock, chip=(), obstacle=(), right="no", ramp=0.0, steps=0, ranks=1, seal=0.0):
    """Rock disks (type 1, IDs first), chip disks (type 2, also in the fix's group), obstacle
    disks (type 3); no pair forces and no integrator: the fix's loads are the only forces."""
    atoms = [f"create_atoms {t} single {x!r} {y!r} 0" for t, pts in ((1, rock), (2, chip), (3, obstacle))
             for x, y in pts]
    return "\n".join([
        "units si", "dimension 2", "boundary f f p", "atom_style sphere", "atom_modify map array",
        f"plugin load {plugin}", *(["processors 2 1 1"] if ranks == 2 else []),
        "region box block -0.002 0.022 -0.002 0.03 -0.5 0.5", "create_box 3 box", *atoms,
        f"set group all diameter {2 * R!r}", f"set type 3 diameter {R_TOOL * 2!r}", "set group all density/disc 2500",
        "pair_style zero 0.002", "pair_coeff * *", "group rock type 1 2", "group tool type 3",
        "timestep 1e-6",
        f"fix bhp rock dem/surface/pressure {P!r} x 0 {W!r} y 0 0.02 cell {CELL!r} dilate {DILATE!r} right {right}"
        + (f" ramp {ramp!r}" if ramp else "") + (" obstacle tool" if obstacle else "") + (f" seal {seal!r}" if seal else ""),
        f"run {steps}",
        'print "$(f_bhp[1]) $(f_bhp[2]) $(f_bhp[3])" file totals.txt screen no',
        "write_dump rock custom loads.txt id x y f_bhp[1] f_bhp[2] modify sort id format float %.17g",
    ]) + "\n"


def loads(folder, plugin, *args, ranks=1, **kw):
    """(totals fx, fy, wetted length; per-disk array id x y fx fy) of one run of `deck`."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "in.lammps").write_text(deck(plugin, *args, ranks=ranks, **kw))
    engine.run_deck(folder, "in.lammps", [], ranks)
    totals = np.array([float(v) for v in (folder / "totals.txt").read_text().split()])
    return totals, np.loadtxt(folder / "loads.txt", skiprows=9, ndmin=2)


# a block 12 disks (12 mm) high with a notch 6 columns wide and 6 rows (6 mm) deep in its middle
NOTCHED = [12] * 7 + [6] * 6 + [12] * 7
NOTCH_DEPTH = 6 * 2 * R


def test_the_load_is_the_pressure_times_the_wetted_projection(plugin, tmp_path):
    totals, per = loads(tmp_path / "notch", plugin, lattice(NOTCHED))
    fx, fy, wetted = totals
    # every column holds rock down to the bottom wall: the vertical load is p x the width exactly
    # (the cells tile the container; the faces' loads cancel but for each column's top)
    assert fy == pytest.approx(-P * W, rel=1e-12)
    # between the side walls the horizontal loads balance exactly: each row's faces cancel
    assert abs(fx) < 1e-9 * P * W
    # the notch's walls: p x its depth each, pushing them apart. A wall's wetted height is the
    # depth to within the dilation and the scallops between the top disks (a fraction of a
    # radius): 5 %, the bound; measured 0.0 % on both (here the rows align with the cells)
    x = per[:, 1]
    left, right = per[x < W / 2], per[x > W / 2]
    assert left[:, 3].sum() == pytest.approx(-P * NOTCH_DEPTH, rel=0.05)
    assert right[:, 3].sum() == pytest.approx(P * NOTCH_DEPTH, rel=0.05)
    # the load is on the surface: only disks on the top row of their column or beside the notch
    loaded = per[np.abs(per[:, 3:5]).sum(axis=1) > 0]
    columns = np.rint((loaded[:, 1] - R) / (2 * R)).astype(int)
    rows = np.rint((loaded[:, 2] - R) / (2 * R)).astype(int)
    tops = np.array(NOTCHED)[columns] - 1
    beside = np.isin(columns, [6, 13]) & (rows >= 6)
    assert np.all((rows == tops) | beside)
    # the wetted length counts every face once: the top's width plus the notch's two walls; the
    # scallops' staircase may lengthen it (measured 32.0 mm against 32 mm here)
    assert W + 2 * NOTCH_DEPTH <= wetted <= 1.1 * (W + 2 * NOTCH_DEPTH)


def test_the_open_right_side_takes_its_height(plugin, tmp_path):
    rock = lattice([12] * 10 + [6] * 10)
    (fx, fy, _), per = loads(tmp_path / "step", plugin, rock, right="yes")
    assert fy == pytest.approx(-P * W, rel=1e-12)
    # the riser's 6 mm and the right face's 6 mm push the rock against the left wall: the load is
    # p x the height of rock at the left wall (12 mm) to within the dilation and a cell (3 %;
    # measured +2.1 %: the dilation's 0.25 mm on top)
    assert fx == pytest.approx(-P * 12e-3, rel=0.03)


def test_a_chip_and_a_closed_pore_carry_no_net_load(plugin, tmp_path):
    # a 3 x 3 chip floating 3 mm above the surface; a pore: one disk missing 4 rows down
    chip = [(8e-3 + 2 * R * i, 9e-3 + 2 * R * j) for i in range(3) for j in range(3)]
    pore = (10, 2)
    totals, per = loads(tmp_path / "chip", plugin, lattice([6] * 20, skip={pore}), chip=chip)
    on_chip = per[per[:, 2] > 8e-3]
    assert len(on_chip) == 9
    # wetted all round, with no net load: a closed body's faces cancel exactly
    assert np.count_nonzero(np.abs(on_chip[:, 3:5]).sum(axis=1)) == 8  # all but the middle disk
    assert np.abs(on_chip[:, 3:5].sum(axis=0)).max() < 1e-9 * P * W
    # the pore stays dry: its neighbours carry nothing
    rock = per[per[:, 2] < 8e-3]
    near = np.hypot(rock[:, 1] - (R + 2 * R * pore[0]), rock[:, 2] - (R + 2 * R * pore[1])) < 2.1 * R
    assert near.sum() == 4 and not np.abs(rock[near, 3:5]).any()
    assert totals[1] == pytest.approx(-P * W, rel=1e-12)


def test_an_obstacle_keeps_the_fluid_off_what_it_covers(plugin, tmp_path):
    # a tool of small disks lying on the surface, centres from x = 5 to 10 mm
    tool = [(5e-3 + 0.25e-3 * k, 6e-3 + R_TOOL + 0.01e-3) for k in range(21)]
    (fx, fy, _), per = loads(tmp_path / "tool", plugin, lattice([6] * 20), obstacle=tool)
    # the covered width carries no pressure: p x (W - the tool's footprint), which is its 5 mm
    # plus at most its dilated disks' reach at each end (R_TOOL + DILATE), to a cell (measured 6.0 mm)
    assert P * (W - 5e-3 - 2 * (R_TOOL + DILATE) - CELL) <= -fy <= P * (W - 5e-3)
    under = per[(per[:, 1] > 5.5e-3) & (per[:, 1] < 9.5e-3)]
    assert not np.abs(under[:, 3:5]).any()


def test_a_sealed_side_keeps_the_fluid_out_of_the_gap_beside_it(plugin, tmp_path):
    # the first column left out: a 1 mm gap between the left wall and the rock, 6 mm deep
    rock = lattice([0] + [6] * 19)
    (fx, fy, _), _ = loads(tmp_path / "open", plugin, rock)
    # unsealed, the fluid fills the gap and pushes the rock off the wall: p x the gap's depth (its
    # wetted height, the rock's 6 mm plus the dilation on top, to a cell)
    assert fx == pytest.approx(P * 6e-3, abs=P * (DILATE + CELL))
    # sealed over the gap and the first column's centres (3R: the scene seals a max diameter, where
    # the side walls stand at the outermost disk edges), up to the rock's top there: no sideways
    # load, and the sealed gap's top passes its share to the nearest disk of its row, so the
    # vertical load is p x the width exactly again
    (fx, fy, _), per = loads(tmp_path / "sealed", plugin, rock, seal=3 * R)
    assert abs(fx) < 1e-9 * P * W
    assert -fy == pytest.approx(P * W, rel=1e-12)
    first = per[np.isclose(per[:, 1], 3 * R)]  # the first column's disks (x = 3R)
    assert first[:, 4].min() < -P * 2 * R  # its top disk carries the gap's share as well as its own


def test_the_ramp_raises_the_load_linearly(plugin, tmp_path):
    (fx, fy, _), _ = loads(tmp_path / "ramp", plugin, lattice([6] * 20), ramp=4e-5, steps=10)
    assert fy == pytest.approx(-P * W * 10 * 1e-6 / 4e-5, rel=1e-12)  # 10 steps of 1 us of 40 us


def test_the_same_loads_on_two_ranks(plugin, tmp_path):
    chip = [(9.5e-3 + 2 * R * i, 9e-3) for i in range(3)]  # straddles the ranks' boundary
    one, per1 = loads(tmp_path / "one", plugin, lattice(NOTCHED), chip=chip, right="yes")
    two, per2 = loads(tmp_path / "two", plugin, lattice(NOTCHED), chip=chip, right="yes", ranks=2)
    assert np.array_equal(per1[:, 0], per2[:, 0])
    assert np.array_equal(per1[:, 3:5], per2[:, 3:5])  # the same faces on the same disks
    assert np.allclose(one, two, rtol=1e-12, atol=0)


@pytest.mark.parametrize("args, message", [
    ("1e6 x 0 0.02 y 0 0.02", "cell C > 0 is required"),
    ("1e6 x 0 0.02 cell 1e-4", "x XLO XHI and y YLO YHI are required"),
    ("1e6 x 0.02 0 y 0 0.02 cell 1e-4", "x needs LO < HI"),
    ("-1 x 0 0.02 y 0 0.02 cell 1e-4", "P must be >= 0"),
    ("1e6 x 0 0.02 y 0 0.02 cell 1e-4 dilate -1e-5", "dilate must be >= 0"),
    ("1e6 x 0 0.02 y 0 0.02 cell 1e-4 obstacle nosuch", "no group nosuch"),
    ("1e6 x 0 0.02 y 0 0.02 cell 1e-4 colour red", "unknown keyword colour"),
])
def test_bad_arguments_are_named(plugin, tmp_path, args, message):
    lmp = open_lammps(log=str(tmp_path / "log.lammps"))
    for line in ["units si", "dimension 2", "boundary f f p", "atom_style sphere", f"plugin load {plugin}",
                 "region box block 0 0.02 0 0.02 -0.5 0.5", "create_box 1 box"]:
        lmp.command(line)
    with pytest.raises(Exception, match=message):
        lmp.command(f"fix bhp all dem/surface/pressure {args}")
