"""dempipe: scenario files -> LAMMPS decks -> real runs -> drilling and rock-mechanics numbers.

    run = dempipe.run("specimen", **{"rock.min_diameter": 6e-4})
    run.metrics["disks"]
"""

from __future__ import annotations

from pathlib import Path

__version__ = "0.1.0"


def run(scenario: str, *, np: int = 1, runs_dir: str | Path = "runs", force: bool = False,
        templates: str | Path | None = None, cache_dir: str | Path | None = None, **fields):
    """Run a scenario (built-in name or file) and return its `Run` (path, metrics, status).

    Keyword fields are overrides by dotted name: ``run("specimen", **{"rock.seed": 3})``.
    """
    from .runs import execute
    from .scenes import RunOptions

    overrides = [f"{k}={_toml_value(v)}" for k, v in fields.items()]
    opts = RunOptions(ranks=np, runs_dir=Path(runs_dir), force=force,
                      templates=Path(templates) if templates else None,
                      cache_dir=Path(cache_dir) if cache_dir else None)
    return execute(scenario, overrides, opts)


def _toml_value(v) -> str:
    import tomli_w

    return tomli_w.dumps({"v": v}).split("=", 1)[1].strip()
