"""Replicates: one scenario on N specimens that differ only in ``rock.seed``, pooled (issue 14).

One cut is one sample of a chaotic process; its own confidence intervals say how well its window
pins its own time averages, not how much another specimen of the same rock would differ. N
replicates give the between-specimen scatter: the pooled mean of each metric over the replicates
that finished, with a Student t 95 % interval on N - 1 degrees of freedom
(`dempipe.analysis.steady.student_ci`).

``dempipe run SCENARIO --replicates N [--jobs J]`` writes ``<runs>/replicates-<scene>-<hash>/``:

* the N child run folders (ordinary run folders: cached and reused like any run);
* ``replicates.csv``: one row per replicate (seed, state, reason, run folder, wall time, every
  numeric metric and its within-run CI);
* ``summary.json`` / ``summary.md``: per metric the pooled mean, its 95 % half-width, and how many
  replicates it stands on (a failed replicate is a row with its reason, never dropped silently);
* ``study.json`` and ``status.json`` like any study.

J replicates run at a time (threads, each waiting on its own LAMMPS worker); J x ranks may not
exceed the machine's cores unless asked (``oversubscribe``).
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, replace
from pathlib import Path

from . import engine, runs
from .errors import InputError, Interrupted, SimulationError
from .scenes import RunOptions
from .study import open_study, rocks_line, written_by

# a cap that no study of one scenario here needs (the measurement grade is ~5-10): more
# is a sweep's job (issue 17), and a typo such as 1000 would queue days of runs
MAX_REPLICATES = 64
SUMMARY = "summary.json"
BOOKKEEPING = frozenset({"ranks", "wall_time_s", "generation_wall_time_s", "from_cache", "steps",
                         "specimen_disks", "n_samples", "ci_batches"})


@dataclass
class ReplicateResult:
    path: Path
    rows: list
    summary: dict
    messages: list


def check_counts(n: int, jobs: int, ranks: int, oversubscribe: bool = False) -> None:
    """Refuse counts that make no sense before anything is resolved or run."""
    if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= MAX_REPLICATES:
        raise InputError(f"--replicates {n}: allowed: an integer from 1 to {MAX_REPLICATES}")
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise InputError(f"--jobs {jobs}: allowed: an integer of at least 1")
    cores = os.cpu_count() or 1
    if jobs * ranks > cores and not oversubscribe:
        raise InputError(f"--jobs {jobs} x --np {ranks} = {jobs * ranks} MPI ranks on {cores} cores; allowed: at "
                         f"most {cores} (--oversubscribe to run more)")


def replicate_seeds(overrides, seed0: int, n: int) -> list[tuple[int, list]]:
    """The n replicates of a run: (seed, its overrides), on rock.seed = seed0, seed0 + 1, ...
    (any rock.seed in `overrides` replaced). The one seeding rule of replicates and sweeps."""
    others = [o for o in overrides if o.split("=", 1)[0].strip() != "rock.seed"]
    return [(seed0 + i, others + [f"rock.seed={seed0 + i}"]) for i in range(n)]


def run_replicates(ref: str, overrides=(), n: int = 3, jobs: int = 1, options: RunOptions = RunOptions(),
                   oversubscribe: bool = False) -> ReplicateResult:
    """Run `ref` on seeds base..base+n-1 (base: the scenario's rock.seed), J at a time; pool them."""
    check_counts(n, jobs, options.ranks, oversubscribe)
    overrides = [o for o in overrides]
    base = runs.resolve(ref, overrides, options.templates)
    if not hasattr(base.scenario, "rock"):
        raise InputError(f"{ref}: the {base.scene.name} scene has no rock.seed to replicate over")
    others = [o for o in overrides if o.split("=", 1)[0].strip() != "rock.seed"]
    seeded = replicate_seeds(others, int(base.scenario.rock.seed), n)
    seeds = [s for s, _ in seeded]
    resolved = [runs.resolve(ref, over, options.templates) for _, over in seeded]
    scene = base.scene.name
    folder = open_study(options, f"replicates-{scene}", [r.digest for r in resolved],
                        {"study": "replicates", "scenario": ref, "set": others, "seeds": seeds, "jobs": jobs,
                         "runs": [r.name for r in resolved]})
    t_study = time.time()
    child = replace(options, runs_dir=folder, progress=options.progress and jobs == 1)
    rows: list = [None] * n
    messages: list = []

    def one(i: int) -> dict:
        t0 = time.time()
        row = {"replicate": i + 1, "seed": seeds[i], "run": resolved[i].name}
        try:
            run = runs.execute_resolved(resolved[i], child)
            messages.extend(run.messages)
            status = json.loads((run.path / runs.STATUS).read_text())
            row.update({"state": "done", "wall_time_s": status.get("wall_time_s", time.time() - t0),
                        **_numeric(run.metrics)})
        except Interrupted:
            raise
        except SimulationError as exc:
            row.update({"state": "failed", "reason": str(exc), "wall_time_s": time.time() - t0})
            messages.append(f"replicate {i + 1} (rock.seed = {seeds[i]}): failed: {exc}")
        return row

    try:
        if jobs == 1:
            for i in range(n):
                rows[i] = one(i)
        else:
            engine.run_threads([lambda i=i: one(i) for i in range(n)], jobs, done=rows.__setitem__)
    except (Interrupted, KeyboardInterrupt) as exc:
        runs.write_status(folder, "failed", reason=str(exc) or "interrupted by the user",
                          wall_time_s=time.time() - t_study)
        raise
    summary = pool(rows)
    summary["written"] = written_by(f"dempipe run {ref} --replicates {n} --jobs {jobs} --np {options.ranks}"
                                    + "".join(f" --set {o}" for o in others))
    write_tables(folder, rows, summary)
    done = summary["replicates_done"]
    if done == 0:
        runs.write_status(folder, "failed", reason="no replicate finished", wall_time_s=time.time() - t_study)
        raise SimulationError(f"replicates {folder}: no replicate finished", run_dir=folder)
    runs.write_status(folder, "done", wall_time_s=time.time() - t_study, replicates=n, failed=n - done)
    return ReplicateResult(folder, rows, summary, messages)


def _numeric(metrics: dict) -> dict:
    return {k: float(v) for k, v in metrics.items()
            if k not in BOOKKEEPING and isinstance(v, (int, float)) and not isinstance(v, bool)}


def pool(rows: list) -> dict:
    """Pooled mean and Student t 95 % half-width of every metric over the replicates that finished."""
    from .analysis.steady import student_ci

    done = [r for r in rows if r["state"] == "done"]
    names = sorted({k for r in done for k in r if k not in {"replicate", "seed", "run", "state", "reason",
                                                          "wall_time_s"}
                    and not k.endswith("_ci95") and not k.endswith("_n_eff")})
    metrics = {}
    for name in names:
        values = [r.get(name, math.nan) for r in done]
        iv = student_ci(values)
        metrics[name] = {"mean": iv.value, "ci95": iv.half_width, "n": iv.batches}
    return {"replicates": len(rows), "replicates_done": len(done),
            "failed": [{"replicate": r["replicate"], "seed": r["seed"], "reason": r.get("reason", "")}
                       for r in rows if r["state"] != "done"],
            "metrics": metrics}


def write_tables(folder: Path, rows: list, summary: dict) -> None:
    import pandas as pd

    pd.DataFrame(rows).to_csv(folder / "replicates.csv", index=False)
    (folder / SUMMARY).write_text(json.dumps(_finite(summary), indent=2, sort_keys=True))
    (folder / "summary.md").write_text(markdown(summary, rocks_line([folder / r["run"] for r in rows if r.get("run")])))


def _finite(obj):
    """JSON has no inf/NaN: a single replicate's half-width is written as null."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def markdown(summary: dict, rocks: str = "") -> str:
    """The pooled table; `rocks`, the line naming the rocks the replicates ran on (study.rocks_line)."""
    lines = [f"{summary['written']}. Pooled over {summary['replicates_done']} of "
             f"{summary['replicates']} replicates (Student t, 95 %):", ""] + ([rocks, ""] if rocks else []) + [
        "| metric | mean | ± 95 % | replicates |", "|---|---|---|---|"]
    for name, m in summary["metrics"].items():
        half = m["ci95"]
        lines.append(f"| {name} | {m['mean']:.5g} | "
                     f"{'-' if half is None or not math.isfinite(half) else f'{half:.3g}'} | {m['n']} |")
    for f in summary["failed"]:
        lines.append(f"\nreplicate {f['replicate']} (rock.seed = {f['seed']}) failed: {f['reason']}")
    return "\n".join(lines) + "\n"


def is_replicates_folder(path: Path) -> bool:
    try:
        return json.loads((Path(path) / "study.json").read_text()).get("study") == "replicates"
    except (OSError, ValueError):
        return False

