"""`dempipe study convergence`: a tiny UCS study on the real engine, its table and figure, and
bad requests refused before anything runs."""

import json
import math
import subprocess
import sys

import pandas as pd
import pytest

from dempipe.errors import InputError
from dempipe.scenes import RunOptions
from dempipe.study import convergence, parse_vary

TINY_UCS = ["rock.width=0.005", "rock.height=0.01", "rock.min_diameter=6e-4"]


def dempipe(*args):
    return subprocess.run([sys.executable, "-m", "dempipe.cli", *args], capture_output=True, text=True)


def test_vary_parses_numbers_and_refuses_the_rest():
    assert parse_vary("rock.min_diameter=6e-4,5e-4") == ("rock.min_diameter", [6e-4, 5e-4])
    for bad in ("rock.min_diameter", "rock.min_diameter=6e-4", "rock.min_diameter=6e-4,6e-4",
                "rock.min_diameter=6e-4,abc", "cleaning.enabled=true,false"):
        with pytest.raises(InputError, match="--vary"):
            parse_vary(bad)


@pytest.mark.parametrize("vary,named", [
    ("rock.min_diameter=5e-4,-1", "rock.min_diameter"),
    ("loading.dt_safety=0.15,0.9", "loading.dt_safety"),  # above the stability limit
    ("rock.colour=1,2", "rock.colour"),
])
@pytest.mark.engine  # renders a deck of a plugin rock: the plugin is compiled (a C++ compiler)
def test_bad_study_is_refused_before_anything_runs(tmp_path, vary, named):
    with pytest.raises(InputError, match=named.replace(".", r"\.")):
        convergence("ucs", vary, [], RunOptions(runs_dir=tmp_path / "runs"))
    assert not (tmp_path / "runs").exists()


@pytest.mark.engine  # renders a deck of a plugin rock: the plugin is compiled (a C++ compiler)
def test_bad_study_exits_2(tmp_path):
    res = dempipe("study", "convergence", "ucs", "--vary", "rock.min_diameter=5e-4,-1", "--runs-dir",
                  str(tmp_path / "runs"))
    assert res.returncode == 2 and "rock.min_diameter" in res.stderr and "Traceback" not in res.stderr, res.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.engine
def test_tiny_ucs_time_step_study_writes_table_and_figure(tmp_path, cache_dir):
    result = convergence("ucs", "loading.dt_safety=0.3,0.15", TINY_UCS,
                         RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
    folder = result.path
    assert folder.parent == tmp_path and folder.name.startswith("study-convergence-ucs-")
    assert json.loads((folder / "status.json").read_text())["state"] == "done"
    table = pd.read_csv(folder / "convergence.csv")
    assert list(table["loading.dt_safety"]) == [0.3, 0.15] and (table["state"] == "done").all()
    # the child runs are ordinary run folders inside the study folder
    for name in table["run"]:
        assert json.loads((folder / name / "status.json").read_text())["state"] == "done"
    ref = table.iloc[1]  # the smaller time step: twice the steps, the most expensive
    assert result.reference == 1 and ref["ucs_Pa_rel_error"] == 0
    # half the time step: about twice the steps to the same strain (the stop after the peak varies)
    assert table["steps"][1] > 1.5 * table["steps"][0]
    assert (table["particles"] == table["particles"][0]).all() and table["particles"][0] > 20
    assert (table["atom_steps_per_s"] > 0).all()
    err = table["ucs_Pa_rel_error"][0]
    assert math.isclose(err, (table["ucs_Pa"][0] - ref["ucs_Pa"]) / abs(ref["ucs_Pa"]))
    assert table["speedup"][0] > 1
    md = (folder / "convergence.md").read_text()
    assert "| ucs_Pa |" in md and "reference" in md
    assert (folder / "convergence.png").stat().st_size > 10_000
    # again: the child runs are reused, the same table comes back
    again = convergence("ucs", "loading.dt_safety=0.3,0.15", TINY_UCS, RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
    assert again.path == folder and any("reusing" in m for m in again.messages)
    assert list(again.table["ucs_Pa"]) == list(table["ucs_Pa"])


@pytest.mark.engine
def test_a_replicated_study_pools_each_value_over_its_seeds(tmp_path, cache_dir):
    """--replicates 2: each value is a replicates folder of two seeds; its metric is their mean and
    its interval the Student t half-width between them, t(0.975, 1) |a - b| / 2 (n = 2: s = |a - b|
    / sqrt 2, half-width t s / sqrt 2), the one that covers seed-to-seed scatter."""
    quick = TINY_UCS + ["loading.platen_speed=0.1"]  # 4x faster; the pooling does not need quasi-statics
    result = convergence("ucs", "loading.dt_safety=0.3,0.15", quick, RunOptions(runs_dir=tmp_path, cache_dir=cache_dir),
                         replicates=2, jobs=2)
    table, folder = result.table, result.path
    assert (table["state"] == "done").all() and list(table["replicates_done"]) == [2, 2]
    for _, row in table.iterrows():
        level = folder / row["run"]
        assert row["run"].startswith("replicates-ucs-")
        values = [json.loads((level / r / "metrics.json").read_text())["ucs_Pa"]
                  for r in pd.read_csv(level / "replicates.csv")["run"]]
        assert row["ucs_Pa"] == pytest.approx(sum(values) / 2, rel=1e-12)
        assert row["ucs_Pa_ci95"] == pytest.approx(12.7062047 * abs(values[0] - values[1]) / 2, rel=1e-6)
    text = (folder / "convergence.md").read_text()
    assert "Each value is 2 replicates" in text
    # the count each pooled value stands on is in its row
    assert "replicates that finished |" in text and text.count(" 2 of 2 |") == 2
    assert table["steps"][1] > 1.5 * table["steps"][0]  # the replicates' mean cost, per value


@pytest.mark.engine
def test_a_failed_run_is_a_row_and_the_study_goes_on(tmp_path, cache_dir):
    """One sample per 1 % of strain gives the UCS test two samples before its peak is passed: the
    scene's own check fails that run, for real (it ran LAMMPS to the end), and it is a failed row
    with its reason; the study still runs the next point."""
    result = convergence("ucs", "loading.sample_strain=0.01,1e-5", TINY_UCS, RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
    table = result.table
    assert list(table["state"]) == ["failed", "done"], table
    assert isinstance(table["reason"][0], str) and table["reason"][0]
    assert json.loads((result.path / table["run"][0] / "status.json").read_text())["state"] == "failed"
    assert any("failed" in m for m in result.messages)


@pytest.mark.engine
def test_a_study_stops_when_a_run_is_interrupted(tmp_path, cache_dir):
    """Ctrl-C or SIGTERM while a study's run is running (engine.STOP is what both set): that run
    is failed as interrupted and the study stops; its next point never starts."""
    import threading
    import time

    from dempipe import engine
    from dempipe.errors import Interrupted

    caught = []

    def study():
        try:
            convergence("ucs", "loading.dt_safety=0.15,0.1,0.08", TINY_UCS, RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
        except BaseException as exc:  # noqa: B036 - the interrupt is what this test waits for
            caught.append(exc)

    thread = threading.Thread(target=study)
    thread.start()
    try:
        running = []
        for _ in range(1200):  # the first UCS deck starts within seconds (its specimen is cached or small)
            running = [p for p in tmp_path.glob("study-*/ucs-*/status.json") if "running" in p.read_text()]
            if running or not thread.is_alive():
                break
            time.sleep(0.05)
        assert running, "the study's first run never started"
        time.sleep(0.5)
        engine.STOP.set()
        thread.join(60)
    finally:
        engine.STOP.set() if thread.is_alive() else None
        thread.join(60)
        engine.STOP.clear()
    assert caught and isinstance(caught[0], Interrupted), caught
    # a tiny UCS run can end (0.67 s measured on a clean CI) before the stop lands, and the next
    # point is the one stopped: so three points, and what must hold is that the run stopped is the
    # last one started (every other done) and a point after it never started
    folders = list(tmp_path.glob("study-*/ucs-*"))
    states = [json.loads((f / "status.json").read_text()) for f in folders]
    stopped = [s for s in states if s["state"] == "failed"]
    assert len(stopped) == 1 and "interrupted" in stopped[0]["reason"]
    assert all(s["state"] == "done" for s in states if s is not stopped[0])
    assert len(folders) < 3  # the point after the stopped run never started


@pytest.mark.parametrize("depths", ["1e-3,2e-3", "1e-3,1e-3,2e-3,3e-3", "a,b,c,d", "-1e-3,1e-3,2e-3,3e-3"])
def test_es_diagram_needs_four_different_positive_depths(tmp_path, depths):
    from tests.test_cli import dempipe

    res = dempipe("study", "es-diagram", "cutting-demo", "--depths", depths, "--runs-dir", str(tmp_path / "runs"))
    assert res.returncode == 2 and "--depths" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "runs").exists()


def test_a_generated_header_names_each_rock_and_its_micro_parameters(tmp_path):
    # the digest follows what reaches a deck (a bond strength), not the file's words (summary,
    # targets); rocks_line counts run folders per rock and digest, a replicates folder by its runs
    from dempipe.components.material import ROCKS_AS_RUN, load_material, micro_digest
    from dempipe.runs import toml_text
    from dempipe.study import rocks_line

    medium = load_material("medium")
    worded = medium.model_copy(deep=True)
    worded.summary, worded.targets.ucs = "another summary", 1.0e6
    stronger = medium.model_copy(deep=True)
    stronger.bond.tensile_strength *= 1.01
    assert micro_digest(worded) == micro_digest(medium) != micro_digest(stronger)
    for folder, m in [("a", medium), ("reps/r1", medium), ("reps/r2", stronger), ("reps/specimen-1", medium),
                      ("b", load_material("weak"))]:
        (tmp_path / folder).mkdir(parents=True)
        (tmp_path / folder / "material.toml").write_text(toml_text(m))
    # a replicates folder's runs are those its table lists, not the specimens cut beside them
    (tmp_path / "reps" / "replicates.csv").write_text("replicate,run,state\n1,r1,done\n2,r2,failed\n")
    line = rocks_line([tmp_path / "a", tmp_path / "reps", tmp_path / "b"])
    first, second = sorted([micro_digest(medium), micro_digest(stronger)])
    n = {micro_digest(medium): 2, micro_digest(stronger): 1}
    assert line == (f"{ROCKS_AS_RUN} `medium` `{first}` in {n[first]} run{'s' * (n[first] > 1)}, `{second}` in "
                    f"{n[second]} run{'s' * (n[second] > 1)}; `weak` `{micro_digest(load_material('weak'))}` in 1 run.")
    assert rocks_line([tmp_path / "nothing-here"]) == ""


def test_a_generated_header_opens_with_its_command_date_and_machine():
    # one helper writes every generated file's opening (benchmarks/*.py, study tables, replicates'
    # summary.md): the command in backticks, the UTC minute, the machine and its cores, a note
    import re

    from dempipe.replicates import markdown
    from dempipe.study import written_by

    line = written_by("python benchmarks/x.py a b", ", 1 rank a replicate")
    assert re.fullmatch(r"Written by `python benchmarks/x\.py a b` on \d{4}-\d\d-\d\d \d\d:\d\d UTC "
                        r"\([^,()]+, \d+ cores, 1 rank a replicate\)", line), line
    summary = {"written": line, "replicates_done": 1, "replicates": 2, "metrics": {}, "failed": []}
    assert markdown(summary).startswith(f"{line}. Pooled over 1 of 2 replicates (Student t, 95 %):")
