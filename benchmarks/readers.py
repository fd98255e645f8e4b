"""Dump readers: dempipe's (text, gzipped text, binary) against pandas and MDAnalysis.

A real LAMMPS run writes the dump: 40,000 disks on a square lattice with random velocities
(granular contacts, 2D), 50 frames of the columns id type x y z vx vy radius fx fy, once per
dump kind (none, text, gzipped text, binary) so the wall time of each run says what writing that
kind costs LAMMPS (its "Output" section of the timing breakdown too). Then each reader reads all
frames, best of REPEATS, one after the other; the wall time and the CPU time of all the reader's
threads are both reported (on a shared machine the second says what a reader costs). Usage:
python benchmarks/readers.py [REPEATS] [--keep DIR]   (default 2; --keep: write the dumps into DIR
                                                       once and read them from there on later calls)
"""

from __future__ import annotations

import argparse
import io
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

from dempipe import engine
from dempipe.io.dump import read_dump
from dempipe.io.log import read_log
from dempipe.study import written_by

COLUMNS = "id type x y z vx vy radius fx fy"
FRAMES, EVERY = 50, 2
DECK = """\
units           si
dimension       2
atom_style      sphere
boundary        p p p
comm_modify     vel yes
lattice         sq 1.0
region          box block 0 200 0 200 -0.5 0.5
create_box      1 box
create_atoms    1 box
set             type 1 diameter 1.0 density 1000
velocity        all create 1e24 4928 dist gaussian
pair_style      granular
pair_coeff      * * hooke 1e5 0.5 tangential linear_nohistory 1.0 0.5
fix             integrate all nve/sphere
fix             plane all enforce2d
timestep        1e-3
thermo          {last}
{dump}
run             {last}
"""


def write_dumps(work: Path) -> dict[str, dict]:
    """One run per dump kind; wall time (s), LAMMPS's Output time (s) and the file of each."""
    out = {}
    for kind, name in (("none", None), ("text", "dump.txt"), ("gz", "dump.txt.gz"), ("binary", "dump.bin")):
        folder = work / kind
        if (folder / "log.lammps").exists() and (name is None or (folder / name).exists()):
            out[kind] = {"wall_s": float("nan"), "output_s": read_log(folder / "log.lammps").runs[-1].breakdown["Output"],
                         "file": folder / name if name else None}
            continue  # kept from an earlier call: its wall time is not known
        folder.mkdir(parents=True, exist_ok=True)
        dump = f"dump            d all custom {EVERY} {name} {COLUMNS}" if name else ""
        (folder / "in.lammps").write_text(DECK.format(dump=dump, last=EVERY * (FRAMES - 1)))
        t0 = time.perf_counter()
        engine.run_deck(folder, "in.lammps", [("pair", "granular")])
        wall = time.perf_counter() - t0
        run = read_log(folder / "log.lammps").runs[-1]
        out[kind] = {"wall_s": wall, "output_s": run.breakdown.get("Output", float("nan")),
                     "file": folder / name if name else None}
    return out


def pandas_per_frame(path: Path) -> int:
    """What a user does with pandas: find each frame's rows, read_csv them (C engine)."""
    import pandas as pd

    data = path.read_bytes()
    frames, pos = 0, 0
    while (start := data.find(b"ITEM: ATOMS", pos)) >= 0:
        names = data[start:data.find(b"\n", start)].split()[2:]
        begin = data.find(b"\n", start) + 1
        end = data.find(b"ITEM:", begin)
        end = len(data) if end < 0 else end
        pd.read_csv(io.BytesIO(data[begin:end]), sep=" ", header=None, names=[n.decode() for n in names])
        frames, pos = frames + 1, end
    return frames


def mdanalysis(path: Path) -> int:
    import MDAnalysis as mda

    u = mda.Universe(str(path), format="LAMMPSDUMP")
    for _ in u.trajectory:
        u.atoms.positions.sum()
    return u.trajectory.n_frames


def best_of(repeats: int, fn, path: Path):
    """Best wall time and best CPU time (all the process's threads: what a reader costs whatever
    else the shared machine runs) of `repeats` reads, and the frame count."""
    walls, cpus, frames = [], [], 0
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        frames = fn(path)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(walls), min(cpus), frames


def machine_note() -> str:
    """The CPU and the load, for the header (written_by): a reader's rate depends on both."""
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f", {platform.machine()}, {model}, Python {platform.python_version()}, load average {load:.1f} at the start"


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("repeats", nargs="?", type=int, default=2)
    parser.add_argument("--keep", type=Path, metavar="DIR")
    args = parser.parse_args(argv)
    keep, repeats = args.keep, args.repeats
    work = keep if keep is not None else Path(tempfile.mkdtemp(prefix="dempipe-readers-"))
    where = machine_note()
    written = write_dumps(work)
    text = written["text"]["file"]
    mb = {k: v["file"].stat().st_size / 1e6 for k, v in written.items() if v["file"]}
    cases = [("dempipe read_dump", "text", lambda p: len(read_dump(p))),
             ("dempipe read_dump", "gz", lambda p: len(read_dump(p))),
             ("dempipe read_dump", "binary", lambda p: len(read_dump(p))),
             ("pandas read_csv per frame", "text", pandas_per_frame)]
    try:
        import MDAnalysis  # noqa: F401

        cases.append(("MDAnalysis LAMMPSDUMP", "text", mdanalysis))
    except ImportError:
        print("MDAnalysis not installed: its row is left out", file=sys.stderr)
    rows = []
    for reader, kind, fn in cases:
        seconds, cpu, frames = best_of(repeats, fn, written[kind]["file"])
        if frames != FRAMES:
            raise SystemExit(f"{reader} read {frames} frames of {written[kind]['file']}, expected {FRAMES}")
        rows.append((reader, kind, mb[kind], seconds, mb[kind] / seconds, mb["text"] / seconds, frames / seconds,
                     mb[kind] / cpu))
    none = written["none"]["wall_s"]
    print(written_by(f"python benchmarks/readers.py {' '.join(argv)}".strip(), where))
    print(f"dump: 40,000 disks x {FRAMES} frames, columns {COLUMNS}; text {mb['text']:.0f} MB, "
          f"gz {mb['gz']:.0f} MB, binary {mb['binary']:.0f} MB")
    print()
    print("| LAMMPS run writing | wall (s) | wall - no dump (s) | LAMMPS Output section (s) |")
    print("|---|---|---|---|")
    for kind in ("none", "text", "gz", "binary"):
        w = written[kind]
        print(f"| {kind} | {w['wall_s']:.2f} | {w['wall_s'] - none:.2f} | {w['output_s']:.2f} |")
    print()
    print(f"| reader | file | file MB | wall, best of {repeats} (s) | MB/s of the file | MB/s of the text | frames/s "
          "| MB of the file per CPU s |")
    print("|---|---|---|---|---|---|---|---|")
    for reader, kind, size, s, rate, text_rate, fps, per_cpu in rows:
        print(f"| {reader} | {kind} | {size:.0f} | {s:.2f} | {rate:.0f} | {text_rate:.0f} | {fps:.0f} | {per_cpu:.0f} |")
    if keep is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:])
