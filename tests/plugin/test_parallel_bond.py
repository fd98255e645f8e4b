"""dem/parallel (linear parallel bond, seed 3.2.3.2; Potyondy & Cundall 2004) against hand-computed
values: two disks of unit thickness, R = lambda min(r_a, r_b), A = 2 R, I = (2 R)^3 / 12."""

import math

import numpy as np
import pytest

from dempipe.io.bond_breaks import read_bond_breaks
from tests.plugin.conftest import disks, forces, two_disks

pytestmark = pytest.mark.engine

KN, KS = 2e13, 8e12          # Pa/m
LAM = 0.9
SIGMA_C, COH, PHI = 1e7, 2e7, 30.0


def coeff(sigma_c=SIGMA_C, coh=COH, phi=PHI, gn=0.0, gs=0.0):
    """The bond's values, then its contact's: two_disks's pair contact (kn 1e10, kt 0.4 kn,
    friction 0.5, restitution 0.5, x_t 1)."""
    return f"{KN!r} {KS!r} {LAM!r} {sigma_c!r} {coh!r} {phi!r} {gn!r} {gs!r} 1e10 4e9 0.5 0.5 1.0"


def geometry(r_a, r_b):
    R = LAM * min(r_a, r_b)
    return 2 * R, (2 * R) ** 3 / 12, R


def read_breaks(path):
    """The plugin's break record as dicts (dempipe.io.bond_breaks)."""
    df = read_bond_breaks(path)
    modes = {"tension": 1, "shear": 2, "deleted": 3}
    return [dict(time=r.time_s, x=r.x_m, y=r.y_m, mode=modes[r.mode], a=r.id_a, b=r.id_b, sigma=r.sigma_Pa,
                 tau=r.tau_Pa, sigma_n=r.extra, segment=int(r.extra)) for r in df.itertuples()]


def test_normal_stiffness(plugin, tmp_path):
    r_a, r_b = 1e-3, 0.8e-3
    lmp = two_disks(plugin, tmp_path / "log", r_a, r_b, 0.0, "dem/parallel", coeff())
    area, _, _ = geometry(r_a, r_b)
    for d in (1e-8, -2e-8):  # tension, then compression (the disks overlap by 1e-8: contact too)
        lmp.command(f"displace_atoms b move {d!r} 0 0 units box")
        lmp.command("run 0 post no")
        f, t = forces(lmp)
        total = d if d > 0 else d + 1e-8
        bond = -KN * area * total
        contact = 1e10 * max(0.0, -total)
        assert f[1, 0] == pytest.approx(bond + contact, rel=1e-9)
        assert f[0, 0] == pytest.approx(-f[1, 0], rel=1e-12)
        assert abs(f[1, 1]) < 1e-9 * abs(f[1, 0]) and np.all(np.abs(t) < 1e-12)
    lmp.close()


def test_shear_stiffness(plugin, tmp_path):
    """Disk 2 slides by u_s = v dt N across the bond: Fs = -ks A u_s, torques -l Fs."""
    r_a, r_b = 1e-3, 0.8e-3
    dt, v, n = 1e-8, 1e-3, 1000
    lmp = two_disks(plugin, tmp_path / "log", r_a, r_b, 0.0, "dem/parallel", coeff(), dt=dt)
    lmp.command(f"fix slide b move linear 0 {v!r} 0")
    lmp.command(f"run {n} post no")
    f, t = forces(lmp)
    area, _, _ = geometry(r_a, r_b)
    us = v * dt * n
    fs = -KS * area * us
    assert f[1, 1] == pytest.approx(fs, rel=1e-4)  # the bond axis turned by u_s / L = 6e-6 rad
    assert f[0, 1] == pytest.approx(-fs, rel=1e-4)
    # lever arms: the contact point at distance r from each centre (touching disks)
    assert t[1] == pytest.approx(-r_b * fs, rel=1e-4)
    assert t[0] == pytest.approx(-r_a * fs, rel=1e-4)
    lmp.close()


def test_bending_stiffness(plugin, tmp_path):
    """Equal disks spun oppositely: a relative rotation theta with no shear at the contact point;
    M = -kn I theta on disk 2, +kn I theta on disk 1, no force."""
    r = 1e-3
    dt, w, n = 1e-8, 0.5, 1000
    lmp = two_disks(plugin, tmp_path / "log", r, r, 0.0, "dem/parallel", coeff(), dt=dt)
    lmp.command(f"set atom 1 omega 0 0 {-w!r}")
    lmp.command(f"set atom 2 omega 0 0 {w!r}")
    lmp.command(f"run {n} post no")
    f, t = forces(lmp)
    _, inertia, _ = geometry(r, r)
    theta = 2 * w * dt * n
    m = -KN * inertia * theta
    assert t[1] == pytest.approx(m, rel=1e-9)
    assert t[0] == pytest.approx(-m, rel=1e-9)
    assert np.all(np.abs(f) < 1e-9 * abs(m) / r)
    lmp.close()


def _pull_until_break(lmp, step_block, max_blocks, component):
    """Run in blocks; the largest |force| on disk 2 (component) while the bond held, and the
    block it broke in."""
    fmax = 0.0
    for k in range(max_blocks):
        lmp.command(f"run {step_block} post no")
        if lmp.get_thermo("bonds") == 0:
            return fmax, k
        f, _ = forces(lmp)
        fmax = max(fmax, abs(f[1, component]))
    raise AssertionError("the bond never broke")


def test_tensile_break_at_the_strength(plugin, tmp_path):
    r_a, r_b = 1e-3, 0.8e-3
    dt, v = 1e-8, 0.1   # 1e-9 m per step: the force grows by kn A 1e-9 = 0.2 % of the strength
    lmp = two_disks(plugin, tmp_path / "log", r_a, r_b, 0.0, f"dem/parallel record {tmp_path / 'breaks.txt'}",
                    coeff(), dt=dt)
    area, _, _ = geometry(r_a, r_b)
    lmp.command(f"fix pull b move linear {v!r} 0 0")
    fmax, _ = _pull_until_break(lmp, 1, 2000, 0)
    step_df = KN * area * v * dt
    assert SIGMA_C * area - 1.001 * step_df <= fmax < SIGMA_C * area
    f, _ = forces(lmp)
    assert np.all(f == 0.0)  # broken: no bond force, and the disks are apart (no contact)
    lmp.command("run 0 post yes")  # post_run writes the break record
    (rec,) = read_breaks(tmp_path / "breaks.txt")
    assert rec["mode"] == 1 and (rec["a"], rec["b"]) == (1, 2)
    assert rec["sigma"] == pytest.approx(SIGMA_C, rel=3e-3)
    assert rec["x"] == pytest.approx(r_a, rel=1e-3) and abs(rec["y"]) < 1e-12
    assert lmp.extract_fix("DEMPIPE_PARALLEL_STATE", 0, 1, 0) == 1.0  # tension breaks so far
    lmp.close()


def test_bending_break(plugin, tmp_path):
    """Pure bending breaks when |M| R / I reaches sigma_c (the maximum normal stress)."""
    r = 1e-3
    dt, w = 1e-8, 50.0
    lmp = two_disks(plugin, tmp_path / "log", r, r, 0.0, f"dem/parallel record {tmp_path / 'breaks.txt'}",
                    coeff(), dt=dt)
    _, inertia, R = geometry(r, r)
    lmp.command(f"set atom 1 omega 0 0 {-w!r}")
    lmp.command(f"set atom 2 omega 0 0 {w!r}")
    _, block = _pull_until_break(lmp, 10, 5000, 0)
    lmp.command("run 0 post yes")
    (rec,) = read_breaks(tmp_path / "breaks.txt")
    assert rec["mode"] == 1
    theta_c = SIGMA_C * inertia / R / (KN * inertia)
    steps = math.ceil(theta_c / (2 * w * dt))
    assert rec["time"] == pytest.approx(steps * dt, abs=1.5 * dt)
    lmp.close()


@pytest.mark.parametrize("sigma_n", [-4e6, 5e6, 2e7])
def test_shear_break_on_the_mohr_coulomb_line(plugin, tmp_path, sigma_n):
    """Hold a normal stress (tension negative), slide: the bond breaks in shear when
    tau = |Fs| / A reaches c + sigma_n tan(phi). A gap keeps the contact out of it."""
    r_a, r_b, gap = 1e-3, 0.8e-3, 5e-6
    dt, v = 1e-8, 0.1
    lmp = two_disks(plugin, tmp_path / "log", r_a, r_b, gap, f"dem/parallel record {tmp_path / 'breaks.txt'}",
                    coeff(), dt=dt)
    area, _, _ = geometry(r_a, r_b)
    lmp.command(f"displace_atoms b move {-sigma_n / KN!r} 0 0 units box")
    lmp.command(f"fix slide b move linear 0 {v!r} 0")
    _pull_until_break(lmp, 1, 20000, 1)
    lmp.command("run 0 post yes")
    (rec,) = read_breaks(tmp_path / "breaks.txt")
    assert rec["mode"] == 2
    # the normal stress drifts a little as the disk slides (the bond axis turns): the strength
    # is the one at the normal stress of the breaking step
    assert rec["sigma_n"] == pytest.approx(sigma_n, abs=0.01 * abs(sigma_n))
    strength = COH + rec["sigma_n"] * math.tan(math.radians(PHI))
    step_tau = KS * v * dt
    assert strength <= rec["tau"] < strength + 1.01 * step_tau
    lmp.close()


def _contact_damping(r_a, r_b, e=0.5, kn=1e10, density=2500.0):
    """c = d sqrt(m_eff kn), d = -2 ln e / sqrt(pi^2 + ln^2 e): the hooke contact's dashpot."""
    m_a, m_b = density * math.pi * r_a**2, density * math.pi * r_b**2
    d = -2 * math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
    return d * math.sqrt(m_a * m_b / (m_a + m_b) * kn)


def test_bonded_disks_that_overlap_push_and_rub_through_the_bond_s_contact(plugin, tmp_path):
    """PFC's linear parallel bond model: the linear contact beside the bond. Overlapping by delta
    and sliding at v: the shear on disk 2 is the bond's -ks A u_s plus the contact's -kt u_s - c v
    until that reaches the Coulomb limit mu kn delta, then the bond's plus the limit."""
    r_a, r_b, delta = 1e-3, 0.8e-3, 1e-8
    dt, v = 1e-8, 1e-3
    lmp = two_disks(plugin, tmp_path / "log", r_a, r_b, -delta, "dem/parallel", coeff(), dt=dt)
    area, _, _ = geometry(r_a, r_b)
    c = _contact_damping(r_a, r_b)
    lmp.command(f"fix slide b move linear 0 {v!r} 0")
    lmp.command("run 500 post no")  # u_s = 5e-9 m: the contact sticks (kt u_s = 20 N < 50 N)
    f, _ = forces(lmp)
    us = v * dt * 500
    assert f[1, 0] == pytest.approx(1e10 * delta, rel=1e-3)  # pushed apart by the contact
    assert f[1, 1] == pytest.approx(-KS * area * us - (4e9 * us + c * v), rel=1e-4)
    lmp.command("run 9500 post no")  # u_s = 1e-7 m: sliding
    f, _ = forces(lmp)
    us = v * dt * 10000
    assert f[1, 1] == pytest.approx(-KS * area * us - 0.5 * 1e10 * delta, rel=1e-4)
    lmp.close()


def test_the_pair_style_takes_the_contact_over_when_the_bond_breaks(plugin, tmp_path):
    """The bond breaks in shear between overlapping disks: from the next step the pair style
    pushes them apart (its neighbour list is told at once, not at its next rebuild). Its shear
    starts again from the dashpot alone (the pair keeps its own history, as with LAMMPS's bpm
    styles): the contact's elastic shear is not handed over."""
    r_a, r_b, delta = 1e-3, 0.8e-3, 1e-8
    dt, v = 1e-8, 1e-3
    lmp = two_disks(plugin, tmp_path / "log", r_a, r_b, -delta, "dem/parallel", coeff(coh=1e5, phi=0.0), dt=dt)
    lmp.command(f"fix slide b move linear 0 {v!r} 0")
    _pull_until_break(lmp, 10, 1000, 1)
    lmp.command("run 1 post no")
    f, _ = forces(lmp)
    assert lmp.get_thermo("bonds") == 0
    assert f[1, 0] == pytest.approx(1e10 * delta, rel=1e-3)
    c = _contact_damping(r_a, r_b)
    assert c * v <= abs(f[1, 1]) < c * v + 4e9 * v * dt * 11
    lmp.close()


def _rubbing_pair(plugin, log, bonded):
    """Disks of 1 and 0.8 mm overlapping by 1e-8 m, disk 2 pressed in and slid past disk 1 while
    both spin; bonded: a dem/parallel bond of negligible stiffness carries the contact (it
    computes it itself); not bonded: the pair style's granular contact. Forces after 300 steps."""
    r_a, r_b = 1e-3, 0.8e-3
    bond = "1e-20 1e-20 0.9 1e30 1e30 0 0 0 1e10 4e9 0.5 0.5 1.0"
    lmp = disks(plugin, log, [(0.0, 0.0, r_a), (r_a + r_b - 1e-8, 0.0, r_b)], [(1, 2)] if bonded else [],
                "dem/parallel", bond)
    for line in ("set atom 1 omega 0 0 5.0", "set atom 2 omega 0 0 -3.0", "fix move b move linear -1e-5 2e-4 0",
                 "run 300 post no"):
        lmp.command(line)
    f, t = forces(lmp)
    lmp.close()
    return f, t


def test_the_bond_s_contact_is_the_pair_style_s(plugin, tmp_path):
    """The same overlapping, sliding, spinning pair: the contact as dem/parallel computes it for
    bonded disks and as LAMMPS's granular hooke / linear_history / coeff_restitution does for
    unbonded ones agree (measured 1.4e-6 in force, 4.2e-6 in torque: the pair style takes the
    spin's lever arms as the radii, the bond as the distances to the contact point, r - delta/2)."""
    f_pair, t_pair = _rubbing_pair(plugin, tmp_path / "log.pair", bonded=False)
    f_bond, t_bond = _rubbing_pair(plugin, tmp_path / "log.bond", bonded=True)
    assert abs(f_pair[1, 0]) > 10 and abs(f_pair[1, 1]) > 1  # pressed and rubbing
    np.testing.assert_allclose(f_bond, f_pair, rtol=2e-5, atol=1e-6 * np.abs(f_pair).max())
    np.testing.assert_allclose(t_bond, t_pair, rtol=2e-5, atol=1e-6 * np.abs(t_pair).max())
