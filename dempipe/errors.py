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
