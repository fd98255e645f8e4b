"""`dempipe report`: self-contained HTML pages of real runs, opened in headless Chromium."""

import re
import shutil
import subprocess

import pytest
from typer.testing import CliRunner
from matplotlib import image

from dempipe.cli import app
from dempipe.report import collect, flatten, varied_fields

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def browser():
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no Chromium binary found (apt-get install -y chromium); the report pages are not opened")


def dempipe(*args):
    """The command in-process (tests/test_cli.py runs it as a process): exit_code, stdout, stderr."""
    return CliRunner().invoke(app, [str(a) for a in args])


def open_in_chromium(page, shot=None):
    """Load the page headless: its DOM after load (the page marks broken images on <body>), the
    console messages it logged, and, when ``shot`` names a file, a screenshot."""
    exe = browser()
    common = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0",
              "--virtual-time-budget=5000", "--window-size=1200,2400"]
    url = page.resolve().as_uri()
    dom = subprocess.run(common + ["--dump-dom", url], capture_output=True, text=True, timeout=120)
    logs = dom.stderr
    if shot is not None:
        logs += subprocess.run(common + [f"--screenshot={shot}", url], capture_output=True, text=True,
                               timeout=120).stderr
    console = [line for line in logs.splitlines() if ":CONSOLE" in line]
    return dom.stdout, console


def assert_self_contained(text):
    # no resource from outside the page: no http(s) or file reference in src/href, no stylesheet link
    assert not re.search(r'(src|href)\s*=\s*"(?!data:)', text)
    assert "<link" not in text


@pytest.mark.engine
def test_one_run_page_loads_in_chromium(small_cuts, tmp_path):
    run = small_cuts[0]
    page = tmp_path / "one.html"
    res = dempipe("report", str(run.path), "--out", str(page))
    assert res.exit_code == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == str(page)
    text = page.read_text()
    assert_self_contained(text)
    assert text.count("data:image/png;base64,") == 4  # path, forces, spectra, last frame
    for key in ("mse_x_Pa", "mean_doc_m", "rop_m_per_h", "cutter.wob"):
        assert key in text
    assert f"{run.metrics['mse_x_Pa']:.5g}" in text
    dom, console = open_in_chromium(page, tmp_path / "one.png")
    assert 'data-images="ok"' in dom, dom[:300]
    assert console == []
    shot = image.imread(tmp_path / "one.png")
    assert shot.shape[:2] == (2400, 1200) and shot[..., :3].std() > 0.05


@pytest.mark.engine
def test_several_runs_give_one_comparison_page(small_cuts, small_lab, tmp_path):
    page = tmp_path / "cmp.html"
    res = dempipe("report", *[str(r.path) for r in small_cuts], "--out", str(page))
    assert res.exit_code == 0, res.stderr
    text = page.read_text()
    assert_self_contained(text)
    reports = [collect(r.path, draw=False) for r in small_cuts]
    assert varied_fields(reports) == ["cutter.wob"]
    assert "ROP against WOB" in text and "ROP against WOB squared" in text and "against cutter.wob" in text
    for r in small_cuts:
        assert r.path.name in text
    dom, console = open_in_chromium(page)
    assert 'data-images="ok"' in dom and console == []
    # runs of different scenes: one table, no comparison figures
    mixed = tmp_path / "mixed.html"
    assert dempipe("report", str(small_cuts[0].path), str(small_lab["ucs"].path), "--out", str(mixed)).exit_code == 0
    assert "none: no numeric field varies among runs of one scene" in mixed.read_text()


@pytest.mark.engine
def test_ccs_page_has_the_mohr_circles_and_every_test(small_lab, tmp_path):
    page = tmp_path / "ccs.html"
    assert dempipe("report", str(small_lab["ccs"].path), "--out", str(page)).exit_code == 0
    text = page.read_text()
    assert "mohr circles" in text and "test 3" in text and "friction_angle_deg" in text
    # one curve per test, all together, and the Mohr circles
    assert text.count("data:image/png;base64,") == 5


@pytest.mark.engine
def test_an_unfinished_folder_is_not_reported(small_cuts, tmp_path):
    folder = tmp_path / small_cuts[0].path.name
    shutil.copytree(small_cuts[0].path, folder)
    (folder / "status.json").write_text('{"state": "failed", "reason": "interrupted by the user"}')
    res = dempipe("report", str(folder))
    assert res.exit_code == 2 and "interrupted by the user" in res.stderr and res.exception.__class__ is SystemExit
    assert not (folder / "report.html").exists()
    res = dempipe("report", "--force", str(folder))
    assert res.exit_code == 0 and "interrupted by the user" in (folder / "report.html").read_text()


def test_out_must_be_a_file(tmp_path):
    res = dempipe("report", str(tmp_path), "--out", str(tmp_path))
    assert res.exit_code == 2 and "--out" in res.stderr and "is a folder" in res.stderr


def test_flatten_names_fields_as_set_does():
    assert flatten({"a": 1, "b": {"c": 2, "d": {"e": 3}}}) == {"a": 1, "b.c": 2, "b.d.e": 3}


def test_runs_varying_wob_speed_and_mass_get_the_response_surface(tmp_path):
    """Seed Figures 4.3 and 4.4b on a table of cuts: here the seed's own 27 runs (Table 4-1) as
    run reports, so the fit can be checked against analysis.regression on the same numbers."""
    import pandas as pd

    from dempipe.analysis.regression import fit_response_surface
    from dempipe.report import RunReport, comparison_figures
    from tests.test_plots import TABLE_4_1

    if not TABLE_4_1.exists():
        pytest.skip(f"reference table not found at {TABLE_4_1}")
    table = pd.read_csv(TABLE_4_1)
    reports = [RunReport(tmp_path / f"cut{k}", "cutting", "done",
                         {"cutter": {"wob": row.vertical_load_kN * 1e3, "vx": row.vx_m_per_s,
                                     "mass": row.cutter_mass_t * 1e3}},
                         {"name": "medium", "targets": {"ucs": 48.9e6}},
                         {"mse_x_Pa": row.mse_MPa * 1e6}, [])
               for k, row in enumerate(table.itertuples())]
    figs = comparison_figures(reports, varied_fields(reports), tmp_path)
    captions = [c for _, c in figs]
    surface = [c for c in captions if c.startswith("MSE_x fitted as")]
    expected = fit_response_surface(table.rename(columns={"vertical_load_kN": "wob", "vx_m_per_s": "vx",
                                                          "cutter_mass_t": "mass"}),
                                    "mse_MPa ~ wob + vx + mass + mass:vx")
    assert surface == [f"MSE_x fitted as mse_x_MPa ~ wob_kN_per_m + vx_m_per_s + mass_t_per_m + "
                       f"mass_t_per_m:vx_m_per_s (R^2 = {expected.r_squared:.3f}, 27 runs)"]
    assert (tmp_path / "mse_surface.png").stat().st_size > 5000 and (tmp_path / "mse_predicted.png").exists()
