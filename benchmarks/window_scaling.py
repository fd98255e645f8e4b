"""Strong scaling of a windowed cut across MPI ranks (issue 16 item 7), and what it projects for a
cluster:

    python benchmarks/window_scaling.py [--ranks 1 2] [--max-wall 150] [--work DIR] > benchmarks/window-scaling.md
    python benchmarks/window_scaling.py --ranks 2 --tiles 5 4 [--work DIR] > benchmarks/window-tiles.md

The cut: the seed's chapter 4 scene (`cutting-ch4`: Carthage on the parallel bond at 0.35 mm disks,
30 mm deep, the 15 mm cutter at WOB 125 kN/m, 6.8 MPa on the rock's top) through the moving window,
5 tiles of 15 mm (its `window.ahead` the scene's minimum for the 10 mm absorbing layer and the
15 mm cutter's face). The same deck runs on each rank count, one after the other in this one
command (the machine is shared: only a ratio measured side by side means anything), each stopped
by `--max-wall` after its first chunks of the cut (LAMMPS prints each chunk's `run` timing); the
chunks every rank count completed are compared: the loop time per step, LAMMPS's timing
breakdown (the ranks' average per section) and the atoms a rank owns (Nlocal max / ave: the load
imbalance that `balance` and `fix balance` leave, templates/_window_balance.j2).

The projection (a model, stated so that it can be checked against a cluster's own run):
* t(P) = t_work / P x imbalance + t_comm(P), per step, where t_work is the 1-rank time per step
  less its Comm section and the imbalance the measured Nlocal max / ave at 2 ranks (taken as
  holding at more ranks: `fix balance` cuts slabs to even atom counts);
* the domains are x slabs (LAMMPS picks them for a box this long and flat; the `processors`
  command can force them): a slab exchanges ghosts with one neighbour at 2 ranks and with two
  inside a longer row, so t_comm(P) = 2 x t_comm(2) for P >= 3, where t_comm(2) is the 2-rank
  Comm section plus the rise of Other over 1 rank (Other holds the wait at the next exchange);
* a slab must stay wider than the ghost cutoff for one exchange a side: P <= window length / the
  ghost cutoff (`comm_modify cutoff` in the deck), past which LAMMPS needs multi-hop ghosts and
  the model does not hold;
* ranks on one node (shared-memory MPI), as here: across nodes each exchange adds the network's
  latency, a few us a message against the ~100 us a step below, not counted.
The whole `cutting-ch4` cut (250 mm at 1 m/s) is its rendered steps x t(P).
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile
from dempipe.study import written_by

SCENARIO = "cutting-ch4"
TILE = 0.015  # m
TILES = 5


def window(tiles: int = TILES) -> list[str]:
    return [f"rock.width={TILE}", "window.enabled=true", f"window.tiles={tiles}", "window.cut_length=0.03",
            # the front's absorbing layer (10 mm) + the 15 mm cutter's face height + one max diameter
            "window.ahead=0.025",
            # the window keeps no right side to press (docs/moving-window.md), and its study region
            # ends 5 mm before the window's end
            "bottom_hole.right_side=false", "study.margin=0.005"]


WINDOW = window()
PROJECT = (1, 2, 4, 8, 16, 32)
SECTIONS = ("Pair", "Bond", "Neigh", "Comm", "Modify", "Output", "Other")


def measure(work: pathlib.Path, ranks: int, max_wall: float, cache: pathlib.Path, tiles: int = TILES) -> list:
    from dempipe.errors import SimulationError
    from dempipe.io.log import read_log
    from dempipe.runs import execute
    from dempipe.scenes import RunOptions

    try:
        where = work / (f"np{ranks}" if tiles == TILES else f"tiles{tiles}-np{ranks}")
        folder = execute(SCENARIO, window(tiles), RunOptions(ranks=ranks, runs_dir=where, cache_dir=cache,
                                                             max_wall_s=max_wall)).path
    except SimulationError as exc:  # stopped at --max-wall, as meant: its completed chunks are read
        if exc.run_dir is None:
            raise
        folder = exc.run_dir
    return [r for r in read_log(folder / "log.lammps").runs if r.complete and r.steps > 0]


def totals(runs: list) -> dict:
    steps = sum(r.steps for r in runs)
    out = {"steps": steps, "loop_s": sum(r.loop_time_s for r in runs),
           "atoms": sum(r.atoms * r.steps for r in runs) / steps,
           "imbalance": sum(r.nlocal[1] / r.nlocal[0] * r.steps for r in runs) / steps}
    for s in SECTIONS:
        out[s] = sum(r.breakdown.get(s, 0.0) for r in runs)
    return out


def compared(runs: dict, what: str) -> tuple[int, dict]:
    """The chunks every measured deck completed (the first k of each) and their totals."""
    k = min(len(r) for r in runs.values())
    if k == 0:
        sys.exit(f"{what} completed no chunk within --max-wall: give it longer")
    return k, {key: totals(r[:k]) for key, r in runs.items()}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--max-wall", type=float, default=150.0)
    ap.add_argument("--work", type=pathlib.Path, default=None)
    ap.add_argument("--tiles", type=int, nargs="+", default=None,
                    help="window sizes to compare side by side at the first --ranks (what fewer disks buy)")
    args = ap.parse_args()
    if args.tiles:
        return compare_tiles(args)
    work = args.work or pathlib.Path(tempfile.mkdtemp(prefix="dempipe-wscale-"))
    cache = work / "cache"

    from dempipe.render import deck_steps
    from dempipe.runs import resolve, run_inputs
    from dempipe.scenes import RunOptions

    res = resolve(SCENARIO, WINDOW)
    run_inputs(res, RunOptions(ranks=max(args.ranks), runs_dir=work / "inputs", cache_dir=cache))  # the tile first
    ctx = res.prepared.extra["context"]
    cutoff = float(ctx["comm_cutoff"])
    window_m = TILES * TILE
    whole = max(deck_steps(d)[0] for d in resolve(SCENARIO).prepared.decks.values())

    k, t = compared({p: measure(work, p, args.max_wall, cache) for p in args.ranks}, "a rank count")
    one = t[args.ranks[0]]

    lines = ["| ranks | chunks | steps | disks (mean) | loop (s) | per step (ms) | speed-up | efficiency "
             "| atoms a rank, max / ave | " + " | ".join(f"{s} %" for s in SECTIONS) + " |",
             "|---" * (9 + len(SECTIONS)) + "|"]
    for p in args.ranks:
        r = t[p]
        speed = one["loop_s"] / r["loop_s"]
        lines.append(f"| {p} | {k} | {r['steps']:,} | {r['atoms']:,.0f} | {r['loop_s']:.1f} "
                     f"| {1e3 * r['loop_s'] / r['steps']:.3f} | {speed:.2f} | {speed / p * args.ranks[0]:.2f} "
                     f"| {r['imbalance']:.3f} | " + " | ".join(f"{100 * r[s] / r['loop_s']:.1f}" for s in SECTIONS) + " |")

    model = ""
    if 1 in t and 2 in t:
        a, b = t[1], t[2]
        work_s = (a["loop_s"] - a["Comm"]) / a["steps"]  # per step, 1 rank, no exchange
        comm2 = (b["Comm"] + max(b["Other"] - a["Other"], 0.0)) / b["steps"]
        imb = b["imbalance"]
        most = int(window_m / cutoff)
        rows = ["| ranks | disks a rank | per step (ms) | speed-up | efficiency | comm share | whole cut (250 mm, "
                f"{whole:,} steps) |", "|---|---|---|---|---|---|---|"]
        hours_at = {}
        for p in PROJECT:
            if p > most:
                break
            tp = work_s if p == 1 else work_s / p * imb + comm2 * (1 if p == 2 else 2)
            hours_at[p] = whole * tp / 3600
            comm_share = 0.0 if p == 1 else comm2 * (1 if p == 2 else 2) / tp
            hours = whole * tp / 3600
            rows.append(f"| {p} | {a['atoms'] / p:,.0f} | {1e3 * tp:.3f} | {work_s / tp:.2f} | {work_s / tp / p:.2f} "
                        f"| {100 * comm_share:.0f} % | {hours:.1f} h |")
        model = (f"\nProjected (the model of the script's docstring: 1-rank work {1e3 * work_s:.3f} ms a step, "
                 f"2-rank exchange {1e3 * comm2:.3f} ms a step, imbalance {imb:.3f}; slabs of the {1e3 * window_m:.0f} mm "
                 f"window wider than the {1e3 * cutoff:.2f} mm ghost cutoff up to {most} ranks):\n\n" + "\n".join(rows) + "\n")
        # issue 16 item 5: the chapter 4 cut in 3 hours, on this machine's 2 ranks or how many
        enough = [p for p, h in hours_at.items() if h <= 3.0]
        measured_h = whole * b["loop_s"] / b["steps"] / 3600
        model += (f"\nThe whole chapter 4 cut at the 2-rank rate measured above: {measured_h:.1f} h on this machine"
                  + (f"; 3 hours by the model at {enough[0]} ranks" if enough else
                     f"; 3 hours is out of the model's reach up to {max(hours_at)} ranks") + ".\n")

    command = " ".join(["python benchmarks/window_scaling.py"] + sys.argv[1:])
    sys.stdout.write(
        written_by(command, "; the rank counts one after the other") + f": `{SCENARIO}` "
        f"through the moving window ({TILES} tiles of {1e3 * TILE:.0f} mm x {1e3 * res.scenario.rock.height:.0f} mm), "
        f"the first {k} chunks of its cut on each rank count (each stopped at --max-wall {args.max_wall:g} s). "
        f"Sections: LAMMPS's timing breakdown, the ranks' average, as a share of the loop time.\n\n"
        + "\n".join(lines) + "\n" + model)


def compare_tiles(args) -> None:
    """The window's size against its cost: the same cut with each --tiles, one after the other at
    the first --ranks, the chunks all completed compared (the disks a step integrates, the time a
    step, the whole chapter 4 cut at that rate). Whether the fewer tiles measure the same cut is not
    this benchmark's question (the window's equivalence: benchmarks/window_equivalence.py)."""
    from dempipe.render import deck_steps
    from dempipe.runs import resolve, run_inputs
    from dempipe.scenes import RunOptions

    work = args.work or pathlib.Path(tempfile.mkdtemp(prefix="dempipe-wscale-"))
    cache, ranks = work / "cache", args.ranks[0]
    for n in args.tiles:  # every window is valid before anything runs (the scene's validation)
        resolve(SCENARIO, window(n))
    run_inputs(resolve(SCENARIO, window(args.tiles[0])), RunOptions(ranks=ranks, runs_dir=work / "inputs", cache_dir=cache))
    whole = max(deck_steps(d)[0] for d in resolve(SCENARIO).prepared.decks.values())
    k, t = compared({n: measure(work, ranks, args.max_wall, cache, n) for n in args.tiles}, "a window")
    first = t[args.tiles[0]]
    lines = ["| tiles | window (mm) | disks (mean) | per step (ms) | against the first | whole cut "
             f"({whole:,} steps) |", "|---|---|---|---|---|---|"]
    for n in args.tiles:
        r = t[n]
        step = r["loop_s"] / r["steps"]
        lines.append(f"| {n} | {1e3 * n * TILE:.0f} | {r['atoms']:,.0f} | {1e3 * step:.3f} | "
                     f"{step / (first['loop_s'] / first['steps']):.2f} | {whole * step / 3600:.1f} h |")
    command = " ".join(["python benchmarks/window_scaling.py"] + sys.argv[1:])
    sys.stdout.write(
        written_by(command, "; the windows one after the other") + f": `{SCENARIO}` "
        f"through the moving window of tiles of {1e3 * TILE:.0f} mm on {ranks} rank(s), the first {k} chunks of "
        f"its cut each (each stopped at --max-wall {args.max_wall:g} s).\n\n" + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
