"""The Jinja environment that turns a scene's context into a LAMMPS deck.

StrictUndefined: a missing variable is an error naming it, never an empty string. A user
template folder (``--templates DIR`` or the scenario's ``run.templates``) is searched before
the package's own, so dropping a file named like a partial there overrides that partial.
Numbers reach the deck through the ``num`` filter, which accepts only finite ints and floats.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path
from typing import Iterable, Optional

import jinja2

from .components.base import NAME_PATTERN
from .errors import InputError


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


def plugin_for(bond_model: str) -> str:
    """The path of dempipe's LAMMPS plugin if `bond_model` runs in it (built on first use), else ""."""
    from .components.bonds import BOND_MODELS
    from .plugin import plugin_path

    model = BOND_MODELS.get(bond_model)
    return str(plugin_path()) if model is not None and model.plugin else ""


def integrator_for(bond_model: str) -> str:
    """The fix style that integrates disks bonded by `bond_model` (components.bonds.BondModel)."""
    from .components.bonds import BOND_MODELS

    return BOND_MODELS[bond_model].integrator


def environment(user_dirs: Iterable[Path] = ()) -> jinja2.Environment:
    search = [str(Path(d)) for d in user_dirs] + [str(package_templates())]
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
        user_dir = Path(user_dir).expanduser()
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
