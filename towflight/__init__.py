"""towflight: a body towed by an aircraft on a long, thin, elastic cable.

The model is Chin, May and Connell, "A numerical model of a towed cable-body system":
the cable PDEs (1)-(6) on an implicit box scheme, a towed body at the lower end and a tow
point (prescribed path or a JSBSim aircraft) at the upper end.

The Python API (towflight/api.py; README "Python API"): ``load_scenario``, ``run``,
``load_results`` and ``Results``, ``steady`` (the steady tow solved directly) and ``sweep`` (a
parameter sweep on Dask, its table as a DataFrame); the errors; and the model classes, for
those who build a simulation in code. Each name is imported when first used, so that
``import towflight`` (and the CLI's ``--help``) stays instant.
"""

from __future__ import annotations

import importlib
import types
from pathlib import Path
from typing import Any

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    # the API
    "load_scenario": "towflight.api",
    "run": "towflight.api",
    "load_results": "towflight.api",
    "Results": "towflight.api",
    "Scenario": "towflight.api",
    "sweep": "towflight.api",
    # errors
    "TowflightError": "towflight.errors",
    "ScenarioError": "towflight.errors",
    "SolverError": "towflight.errors",
    "CableStateError": "towflight.errors",
    # results
    "StepRecord": "towflight.results",
    "RunData": "towflight.results",
    # the models, to build a simulation in code
    "Simulation": "towflight.simulation",
    "simulate": "towflight.simulation",
    "Environment": "towflight.environment",
    "CableProperties": "towflight.cable.properties",
    "Drogue": "towflight.body.drogue",
    "ModuleBody": "towflight.body.module",
    "ModuleParameters": "towflight.body.module_parameters",
    "PrescribedPath": "towflight.towpoint.prescribed",
    "JSBSimTowPoint": "towflight.towpoint.jsbsim_aircraft",
    "Schedule": "towflight.schedule",
}

__all__ = ["__version__", "steady", *_EXPORTS]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'towflight' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # once imported, a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


class _SteadyPackage(types.ModuleType):
    """``towflight.steady``: the package of the steady-state solvers, and called, the API's
    ``towflight.api.steady`` (the steady tow of a scenario, solved directly).

    The two share the name because Python binds ``towflight.steady`` to the package as soon
    as any of its modules is imported (every run imports ``steady.straight``): an API
    function of that name would be replaced. So the package's module class forwards calls
    (set here, at the top, so that the package itself knows nothing of the API)."""

    def __call__(
        self,
        scenario: Any,
        turn_rate_rad_s: float = 0.0,
        climb_rate_m_s: float = 0.0,
        out: str | Path | None = None,
    ) -> Any:
        from towflight.api import steady as solve

        return solve(scenario, turn_rate_rad_s, climb_rate_m_s, out)


# (the package's __init__ imports nothing: this costs nothing)
importlib.import_module("towflight.steady").__class__ = _SteadyPackage
