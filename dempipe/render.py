"""The Jinja environment that turns a scene's context into a LAMMPS deck.

StrictUndefined: a missing variable is an error naming it, never an empty string. A user
template folder (``--templates DIR`` or the scenario's ``run.templates``) is searched before
the package's own, so dropping a file named like a partial there overrides that partial.
Numbers reach the deck through the ``num`` filter, which accepts only finite ints and floats.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Iterable, Optional

import jinja2

from .components.base import NAME_PATTERN
from .errors import InputError
from .paths import user_path


def package_templates() -> Path:
    """The built-in templates: `dempipe/templates` in an installed wheel; the top-level
    `templates/` when dempipe is imported from a source checkout."""
    try:
        return Path(str(resources.files("dempipe.templates")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parent.parent / "templates"


def _num(value) -> str:
    """A number as LAMMPS reads it, shortest exact form; anything else is refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"template: expected a number for the deck, got {value!r}")
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise InputError(f"template: non-finite number {value!r} cannot reach a deck")
    return repr(float(value))


def _name(value) -> str:
    if not isinstance(value, str) or not re.fullmatch(NAME_PATTERN, value):
        raise InputError(f"template: {value!r} is not a name allowed in a deck")
    return value


def plugin_for(bond_model: str, plugin_fix: bool = False) -> str:
    """The path of dempipe's LAMMPS plugin if `bond_model` runs in it or the deck uses one of its
    fixes (`plugin_fix`; built on first use), else ""."""
    from .components.bonds import BOND_MODELS
    from .plugin import plugin_path

    model = BOND_MODELS.get(bond_model)
    return str(plugin_path()) if plugin_fix or (model is not None and model.plugin) else ""


def integrator_for(bond_model: str) -> str:
    """The fix style that integrates disks bonded by `bond_model` (components.bonds.BondModel)."""
    from .components.bonds import BOND_MODELS

    return BOND_MODELS[bond_model].integrator


def environment(user_dirs: Iterable[Path] = ()) -> jinja2.Environment:
    return _environment(tuple(str(Path(d)) for d in user_dirs) + (str(package_templates()),))


@lru_cache(maxsize=16)
def _environment(search: tuple[str, ...]) -> jinja2.Environment:
    # one per search path, kept: compiling the templates was most of a render's time (0.2-0.5 s
    # a scene); jinja's auto_reload still re-reads a template whose file changed
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(search),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )
    env.filters["num"] = _num
    env.filters["name"] = _name
    env.globals["plugin_for"] = plugin_for
    env.globals["integrator_for"] = integrator_for
    return env


def render(template: str, context: dict, user_dir: Optional[Path] = None) -> str:
    """Render one scene template; template errors become InputError with the culprit named."""
    dirs = []
    if user_dir is not None:
        user_dir = user_path(user_dir, "templates")
        if not user_dir.is_dir():
            raise InputError(f"templates: {str(user_dir)!r} is not a folder")
        dirs.append(user_dir)
    env = environment(dirs)
    try:
        return env.get_template(template).render(**context)
    except jinja2.UndefinedError as exc:
        raise InputError(f"template {template}: undefined variable: {exc.message}") from None
    except jinja2.TemplateSyntaxError as exc:
        raise InputError(f"template {exc.filename or exc.name}, line {exc.lineno}: {exc.message}") from None
    except jinja2.TemplateNotFound as exc:
        raise InputError(f"template not found: {exc.name}") from None


_LOOP_RE = re.compile(r"^\s*variable\s+(\S+)\s+loop\s+(\d+)\s*$")
_LABEL_RE = re.compile(r"^\s*label\s+(\S+)\s*$")
_JUMP_RE = re.compile(r"^\s*jump\s+SELF\s+(\S+)\s*$")
_RUNN_RE = re.compile(r"^\s*run\s+(\d+)")


def deck_steps(deck: str) -> tuple[int, int, str]:
    """The most steps `deck` can take, the line number and text of its longest `run`.

    Counts every `run N`, a loop's body (`variable v loop N` / `label L` ... `jump SELF L`, the
    form dempipe's templates use) N times; early exits (`if ... jump SELF L_done`) are not taken,
    so this is an upper bound. A deck is text only: a user template is counted the same way."""
    total_stack = [0]  # steps of the open loop bodies, outermost first
    open_loops: list[tuple[str, int]] = []  # (label, count)
    pending_loop = None
    longest = (0, 0, "")
    for i, line in enumerate(deck.splitlines(), 1):
        m = _LOOP_RE.match(line)
        if m:
            pending_loop = int(m.group(2))
            continue
        m = _LABEL_RE.match(line)
        if m:
            if pending_loop is not None:
                open_loops.append((m.group(1), pending_loop))
                total_stack.append(0)
            pending_loop = None
            continue
        m = _JUMP_RE.match(line)
        if m and open_loops and open_loops[-1][0] == m.group(1):
            _, count = open_loops.pop()
            body = total_stack.pop()
            total_stack[-1] += body * count
            continue
        m = _RUNN_RE.match(line)
        if m:
            n = int(m.group(1))
            total_stack[-1] += n
            if n > longest[0]:
                longest = (n, i, line.strip()[:80])
    while len(total_stack) > 1:  # a loop never closed: count its body once
        body = total_stack.pop()
        total_stack[-1] += body
    return total_stack[0], longest[1], longest[2]
