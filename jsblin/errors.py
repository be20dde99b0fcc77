"""The exceptions jsblin raises.

Every error is a :class:`JsblinError` and also a subclass of the builtin it resembles,
so callers may catch either. Messages name the thing, what was expected and what came,
with units. The CLI maps :class:`UsageError` to exit status 2 and every other
:class:`JsblinError` to exit status 1.

A library error names the Python parameter (``step_scale``, ``dt_s``); the one that
carries it in :attr:`UsageError.parameter` is shown by the CLI with the flag's name
instead (``--step-scale``, ``--dt``: ``jsblin.cli._common.FLAGS``).
"""

from __future__ import annotations

__all__ = [
    "JsblinError",
    "UsageError",
    "UnknownNameError",
    "AircraftFileError",
    "OutputError",
    "ModelLoadError",
    "CacheError",
    "PropertyError",
    "TrimError",
]


class JsblinError(Exception):
    """Root of every error jsblin raises on purpose."""


class UsageError(JsblinError, ValueError):
    """A value or a combination of options the user gave is not allowed (exit status 2).

    Attributes
    ----------
    parameter : tuple of str
        The parameters the message names by their Python names (e.g. ``("dt_s",
        "duration_s")``); empty when it names none.
    """

    def __init__(self, message: str = "", *, parameter: str | tuple[str, ...] = ()):
        super().__init__(message)
        self.parameter = (parameter,) if isinstance(parameter, str) else tuple(parameter)


class UnknownNameError(UsageError, LookupError):
    """A name (aircraft, condition, control, parameter, state) that does not exist (exit 2)."""


class AircraftFileError(UsageError):
    """An aircraft TOML file that cannot be read; the message names the file and line."""


class OutputError(UsageError):
    """An output path that cannot be written (a file where a directory is asked, no permission,
    a read-only or impossible place); the message names the path and why (exit status 2)."""


class ModelLoadError(JsblinError, RuntimeError):
    """JSBSim could not load the aircraft model (exit status 1)."""


class CacheError(JsblinError, PermissionError):
    """The runtime cache cannot be trusted or written: a directory another user owns or may
    write, or one that cannot be created; the message names it and why (exit status 1)."""


class PropertyError(JsblinError, LookupError):
    """A JSBSim property that does not exist was written or read (exit status 1)."""


class TrimError(JsblinError, RuntimeError):
    """No trim was found; the message says which axis and by how much (exit status 1).

    Attributes
    ----------
    axis : str
        The body axis (``"u_dot"``, ``"w_dot"``, ``"q_dot"``, ``"v_dot"``, ``"p_dot"``,
        ``"r_dot"``) whose residual is the largest, ``"rpm_dot"`` for a propeller whose RPM
        is not steady at the trim (residual in rad/s^2 of the propeller), or ``""`` when unknown.
    residual : float
        That residual in SI (m/s^2 or rad/s^2).
    """

    def __init__(self, message: str, axis: str = "", residual: float = float("nan")):
        super().__init__(message)
        self.axis = axis
        self.residual = residual
