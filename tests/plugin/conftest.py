"""Two-disk decks on the real engine, in-process, for the plugin's bond styles."""

import pytest

from dempipe.engine import open_lammps
from dempipe.plugin import plugin_path


@pytest.fixture(scope="session")
def plugin(cache_dir):
    """The plugin, built once into the session's cache (as a first use on a fresh machine)."""
    return plugin_path()


def two_disks(plugin, log, r_a, r_b, gap, bond_style, bond_coeff, dt=1e-8, kn_contact=1e10,
              special="lj 0 1 1 coul 1 1 1"):
    """Disk 1 at the origin, disk 2 on +x at r_a + r_b + gap, bonded; no integrator: tests move
    what they move. The pair contact (granular hooke, friction 0.5, restitution 0.5) skips bonded
    pairs by the default `special` (both plugin styles replace it while bonded)."""
    lmp = open_lammps(log=str(log))
    L = r_a + r_b + gap
    for line in f"""
        units si
        dimension 2
        boundary f f p
        atom_style bpm/sphere
        comm_modify vel yes cutoff 0.01
        newton on off
        plugin load {plugin}
        region box block -0.01 0.01 -0.01 0.01 -0.5 0.5
        create_box 1 box bond/types 1 extra/bond/per/atom 4 extra/special/per/atom 10
        create_atoms 1 single 0 0 0
        create_atoms 1 single {L!r} 0 0
        set atom 1 diameter {2 * r_a!r}
        set atom 2 diameter {2 * r_b!r}
        set group all density/disc 2500
        group a id 1
        group b id 2
        pair_style granular
        pair_coeff * * hooke {kn_contact!r} 0.5 tangential linear_history {0.4 * kn_contact!r} 1.0 0.5 damping coeff_restitution
        special_bonds {special}
        bond_style {bond_style}
        bond_coeff 1 {bond_coeff}
        create_bonds single/bond 1 1 2
        fix 2d all enforce2d
        timestep {dt!r}
        thermo_style custom step bonds
        run 0 post no
    """.strip().splitlines():
        lmp.command(line.strip())
    return lmp


def forces(lmp):
    """(f, torque_z) of atoms 1 and 2, in ID order."""
    ids = lmp.numpy.extract_atom("id")
    order = ids.argsort()
    f = lmp.numpy.extract_atom("f")[order, :2].copy()
    t = lmp.numpy.extract_atom("torque")[order, 2].copy()
    return f, t
