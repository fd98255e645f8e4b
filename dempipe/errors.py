"""The two ways a dempipe call fails: bad input (nothing started) and a failed simulation."""


class DempipeError(Exception):
    """Base class of dempipe's own errors."""


class InputError(DempipeError):
    """Bad input found before anything ran: CLI exit code 2, nothing written under runs/."""


class SimulationError(DempipeError):
    """LAMMPS (or a check of its results) failed: CLI exit code 1, the run marked failed."""

    def __init__(self, message: str, run_dir=None, log_path=None, reused: bool = False):
        super().__init__(message)
        self.run_dir = run_dir
        self.log_path = log_path
        self.reused = reused  # a verdict given again from a folder whose decks ran before: nothing ran now


class Interrupted(SimulationError):
    """The run was stopped from outside (Ctrl-C or SIGTERM): the run marked failed, and a study or
    calibration stops too rather than going on to its next run."""


class WallClockLimit(SimulationError):
    """A deck ran past its wall-clock limit (`--max-wall`, RunOptions.max_wall_s) and was stopped."""


class FileFormatError(DempipeError, ValueError):
    """A file LAMMPS wrote is truncated or not in the format expected: the message names the file
    and the line (text) or byte offset (binary); `path`, `line`, `offset` hold them."""

    def __init__(self, message: str, path=None, line=None, offset=None):
        super().__init__(message)
        self.path, self.line, self.offset = path, line, offset


def field_help(model, loc: tuple) -> str:
    """The description (unit and meaning) and bounds of the field at loc, if it is one."""
    from pydantic import BaseModel

    cls, info = model, None
    for part in loc:
        if not (isinstance(cls, type) and issubclass(cls, BaseModel)) or part not in cls.model_fields:
            return ""
        info = cls.model_fields[part]
        ann = info.annotation
        cls = next((a for a in getattr(ann, "__args__", (ann,)) if isinstance(a, type)), ann)
    if info is None:
        return ""
    bounds = []
    for m in info.metadata:
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            v = getattr(m, attr, None)
            if v is not None:
                bounds.append(f"{sym} {v}")
    text = info.description or ""
    if bounds:
        text += ("; " if text else "") + "allowed: " + ", ".join(bounds)
    return text


def format_validation_error(exc, where: str = "scenario", model=None) -> str:
    """A pydantic ValidationError as dempipe's message: each field, its value, what is wrong and
    (with `model`) the field's unit, meaning and bounds. Here, the lowest module, so that a
    component, a material file and a scenario all format errors alike without importing upward."""
    lines = [f"{where}: {exc.error_count()} invalid field(s)"]
    for err in exc.errors():
        loc = tuple(p for p in err["loc"] if isinstance(p, str))
        field = ".".join(str(p) for p in err["loc"]) or "(top level)"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; `dempipe show` lists every field)"
        if err["type"] == "string_pattern_mismatch":
            msg = "not allowed: only a single-line name (letters, digits, _ - .) may reach a deck"
        value = err.get("input")
        if err["type"] == "finite_number":
            msg = "not a number (NaN)" if value != value else "infinite"
            msg += "; allowed: a finite number"
        if err["type"] in ("float_type", "int_type", "bool_type") and isinstance(value, (bool, str)):
            # strict types: true is not 1, "7" is not 7 (a quoted number in TOML is text)
            kind = "a boolean" if isinstance(value, bool) else "text"
            want = {"float_type": "a number", "int_type": "an integer", "bool_type": "true or false"}[err["type"]]
            msg = f"{kind}, not {want} (no conversion: write it unquoted, e.g. 7 or 0.5)"
        elif err["type"] == "int_type" and isinstance(value, float):
            msg = "not an integer (no conversion: write it without a decimal point or exponent)"
        shown = repr(value) if not isinstance(value, dict) else "{...}"
        help_text = field_help(model, loc) if model is not None else ""
        line = f"  {field} = {shown}: {msg}"
        if help_text:
            line += f" [{help_text}]"
        lines.append(line)
    return "\n".join(lines)
