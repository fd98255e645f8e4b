"""dempipe's own LAMMPS plugin: the `dem/parallel` and `dem/flatjoint` bond styles (and their
state fix) and the `dem/surface/pressure` fix (the bottom-hole pressure along the surface's
normal), built on first use (`python -m dempipe.plugin build` builds it now, `path` says where).

The C++17 sources ship in `dempipe/plugin/src/`. They are compiled once against the headers of
the pinned LAMMPS wheel (`site-packages/lammps/include/lammps`) and the mpich wheel's
`include/`, into the cache (`$DEMPIPE_CACHE` or `~/.cache/dempipe`, under `plugin/<key>/`),
keyed by a hash of the sources, the LAMMPS version and the compiler command; later calls reuse
it. A deck loads it with `plugin load <path>` only when the material's bond model or the scene's
bottom-hole pressure needs it.

A machine without a C++ compiler gets `PluginUnavailable` (an InputError: nothing started)
when such a model is asked for; the native LAMMPS bond models need no plugin.
"""

from __future__ import annotations

import datetime
import hashlib
import os
import re
import shutil
import subprocess
import sys
import time
from importlib import metadata, resources
from pathlib import Path
from typing import Optional

from ..errors import InputError

PLUGIN_NAME = "dempipe_plugin.so"
# -fno-math-errno: sqrt needs no errno check (the bond loops never read errno), so it vectorises
CXXFLAGS = ("-std=c++17", "-O2", "-fno-math-errno", "-fPIC", "-shared", "-DLAMMPS_SMALLBIG")

# A path that goes into a deck: LAMMPS would read '$' as a variable, '#' as a comment, a quote or
# a space as a word break, so only these characters are allowed.
SAFE_PATH = re.compile(r"^/[A-Za-z0-9_./+\-]+$")


class PluginUnavailable(InputError):
    """The plugin cannot be built here (no compiler, no headers, or the compiler failed)."""


def _source_files() -> list[tuple[str, bytes]]:
    root = resources.files("dempipe.plugin") / "src"
    files = [(p.name, p.read_bytes()) for p in root.iterdir() if p.name.endswith((".cpp", ".h"))]
    return sorted(files)


def lammps_version_string() -> str:
    """LAMMPS_VERSION of the installed wheel ('22 Jul 2025'), which a plugin must carry.

    The wheel's version is date.update (2025.7.22.4.0 = 22 Jul 2025, update 4); LAMMPS writes
    the day without a leading zero."""
    try:
        version = metadata.version("lammps")
    except metadata.PackageNotFoundError:
        raise PluginUnavailable("the lammps wheel is not installed (`pip install .` installs it)") from None
    year, month, day = (int(p) for p in version.split(".")[:3])
    date = datetime.date(year, month, day)
    return f"{date.day} {date.strftime('%b')} {date.year}"


def include_dirs() -> list[Path]:
    """The LAMMPS wheel's headers and the mpich wheel's (mpi.h)."""
    import importlib.util

    spec = importlib.util.find_spec("lammps")
    if spec is None or spec.origin is None:
        raise PluginUnavailable("the lammps wheel is not installed (`pip install .` installs it)")
    lammps_inc = Path(spec.origin).parent / "include" / "lammps"
    mpi_h = None
    try:
        for f in metadata.files("mpich") or []:
            if f.name == "mpi.h":
                mpi_h = Path(f.locate()).resolve()
    except metadata.PackageNotFoundError:
        pass
    if not (lammps_inc / "bond.h").exists():
        raise PluginUnavailable(f"the LAMMPS headers were not found in {lammps_inc}")
    if mpi_h is None or not mpi_h.exists():
        raise PluginUnavailable("the mpich wheel's mpi.h was not found (`pip install .` installs mpich)")
    return [lammps_inc, mpi_h.parent]


def compiler() -> str:
    """The C++ compiler: $CXX, else g++, else c++."""
    for cand in (os.environ.get("CXX"), "g++", "c++"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    raise PluginUnavailable(
        "no C++ compiler found ($CXX, g++, c++): the `parallel` and `flatjoint` bond models run in "
        "dempipe's LAMMPS plugin, which is compiled on first use. Install one (Debian/Ubuntu: apt-get install g++) "
        "or choose a native bond model (bond.model = 'rotational' or 'spring')"
    )


def cache_root() -> Path:
    env = os.environ.get("DEMPIPE_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "dempipe"


def _command(cxx: str, sources: list[Path], out: Path) -> list[str]:
    incs = [f"-I{d}" for d in include_dirs()]
    return [cxx, *CXXFLAGS, f'-DDEMPIPE_LAMMPS_VERSION="{lammps_version_string()}"', *incs,
            *map(str, sources), "-o", str(out)]


def build_key(cxx: str) -> str:
    """Hash of the sources, the LAMMPS version and the compiler command."""
    h = hashlib.sha256()
    for name, data in _source_files():
        h.update(name.encode() + b"\0" + data + b"\0")
    h.update(lammps_version_string().encode())
    h.update(" ".join([cxx, *CXXFLAGS]).encode())
    return h.hexdigest()[:16]


def plugin_path(build: bool = True, root: Optional[Path] = None, quiet: bool = False) -> Path:
    """The path of the built plugin (built now if it is not in the cache and `build`).

    Raises PluginUnavailable when it cannot be built, or when the path is not one a deck can
    carry (characters outside SAFE_PATH: move the cache with $DEMPIPE_CACHE). The deck's header
    (`_header.j2`) asks for it through `dempipe.render.plugin_for` when the material needs it."""
    cxx = compiler()
    root = Path(root) if root is not None else cache_root()
    folder = (root / "plugin" / build_key(cxx)).absolute()
    path = folder / PLUGIN_NAME
    if not SAFE_PATH.match(str(path)):
        raise PluginUnavailable(
            f"plugin path {str(path)!r} has characters a LAMMPS deck cannot carry (allowed: letters, "
            "digits, _ . / + -): set DEMPIPE_CACHE to a plain absolute folder"
        )
    if path.exists() or not build:
        return path
    _build(cxx, folder, path, quiet)
    return path


def _build(cxx: str, folder: Path, path: Path, quiet: bool) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    src_dir = folder / "src"
    src_dir.mkdir(exist_ok=True)
    sources = []
    for name, data in _source_files():
        (src_dir / name).write_bytes(data)
        if name.endswith(".cpp"):
            sources.append(src_dir / name)
    tmp = folder / f".{PLUGIN_NAME}.{os.getpid()}.tmp"
    cmd = _command(cxx, sources, tmp)
    if not quiet:
        print(f"dempipe: building the LAMMPS plugin (dem/parallel, dem/flatjoint, dem/surface/pressure) into {folder} ...", file=sys.stderr, flush=True)
    t0 = time.time()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        tmp.unlink(missing_ok=True)
        (folder / "build.log").write_text(" ".join(cmd) + "\n" + proc.stdout + proc.stderr)
        raise PluginUnavailable(
            f"building the LAMMPS plugin failed ({cxx}, exit {proc.returncode}); log: {folder / 'build.log'}\n"
            + "\n".join(proc.stderr.strip().splitlines()[-10:])
        )
    (folder / "build.log").write_text(" ".join(cmd) + "\n" + proc.stdout + proc.stderr)
    os.replace(tmp, path)  # atomic: a concurrent build or reader never sees half a file
    if not quiet:
        print(f"dempipe: plugin built in {time.time() - t0:.1f} s: {path}", file=sys.stderr, flush=True)


def build(root: Optional[Path] = None, force: bool = False, quiet: bool = False) -> Path:
    """Build the plugin (again, with `force`) and return its path."""
    path = plugin_path(build=False, root=root)
    if force and path.exists():
        path.unlink()
    return plugin_path(build=True, root=root, quiet=quiet)
