"""An undamped, unbroken elastic specimen conserves its energy: the integrator and the derived
time step are sound (issue 6). Real LAMMPS, the small specimen (467 disks, 923 bonds).

Energy is measurable only where a style reports it: bpm/spring tallies its bond energy, while
bpm/rotational and the granular pair report 0 (seen here: thermo `ebond` and `epair` stay 0), so the
test runs the cached specimen's bonds as bpm/spring with contacts off (see the deck: a contact's
energy would be unseen, and the floppy spring network brings unbonded disks into touch).
Measured here: at most 6.8e-5 of the total over 20,000 steps at dt_safety 0.15 (dt 1.6e-8 s)."""

import math
from pathlib import Path

import pytest

from dempipe import engine
from dempipe.components.timestep import derive_timestep, disk_mass
from dempipe.io.fix_print import read_fix_print
from dempipe.runs import resolve
from dempipe.scenes.specimen import SpecimenScene

from ..conftest import SMALL

DECK = Path(__file__).parent / "decks" / "elastic_energy.lammps"
DRIFT_TOLERANCE = 2e-4  # |E(t) - E(0)| / E(0) over the run


def run_elastic(tmp_path, small_specimen, safety: float, steps: int):
    res = resolve("specimen", SMALL)
    ctx, mat = res.prepared.extra["context"], res.material
    rock = res.scenario.rock
    k_bond = mat.bond.modulus * mat.bond.radius_multiplier  # bpm/spring: E_b lambda t (components.bonds)
    m_min = disk_mass(mat.density, rock.min_diameter / 2)
    step = derive_timestep(safety, m_min, {"contact kn": mat.contact.kn, "bond": k_bond})
    folder = tmp_path / f"elastic-{safety:g}"
    folder.mkdir()
    (folder / "specimen.restart").write_bytes((small_specimen.path / "specimen.restart").read_bytes())
    (folder / "in.lammps").write_text(DECK.read_text().format(
        comm_cutoff=ctx["comm_cutoff"], pair_cutoff=rock.max_diameter, k_bond=k_bond,
        skin=ctx["neighbor"]["skin"], dt=step.dt, v0=0.5, xc=rock.width / 2, yc=rock.height / 2,
        every=max(1, steps // 200), steps=steps))
    styles = SpecimenScene().styles(mat) + [("bond", "bpm/spring"), ("fix", "print")]
    engine.run_deck(folder, "in.lammps", styles)
    return read_fix_print(folder / "energy.txt"), step


@pytest.mark.engine
def test_undamped_elastic_specimen_conserves_energy(tmp_path, small_specimen):
    e, step = run_elastic(tmp_path, small_specimen, safety=0.15, steps=20_000)
    e0 = e["total"].iloc[0]
    assert e0 > 0 and e["ebond"].max() > 0.3 * e0  # energy really moves between kinetic and bond
    drift = float((e["total"] - e0).abs().max() / e0)
    assert drift < DRIFT_TOLERANCE, f"energy drift {drift:.2e} at dt {step.dt:.3g} s"
    assert math.isclose(e["total"].iloc[-1], e0, rel_tol=DRIFT_TOLERANCE)
