"""`dempipe.run()` (the Python API), `force` and the kept previous attempt, a template override's
new folder, and the progress bar over a real log (issue 20: each was untested)."""

import json
import shutil

import pytest

import dempipe
from dempipe.render import package_templates
from dempipe.runs import resolve
from tests.conftest import TEST_ROCK

TINY = {"rock.width": 0.005, "rock.height": 0.005, "rock.min_diameter": 6e-4, "material": str(TEST_ROCK)}


@pytest.mark.engine
def test_the_api_runs_reuses_and_with_force_reruns_keeping_the_previous_attempt(tmp_path, cache_dir):
    first = dempipe.run("specimen", runs_dir=tmp_path, cache_dir=cache_dir, **TINY)
    assert first.status["state"] == "done" and first.metrics["disks"] > 10
    assert first.path.parent == tmp_path and first.path.name.startswith("specimen-")
    # the keyword fields are the scenario's: the folder's resolved scenario holds them
    assert "min_diameter = 0.0006" in (first.path / "scenario.toml").read_text()
    again = dempipe.run("specimen", runs_dir=tmp_path, cache_dir=cache_dir, **TINY)
    assert again.reused and again.path == first.path
    forced = dempipe.run("specimen", runs_dir=tmp_path, cache_dir=cache_dir, force=True, **TINY)
    assert not forced.reused and forced.path == first.path
    assert json.loads((forced.path / "status.json").read_text())["state"] == "done"
    # the done folder it replaced is kept beside it, named by its state
    (aside,) = tmp_path.glob(f"{first.path.name}.attempt-*-done")
    assert json.loads((aside / "metrics.json").read_text())["disks"] == first.metrics["disks"]


def test_a_template_override_gives_a_new_folder(tmp_path):
    mine = tmp_path / "templates"
    shutil.copytree(package_templates(), mine)
    deck = mine / "specimen.lammps.j2"
    deck.write_text(deck.read_text() + "\n# a user's own line\n")
    overrides = [f"{k}={v!r}" if not isinstance(v, str) else f'{k}="{v}"' for k, v in TINY.items()]
    default, own = resolve("specimen", overrides), resolve("specimen", overrides, mine)
    assert own.name != default.name  # the folder's hash covers the rendered deck
    assert "# a user's own line" in own.prepared.decks["in.lammps"]
    assert "# a user's own line" not in default.prepared.decks["in.lammps"]


@pytest.mark.engine
def test_the_progress_bar_reads_the_run_and_its_steps_from_a_real_log(tmp_path):
    from dempipe import engine

    (tmp_path / "in.lammps").write_text(
        "units lj\nregion b block 0 5 0 5 -0.5 0.5\ncreate_box 1 b\ncreate_atoms 1 random 10 1 NULL\n"
        "mass 1 1.0\nthermo 100\nrun 300\nrun 500\n")
    engine.run_deck(tmp_path, "in.lammps", [], ranks=1)
    follower = engine.LogFollower(tmp_path / "log.lammps")
    bar = engine._Bar(follower, "test")
    bar.update()
    task = bar.bar.tasks[0]
    # the second `run`, its 500 steps all done
    assert follower.runs_seen == 2 and task.description == "test: run 2"
    assert task.total == 500 and task.completed == 500


@pytest.mark.engine
def test_a_run_whose_decks_ended_but_whose_analysis_refused_it_is_given_again_not_run_again(tmp_path, cache_dir):
    """A verdict (issue 17 item 2: a resumed sweep recomputes nothing): the deck ran to its end and
    the analysis refused what it wrote, here a specimen whose statistics file says it holds no
    disks (a template override rewrites it after the real one). The same run again raises the same
    error from the folder without running the deck; --force runs it again."""
    from dempipe.errors import SimulationError

    mine = tmp_path / "templates"
    mine.mkdir()
    original = (package_templates() / "specimen.lammps.j2").read_text()
    (mine / "specimen.lammps.j2").write_text(
        original + '\nprint """{"disks": 0, "bonds_installed": 0}""" file specimen_stats.json screen no\n')
    with pytest.raises(SimulationError, match="specimen has 0 disks") as first:
        dempipe.run("specimen", runs_dir=tmp_path / "runs", cache_dir=cache_dir, templates=mine, **TINY)
    folder = first.value.run_dir
    status = json.loads((folder / "status.json").read_text())
    assert status["state"] == "failed" and status["verdict"] is True
    log_time = (folder / "log.lammps").stat().st_mtime_ns
    with pytest.raises(SimulationError) as again:
        dempipe.run("specimen", runs_dir=tmp_path / "runs", cache_dir=cache_dir, templates=mine, **TINY)
    assert str(again.value) == str(first.value) and again.value.run_dir == folder
    # a sweep's progress counts it as reused, not as a run of its recorded wall time (its ETA's rate)
    assert again.value.reused and not first.value.reused
    assert (folder / "log.lammps").stat().st_mtime_ns == log_time and not list(folder.parent.glob("*.attempt-*"))
    # a folder failed before verdicts were recorded (no `verdict` in its status): today's analysis of
    # its files gives the verdict, again without running the deck, and records it
    (folder / "status.json").write_text(json.dumps({k: v for k, v in status.items() if k not in ("verdict", "analysis")}))
    with pytest.raises(SimulationError) as legacy:
        dempipe.run("specimen", runs_dir=tmp_path / "runs", cache_dir=cache_dir, templates=mine, **TINY)
    assert str(legacy.value) == str(first.value) and (folder / "log.lammps").stat().st_mtime_ns == log_time
    assert legacy.value.reused
    assert json.loads((folder / "status.json").read_text())["verdict"] is True
    with pytest.raises(SimulationError, match="specimen has 0 disks"):
        dempipe.run("specimen", runs_dir=tmp_path / "runs", cache_dir=cache_dir, templates=mine, force=True, **TINY)
    assert len(list(folder.parent.glob(f"{folder.name}.attempt-*-failed"))) == 1


@pytest.mark.engine
def test_a_run_stopped_after_its_decks_ended_is_no_verdict(tmp_path, monkeypatch):
    """A SIGTERM or Ctrl-C that lands after the decks ended (in the analysis) is an interruption,
    not the analysis's verdict: the folder records none, and the same run again runs the deck (seen
    on a clean CI: a Parsl sweep stopped by SIGTERM resumed with that point failed 'interrupted')."""
    from dempipe.errors import Interrupted
    from dempipe.scenes.specimen import SpecimenScene

    def stopped(*args, **kwargs):
        raise Interrupted("interrupted by SIGTERM")

    cache_dir = tmp_path / "cache"  # its own: a specimen in the shared cache is loaded, its deck not run
    monkeypatch.setattr(SpecimenScene, "analyze", stopped)
    with pytest.raises(Interrupted) as first:
        dempipe.run("specimen", runs_dir=tmp_path / "runs", cache_dir=cache_dir, **TINY)
    folder = first.value.run_dir
    status = json.loads((folder / "status.json").read_text())
    assert (folder / "log.lammps").exists() and status["state"] == "failed" and "verdict" not in status
    monkeypatch.undo()
    again = dempipe.run("specimen", runs_dir=tmp_path / "runs", cache_dir=cache_dir, **TINY)
    assert again.path == folder and not again.reused
    assert json.loads((folder / "status.json").read_text())["state"] == "done"
