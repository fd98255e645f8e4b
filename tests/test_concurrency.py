"""Concurrent commands on one runs folder and one specimen cache: the second waits for the
first (a file lock per run folder and per cache entry), then reuses its result; a live run's
folder is never moved away (before the locks, one of two such commands failed every time)."""

import json
from pathlib import Path

import pytest

from tests.conftest import ROCK
from tests.launch import at_once

pytestmark = pytest.mark.engine

# ~60 disks: a generation takes ~2 s, so the commands overlap while LAMMPS runs
TINY = ["rock.width=0.005", "rock.height=0.005", "rock.min_diameter=5e-4", ROCK]


def run_args(runs: Path, cache: Path) -> list[str]:
    args = ["run", "specimen", "--runs-dir", str(runs), "--cache-dir", str(cache)]
    for item in TINY:
        args += ["--set", item]
    return args


@pytest.mark.parametrize("n", [4])  # 4 at once on 2 cores holds every race 2 at once does (2 cost 24 s more)
def test_concurrent_runs_of_one_scenario_all_succeed_in_one_folder_with_one_generation(tmp_path, n):
    for rep in range(5):
        runs, cache = tmp_path / f"runs{rep}", tmp_path / f"cache{rep}"
        results = at_once([run_args(runs, cache)] * n, tmp_path / f"logs{rep}")
        for code, out in results:
            assert code == 0 and "Traceback" not in out, out
        folders = {out.strip().splitlines()[-1] for _, out in results}
        assert len(folders) == 1  # every command names the same folder
        (folder,) = [p for p in runs.iterdir() if not p.name.startswith(".")]
        assert str(folder) in folders  # and no previous attempt was moved aside
        assert json.loads((folder / "status.json").read_text())["state"] == "done"
        assert sum("reusing the finished run" in out for _, out in results) == n - 1
        assert len([p for p in (cache / "specimens").iterdir() if not p.name.startswith(".")]) == 1


def test_one_specimen_needed_from_two_runs_folders_at_once_is_generated_once(tmp_path):
    """Two run folders, one cache entry: the second waits for the entry and loads it."""
    cache = tmp_path / "cache"
    results = at_once([run_args(tmp_path / "a", cache), run_args(tmp_path / "b", cache)], tmp_path / "logs")
    assert [code for code, _ in results] == [0, 0], results
    metrics = [json.loads((Path(out.strip().splitlines()[-1]) / "metrics.json").read_text()) for _, out in results]
    assert sorted(m["from_cache"] for m in metrics) == [False, True]


def test_a_folder_whose_owner_is_alive_is_never_moved(tmp_path):
    """A status `running` whose process lives (a dempipe without the lock, say): refused, untouched."""
    import subprocess
    import sys

    from dempipe.cli import app
    from dempipe.runs import _pid_start, resolve, write_status
    from typer.testing import CliRunner

    runs, cache = tmp_path / "runs", tmp_path / "cache"
    folder = runs / resolve("specimen", TINY).name
    folder.mkdir(parents=True)
    owner = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        write_status(folder, "running")
        status = json.loads((folder / "status.json").read_text())
        (folder / "status.json").write_text(json.dumps(dict(status, pid=owner.pid, pid_start=_pid_start(owner.pid))))
        result = CliRunner().invoke(app, run_args(runs, cache))
        assert result.exit_code == 2 and f"being run by process {owner.pid}" in result.output
        assert [p.name for p in runs.iterdir() if p.is_dir()] == [folder.name]  # not moved aside
        assert json.loads((folder / "status.json").read_text())["pid"] == owner.pid
    finally:
        owner.kill()
        owner.wait()


def test_a_running_status_whose_pid_now_names_another_process_reads_interrupted(tmp_path):
    """A pid is reused (after its process died, or a reboot): the status records when its process
    started, and a live process with that pid but another start time is not the owner."""
    import subprocess
    import sys

    from dempipe.runs import _pid_start, read_status, write_status

    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        write_status(tmp_path, "running")
        status = json.loads((tmp_path / "status.json").read_text())
        start = _pid_start(other.pid)
        assert start is not None  # Linux: /proc is there
        (tmp_path / "status.json").write_text(json.dumps(dict(status, pid=other.pid, pid_start=start)))
        assert read_status(tmp_path)["state"] == "running"
        (tmp_path / "status.json").write_text(json.dumps(dict(status, pid=other.pid, pid_start=start - 1)))
        after = read_status(tmp_path)
        assert after["state"] == "interrupted" and "gone" in after["reason"]
    finally:
        other.kill()
        other.wait()
