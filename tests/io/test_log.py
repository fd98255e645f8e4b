from datetime import datetime

import numpy as np
import pytest

from dempipe.errors import FileFormatError
from dempipe.io.dump import read_dump
from dempipe.io.log import read_log


@pytest.mark.engine
def test_two_runs_with_a_changed_thermo_style(lammps_outputs):
    log = read_log(lammps_outputs.log)
    first, second = log.runs
    assert list(first.thermo.columns) == ["Step", "Atoms", "KinEng"]
    assert list(second.thermo.columns) == ["Step", "Time", "Atoms", "KinEng", "Press"]
    assert first.thermo["Step"].tolist() == [0, 50, 100] and second.thermo["Step"].tolist() == [100, 150, 200]
    assert first.thermo["Step"].dtype == np.int64
    assert (first.procs, first.steps, first.atoms) == (2, 100, 192) and first.complete
    assert first.memory_mb > 0 and second.memory_mb > 0  # each run's "Per MPI rank memory allocation"
    assert second.loop_time_s > 0 and second.steps == 100
    assert set(second.breakdown) >= {"Pair", "Neigh", "Comm", "Output", "Modify", "Other"}
    assert sum(second.breakdown.values()) == pytest.approx(second.loop_time_s, rel=0.05, abs=1e-4)
    ave, most, least = first.nlocal  # the atoms each of the 2 ranks owns: they add up to the run's
    assert ave * first.procs == pytest.approx(first.atoms) and least <= ave <= most
    # the log agrees with the dumps: atoms after deletion and loss, time = step x 1e-3 s
    frames = {f.timestep: f for f in read_dump(lammps_outputs.text)}
    assert second.atoms == second.thermo["Atoms"].iloc[-1] == len(frames[200].atoms)
    assert np.allclose(second.thermo["Time"], second.thermo["Step"] * 1e-3)
    assert any(w.startswith("Lost atoms: original") for w in log.warnings) and log.errors == []
    # "22 Jul 2025 - Update 4" is the version the engine reported (20250722)
    date = datetime.strptime(log.version.split(" - ")[0], "%d %b %Y")
    assert date.strftime("%Y%m%d") == str(lammps_outputs.lammps_version)
    both = log.thermo
    assert both["run"].tolist() == [0, 0, 0, 1, 1, 1] and both["Press"].isna().sum() == 3


def test_log_cut_off_inside_a_run(tmp_path):
    f = tmp_path / "log.lammps"
    f.write_text("LAMMPS (22 Jul 2025 - Update 4)\nrun 100\n"
                 "Per MPI rank memory allocation (min/avg/max) = 4.3 | 4.3 | 4.3 Mbytes\n"
                 "   Step          Temp     \n         0   1.5\n"
                 "WARNING: Something odd (src/thermo.cpp:1)\n        50   1.25\n       100   1.")
    log = read_log(f)
    (run,) = log.runs
    # the last line has no newline: it may be cut inside its number (1.25 read as 1.0), left out
    assert not run.complete and run.thermo["Step"].tolist() == [0, 50]
    assert run.memory_mb == 4.3
    assert log.warnings == ["Something odd (src/thermo.cpp:1)"]


def test_a_last_number_cut_is_not_read(tmp_path):
    f = tmp_path / "log.lammps"
    f.write_text("LAMMPS (22 Jul 2025 - Update 4)\n" + MEM + "   Step          Atoms     \n         0   5000\n"
                 "        50   50")  # "5000" cut to "50"
    assert read_log(f).runs[0].thermo["Atoms"].tolist() == [5000]


MEM = "Per MPI rank memory allocation (min/avg/max) = 3 | 3 | 3 Mbytes\n"


def test_multi_and_yaml_runs_are_read(tmp_path):
    f = tmp_path / "log.lammps"
    f.write_text("LAMMPS (22 Jul 2025 - Update 4)\n" + MEM
                 + "------------ Step              0 ----- CPU =            0 (sec) -------------\n"
                 "TotEng   =        -4.7 KinEng   =         1.5 Temp     =         1.0 \n"
                 "------------ Step             20 ----- CPU =       0.0014 (sec) -------------\n"
                 "TotEng   =        -4.6 KinEng   =         1.4 Temp     =         0.9 \n"
                 "Loop time of 0.0014 on 1 procs for 20 steps with 108 atoms\n\n" + MEM
                 + "---\nkeywords: ['Step', 'Temp', 'c_a[1]', ]\ndata:\n  - [20, 0.7, 3, ]\n  - [40, 0.72, 4, ]\n...\n"
                 "Loop time of 0.0015 on 1 procs for 20 steps with 108 atoms\n")
    multi, yaml = read_log(f).runs
    assert list(multi.thermo.columns) == ["Step", "CPU", "TotEng", "KinEng", "Temp"]
    assert multi.thermo["Step"].tolist() == [0, 20] and multi.thermo["Temp"].tolist() == [1.0, 0.9]
    assert multi.complete and multi.steps == 20
    assert list(yaml.thermo.columns) == ["Step", "Temp", "c_a[1]"] and yaml.thermo["c_a[1]"].tolist() == [3, 4]


def test_a_finished_run_whose_rows_are_not_read_is_refused(tmp_path):
    f = tmp_path / "log.lammps"
    f.write_text("LAMMPS (22 Jul 2025 - Update 4)\n" + MEM + "   Step          Temp     \n    0 | 1.5 |\n"
                 "Loop time of 0.0014 on 1 procs for 0 steps with 108 atoms\n")
    with pytest.raises(FileFormatError, match="log.lammps: line 3: a finished run with no thermo row"):
        read_log(f)


def test_logs_before_2017(tmp_path):
    # "Memory usage per processor" (LAMMPS before 2017), or no memory line at all: found by `Step`
    rows = "Step Temp E_pair \n       0         1.44   -6.7733681 \n      50    0.70303849   -5.6796164 \n"
    loop = "Loop time of 0.0158439 on 1 procs for 50 steps with 4000 atoms\n"
    for memory in ("Memory usage per processor = 2.19271 Mbytes\n", ""):
        f = tmp_path / "log.lammps"
        f.write_text("LAMMPS (30 Jul 2016)\nrun 50\n" + memory + rows + loop)
        (run,) = read_log(f).runs
        assert run.complete and run.thermo["Step"].tolist() == [0, 50]
        assert run.thermo["Temp"].tolist() == [1.44, 0.70303849]


def test_a_keyword_listed_twice(tmp_path):
    f = tmp_path / "log.lammps"
    f.write_text("LAMMPS (22 Jul 2025 - Update 4)\n" + MEM + "   Step   KinEng   KinEng   PotEng\n"
                 "   0   0.8   0.8   -2.5\n"
                 "Loop time of 0.0014 on 1 procs for 0 steps with 6 atoms\n")
    log = read_log(f)
    assert list(log.thermo.columns) == ["run", "Step", "KinEng", "KinEng.1", "PotEng"]
    assert log.thermo["KinEng.1"].tolist() == [0.8]


def test_the_flat_joint_s_lambda_report(tmp_path):
    f = tmp_path / "log.lammps"
    f.write_text("LAMMPS (22 Jul 2025 - Update 4)\nrun 0 post no\n"
                 "dem/flatjoint: lambda max: 1091 joints installed, mean lambda 0.6521, 1054 reduced to keep their "
                 "disks' facets apart\n"
                 "Per MPI rank memory allocation (min/avg/max) = 4.3 | 4.3 | 4.3 Mbytes\n"
                 "   Step          Temp     \n         0   1.5\n"
                 "Loop time of 0.0014 on 1 procs for 0 steps with 463 atoms\n")
    log = read_log(f)
    assert log.joint_lambda == [{"joints": 1091, "mean_lambda": 0.6521, "reduced": 1054}]
    assert log.runs[0].thermo["Step"].tolist() == [0]
