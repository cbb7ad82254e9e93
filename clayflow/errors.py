"""The clayflow error hierarchy.

Every error a user can cause or meet derives from :class:`ClayflowError`, and also from
the built-in it resembles, so ``except ValueError`` keeps working for callers that do not
know clayflow. Setup errors are raised before LAMMPS starts; simulation errors carry the
LAMMPS message and the run folder; read errors come after a run.
"""

import math


class ClayflowError(Exception):
    """Root of all clayflow errors."""


class ParameterError(ClayflowError, ValueError):
    """An input (geometry, law, protocol) is outside its accepted range.

    The message names the parameter, the value given and the accepted range.
    """

    def __init__(self, name: str, value, accepted: str):
        self.name = name
        self.value = value
        self.accepted = accepted
        super().__init__(f"{name} = {value!r} is invalid: accepted {accepted}")


def require_positive(name: str, value) -> None:
    """Raise :class:`ParameterError` unless value is a finite number > 0."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ParameterError(name, value, "a finite number > 0")


def require_non_negative(name: str, value) -> None:
    """Raise :class:`ParameterError` unless value is a finite number >= 0."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ParameterError(name, value, "a finite number >= 0")


class LawError(ClayflowError, ValueError):
    """A sphere law or its table fails a check (consistency, range, resolution, NaN)."""


class RunFolderError(ClayflowError, OSError):
    """A run folder cannot be written, or holds something that contradicts the request."""


class SimulationError(ClayflowError, RuntimeError):
    """LAMMPS failed or the simulation blew up.

    Carries the LAMMPS message, the run folder and a suggested fix.
    """

    def __init__(self, cause: str, run_dir=None, fix: str = "", lammps_message: str = ""):
        self.cause = cause
        self.run_dir = run_dir
        self.fix = fix
        self.lammps_message = lammps_message
        parts = [cause]
        if lammps_message:
            parts.append(f"LAMMPS said: {lammps_message.strip()}")
        if run_dir is not None:
            parts.append(f"run folder: {run_dir} (what was measured before the failure is kept)")
        if fix:
            parts.append(f"fix: {fix}")
        super().__init__("; ".join(parts))


class AnalysisError(ClayflowError, OSError):
    """Raw outputs of a run are missing or unreadable."""


class PluginBuildError(ClayflowError, RuntimeError):
    """The clayflow/table pair-style plugin cannot be built here (no compiler, no headers, a
    compile error); ``str(exc)`` is one line saying why."""


class CalibrationError(ClayflowError, RuntimeError):
    """A calibration cannot reach its target: not bracketed, not converged, or unreachable.

    Raised after LAMMPS has run: every iterate is kept in the calibration folder.
    """
