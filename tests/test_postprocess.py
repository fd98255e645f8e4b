"""`dempipe analyze`: the metrics again from a run folder's files, its figures, and refusal of a
folder that did not finish; on folders of real runs, including one the bare `lmp` ran."""

import json
import os
import shutil
import subprocess

import pytest
from typer.testing import CliRunner

from dempipe import engine
from dempipe.cli import app
from dempipe.errors import InputError, SimulationError
from dempipe.postprocess import RUN_FACTS, analyze_run
from tests.conftest import LAB_QUICK


def dempipe(*args):
    """The command in-process (tests/test_cli.py runs it as a process): exit_code, stdout, stderr."""
    return CliRunner().invoke(app, [str(a) for a in args])


def clean(res) -> bool:
    """Ended by the command's own exit, not by an exception escaping it."""
    return res.exception is None or isinstance(res.exception, SystemExit)


def assert_same_metrics(new: dict, old: dict) -> None:
    keys = set(old) - set(RUN_FACTS)
    assert keys <= set(new), keys - set(new)
    for k in sorted(keys):
        if isinstance(old[k], float):
            assert new[k] == pytest.approx(old[k], rel=1e-12, nan_ok=True), k
        else:
            assert new[k] == old[k], k


def copy_run(run, tmp_path):
    """The run folder as the run left it: without figures/, which a test before (a report of the
    shared fixture run) may have drawn into it."""
    folder = tmp_path / run.path.name
    shutil.copytree(run.path, folder, ignore=shutil.ignore_patterns("figures"))
    return folder


@pytest.mark.engine
@pytest.mark.parametrize("which", ["cut", "ucs", "ccs", "tension"])
def test_analyze_recomputes_the_metrics_the_run_wrote(which, small_cuts, small_lab, tmp_path):
    run = small_cuts[0] if which == "cut" else small_lab[which]
    folder = copy_run(run, tmp_path)
    (folder / "metrics.json").unlink()
    # the ccs folder's figures are drawn by the report test
    res = dempipe("analyze", str(folder), *(["--no-figures"] if which == "ccs" else []))
    assert res.exit_code == 0, res.stderr
    assert_same_metrics(json.loads((folder / "metrics.json").read_text()), run.metrics)
    if which == "cut":
        figures = sorted(p.name for p in (folder / "figures").glob("*.png"))
        assert figures == ["cutter_path.png", "forces.png", "last_frame.png", "spectra.png"], figures
        assert all((folder / "figures" / f).stat().st_size > 5000 for f in figures)
        assert "4 figure(s)" in res.stdout
    if which in ("ucs", "tension"):
        assert (folder / "figures" / "stress_strain.png").stat().st_size > 5000
    if which == "tension":
        assert run.metrics["grip_top_continuous"] is True


@pytest.mark.engine
def test_a_generated_specimen_is_analysed_and_pictured(small_specimen, tmp_path):
    assert not small_specimen.metrics["from_cache"]  # the session's first request generates it
    folder = copy_run(small_specimen, tmp_path)
    (folder / "metrics.json").unlink()
    result = analyze_run(folder)
    assert_same_metrics(result.metrics, small_specimen.metrics)
    assert [p.name for p in result.figures] == ["specimen.png"] and result.figures[0].stat().st_size > 20000
    # a folder that loaded its specimen from the cache has no statistics of its own: said, not guessed
    (folder / "specimen_stats.json").unlink()
    with pytest.raises(SimulationError, match="loaded its specimen from the cache"):
        analyze_run(folder, force=True)


@pytest.mark.engine
def test_analyze_keeps_what_only_the_run_knew(small_cuts, tmp_path):
    folder = copy_run(small_cuts[0], tmp_path)
    result = analyze_run(folder, figures=False)
    kept = [k for k in RUN_FACTS if k in small_cuts[0].metrics]
    assert kept == ["ranks", "wall_time_s", "specimen_disks"]
    assert {k: result.metrics[k] for k in kept} == {k: small_cuts[0].metrics[k] for k in kept}
    assert not (folder / "figures").exists()


@pytest.mark.engine
def test_a_folder_the_bare_lmp_ran_is_analysed(small_lab, tmp_path):
    """render -> copy the specimen in -> the wheel's own `lmp` -> analyze: the dempipe run's numbers."""
    deck = tmp_path / "deck"
    res = dempipe("render", "ucs", *[a for s in LAB_QUICK for a in ("--set", s)], "--out", str(deck))
    assert res.exit_code == 0, res.stderr
    shutil.copy2(small_lab["ucs"].path / "specimen.restart", deck / "specimen.restart")
    subprocess.run([str(engine.lmp_binary()), "-in", "in.lammps", "-screen", "none"], cwd=deck, check=True,
                   env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert not (deck / "status.json").exists()
    res = dempipe("analyze", str(deck))
    assert res.exit_code == 0, res.stderr
    assert_same_metrics(json.loads((deck / "metrics.json").read_text()), small_lab["ucs"].metrics)
    assert (deck / "figures" / "stress_strain.png").exists()


@pytest.mark.engine
def test_an_unfinished_or_failed_folder_is_refused_unless_forced(small_cuts, tmp_path):
    folder = copy_run(small_cuts[0], tmp_path)
    before = (folder / "metrics.json").read_text()
    # as the bare lmp leaves a deck stopped half-way: no status.json, no end record
    (folder / "status.json").unlink()
    (folder / "cutting_end.json").unlink()
    res = dempipe("analyze", str(folder))
    assert res.exit_code == 2 and "cutting_end.json" in res.stderr and "--force" in res.stderr, res.stderr
    assert clean(res)
    assert (folder / "metrics.json").read_text() == before
    # forced: analysed as far as the files allow; here the end record is missing, so it fails (1)
    res = dempipe("analyze", "--force", str(folder))
    assert res.exit_code == 1 and "cutting_end.json" in res.stderr and clean(res)
    # a LAMMPS error in the log is an unfinished run as well
    other = copy_run(small_cuts[1], tmp_path)
    (other / "status.json").unlink()
    with open(other / "log.lammps", "a") as log:
        log.write("ERROR: Lost atoms: original 272 current 271 (src/thermo.cpp:494)\n")
    with pytest.raises(InputError, match="Lost atoms"):
        analyze_run(other)
    # a dempipe folder whose status says failed
    (other / "status.json").write_text(json.dumps({"state": "failed", "reason": "halted: kinetic energy"}))
    res = dempipe("analyze", str(other))
    assert res.exit_code == 2 and "status failed: halted" in res.stderr
    forced = analyze_run(other, force=True, figures=False)
    assert any("--force" in w and "failed" in w for w in forced.metrics["warnings"])


def test_not_a_run_folder(tmp_path):
    res = dempipe("analyze", str(tmp_path))
    assert res.exit_code == 2 and "scenario.toml" in res.stderr and clean(res)


@pytest.mark.engine
def test_a_reused_folder_analysed_by_other_analysis_code_is_analysed_again(small_lab, cache_dir, tmp_path):
    """A done folder records the digest of the analysis code that wrote its metrics.json; reused
    under other code (2026-12-18: the E/nu fit changed under every stored UCS folder), it is analysed
    again from its files before its metrics are given out, and says so; under the same code it is
    reused as it is (no work, the file untouched)."""
    from dempipe.runs import analysis_digest, execute, read_status
    from dempipe.scenes import RunOptions

    run = small_lab["ucs"]
    assert read_status(run.path)["analysis"] == analysis_digest()
    runs = tmp_path / "runs"
    runs.mkdir()
    folder = runs / run.path.name
    shutil.copytree(run.path, folder, ignore=shutil.ignore_patterns("figures"))
    options = RunOptions(runs_dir=runs, cache_dir=cache_dir)
    # as an older analysis left it: another E, another digest
    stale = dict(run.metrics, young_fit_Pa=1.0)
    (folder / "metrics.json").write_text(json.dumps(stale))
    status = read_status(folder)
    (folder / "status.json").write_text(json.dumps(dict(status, analysis="0" * 16)))
    again = execute("ucs", LAB_QUICK, options)
    assert again.reused and any("analysed again" in m for m in again.messages), again.messages
    assert_same_metrics(again.metrics, run.metrics)
    assert read_status(folder)["analysis"] == analysis_digest() and read_status(folder)["state"] == "done"
    # the same code: reused untouched
    before = (folder / "metrics.json").stat().st_mtime_ns
    third = execute("ucs", LAB_QUICK, options)
    assert third.reused and not any("analysed again" in m for m in third.messages)
    assert (folder / "metrics.json").stat().st_mtime_ns == before


@pytest.mark.engine
def test_a_reused_specimen_loaded_from_the_cache_keeps_its_metrics_under_new_analysis_code(small_specimen, cache_dir,
                                                                                         tmp_path):
    """Its metrics are its cache entry's (the deck that made it wrote them): there is nothing here
    to analyse again, so it takes the digest and is reused, not failed."""
    from dempipe.runs import analysis_digest, execute, read_status
    from dempipe.scenes import RunOptions
    from tests.conftest import SMALL

    options = RunOptions(runs_dir=tmp_path, cache_dir=cache_dir)
    loaded = execute("specimen", SMALL, options)  # the session's small specimen is in the cache
    assert loaded.metrics["from_cache"] and not small_specimen.metrics["from_cache"]
    status = read_status(loaded.path)
    (loaded.path / "status.json").write_text(json.dumps(dict(status, analysis="0" * 16)))
    again = execute("specimen", SMALL, options)
    assert again.reused and again.path == loaded.path and again.metrics == loaded.metrics
    assert read_status(loaded.path)["state"] == "done" and read_status(loaded.path)["analysis"] == analysis_digest()
