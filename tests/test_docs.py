"""Docs that stay true (issue 20): the site builds with `mkdocs build --strict`, and no page quotes
a generated file's numbers by hand or names a command, option, field or path that does not exist
(dempipe.tools.docs_check). Neither needs LAMMPS."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from dempipe.tools import docs_check

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def checker():
    return docs_check.Checker(ROOT)


def test_docs_and_readme_are_current(checker):
    problems = checker.check()
    assert not problems, "stale items in the docs:\n" + "\n".join(map(str, problems))


def test_the_site_builds_strict(tmp_path):
    # a broken link, a missing include (check_paths) or a bad page fails the build
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet",
                           "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    page = (tmp_path / "site" / "benchmarks" / "index.html").read_text()
    # the generated file's own words reach the page through its include
    pooled = re.search(r"Pooled over \d+ of \d+ replicates", (ROOT / "benchmarks" / "demo-replicates.md").read_text())
    assert pooled and pooled.group(0) in page


def _stamped(text: str) -> bool:
    """A date, a machine and a command (dempipe's own or a benchmark script)."""
    return bool(re.search(r"\d{4}-\d{2}-\d{2}", text) and re.search(r"machine|cores|nproc", text)
                and re.search(r"dempipe (run|study|calibrate)|python benchmarks/", text))


def test_every_generated_benchmark_file_says_when_where_and_how():
    # a number that cannot drift needs its date, machine and command beside it: in the file's
    # opening, or (a file of several measurements, RESULTS.md) in each of its sections
    for path in sorted((ROOT / "benchmarks").glob("*.md")):
        opening, *sections = re.split(r"^## ", path.read_text(), flags=re.M)
        if not _stamped(opening):
            unstamped = [s.splitlines()[0] for s in sections if not _stamped(s)]
            assert sections and not unstamped, f"{path.name}: no date, machine and command: {unstamped}"


# ---- the checker catches what it is meant to --------------------------------------------------

def _page(root: Path, text: str) -> list[str]:
    (root / "docs").mkdir(exist_ok=True)
    (root / "docs" / "page.md").write_text(text)
    return [f"{p.line}: {p.item} ({p.why})" for p in docs_check.Checker(root).check_page(root / "docs" / "page.md")]


@pytest.fixture
def repo(tmp_path):
    """A copy of the parts of the repository the checker reads: benchmarks/, templates/, dempipe/
    as links."""
    for name in ("dempipe", "templates", "tests"):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "benchmarks" / "made.md").write_text(
        "Written by `dempipe run cutting-demo` on 2026-12-17 (vm, 2 cores).\n\n"
        "| metric | mean | ± 95 % |\n|---|---|---|\n| mse_x_Pa | 1.2345e+07 | 3.2e+06 |\n"
        "| mean_doc_m | 0.00421 | 0.0003 |\n")
    return tmp_path


def test_a_hand_copied_table_row_is_caught_stale_or_not(repo):
    copied = _page(repo, "| metric | value |\n|---|---|\n| mse_x_Pa | 1.2345e+07 ± 3.2e+06 |\n")
    assert len(copied) == 1 and "hand-typed copy of benchmarks/made.md line 5" in copied[0]
    stale = _page(repo, "| metric | value |\n|---|---|\n| mean_doc_m | 0.00399 ± 0.0003 |\n")
    assert len(stale) == 1 and "line 6" in stale[0]
    assert _page(repo, '--8<-- "benchmarks/made.md"\n') == []
    # counts that happen to be in a generated row are not a copy of it
    assert _page(repo, "| ranks | seeds |\n|---|---|\n| 1 | 95 |\n") == []
    assert "included file does not exist" in _page(repo, '--8<-- "benchmarks/gone.md"\n')[0]


def test_a_number_beside_a_generated_file_is_caught(repo):
    found = _page(repo, "The demo's MSE_x is in `benchmarks/made.md`:\n12.3 MPa over 4 seeds.\n")
    assert len(found) == 1 and found[0].startswith("1: 12.3, 4")
    assert _page(repo, "The demo's MSE_x is in `benchmarks/made.md`, with its interval.\n") == []


def test_a_missing_command_or_option_is_caught(repo):
    found = _page(repo, "Run `dempipe run cutting-demo --np 2 --fast` or `dempipe study sweeps X`, "
                        "then `--no-such`.\n\n```\n$ dempipe analyze RUN_DIR --figures\n```\n")
    assert any("`--fast`" in f and "not an option of `dempipe run`" in f for f in found), found
    assert any("`dempipe study sweeps`" in f and "no such command" in f for f in found), found
    assert any("`--no-such`" in f for f in found), found
    assert any(f.startswith("4: `--figures`") for f in found), found
    assert len(found) == 4
    assert _page(repo, "`dempipe study convergence cutting-demo --vary rock.min_diameter=6e-4,5e-4`, "
                       "`--max-wall S`, `dempipe report RUN_DIR... [--out FILE]`\n") == []


def test_a_missing_field_is_caught(repo):
    found = _page(repo, "`cutter.wob`, `cutter.weight`, `rock.min_diameter`, `study.settle_*`, "
                        "`study.force_balance_tolerance`, `bond.model`, `bond.colour`, "
                        "`--set rock.diameter=1e-3`, `study.json`\n")
    assert [f.split(" (")[0] for f in found] == ["1: `cutter.weight`", "1: `bond.colour`", "1: `rock.diameter`"]


def test_a_missing_path_or_name_is_caught(repo):
    found = _page(repo, "`dempipe/analysis/steady.py`, `dempipe/analysis/steadier.py`, `_cutter.j2`, "
                        "`_cutters.j2`, `tests/scenes/`, `runs/<scene>-<hash>/`, `templates/_NAME.j2`, "
                        "`dempipe.io.dump.read_dump`, `dempipe.io.dump.read_dumps`, `metrics.json`\n")
    assert [f.split(" (")[0] for f in found] == ["1: `dempipe/analysis/steadier.py`", "1: `_cutters.j2`",
                                                "1: `dempipe.io.dump.read_dumps`"]
    assert _page(repo, "[ok](page.md#top), [web](https://example.org), [gone](nowhere.md)\n") == [
        "1: (nowhere.md) (the link's target does not exist)"]


def test_the_command_line_prints_page_line_and_item(repo, capsys):
    (repo / "docs").mkdir()
    (repo / "docs" / "a.md").write_text("# A\n\nSee `dempipe run X --nope`.\n")
    assert docs_check.main([str(repo)]) == 1
    out = capsys.readouterr().out
    assert "docs/a.md:3: `--nope` (not an option of `dempipe run`)" in out


def test_a_table_on_a_rock_file_of_before_is_caught(repo):
    # check (e): a generated file names each rock it ran on with its micro-parameter digest; a
    # built-in rock whose shipped file now has other micro-parameters makes the file stale
    from dempipe.components.material import ROCKS_AS_RUN, load_material, micro_digest

    now = micro_digest(load_material("medium"))
    (repo / "benchmarks" / "made.md").write_text(
        f"Written by `dempipe run cutting-demo` on 2026-12-24 (vm, 2 cores). {ROCKS_AS_RUN} `medium` `{now}` in 3 "
        f"runs, `0123456789ab` in 2 runs; `my-rock` `ba9876543210` in 1 run.\n")
    found = [str(p) for p in docs_check.Checker(repo).check_rocks()]
    # only the shipped rock's old digest: a rock not shipped (a user's file) cannot be checked
    assert len(found) == 1 and found[0].startswith("benchmarks/made.md:1: `medium` `0123456789ab` (stale: 2 of its runs")
    assert f"now {now}" in found[0]
    (repo / "benchmarks" / "made.md").write_text(f"Written ... {ROCKS_AS_RUN} `medium` `{now}` in 3 runs.\n")
    assert docs_check.Checker(repo).check_rocks() == []
