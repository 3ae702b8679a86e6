"""Exception types of fcc-pin.

Every error a user can provoke with bad input is one of these, with a one-line
message naming the parameter, the offending value and what was expected.
"""

from __future__ import annotations


class FccPinError(Exception):
    """Base class of all errors raised on purpose by fcc-pin."""


class ConfigError(FccPinError, ValueError):
    """A configuration key or value is invalid."""


class RobotLoadError(FccPinError, ValueError):
    """A robot description cannot be loaded or is not a usable fixed-base arm."""


class SimulationDivergedError(FccPinError, RuntimeError):
    """The simulated state became non-finite or ran away.

    Attributes:
        time: Simulation time (s) of the first bad sample.
        joint: Index of the first offending joint.
    """

    def __init__(self, message: str, time: float, joint: int) -> None:
        super().__init__(message)
        self.time = time
        self.joint = joint

    def __reduce__(self) -> tuple[type, tuple[str, float, int]]:
        """Pickle with all three arguments (the error crosses process pools)."""
        return (type(self), (str(self), self.time, self.joint))


class OutputExistsError(FccPinError, FileExistsError):
    """An output directory already holds results and overwriting was not allowed."""


class FccPinWarning(UserWarning):
    """A run was adjusted or may misbehave (reference scaled, M̄ outside eq. 12)."""


class LogError(FccPinError, ValueError):
    """A measured log (CSV) cannot be used: a missing column, a bad value or too few rows."""


class PluginError(FccPinError, RuntimeError):
    """A controller plugin cannot be loaded, or misbehaved in a run (raised, a wrong shape, NaN).

    Its message is one line naming the plugin, its entry point and what went wrong.
    """
