"""Probes of chapter4-doe's corners that gave no measurement (issue 17 item 4): the slow light
cutters that bury themselves and the heavy ones that never settle, each tried again another way
(benchmarks/chapter4-probes/*.toml: a taller rock and cutter face; a 150 mm cut through the moving
window; a lower load):

    dempipe study sweep benchmarks/chapter4-probes/NAME.toml --jobs 2      (each of the three)
    python benchmarks/chapter4_probes.py SWEEP_FOLDER ... > benchmarks/chapter4-probes.md

Per cut: its outcome (chapter4_doe.failure_kind), and where its deck ran to its end and it was not
buried, its whole cut past the entry (seed_studies.whole_cut): the mean depth, the share of samples
the cutter touched rock, the share it spent above the surface, and how far its depth stays
correlated (the cut over the batch means' effective count: a cutter flying in arcs after a chip's
kick keeps its depth correlated over an arc's length)."""
from __future__ import annotations

import argparse
import pathlib
import sys
import tomllib

import pandas as pd

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import chapter4_doe  # noqa: E402
import seed_studies  # noqa: E402
from dempipe.study import written_by


def render(folders: list[pathlib.Path]) -> str:
    lines = [written_by(f"python benchmarks/chapter4_probes.py {' '.join(str(f) for f in folders)}") + ": chapter4-doe's corners tried again (the script's docstring).", ""]
    for folder in folders:
        study = tomllib.loads((folder / "study.toml").read_text())
        x_hi = seed_studies.cut_end(study)
        runs = pd.read_csv(folder / "runs.csv")
        lines += [f"## {study.get('summary', folder.name)}", "",
                  f"`cutting-demo` with set = {study.get('set', [])}; whole cut x = {1e3 * seed_studies.ENTRY:g} to "
                  f"{1e3 * x_hi:g} mm.", "",
                  "| vx (m/s) | mass (t/m) | WOB (kN/m) | rock.seed | outcome | mean depth (mm) | touching rock | "
                  "above the surface | depth correlated over (mm) |", "|---|---|---|---|---|---|---|---|---|"]
        for r in runs.itertuples():
            kind = "done" if r.state == "done" else chapter4_doe.failure_kind(r.reason)
            w = None if kind == "buried" else seed_studies.whole_cut(folder, r.run, x_hi)
            cells = ("-",) * 4 if w is None else (f"{1e3 * w['doc_m']:.2f}", f"{w['contact_fraction']:.2f}",
                                                   f"{w['above_fraction']:.2f}", f"{1e3 * w['doc_correlation_m']:.1f}")
            lines.append(f"| {r.vx_m_per_s:g} | {r.mass_kg_per_m / 1e3:g} | {r.wob_N_per_m / 1e3:g} | {r.seed} | "
                         f"{kind} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", type=pathlib.Path, metavar="STUDY_FOLDER")
    sys.stdout.write(render(parser.parse_args().folders))
