"""Vibration (seed chapter 5.2.6 and 6.4, the vibration-assisted drilling of Babatunde et al.):
the family of loads that oscillate in time.

`ShakingTable` (seed 5.2.6, Figs 5.8-5.9): the rock's container moves, y(t) = amplitude
sin(2 pi frequency t): the bottom wall with LAMMPS's `wiggle` and two small pins over the rock's
top corners with it, so the rock is held and follows; no absorbing layer (it would damp the
motion the table applies).

`WobVibration` (beyond the seed's scenes, whose vibration is the shaking table's): the weight on
bit oscillates about its mean, WOB(t) = wob + amplitude sin(2 pi frequency t + phase), the load a
downhole axial oscillation tool puts on the bit. The deck's `fix addforce` on the cutter then
takes an equal-style variable of LAMMPS's simulated `time` (the `time` column of
cutting_series.txt, so the analysis evaluates the same WOB(t) at every sample). A cutter in free
flight follows M dvy/dt = -WOB(t): vy(t) - vy(t0) = -[wob (t - t0) + amplitude (cos(w t0 + phase)
- cos(w t + phase)) / w] / M, w = 2 pi frequency (`free_flight_vy`).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from .base import Strict

# a period resolved by fewer steps than this is not a sine the integrator sees (20: the issue's
# bound; at 20 steps per period velocity Verlet's phase error is ~0.4 %, (w dt)^2 / 24)
MIN_STEPS_PER_PERIOD = 20


class WobVibration(Strict):
    amplitude: float = Field(0.0, ge=0, le=1e9, description="amplitude of the WOB's oscillation, N per metre "
                             "of thickness (0: a constant WOB, no vibration in the deck)")
    frequency: float = Field(50.0, gt=0, le=1e7, description="frequency of the WOB's oscillation, Hz (Babatunde: 45-65 Hz)")
    phase_deg: float = Field(0.0, ge=-360, le=360, description="phase of the oscillation at time 0, degrees")

    @property
    def enabled(self) -> bool:
        return self.amplitude > 0

    @property
    def omega(self) -> float:
        return 2 * math.pi * self.frequency

    def check(self, dt: float, duration: float) -> None:
        """ValueError naming the field and the limit when the period is under MIN_STEPS_PER_PERIOD
        time steps (the deck cannot resolve it) or longer than the cut (no oscillation at all)."""
        if not self.enabled:
            return
        period = 1.0 / self.frequency
        if period < MIN_STEPS_PER_PERIOD * dt:
            raise ValueError(f"wob_vibration.frequency = {self.frequency:g} Hz: its period {period:.4g} s is "
                             f"shorter than {MIN_STEPS_PER_PERIOD} time steps ({MIN_STEPS_PER_PERIOD * dt:.4g} s); "
                             f"allowed: <= {1.0 / (MIN_STEPS_PER_PERIOD * dt):.4g} Hz")
        if period > duration:
            raise ValueError(f"wob_vibration.frequency = {self.frequency:g} Hz: its period {period:.4g} s is "
                             f"longer than the cut ({duration:.4g} s); allowed: >= {1.0 / duration:.4g} Hz")

    def wob(self, mean_wob: float, time) -> np.ndarray:
        """WOB(t), N/m, at the times `time` (s, LAMMPS's simulated time)."""
        t = np.asarray(time, dtype=float)
        return mean_wob + self.amplitude * np.sin(self.omega * t + math.radians(self.phase_deg))

    def free_flight_vy(self, mean_wob: float, mass: float, time, vy0: float = 0.0) -> np.ndarray:
        """The cutter's vy at `time` with no rock force, from vy0 at time[0]: the WOB's integral / M."""
        t = np.asarray(time, dtype=float)
        p = math.radians(self.phase_deg)
        impulse = mean_wob * (t - t[0]) + self.amplitude * (np.cos(self.omega * t[0] + p) - np.cos(self.omega * t + p)) / self.omega
        return vy0 - impulse / mass


class Table(Strict):
    """What every shaking table shares (seed 5.2.6): vertical motion, amplitude and frequency as
    fields (Babatunde's tests: 45-65 Hz), and the two pins over the rock's top corners."""

    amplitude: float = Field(5e-6, gt=0, le=0.01, description="amplitude of the table's vertical motion, m")
    frequency: float = Field(50.0, gt=0, le=1e7, description="frequency of the table's motion, Hz (Babatunde: 45-65 Hz)")
    pin_width: float = Field(1e-3, gt=0, le=1, description="width of each pin over a top corner of the rock, m")
    pin_height: float = Field(5e-4, gt=0, le=1, description="height of each pin, m")

    @property
    def omega(self) -> float:
        return 2 * math.pi * self.frequency

    def check(self, dt: float, rock_width: float, rock_height: float) -> None:
        """ValueError naming the field and the limit: a period under MIN_STEPS_PER_PERIOD time
        steps, or pins that cover the rock."""
        self.check_period(dt)
        if 2 * self.pin_width >= rock_width:
            raise ValueError(f"shaking.pin_width = {self.pin_width:g} m: two pins cover the whole rock "
                             f"({rock_width:g} m wide); allowed: < {rock_width / 2:g} m")
        if self.pin_height >= rock_height:
            raise ValueError(f"shaking.pin_height = {self.pin_height:g} m: taller than the rock ({rock_height:g} m); "
                             f"allowed: < {rock_height:g} m")

    def check_period(self, dt: float) -> None:
        period = 1.0 / self.frequency
        if period < MIN_STEPS_PER_PERIOD * dt:
            raise ValueError(f"shaking.frequency = {self.frequency:g} Hz: its period {period:.4g} s is shorter than "
                             f"{MIN_STEPS_PER_PERIOD} time steps ({MIN_STEPS_PER_PERIOD * dt:.4g} s); allowed: <= "
                             f"{1.0 / (MIN_STEPS_PER_PERIOD * dt):.4g} Hz")

    def context(self, group: str, kn: float, restitution: float) -> dict:
        """What _shaking.j2 takes: the table's motion and pins, the group it shakes, the walls' contact."""
        return {"amplitude": self.amplitude, "frequency": self.frequency, "omega": self.omega,
                "pin_width": self.pin_width, "pin_height": self.pin_height, "group": group,
                "kn": kn, "restitution": restitution}


class ShakingTable(Table):
    """The shaking table of seed 5.2.6 alone, no cutter (the `shaking` scene, templates/_shaking.j2)."""

    periods: float = Field(10.0, ge=1, le=1e4, description="how long the table shakes, periods (at least one)")
    samples_per_period: int = Field(40, ge=8, le=10_000, description="series samples per period of the motion")
    wall_stiffness_factor: float = Field(1.1, gt=0, le=1000, description="table and pin kn / rock kn, - (the "
                                         "cutting container's, seed 4.2.2)")
    dt_safety: float = Field(0.15, gt=0, le=1, description="time step / sqrt(m_min / k_max), -")

    @property
    def duration(self) -> float:
        return self.periods / self.frequency

    def table_y(self, time) -> np.ndarray:
        """The table's displacement at `time` (s since the shaking began), m."""
        return self.amplitude * np.sin(self.omega * np.asarray(time, dtype=float))


class CutTable(Table):
    """The shaking table under the cut (seed 5.2.6, 5.3.2: Babatunde's tests on a shaking table,
    the rock vibrated so that the contact with the cutter vibrates under a constant WOB). Off at
    amplitude 0; the container's walls and kn are the cut's (templates/_shaking.j2).

    `frame = "lab"` moves the rock's bottom layer with the table, as the seed does. `frame = "rock"`
    applies the same motion in the table's own frame (d'Alembert): there the rock is at rest and
    every body is pushed by -m y_table''; the cutter, under its WOB, is pushed by
    M A w^2 sin(w t) (upwards when the table moves up), so WOB(t) = wob - M A w^2 sin(w t)
    (`cutter_load`). That is the lab-frame table exactly when the rock moves as one body with the
    table, which it does far below its first mode: the `shaking` scene measured the surface and
    centre of the demo's rock following a 50 Hz table within its 5 % test (Figs 5.8-5.9), and the
    scene refuses a frequency above a tenth of the rock's quarter-wave mode. Loose debris is the
    only body this leaves unshaken (the cleaning takes it away). With no rock motion the frame
    works through the moving window, which the lab frame's cemented bottom layer does not."""

    amplitude: float = Field(0.0, ge=0, le=0.01, description="amplitude of the table's vertical motion, m "
                             "(0: no table; the rock rests on the container's bottom wall)")
    frame: Literal["lab", "rock"] = Field(
        "lab", description="lab: the rock's bottom layer moves with the table (seed 5.2.6); rock: the table's motion "
                           "in its own frame, as the WOB's oscillation M A w^2 of the cutter (force mode; with the window)")

    @property
    def enabled(self) -> bool:
        return self.amplitude > 0

    @property
    def moves_rock(self) -> bool:
        """The deck moves the rock with the table (the lab frame)."""
        return self.enabled and self.frame == "lab"

    def cutter_load(self, cutter_mass: float) -> "WobVibration":
        """The rock frame's load on the cutter: WOB(t) = wob - M A w^2 sin(w t), as a WOB oscillation
        (amplitude M A w^2, phase 180 degrees); M the cutter's mass per metre."""
        # derived from validated fields, not an input: no bound of the WOB field's to meet
        return WobVibration.model_construct(amplitude=cutter_mass * self.amplitude * self.omega ** 2,
                                            frequency=self.frequency, phase_deg=180.0)

    def check_frame(self, rock_modulus: float, rock_density: float, rock_height: float) -> None:
        """The rock frame needs the rock to move as one body: the frequency at most a tenth of its
        quarter-wave mode c / (4 H), c = sqrt(E / rho) (the deck's density, scaled)."""
        if not self.enabled or self.frame != "rock":
            return
        mode = math.sqrt(rock_modulus / rock_density) / (4.0 * rock_height)
        if self.frequency > mode / 10:
            raise ValueError(f"shaking.frequency = {self.frequency:g} Hz with shaking.frame = \"rock\": the rock "
                             f"({rock_height:g} m high, its quarter-wave mode {mode:.4g} Hz) no longer moves as one body "
                             f"with the table; allowed: <= {mode / 10:.4g} Hz, or shaking.frame = \"lab\"")

    def check_cut(self, dt: float, duration: float, rock_width: float, rock_height: float, depth: float) -> None:
        """Besides Table.check: a period longer than the cut shakes nothing, and an amplitude of
        the depth the cutter is set to (or more) lifts the rock off the cutter every period."""
        if not self.enabled:
            return
        if self.frame == "lab":
            self.check(dt, rock_width, rock_height)
        else:  # no pins in the rock's frame: the period alone
            self.check_period(dt)
        period = 1.0 / self.frequency
        if period > duration:
            raise ValueError(f"shaking.frequency = {self.frequency:g} Hz: its period {period:.4g} s is longer than "
                             f"the cut ({duration:.4g} s); allowed: >= {1.0 / duration:.4g} Hz")
        if self.amplitude >= depth:
            raise ValueError(f"shaking.amplitude = {self.amplitude:g} m: not smaller than the gap the cutter "
                             f"starts in ({depth:.4g} m into the rock); allowed: < {depth:.4g} m")
