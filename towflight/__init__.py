"""towflight: a body towed by an aircraft on a long, thin, elastic cable.

The model is Chin, May and Connell, "A numerical model of a towed cable-body system":
the cable PDEs (1)-(6) on an implicit box scheme, a towed body at the lower end and a tow
point (prescribed path or a JSBSim aircraft) at the upper end.

The Python API (towflight/api.py; README "Python API"): ``load_scenario``, ``run``,
``load_results`` and ``Results``, ``solve_steady`` (the steady tow solved directly) and ``sweep`` (a
parameter sweep on Dask, its table as a DataFrame); the errors; and the model classes, for
those who build a simulation in code. Each name is imported when first used, so that
``import towflight`` (and the CLI's ``--help``) stays instant.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from towflight import kernel_cache

__version__ = "0.1.0"

# before any compiled kernel loads: numba's cache keyed on every kernel source, not each
# kernel's own file only (towflight/kernel_cache.py)
kernel_cache.ensure_fresh(Path(__file__).parent)

#: public name -> the module that defines it
_EXPORTS = {
    # the API
    "load_scenario": "towflight.api",
    "run": "towflight.api",
    "load_results": "towflight.api",
    "Results": "towflight.api",
    "Scenario": "towflight.api",
    "solve_steady": "towflight.api",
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

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'towflight' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # once imported, a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
