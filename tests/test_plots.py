"""Every figure of dempipe.plots drawn from real data: small real runs (session fixtures in
tests/conftest.py) and the seed's Table 4-1; each must write a PNG that is not blank."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib import image

from dempipe import plots
from dempipe.analysis import lab, mohr, spectra
from dempipe.analysis.regression import EQ_4_2, fit_response_surface
from dempipe.io.dump import read_dump
from dempipe.io.fix_print import read_fix_print

TABLE_4_1 = Path(__file__).resolve().parents[2] / "shared" / "reference" / "table_4_1_cutting_doe.csv"


def assert_png(path: Path, min_pixels=200) -> None:
    """A real PNG of some size with something drawn on it (not one flat colour)."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    img = image.imread(path)
    assert img.shape[0] > min_pixels and img.shape[1] > min_pixels, img.shape
    assert img[..., :3].std() > 0.02, f"{path} looks blank"


def cut_series(run):
    return read_fix_print(run.path / "cutting_series.txt")


@pytest.mark.engine
def test_cutting_figures(small_cuts, tmp_path):
    run = small_cuts[0]
    s, m = cut_series(run), run.metrics
    study = (m["x_start_m"], m["x_end_m"])
    assert_png(plots.cutter_path(s["x"], s["y"], m["surface_y_m"], tmp_path / "path.png", study=study,
                                 rock_width=0.025))
    assert_png(plots.forces(s["time"], s["fx"], s["fy"], tmp_path / "forces.png"))
    region = s[(s["x"] >= study[0]) & (s["x"] <= study[1])]
    curves = {}
    for col in ("vy", "fy", "fx", "y"):
        spec = spectra.amplitude_spectrum(region["time"], region[col], resample=True)
        curves[f"{col} (SI)"] = (spec.frequency_Hz, spec.amplitude)
    assert_png(plots.spectra(curves, tmp_path / "spectra.png"))
    _, last = read_dump(run.path / "dump.cutting.bin")[-1]
    assert_png(plots.particles(last["x"], last["y"], last["radius"], tmp_path / "frame.png", types=last["type"],
                               highlight_type=int(last["type"].max()), path=(s["x"], s["y"])))


@pytest.mark.engine
def test_ucs_stress_strain_with_both_fits(small_lab, tmp_path):
    s = read_fix_print(small_lab["ucs"].path / "ucs_series.txt")
    eps, sig, lat = (s[c].to_numpy() for c in ("axial_strain", "axial_stress", "lateral_strain"))
    half, fit = lab.moduli_at_half_peak(eps, sig, lat), lab.moduli_average(eps, sig, lat)
    # the fits drawn are the ones the run reported
    assert fit.E_Pa == pytest.approx(small_lab["ucs"].metrics["young_fit_Pa"])
    assert half.E_Pa == pytest.approx(small_lab["ucs"].metrics["young_half_peak_Pa"])
    assert_png(plots.stress_strain(eps, sig, tmp_path / "ss.png", lateral_strain=lat, half_peak=half, fit=fit))


@pytest.mark.engine
def test_ccs_curves_and_mohr_circles(small_lab, tmp_path):
    run = small_lab["ccs"]
    m = run.metrics
    curves = [(f"p{k + 1}", s["axial_strain"], s["axial_stress"])
              for k, s in enumerate(read_fix_print(run.path / f"ccs_p{k + 1}_series.txt") for k in range(3))]
    assert_png(plots.stress_strain_family(curves, tmp_path / "family.png"))
    s3, s1 = m["confining_pressures_Pa"], m["peak_axial_stresses_Pa"]
    tangents = mohr.tangent_lines(s3, s1)
    assert [phi for phi, _ in tangents] == pytest.approx(
        [np.nan if a is None else a for a in m["tangent_friction_angles_deg"]], nan_ok=True)
    assert_png(plots.mohr_circles(s3, s1, tmp_path / "mohr.png", fit=mohr.mohr_coulomb_fit(s3, s1), tangents=tangents))


def test_response_surface_of_table_4_1(tmp_path):
    """Seed Figures 4.3 and 4.4b from the seed's own 27 runs and the Eq. 4.2 fit."""
    if not TABLE_4_1.exists():
        pytest.skip(f"reference table not found at {TABLE_4_1} (shared/reference beside the repo)")
    table = pd.read_csv(TABLE_4_1)
    fit = fit_response_surface(table, EQ_4_2)
    assert_png(plots.predicted_vs_actual(fit.actual, fit.fitted, tmp_path / "pva.png", r2=fit.r_squared))
    assert_png(plots.response_surface_contour(
        fit.predict, "vx_m_per_s", (0.5, 1.5), "cutter_mass_t", (2, 20), tmp_path / "contour.png",
        fixed={"vertical_load_kN": 125.0}, points=table[table["vertical_load_kN"] == 125],
        x_label="horizontal speed $V_x$ (m/s)", y_label="cutter mass (t per m)"))


@pytest.mark.engine
def test_rop_and_comparison_figures(small_cuts, tmp_path):
    wob = [r.scenario["cutter"]["wob"] for r in small_cuts]
    rop = [r.metrics["rop_m_per_s"] for r in small_cuts]
    ucs = [48.9e6] * len(small_cuts)  # the medium concrete's target UCS (Table 6-1)
    assert len(set(wob)) == 2 and all(v > 0 for v in rop)
    assert_png(plots.rop_vs_wob(wob, rop, tmp_path / "rop_wob.png", groups=["medium"] * 2))
    assert_png(plots.rop_vs_wob(wob, rop, tmp_path / "rop_wob2.png", squared=True,
                                curve=(wob, [rop[0] * (w / wob[0]) ** 2 for w in wob], "ROP ~ WOB$^2$")))
    assert_png(plots.rop_vs_ucs(ucs, rop, tmp_path / "rop_ucs.png", groups=[f"{w:g}" for w in wob]))
    docs = [r.metrics["mean_doc_m"] * 1e3 for r in small_cuts]
    assert_png(plots.metric_vs_field(wob, {"mean DOC (mm)": docs, "ROP (m/s)": rop}, tmp_path / "cmp.png",
                                     field_label="cutter.wob (N/m)"))


def test_mismatched_arrays_are_refused(tmp_path):
    with pytest.raises(ValueError, match="equal length"):
        plots.forces([0, 1, 2], [0, 1], [0, 1, 2], tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()
