"""`dempipe study sweep`: a study file's design run into one folder (tables, response surfaces,
figures, report); bad study files refused before anything runs; failures isolated; a sweep
killed half-way resumed to the same table; the Parsl executor giving the local executor's table.

The real runs are tiny specimens (5 mm x 5 mm, 0.6 mm disks, ~60 disks of the test rock: ~3 s
each here), four points of two 2-level factors that change the specimen's deck."""

import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest

from dempipe import sweep
from dempipe.errors import InputError, Interrupted
from dempipe.runs import read_status
from dempipe.scenes import RunOptions
from tests import launch
from tests.conftest import TEST_ROCK

EXAMPLES = Path(__file__).parent.parent / "examples"
TINY = f'''summary = "tiny specimens: porosity against the size ratio and the packing stress"
scenario = "specimen"
set = ["rock.width=0.005", "rock.height=0.005", "rock.min_diameter=6e-4", 'material="{TEST_ROCK}"']

[factors.diameter_ratio]
field = "rock.diameter_ratio"
levels = [1.5, 1.66]

[factors.stress_fraction]
field = "packing.isotropic_stress_fraction"
levels = [0.005, 0.01]

[[surfaces]]
formula = "porosity_2d ~ diameter_ratio + stress_fraction"
'''
# what differs between two sweeps of the same runs: the time each took
MEASURED = ["wall_time_s"]


def study_file(tmp_path: Path, text: str = TINY, name: str = "tiny") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def same_table(a: pd.DataFrame, b: pd.DataFrame) -> None:
    failed = a[a["state"] != "done"]
    assert failed.empty, failed[["run", "reason"]].to_string()
    pd.testing.assert_frame_equal(a.drop(columns=MEASURED), b.drop(columns=MEASURED), check_exact=True)


@pytest.mark.parametrize("change,key", [
    (("rock.diameter_ratio", "rock.colour"), "factors.diameter_ratio.field"),          # unknown field
    (("rock.diameter_ratio", "rock"), "factors.diameter_ratio.field"),                 # a section, not a field
    (("levels = [1.5, 1.66]", "levels = [1.5, 0.5]"), "factors.diameter_ratio.levels[1]"),  # outside its range
    (("levels = [1.5, 1.66]", "levels = []"), "factors.diameter_ratio.levels"),        # no levels
    (("[[surfaces]]", '[design]\nkind = "list"\npoints = []\n\n[[surfaces]]'), "design.points"),  # empty design
    (("[[surfaces]]", '[design]\nkind = "latin-hypercube"\n\n[[surfaces]]'), "design.samples"),
    (("porosity_2d ~", "porosity ~"), "surfaces[0].formula"),                         # no such column
    (("+ stress_fraction\"", "+ stress_fractio\""), "surfaces[0].formula"),
    (('summary =', 'colour = 1\nsummary ='), "colour"),                                # unknown key
    (('summary =', 'replicates = 0\nsummary ='), "replicates"),
    # a factor named as runs.csv's own columns (runs.csv would hold the name twice, read back as seed and
    # seed.1, the replicate's value overwritten by the factor's): named, with what is allowed
    (("[factors.stress_fraction]", "[factors.seed]"), "factors.seed"),
    (("[factors.stress_fraction]", "[factors.replicate]"), "factors.replicate"),
    (("[factors.stress_fraction]", "[factors.state]"), "factors.state"),
])
def test_a_bad_study_file_is_refused_before_anything_runs_naming_its_key(tmp_path, change, key):
    assert change[0] in TINY
    text = TINY.replace(change[0], change[1])
    path = study_file(tmp_path, text)
    with pytest.raises(InputError) as err:
        sweep.run_sweep(str(path), RunOptions(runs_dir=tmp_path / "runs", cache_dir=tmp_path / "cache"))
    assert str(path) in str(err.value) and key in str(err.value), str(err.value)
    assert not (tmp_path / "runs").exists()


def command(args: list, out: Path) -> tuple[int, str]:
    """`dempipe ARGS` as its own process (tests/launch.py: forked from a server that imported
    dempipe once); its exit code and output."""
    proc = launch.start(args, out)
    proc.join(timeout=120)
    return proc.exitcode, out.read_text()


def test_the_command_exits_2_naming_the_key(tmp_path):
    path = study_file(tmp_path, TINY.replace("rock.diameter_ratio", "rock.colour"))
    code, out = command(["study", "sweep", path, "--runs-dir", tmp_path / "runs"], tmp_path / "1.out")
    assert code == 2 and "factors.diameter_ratio.field" in out and "Traceback" not in out, out
    assert not (tmp_path / "runs").exists()


def test_a_parsl_config_that_cannot_start_exits_2_with_parsl_s_message(tmp_path):
    pytest.importorskip("parsl")
    bad = tmp_path / "parsl-bad.py"
    bad.write_text("from parsl.config import Config\nfrom parsl.executors import HighThroughputExecutor\n"
                   "config = Config(executors=[HighThroughputExecutor(label='a'), HighThroughputExecutor(label='a')])\n")
    code, out = command(["study", "sweep", study_file(tmp_path), "--executor", "parsl", "--parsl-config", bad,
                         "--runs-dir", tmp_path / "runs"], tmp_path / "2.out")
    # Parsl's own words for this config
    assert code == 2 and "Executors must have unique labels" in out and "Traceback" not in out, out
    assert not (tmp_path / "runs").exists()
    # a config that loads but whose workers cannot start (a broken environment on the node):
    # Parsl's block error handler gives up on it, with the block's own stderr
    broken = tmp_path / "parsl-broken.py"
    broken.write_text((EXAMPLES / "parsl-local.py").read_text().replace(
        "max_blocks=1)", "max_blocks=1, worker_init='echo no such environment >&2; exit 3')"))
    with pytest.raises(InputError, match="could not start its workers(.|\n)*no such environment"):
        sweep.run_sweep(str(study_file(tmp_path)), RunOptions(runs_dir=tmp_path / "runs", cache_dir=tmp_path / "c"),
                        executor="parsl", parsl_config=broken)
    assert not (tmp_path / "runs").exists()


def test_designs_full_factorial_and_latin_hypercube(tmp_path):
    s = sweep.load(str(study_file(tmp_path)))
    assert s.points == [{"diameter_ratio": 1.5, "stress_fraction": 0.005}, {"diameter_ratio": 1.5, "stress_fraction": 0.01},
                        {"diameter_ratio": 1.66, "stress_fraction": 0.005}, {"diameter_ratio": 1.66, "stress_fraction": 0.01}]
    lhs = TINY.replace("levels = [1.5, 1.66]", "range = [1.3, 1.8]").replace(
        "[[surfaces]]", '[design]\nkind = "latin-hypercube"\nsamples = 5\nseed = 3\n\n[[surfaces]]')
    a = sweep.load(str(study_file(tmp_path, lhs, "lhs"))).points
    assert a == sweep.load(str(study_file(tmp_path, lhs, "lhs"))).points  # seeded: the same design again
    # one point per stratum of each factor: the Latin hypercube's property
    assert sorted(int((p["diameter_ratio"] - 1.3) / 0.5 * 5) for p in a) == [0, 1, 2, 3, 4]
    assert sorted(p["stress_fraction"] for p in a).count(0.005) in (2, 3)  # levels drawn by stratum


@pytest.mark.engine  # renders decks of a plugin rock (the demo's medium): the plugin is compiled
def test_the_built_in_chapter4_design_is_table_4_1_s():
    s = sweep.load("chapter4-doe")
    assert len(s.points) == 27 and s.scene == "cutting"
    assert {p["vx_m_per_s"] for p in s.points} == {0.5, 1.0, 1.5}
    # Table 4-1's order: the speed varies slowest, the load fastest
    assert [p["wob_N_per_m"] for p in s.points[:3]] == [48000.0, 60000.0, 72000.0]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The four points, uninterrupted, on the local executor, two at a time."""
    root = tmp_path_factory.mktemp("sweep-ref")
    path = study_file(root)
    res = sweep.run_sweep(str(path), RunOptions(runs_dir=root / "runs", cache_dir=root / "cache"), jobs=2)
    return path, res


@pytest.mark.engine
def test_a_sweep_writes_its_table_surfaces_figures_and_report(reference):
    path, res = reference
    folder = res.path
    assert folder.name.startswith("sweep-tiny-")
    table = pd.read_csv(folder / "sweep.csv")
    assert list(table["state"]) == ["done"] * 4 and list(table["point"]) == [1, 2, 3, 4]
    for name in table["run"]:  # each point an ordinary run folder
        assert json.loads((folder / name / "status.json").read_text())["state"] == "done"
    import polars as pl

    parquet = pl.read_parquet(folder / "sweep.parquet")
    assert parquet.columns == list(table.columns) and parquet["porosity_2d"].to_list() == list(table["porosity_2d"])
    assert (table["porosity_2d"] > 0).all() and (table["wall_time_s"] > 0).all()
    fits = json.loads((folder / "surfaces.json").read_text())
    coef = fits[0]["coefficients"]
    assert set(coef) == {"Intercept", "diameter_ratio", "stress_fraction"}
    assert all(c["ci_low"] <= c["estimate"] <= c["ci_high"] for c in coef.values())
    # the fit reproduces the table's own least squares (numpy, independent of statsmodels)
    import numpy as np

    X = np.column_stack([np.ones(4), table["diameter_ratio"], table["stress_fraction"]])
    beta = np.linalg.lstsq(X, table["porosity_2d"], rcond=None)[0]
    assert coef["diameter_ratio"]["estimate"] == pytest.approx(beta[1], rel=1e-9)  # float round-off only
    for fig in ("surface-1-predicted.png", "surface-1-contour.png"):
        assert (folder / "figures" / fig).stat().st_size > 10_000
    page = (folder / "report.html").read_text()
    assert "porosity_2d ~ diameter_ratio + stress_fraction" in page and "data:image/png;base64" in page
    from dempipe.report import write_report

    assert write_report([folder]) == folder / "report.html"  # `dempipe report SWEEP_FOLDER` shows it
    # every response the study file may name before the runs (sweep.RESPONSES) is a column after them
    assert set(sweep.RESPONSES["specimen"]) <= set(table.columns)
    assert json.loads((folder / "status.json").read_text())["state"] == "done"
    # again: everything reused, the same table
    again = sweep.run_sweep(str(path), RunOptions(runs_dir=folder.parent, cache_dir=folder.parent.parent / "cache"))
    assert again.path == folder and sum("reusing" in m for m in again.messages) == 4
    same_table(pd.read_csv(folder / "sweep.csv"), table)


@pytest.mark.engine
def test_a_study_adopts_the_finished_runs_another_study_folder_holds(tmp_path, reference):
    """A run folder is named by its content: a study sharing runs with another study folder under
    the same --runs-dir copies them in and reuses them (babatunde-rocks and maurer-fj-study share
    their low-power cuts); a run another folder holds unfinished is not taken."""
    path, ref = reference
    runs_dir = ref.path.parent
    text = TINY.replace("levels = [0.005, 0.01]", "levels = [0.005]").split("[[surfaces]]")[0]
    lines = []
    res = sweep.run_sweep(str(study_file(tmp_path, text, "other")), RunOptions(runs_dir=runs_dir,
                          cache_dir=runs_dir.parent / "cache"), echo=lambda t, nl=True: lines.append(t))
    assert res.path != ref.path and res.path.parent == runs_dir
    assert any("2 finished run(s) copied from other study folders" in t for t in lines), lines
    assert sum("reusing" in m for m in res.messages) == 2  # nothing ran
    mine, theirs = pd.read_csv(res.path / "sweep.csv"), pd.read_csv(ref.path / "sweep.csv").set_index("run")
    assert list(mine["porosity_2d"]) == list(theirs.loc[mine["run"], "porosity_2d"])
    # elsewhere, a sibling holding the run unfinished (interrupted: its decks did not end) gives nothing;
    # one holding it done gives it
    name, fresh = mine["run"][0], tmp_path / "fresh"
    task = [t.resolved for t in sweep.load(str(study_file(tmp_path, text, "third"))).tasks if t.resolved.name == name]
    for sibling, copy_done in (("sweep-stopped-0", False), ("sweep-finished-0", True)):
        (fresh / sibling).mkdir(parents=True)
        (fresh / sibling / "study.json").write_text(json.dumps({"study": "sweep"}))
        if copy_done:
            shutil.copytree(ref.path / name, fresh / sibling / name, symlinks=True)
        else:
            (fresh / sibling / name).mkdir()
            (fresh / sibling / name / "status.json").write_text(json.dumps({"state": "failed", "reason": "interrupted"}))
        (fresh / "mine").mkdir(exist_ok=True)
        if copy_done:  # while another command holds the run (running it again: --force) it is not taken
            from filelock import FileLock

            from dempipe.locks import lock_path

            held = FileLock(lock_path(fresh / sibling / name), is_singleton=False)
            with held:
                assert sweep.adopt_finished_runs(fresh / "mine", fresh, task) == []
        got = sweep.adopt_finished_runs(fresh / "mine", fresh, task)
        assert got == ([name] if copy_done else []), sibling
    assert read_status(fresh / "mine" / name)["state"] == "done"
    assert not list((fresh / "mine").glob(".adopting-*"))  # moved in whole


@pytest.mark.engine
def test_a_failed_point_is_a_row_with_its_reason_and_the_sweep_goes_on(tmp_path):
    # a template override that LAMMPS refuses at one level only: that point fails, the other runs
    from dempipe.render import package_templates

    mine = tmp_path / "templates"
    mine.mkdir()
    original = (package_templates() / "specimen.lammps.j2").read_text()
    (mine / "specimen.lammps.j2").write_text("{% if rock.diameter_ratio > 1.6 %}no_such_command\n{% endif %}" + original)
    text = TINY.replace('"rock.min_diameter=6e-4",', f'"rock.min_diameter=6e-4", \'run.templates="{mine}"\',').replace(
        "levels = [0.005, 0.01]", "levels = [0.005]").split("[[surfaces]]")[0]
    res = sweep.run_sweep(str(study_file(tmp_path, text)), RunOptions(runs_dir=tmp_path / "runs",
                                                                      cache_dir=tmp_path / "cache"))
    table = pd.read_csv(res.path / "sweep.csv")
    assert list(table["state"]) == ["done", "failed"]
    assert "no_such_command" in table["reason"][1] and pd.isna(table["porosity_2d"][1])
    assert table["porosity_2d"][0] > 0


def _children(study_dir: Path) -> list[str]:
    """Processes still running a deck of this study (the LAMMPS worker names its run folder)."""
    out = subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if "dempipe.worker" in line and str(study_dir) in line]


@pytest.mark.engine
def test_a_sweep_killed_half_way_resumes_to_the_uninterrupted_table(tmp_path, reference):
    path, ref = reference
    runs_dir = tmp_path / "runs"
    args = ["study", "sweep", str(path), "--runs-dir", runs_dir, "--cache-dir", tmp_path / "cache", "--jobs", "2"]
    proc = launch.start(args, tmp_path / "first.out")
    folder = runs_dir / ref.path.name  # the same design: the same folder name
    names = list(pd.read_csv(ref.path / "sweep.csv")["run"])
    deadline = time.time() + 120
    while time.time() < deadline:  # two points done, the other two running: half-way
        states = [json.loads((folder / n / "status.json").read_text()).get("state")
                  if (folder / n / "status.json").exists() else None for n in names]
        if sorted(map(str, states)) == ["done", "done", "running", "running"]:
            break
        time.sleep(0.05)
    else:
        pytest.fail(f"the sweep did not get half-way: {states}; {(tmp_path / 'first.out').read_text()}")
    done = [n for n, st in zip(names, states) if st == "done"]
    done_before = {n: (folder / n / "status.json").read_text() for n in done}
    os.kill(proc.pid, signal.SIGTERM)
    proc.join(timeout=60)
    out = (tmp_path / "first.out").read_text()
    assert proc.exitcode == 1 and "SIGTERM" in out, out
    # not a terminal: a line per point, with what is done, failed and running
    assert out.count("point ") >= 2 and "2 done, 0 failed" in out, out
    assert _children(folder) == []  # nothing orphaned: the running decks and their workers stopped
    # a run seen running may finish in the instant between the poll and the signal (seen in CI, on
    # a loaded machine): that is a real finish (read_status: done with its metrics), reused below;
    # every other run stopped is failed as interrupted, so never reused
    late = [n for n in set(names) - set(done) if read_status(folder / n)["state"] == "done"]
    stopped = set(names) - set(done) - set(late)
    assert stopped, "both running runs finished before the signal reached them: nothing was interrupted"
    for n in stopped:
        st = json.loads((folder / n / "status.json").read_text())
        assert st["state"] == "failed" and "interrupted" in st["reason"], st
    status = json.loads((folder / "status.json").read_text())
    assert status["state"] == "failed" and "resumes" in status["reason"]
    # the same command again: nothing done is recomputed, the table is the uninterrupted one
    again = sweep.run_sweep(str(path), RunOptions(runs_dir=runs_dir, cache_dir=tmp_path / "cache"))
    assert again.path == folder
    assert {n: (folder / n / "status.json").read_text() for n in done} == done_before
    assert sum("reusing" in m for m in again.messages) == len(done) + len(late)
    same_table(pd.read_csv(folder / "sweep.csv"), pd.read_csv(ref.path / "sweep.csv"))
    assert json.loads((folder / "status.json").read_text())["state"] == "done"


@pytest.mark.engine
def test_the_parsl_executor_gives_the_local_executor_s_table(tmp_path, reference):
    pytest.importorskip("parsl")
    path, ref = reference
    res = sweep.run_sweep(str(path), RunOptions(runs_dir=tmp_path / "runs", cache_dir=tmp_path / "cache"),
                          executor="parsl", parsl_config=EXAMPLES / "parsl-local.py")
    assert res.path.name == ref.path.name and (res.path / "parsl").is_dir()  # Parsl's logs with the study
    same_table(pd.read_csv(res.path / "sweep.csv"), pd.read_csv(ref.path / "sweep.csv"))
    assert _children(res.path) == []


def test_more_mpi_ranks_than_cores_is_refused_unless_oversubscribed(tmp_path):
    cores = os.cpu_count() or 1
    with pytest.raises(InputError, match="cores"):
        sweep.run_sweep(str(study_file(tmp_path)), RunOptions(runs_dir=tmp_path / "runs", ranks=2), jobs=cores)
    assert not (tmp_path / "runs").exists()


@pytest.mark.engine
def test_replicates_per_point_are_seeded_and_pooled_as_replicates_are(tmp_path):
    # one point, two replicates: rock.seed 1 and 2 (replicates.replicate_seeds), pooled by Student t
    import numpy as np
    from scipy import stats

    text = TINY.replace("levels = [1.5, 1.66]", "levels = [1.5]").replace("levels = [0.005, 0.01]", "levels = [0.005]")
    text = text.replace("summary =", "replicates = 2\nsummary =").split("[[surfaces]]")[0]
    res = sweep.run_sweep(str(study_file(tmp_path, text)), RunOptions(runs_dir=tmp_path / "runs",
                                                                      cache_dir=tmp_path / "cache"), jobs=2)
    per_run = pd.read_csv(res.path / "runs.csv")
    assert list(per_run["seed"]) == [1, 2] and list(per_run["state"]) == ["done", "done"]
    point = pd.read_csv(res.path / "sweep.csv").iloc[0]
    p = per_run["porosity_2d"].to_numpy()
    assert p[0] != p[1] and point["replicates_done"] == 2 and len(point["run"].split()) == 2
    assert point["porosity_2d"] == pytest.approx(p.mean(), rel=1e-12)  # float round-off only
    assert point["porosity_2d_ci95"] == pytest.approx(stats.t.ppf(0.975, 1) * p.std(ddof=1) / np.sqrt(2), rel=1e-12)


def test_a_replicated_design_is_fitted_to_every_run_that_finished():
    """With replicates the surfaces stand on the runs (pure error in the residual; a point with a
    run failed weighs less), with one run a point on the points: the fit equals numpy's least
    squares on those rows (independent of statsmodels)."""
    import types

    import numpy as np

    surface = types.SimpleNamespace(name="s", formula="y ~ a", contour=["a", "b"])
    spec = types.SimpleNamespace(replicates=2, surfaces=[surface], factors={"a": None, "b": None})
    runs = pd.DataFrame({"a": [1.0, 1.0, 2.0, 2.0, 3.0, 3.0], "b": 0.0, "state": ["done"] * 5 + ["failed"],
                         "y": [3.1, 2.8, 5.2, 4.9, 7.3, np.nan]})
    points = pd.DataFrame({"a": [1.0, 2.0, 3.0], "b": 0.0, "state": ["done", "done", "partial"],
                           "y": [2.95, 5.05, 7.3]})
    rows = sweep.fitted_rows(types.SimpleNamespace(spec=spec), points, runs)
    assert len(rows) == 5
    fit = sweep.fit_surfaces(types.SimpleNamespace(spec=spec), rows)[0]
    X = np.column_stack([np.ones(5), rows["a"]])
    beta = np.linalg.lstsq(X, rows["y"], rcond=None)[0]
    assert fit["rows_are"] == "runs" and fit["n_points"] == 5
    assert fit["coefficients"]["a"]["estimate"] == pytest.approx(beta[1], rel=1e-9)  # round-off only
    spec.replicates = 1
    assert len(sweep.fitted_rows(types.SimpleNamespace(spec=spec), points, runs)) == 3  # the points, partial in


def _parsl_processes(study_dir: Path) -> list[str]:
    """Parsl's worker pools and interchange of this study (their logs are in its parsl/ folder)."""
    out = subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if "process_worker_pool" in line and str(study_dir) in line]


@pytest.mark.engine
def test_a_parsl_sweep_stopped_by_sigterm_leaves_nothing_running_and_resumes_on_the_local_executor(
        tmp_path, reference):
    pytest.importorskip("parsl")
    path, ref = reference
    runs_dir = tmp_path / "runs"
    args = ["study", "sweep", str(path), "--runs-dir", runs_dir, "--cache-dir", tmp_path / "cache",
            "--executor", "parsl", "--parsl-config", EXAMPLES / "parsl-local.py"]
    proc = launch.start(args, tmp_path / "parsl.out")
    folder = runs_dir / ref.path.name
    names = list(pd.read_csv(ref.path / "sweep.csv")["run"])
    deadline = time.time() + 120
    while time.time() < deadline:  # a point done and one running on a Parsl worker
        states = [json.loads((folder / n / "status.json").read_text()).get("state")
                  if (folder / n / "status.json").exists() else None for n in names]
        if "done" in states and "running" in states:
            break
        time.sleep(0.05)
    else:
        pytest.fail(f"the Parsl sweep did not get going: {states}; {(tmp_path / 'parsl.out').read_text()}")
    os.kill(proc.pid, signal.SIGTERM)
    proc.join(timeout=60)
    assert proc.exitcode == 1 and "SIGTERM" in (tmp_path / "parsl.out").read_text()
    time.sleep(1)  # Parsl's cancel signals the worker pool's process group; give the kernel a moment
    assert _children(folder) == [] and _parsl_processes(folder) == []
    # every run the stop caught is marked failed by its worker, none left `running` under a pid
    # that another process may be given later (which would read as a live owner)
    states = [json.loads((folder / n / "status.json").read_text())["state"] for n in names
              if (folder / n / "status.json").exists()]
    assert "running" not in states, states
    done = [n for n in names if (folder / n / "status.json").exists()
            and json.loads((folder / n / "status.json").read_text()).get("state") == "done"]
    again = sweep.run_sweep(str(path), RunOptions(runs_dir=runs_dir, cache_dir=tmp_path / "cache"), jobs=2)
    assert 1 <= len(done) < 4 and sum("reusing" in m for m in again.messages) == len(done)
    same_table(pd.read_csv(folder / "sweep.csv"), pd.read_csv(ref.path / "sweep.csv"))


def test_the_progress_line_counts_a_point_with_some_replicates_failed_as_partial():
    """A point of 3 replicates, 2 done: 'partial (2 of 3 replicates done ...)', not 'failed' (the
    sweep's point table says partial too)."""
    from types import SimpleNamespace

    fake = SimpleNamespace(name="x", points=[{"a": 1.0}, {"a": 2.0}],
                           tasks=[SimpleNamespace(point=p) for p in (0, 0, 0, 1)])
    lines = []
    progress = sweep.Progress(fake, "running", lines.append, tty=False)
    for task, state in zip(fake.tasks, ("done", "failed", "done", "done")):
        progress.started(task)
        progress.finished(task, {"state": state, "run": "r", "wall_time_s": 1.0, "reason": "no window"})
    assert lines[0].startswith("point 1/2 (a = 1): partial (2 of 3 replicates done; the last: done)")
    assert "; 0 done, 1 partial, 0 failed, 0 running of 2" in lines[0]
    assert "1 done, 1 partial, 0 failed" in lines[1] and progress.points_ended == 2
