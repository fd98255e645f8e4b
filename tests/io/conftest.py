from pathlib import Path
from types import SimpleNamespace

import pytest

# Disks on a lattice in a box fixed in x (inset: none touches a wall), periodic in y. Run 1 dumps
# 192 disks; the `corner` disks are deleted after it; in run 2 the `leaving` column is pushed out
# through the right wall (lost atoms, a WARNING) and the thermo style changes. Two MPI ranks: the
# binary dump then has one chunk per rank and the unsorted text dump lists atoms by rank.
DECK = """\
units           si
dimension       2
atom_style      sphere
boundary        f p p
comm_modify     vel yes
lattice         sq 1.0
region          box block -1 17 0 12 -0.5 0.5
create_box      2 box
region          inner block 0 15.5 0 12 -0.5 0.5
create_atoms    1 region inner
set             type 1 diameter 0.9 density 1000
region          corner block 0 4 0 4 -0.5 0.5
set             region corner type 2
region          right block 14.5 15.5 0 12 -0.5 0.5
group           leaving region right
velocity        all create 1e23 4928 dist gaussian
pair_style      granular
pair_coeff      * * hooke 1e5 0.5 tangential linear_nohistory 1.0 0.5
fix             integrate all nve/sphere
fix             plane all enforce2d
timestep        1e-3
compute         ke all ke/atom
variable        ke equal ke
fix             energy all ave/time 10 5 50 v_ke file ave_scalar.txt
compute         ntype all count/type atom
fix             counts all ave/time 50 1 50 c_ntype mode vector file ave_vector.txt
dump            text all custom 50 dump.txt id type x y vx vy radius c_ke
dump_modify     text time yes units yes format float %.17g
dump            gz all custom 50 dump.txt.gz id type x y vx vy radius c_ke
dump_modify     gz format float %.17g
dump            bin all custom 50 dump.bin id type x y vx vy radius c_ke
dump_modify     bin time yes units yes
thermo          50
thermo_style    custom step atoms ke
run             100
delete_atoms    region corner compress no
velocity        leaving set 100 0 0
thermo_style    custom step time atoms ke press
thermo_modify   lost warn
run             100
"""


@pytest.fixture(scope="session")
def lammps_outputs(tmp_path_factory):
    """The deck's dumps, fix ave/time files and log, from one real 2-rank LAMMPS run."""
    from dempipe.engine import run_deck

    folder: Path = tmp_path_factory.mktemp("readers")
    (folder / "in.readers").write_text(DECK)
    done = run_deck(folder, "in.readers", [("pair", "granular")], ranks=2)
    return SimpleNamespace(folder=folder, lammps_version=done["lammps_version"], text=folder / "dump.txt", gz=folder / "dump.txt.gz",
                           binary=folder / "dump.bin", log=folder / "log.lammps",
                           ave_scalar=folder / "ave_scalar.txt", ave_vector=folder / "ave_vector.txt")
