"""Errors a user can act on. The command line prints them without a traceback."""


class TowflightError(Exception):
    """Base class: the message names the cause and the fix."""


class ScenarioError(TowflightError):
    """A scenario file that does not parse, an unknown key or a value out of range."""


class ModelError(TowflightError, ValueError):
    """A model built with an argument it cannot take.

    Raised at construction, in the model's words: ``parameter`` is the argument's name (a
    field of the model), ``problem`` what is allowed. The scenario layer turns it into a
    ``ScenarioError`` naming the scenario key.
    """

    def __init__(self, model: str, parameter: str, problem: str) -> None:
        super().__init__(f"{model}: {parameter} {problem}")
        self.model = model
        self.parameter = parameter
        self.problem = problem


class SolverError(TowflightError):
    """The per-step nonlinear system did not converge."""


class CableStateError(TowflightError):
    """The cable left the model's domain: slack (T <= 0) or vertical (cos(phi) = 0)."""


class RunInterrupted(BaseException):
    """A signal (SIGTERM, SIGHUP) asked the run to stop: handled like Ctrl-C.

    A BaseException, like KeyboardInterrupt, so that no ``except Exception`` swallows it.
    """

    def __init__(self, cause: str) -> None:
        super().__init__(cause)
        self.cause = cause
