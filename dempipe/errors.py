"""The two ways a dempipe call fails: bad input (nothing started) and a failed simulation."""


class DempipeError(Exception):
    """Base class of dempipe's own errors."""


class InputError(DempipeError):
    """Bad input found before anything ran: CLI exit code 2, nothing written under runs/."""


class SimulationError(DempipeError):
    """LAMMPS (or a check of its results) failed: CLI exit code 1, the run marked failed."""

    def __init__(self, message: str, run_dir=None, log_path=None):
        super().__init__(message)
        self.run_dir = run_dir
        self.log_path = log_path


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
