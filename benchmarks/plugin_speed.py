"""Speed of dempipe's dem/parallel and dem/flatjoint bonds against LAMMPS's bpm/rotational and bpm/spring, side by side.

One 2D bonded lattice (~30k disks, default 174 x 174 on a triangular lattice, touching, 70 % of
the touching pairs bonded at random: mean bond coordination ~4.2 like a generated specimen, and
every disk is in contact with its six neighbours through the pair style), the medium concrete's
micro-parameters through each model's own mapping (dempipe.components.bonds), the same time step
(the stiffest model's), small random velocities so the lattice jiggles without breaking, local
damping as the scenes use, and each model on the integrator the scenes give it (nve/sphere;
nve/bpm/sphere for bpm/rotational, which needs the quaternions). Each model runs STEPS steps, REPEATS times in turn; the rate is
disks x steps / LAMMPS's own loop time (setup excluded), best of the repeats. On a shared machine
the wall time says more about the neighbours than about the code, so the table also gives the
rate per CPU second (loop time x LAMMPS's "% CPU use"), which the ratios are taken from. Usage:

    python benchmarks/plugin_speed.py [SIDE] [STEPS] [RANKS] [REPEATS] [SQUEEZE]   (defaults 174 2000 1 2 -1e-4)

SQUEEZE sets the disks' diameters to (1 + SQUEEZE) x the lattice spacing: the default leaves them a
hair apart (no contact force at the start: bonded pairs as a generated specimen has them, shrunk so
none overlaps), 1e-4 makes every neighbour overlap (bonded pairs as a loaded rock has them: the
parallel bond then computes its contact for every bond, and the contacts push the lattice apart).

Note on the pair work: in every deck the pair style skips bonded pairs (special_bonds lj 0): the
bpm styles run with overlay/pair no, the flat joint replaces the contact while it exists, and
dem/parallel computes the linear contact of its bonded pairs itself (PFC's linear parallel bond
model holds both), so its bond loop does that work.
"""

from __future__ import annotations

import argparse
import math
import platform
import re
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from dempipe import engine
from dempipe.components.bonds import BOND_MODELS, BondGeometry
from dempipe.components.material import load_material
from dempipe.components.timestep import disk_mass
from dempipe.plugin import plugin_path
from dempipe.render import render
from dempipe.study import written_by

RADIUS = 2.5e-4  # m
MODELS = ("parallel", "flatjoint", "rotational", "spring")


def lattice(side: int, seed: int = 1):
    """Positions, bonds (pairs of 1-based IDs) and velocities of a triangular lattice."""
    rng = np.random.default_rng(seed)
    s = 2 * RADIUS
    i, j = np.meshgrid(np.arange(side), np.arange(side), indexing="ij")
    x = (i + 0.5 * (j % 2)) * s
    y = j * s * math.sqrt(3) / 2
    pos = np.column_stack([x.ravel(), y.ravel()])
    idx = i * side + j
    # neighbours: (i+1, j) in the row; in the row above, (i-1, i) for an even row, (i, i+1) for an odd
    up_left = np.where(j % 2 == 0, i - 1, i)
    cand = [(i + 1, j), (up_left, j + 1), (up_left + 1, j + 1)]
    pairs = []
    for ni, nj in cand:
        ok = (ni >= 0) & (ni < side) & (nj < side)
        pairs.append(np.column_stack([idx[ok], (ni * side + nj)[ok]]))
    pairs = np.concatenate(pairs)
    d = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1)
    assert np.allclose(d, s), "lattice neighbours must touch"
    keep = rng.random(len(pairs)) < 0.7
    vel = rng.uniform(-0.01, 0.01, size=pos.shape)
    return pos, pairs[keep] + 1, vel


def write_lattice(path: Path, pos, bonds, vel, density: float, squeeze: float = -1e-4) -> None:
    lo, hi = pos.min(axis=0) - 4 * RADIUS, pos.max(axis=0) + 4 * RADIUS
    rho3 = density * math.pi * RADIUS**2 / (4 / 3 * math.pi * RADIUS**3)  # bpm/sphere stores a 3D density
    with open(path, "w") as fh:
        fh.write(f"lattice for benchmarks/plugin_speed.py\n\n{len(pos)} atoms\n1 atom types\n{len(bonds)} bonds\n1 bond types\n")
        fh.write("12 extra bond per atom\n60 extra special per atom\n\n")
        fh.write(f"{lo[0]:.17g} {hi[0]:.17g} xlo xhi\n{lo[1]:.17g} {hi[1]:.17g} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # bpm/sphere\n\n")
        # a hair under touching by default: no contact force at the start
        for k, (x, y) in enumerate(pos, 1):
            fh.write(f"{k} 0 1 {2 * RADIUS * (1 + squeeze):.17g} {rho3:.17g} {x:.17g} {y:.17g} 0\n")
        fh.write("\nVelocities\n\n")
        for k, (vx, vy) in enumerate(vel, 1):
            fh.write(f"{k} {vx:.17g} {vy:.17g} 0 0 0 0\n")
        fh.write("\nBonds\n\n")
        for k, (a, b) in enumerate(bonds, 1):
            fh.write(f"{k} 1 {a} {b}\n")


def deck(model: str, coeffs: dict, contact, dt: float, steps: int, density: float, integrator: str) -> str:
    plugin = f"plugin load {plugin_path()}\n" if BOND_MODELS[model].plugin else ""
    return f"""units si
dimension 2
boundary f f p
atom_style bpm/sphere
comm_modify vel yes cutoff {8 * RADIUS!r}
newton on off
{plugin}read_data lattice.data
set group all density/disc {density!r}
pair_style granular
pair_coeff * * hooke {contact.kn!r} {contact.restitution!r} tangential linear_history {contact.kt!r} {contact.tangential_damping!r} {contact.friction!r} damping coeff_restitution
special_bonds lj 0 1 1 coul 1 1 1
{render(BOND_MODELS[model].partial, {"bond": coeffs, "contact": contact_values(contact)})}
neighbor {0.3 * RADIUS!r} bin
neigh_modify delay 0 every 1 check yes
fix integrate all {integrator} disc
fix plane all enforce2d
fix damp all damping/cundall 0.5 0.5
timestep {dt!r}
thermo_style custom step atoms bonds ke
thermo {steps}
run {steps}
"""


def contact_values(contact) -> dict:
    """The contact's values as the scenes hand them to the partials (dem/parallel computes the
    contact of bonded disks itself)."""
    return {"kn": contact.kn, "kt": contact.kt, "friction": contact.friction,
            "restitution": contact.restitution, "tangential_damping": contact.tangential_damping}


LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
CPU = re.compile(r"([0-9.]+)% CPU use with")


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for name, kind, default in (("side", int, 174), ("steps", int, 2000), ("ranks", int, 1), ("repeats", int, 2),
                                ("squeeze", float, -1e-4)):
        parser.add_argument(name, nargs="?", type=kind, default=default)
    # after "--" every word is a positional: a SQUEEZE such as -2e-4 is not read as an option
    args = parser.parse_args(argv if {"-h", "--help"} & set(argv) else ["--", *argv])
    side, steps, ranks, repeats, squeeze = args.side, args.steps, args.ranks, args.repeats, args.squeeze
    material = load_material("medium")
    pos, bonds, vel = lattice(side)
    geom = BondGeometry(RADIUS, disk_mass(material.density, RADIUS), material.contact.damping_ratio)
    coeffs = {}
    for name in MODELS:
        bond = material.bond.model_copy(update={"model": name, "friction_angle": 30.0})
        coeffs[name] = BOND_MODELS[name].coefficients(bond, geom)
    m = disk_mass(material.density, RADIUS)
    k = max([material.contact.kn] + [c["k_max"] for c in coeffs.values()])
    kr = max(c["k_rot_max"] for c in coeffs.values())
    dt = 0.15 * min(math.sqrt(m / k), math.sqrt(0.5 * m * RADIUS**2 / kr))
    work = Path(tempfile.mkdtemp(prefix="dempipe-plugin-speed-"))
    write_lattice(work / "lattice.data", pos, bonds, vel, material.density, squeeze)
    rows = []
    # each model on the integrator the scenes give it (BondModel.integrator): nve/bpm/sphere
    # only for bpm/rotational, which needs the quaternions
    runs = [(name, BOND_MODELS[name].integrator) for name in MODELS]
    best = {}
    for rep in range(repeats):
        for name, integrator in runs:
            folder = work / f"{name}-{integrator.replace('/', '-')}-{rep}"
            folder.mkdir()
            shutil.copy2(work / "lattice.data", folder / "lattice.data")
            (folder / "in.lammps").write_text(deck(name, coeffs[name], material.contact, dt, steps,
                                                   material.density, integrator))
            engine.run_deck(folder, "in.lammps", [], ranks)
            log = (folder / "log.lammps").read_text()
            loop, procs, nsteps, atoms = LOOP.findall(log)[-1]
            cpu = float(loop) * float(CPU.findall(log)[-1]) / 100.0
            bonds_end = int(re.findall(r"^\s+\d+\s+\d+\s+(\d+)\s", log, re.M)[-1])
            row = (name, integrator, int(atoms), len(bonds), bonds_end, int(nsteps), float(loop), cpu)
            key = (name, integrator)
            best[key] = row if key not in best or cpu < best[key][-1] else best[key]
    rows = [best[k] for k in runs]
    print(written_by(f"python benchmarks/plugin_speed.py {' '.join(argv)}".strip(),
                     f", {platform.machine()}, Python {platform.python_version()}, {ranks} MPI rank(s)")
          + f": dt {dt:.4g} s, diameters (1 + {squeeze:g}) x spacing")
    print("| bond model | LAMMPS style | integrator | disks | bonds (start / end) | steps | loop time (s) | "
          "CPU time (s) | atom-steps per CPU s | rate / bpm/rotational's | rate / bpm/spring's |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    styles = {"parallel": "dem/parallel (plugin)", "flatjoint": "dem/flatjoint (plugin)",
              "rotational": "bpm/rotational", "spring": "bpm/spring"}
    rate = {name: n * st / cpu for name, _, n, _, _, st, _, cpu in rows}
    for name, integ, n, b0, b1, st, loop, cpu in rows:
        print(f"| {name} | {styles[name]} | {integ} | {n} | {b0} / {b1} | {st} | {loop:.2f} | {cpu:.2f} | "
              f"{rate[name]:.3g} | {rate[name] / rate['rotational']:.2f} | {rate[name] / rate['spring']:.2f} |")
    print(f"(best of {repeats} per model, interleaved)")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:])
