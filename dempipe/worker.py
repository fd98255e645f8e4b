"""The child process that runs one deck with the LAMMPS Python module, on one MPI rank each.

Usage (by dempipe.engine only): python -m dempipe.worker RUN_DIR
Reads engine_job.json; rank 0 writes engine_done.json or engine_error.json.
"""

import json
import os
import sys
import time
from pathlib import Path


def main(run_dir: str) -> int:
    from dempipe.engine import DONE_FILE, ERROR_FILE, missing_styles, open_lammps

    os.chdir(run_dir)
    job = json.loads(Path("engine_job.json").read_text())
    t0 = time.time()
    lmp = None
    rank = 0
    try:
        lmp = open_lammps(log=job["log"])
        rank = lmp.extract_setting("world_rank")
        missing = missing_styles(lmp, [tuple(s) for s in job["styles"]])
        if missing:
            raise RuntimeError(
                "this LAMMPS lacks what the scene needs: " + ", ".join(missing)
                + f" (LAMMPS {lmp.version()}, packages: {', '.join(lmp.installed_packages)})"
            )
        lmp.file(job["deck"])
        record = {
            "ranks": lmp.extract_setting("world_size"),
            "wall_s": time.time() - t0,
            "steps": lmp.extract_global("ntimestep"),
            "atoms": lmp.get_natoms(),
            "lammps_version": lmp.version(),
        }
        if rank == 0:
            Path(DONE_FILE).write_text(json.dumps(record))
        return 0
    except Exception as exc:  # LAMMPS errors arrive as plain Exceptions from the module
        if rank == 0:
            Path(ERROR_FILE).write_text(json.dumps({"message": str(exc).strip()}))
        return 1
    finally:
        if lmp is not None:
            lmp.close()
            try:
                lmp.finalize()
            except Exception:
                pass


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
