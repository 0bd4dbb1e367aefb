"""Errors a user can act on. The command line prints them without a traceback."""


class TowflightError(Exception):
    """Base class: the message names the cause and the fix."""


class ScenarioError(TowflightError):
    """A scenario file that does not parse, an unknown key or a value out of range."""


class SolverError(TowflightError):
    """The per-step nonlinear system did not converge."""


class CableStateError(TowflightError):
    """The cable left the model's domain: slack (T <= 0) or vertical (cos(phi) = 0)."""
