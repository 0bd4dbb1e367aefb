"""The data shipped inside the package: the aircraft models and the scenario files.

The repository's top-level ``aircraft/`` and ``scenarios/`` are the one source; the package
reaches them as ``towflight/aircraft`` and ``towflight/scenarios`` (links to those folders),
declared as package data in pyproject.toml, so an editable install, a wheel or a plain
checkout on ``PYTHONPATH`` all find the same files through ``importlib.resources``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from towflight.errors import TowflightError

#: the scenario run when none is given: the paper's manoeuvre 1
DEFAULT_SCENARIO = "paper-1-circle-payout"


def _folder(name: str) -> Path:
    folder = resources.files("towflight") / name
    # JSBSim and the scenario loader need real files: an install on the file system (a
    # zipped package would need extracting, which towflight does not do)
    if not isinstance(folder, Path) or not folder.is_dir():
        raise TowflightError(
            f"towflight's package data {name}/ is not on the file system ({folder}); install "
            "towflight from a wheel or a checkout"
        )
    return folder


def aircraft_dir() -> Path:
    """The folder of towflight's own JSBSim models (``<name>/<name>.xml``)."""
    return _folder("aircraft")


def scenario_file(name: str = DEFAULT_SCENARIO) -> Path:
    """The shipped scenario ``name`` (without ``.toml``)."""
    return _folder("scenarios") / f"{name}.toml"
