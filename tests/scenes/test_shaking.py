"""The shaking table (seed 5.2.6, Figs 5.8-5.9) on the real engine: the rock follows the table and
the shaking alone does not damage it; bad fields exit before LAMMPS starts."""

import pytest

from dempipe.errors import InputError
from dempipe.runs import execute
from dempipe.scenes import RunOptions
from tests.conftest import ROCK

# A small rock (10 mm x 5 mm, 0.7 mm disks) and a faster table than Babatunde's 45-65 Hz: ten
# periods at 5 kHz are 140,000 steps (at 50 Hz, 14 million). The rock follows either as a rigid
# body: its own first vertical mode, ~c / 4H = 4000 / 0.02 = 200 kHz, is 40 times above 5 kHz, so
# the elastic lag is of order (5/200)^2 = 0.06 % of the motion.
SMALL = [ROCK, "rock.width=0.01", "rock.height=0.005", "rock.min_diameter=7e-4",
         "shaking.frequency=5000", "shaking.amplitude=5e-6", "shaking.periods=10"]


@pytest.mark.engine
def test_the_rock_follows_the_table_and_is_not_damaged(tmp_path, cache_dir):
    run = execute("shaking", SMALL, RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
    m = run.metrics
    assert m["surface_disks"] >= 3 and m["centre_disks"] >= 1
    for probe in ("surface", "centre"):
        # the bounds: the spectral peak within one bin of the applied frequency, the
        # amplitude within 5 %
        assert abs(m[f"{probe}_peak_frequency_Hz"] - 5000) <= m["frequency_resolution_Hz"], probe
        assert m[f"{probe}_amplitude_ratio"] == pytest.approx(1.0, abs=0.05), probe
    # the bound: fewer than 1 % of the bonds broken by ten periods of shaking alone
    assert m["bonds_broken_fraction"] < 0.01
    from dempipe.postprocess import analyze_run

    (figure,) = analyze_run(run.path).figures
    assert figure.name == "displacement.png" and figure.stat().st_size > 10_000


@pytest.mark.parametrize("override, field", [
    ("shaking.frequency=1e7", "shaking.frequency"),  # a period of under 20 time steps
    ("shaking.pin_width=0.006", "shaking.pin_width"),  # two pins wider than the 10 mm rock
    ("shaking.pin_height=0.006", "shaking.pin_height"),  # a pin taller than the 5 mm rock
])
def test_bad_tables_are_refused_before_lammps(tmp_path, override, field):
    runs = tmp_path / "runs"
    with pytest.raises(InputError, match=field):
        execute("shaking", SMALL + [override], RunOptions(runs_dir=runs, cache_dir=tmp_path / "cache"))
    assert not runs.exists()
