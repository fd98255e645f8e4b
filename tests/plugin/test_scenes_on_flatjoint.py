"""The lab scenes on a flat-joint rock (the shipped `medium-fj` structure on a small specimen): the
installation gap adds bonds between disks that do not touch, the UCS deck records every segment
break through the plugin, and disks thrown out at failure are counted, not lost."""

import tomllib

import pytest
import tomli_w

from dempipe.components.material import builtin_materials, load_material
from dempipe.postprocess import analyze_run
from dempipe.runs import execute, resolve
from dempipe.scenes import RunOptions

pytestmark = pytest.mark.engine

SMALL_LAB = ["material=medium-fj", "rock.width=0.005", "rock.height=0.01", "loading.platen_speed=0.1",
             "loading.sample_strain=1e-5"]


def test_ucs_deck_declares_the_bond_style_again_with_a_record():
    deck = resolve("ucs", SMALL_LAB).prepared.decks["in.lammps"]
    lines = deck.splitlines()
    restart = lines.index("read_restart    specimen.restart")
    style = [i for i, line in enumerate(lines) if line.startswith("bond_style      dem/flatjoint")]
    assert len(style) == 1 and style[0] > restart
    assert lines[style[0]].endswith("segments 4 lambda fixed record plugin_breaks.txt")
    assert lines[style[0] + 1].startswith("bond_coeff      1 ")
    assert "fix             integrate all nve/sphere disc" in lines


def test_installation_gap_raises_the_bond_coordination(tmp_path, cache_dir):
    opts = RunOptions(runs_dir=tmp_path, cache_dir=cache_dir)
    gap = load_material("medium-fj").bond.installation_gap_ratio
    assert gap > 0
    data = tomllib.loads(builtin_materials()["medium-fj"].read_text())
    data["name"], data["bond"]["installation_gap_ratio"] = "medium-fj-touching", 0.0
    (tmp_path / "touching.toml").write_text(tomli_w.dumps(data))
    with_gap = execute("specimen", SMALL_LAB[:3], opts).metrics
    touching = execute("specimen", [f'material="{tmp_path / "touching.toml"}"', *SMALL_LAB[1:3]], opts).metrics
    assert with_gap["bonds_installed"] > 1.08 * touching["bonds_installed"]


def test_ucs_counts_segment_cracks_from_the_plugin_record(tmp_path, cache_dir):
    run = execute("ucs", SMALL_LAB, RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
    m = run.metrics
    assert m["break_modes"] == "flat-joint segments"
    # compression fails these specimens by tensile segment cracks; joints stay until moved apart
    assert m["cracks_tensile"] > 100 and m["cracks_tensile"] > 10 * m["cracks_shear"]
    # bonds lost are the joints deleted, and those of any disk thrown out of the box
    assert m["bonds_broken_unrecorded"] >= 0
    if m["disks_escaped"] == 0:
        assert m["bonds_broken_unrecorded"] == 0
    assert (run.path / "plugin_breaks.txt").exists()
    assert m["post_peak_strain"] > 0
    # `dempipe analyze` draws the cracks where they formed (the seed's Figs 6.11-6.12)
    figures = [p.name for p in analyze_run(run.path).figures]
    assert "cracks.png" in figures and "stress_strain.png" in figures


def flat_joint_cut(tmp_path, cache_dir, *extra):
    """The scenes' small test cut on medium-fj (later overrides win over the test rock's)."""
    from tests.scenes.test_cutting import cut

    return cut(tmp_path, cache_dir, "material=medium-fj", *extra).metrics


def test_cutting_runs_on_a_flat_joint_rock_in_depth_mode(tmp_path, cache_dir):
    m = flat_joint_cut(tmp_path, cache_dir, "cutter.control=depth", "cutter.depth=4e-4")
    assert m["mean_doc_m"] == pytest.approx(4e-4, rel=0.05)  # measured from the rough surface
    assert m["bonds_lost"] > 50 and m["removed_area_m2"] > 0
    assert m["mse_x_Pa"] > 0 and m["mean_fx_N_per_m"] < 0  # the rock resists the cutter's advance


def test_cutting_a_flat_joint_rock_in_force_mode_goes_deeper_under_a_higher_wob(tmp_path, cache_dir):
    # entering from the side at 1 mm (the demo's way in): from the top, 40 kN/m on this rock
    # (UCS 50 MPa, three times the test rock's) rides above the surface; docs/flat-joint.md.
    # Read from the series: at 40 kN/m the small cut finds no steady window (MSER-5), so the run
    # has no steady-state metrics; what the deck did is still there. One small cut's depth is one
    # draw of a chaotic process: measured on medium-fj (2026-12-18, this test's cut, one seed), the
    # tail depth at 50, 60, 80, 90, 100, 110 kN/m was 0.28, 1.77, 1.12, 0.58, -1.16, 0.36 mm, not
    # monotone between neighbours; so the test steps the WOB by 3 and holds only the sign, with an
    # 8 mm cutter face (at 4 mm the 120 kN/m cut buries the face: 3.93 mm deep). Nor is the removed
    # area: on the medium-fj of 2026-12-18 03:17 the 40 kN/m cut removed 38.6 mm^2, the 120 kN/m one
    # 36.7 (tail depths 1.83 and 2.08 mm); what the WOB sets is the vertical force the rock carries
    # (Newton, in force mode): tail means 37 and 188 kN/m there.
    import json

    from dempipe.io.fix_print import read_fix_print
    from tests.scenes.test_cutting import cut_folder, tail_mean

    depth, carried = [], []
    for w in (4e4, 1.2e5):
        folder = cut_folder(tmp_path / f"w{w:g}", cache_dir, "material=medium-fj", f"cutter.wob={w}",
                            "cutter.start_depth=1e-3", "cutter.length=8e-3")
        s = read_fix_print(folder / "cutting_series.txt")
        surface = json.loads((folder / "cutting_start.json").read_text())["surface_y"]
        depth.append(surface - tail_mean(s, "y"))
        carried.append(tail_mean(s, "fy"))
        assert 0 < depth[-1] < 6e-3 and s["bonds_lost"].iloc[-1] > 50
    assert depth[1] > depth[0], depth
    assert carried[1] > carried[0] > 0, carried


def test_lambda_max_is_reduced_at_installation_and_reported(tmp_path, cache_dir):
    """seed Table 3-1, Fig. 3.9: lambda a maximum, reduced per joint so no two facets of a disk
    overlap; the specimen's metrics say by how much (each facet gets at most half the angle to
    its disk's next one: at ~4.7 joints per disk, lambda ~ tan(38 deg) = 0.79 at most)."""
    data = tomllib.loads(builtin_materials()["medium-fj"].read_text())
    data["name"], data["bond"]["radius_multiplier_mode"] = "medium-fj-lambda-max", "maximum"
    (tmp_path / "lmax.toml").write_text(tomli_w.dumps(data))
    run = execute("specimen", [f'material="{tmp_path / "lmax.toml"}"', *SMALL_LAB[1:3]],
                  RunOptions(runs_dir=tmp_path, cache_dir=cache_dir))
    m = run.metrics
    assert 0.4 < m["joint_lambda_mean"] < 0.85
    assert m["joints_lambda_reduced"] > 0.8 * m["bonds_installed"]
    assert "lambda max" in (run.path / "in.lammps").read_text()
