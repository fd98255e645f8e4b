"""Two-disk decks on the real engine, in-process, for the plugin's bond styles."""

import pytest

from dempipe.engine import open_lammps
from dempipe.plugin import plugin_path


@pytest.fixture(scope="session")
def plugin(cache_dir):
    """The plugin, built once into the session's cache (as a first use on a fresh machine)."""
    return plugin_path()


def disks(plugin, log, placed, bonds=(), bond_style=None, bond_coeff=None, dt=1e-8, kn_contact=1e10,
          special="lj 0 1 1 coul 1 1 1"):
    """Disks `placed` as (x, y, radius), atom IDs 1, 2, ... in groups a, b, c, ...; the pairs
    `bonds` (ID pairs) bonded with `bond_style` / `bond_coeff`; no integrator: tests move what
    they move. The pair contact (granular hooke kn_contact, kt 0.4 kn_contact, friction 0.5,
    restitution 0.5) skips bonded pairs by the default `special` (both plugin styles replace it
    while bonded). Set up by a `run 0`."""
    lmp = open_lammps(log=str(log))
    atoms = []
    for k, (x, y, r) in enumerate(placed, 1):
        atoms += [f"create_atoms 1 single {x!r} {y!r} 0", f"set atom {k} diameter {2 * r!r}",
                  f"group {'abcdefgh'[k - 1]} id {k}"]
    bonding = ([f"bond_style {bond_style}", f"bond_coeff 1 {bond_coeff}"]
               + [f"create_bonds single/bond 1 {i} {j}" for i, j in bonds]) if bonds else []
    for line in [
        "units si", "dimension 2", "boundary f f p", "atom_style bpm/sphere",
        "comm_modify vel yes cutoff 0.01", "newton on off", f"plugin load {plugin}",
        "region box block -0.01 0.01 -0.01 0.01 -0.5 0.5",
        "create_box 1 box bond/types 1 extra/bond/per/atom 4 extra/special/per/atom 10",
        *atoms, "set group all density/disc 2500", "pair_style granular",
        f"pair_coeff * * hooke {kn_contact!r} 0.5 tangential linear_history {0.4 * kn_contact!r} 1.0 0.5 "
        "damping coeff_restitution",
        f"special_bonds {special}", *bonding,
        "fix 2d all enforce2d", f"timestep {dt!r}", "thermo_style custom step bonds", "run 0 post no",
    ]:
        lmp.command(line)
    return lmp


def two_disks(plugin, log, r_a, r_b, gap, bond_style, bond_coeff, dt=1e-8, kn_contact=1e10,
              special="lj 0 1 1 coul 1 1 1"):
    """Disk 1 (group a) at the origin, disk 2 (group b) on +x at r_a + r_b + gap, bonded (see disks)."""
    return disks(plugin, log, [(0.0, 0.0, r_a), (r_a + r_b + gap, 0.0, r_b)], [(1, 2)], bond_style, bond_coeff,
                 dt, kn_contact, special)


def forces(lmp):
    """(f, torque_z) of atoms 1 and 2, in ID order."""
    ids = lmp.numpy.extract_atom("id")
    order = ids.argsort()
    f = lmp.numpy.extract_atom("f")[order, :2].copy()
    t = lmp.numpy.extract_atom("torque")[order, 2].copy()
    return f, t
