"""The public Python API: load a scenario, run it, read results (the CLI is a layer over it).

    import towflight
    sc = towflight.load_scenario("scenarios/level-turn.toml", {"cable.length_m": 600.0})
    results = towflight.run(sc, out="runs/turn600")      # or out=None: in memory only
    results.timeseries                                    # pandas DataFrame, timeseries.csv
    results.tension                                       # (levels, nodes) N, NaN-padded
    again = towflight.load_results("runs/turn600")        # the same Results, from the folder
    tow = towflight.solve_steady(sc, turn_rate_rad_s=0.0748)   # the steady turn, solved directly
    table = towflight.sweep("sweeps/level-turn-grid.toml", out="runs/grid")  # a DataFrame

A scenario mistake raises ``ScenarioError`` with the message the CLI prints (naming the key
and what is allowed); an output that cannot be written raises ``TowflightError`` before any
computation. A run that fails part-way does not raise: its ``Results`` hold what it computed
and ``status``/``message`` say why (the CLI exits 1 then).
"""

from __future__ import annotations

import json
import math
import re
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from towflight import scenario as scenario_io
from towflight.errors import ScenarioError, TowflightError
from towflight.results import (
    CABLE_DIR,
    StepObserver,
    load_cable,
    load_scenario_file,
    load_summary,
    load_timeseries,
)

if TYPE_CHECKING:  # pandas is imported when a timeseries is first asked for
    import pandas

    from towflight.analysis.steady_tow import SteadyTow
    from towflight.analysis.sweep.spec import SweepSpec
    from towflight.simulation import RunOutcome

#: timeseries.csv columns that hold whole numbers (int64 in the DataFrame, as pandas reads them)
INTEGER_COLUMNS = ("node_count", "solver_iterations")


class Scenario(dict):
    """A validated scenario (every default filled in), as ``load_scenario`` returns it.

    A dict of sections and keys (``sc["cable"]["length_m"]``), written as the run's
    scenario.toml; ``source`` is where it came from, for messages. Change it through
    ``load_scenario``'s overrides, which validate, not by assignment.
    """

    def __init__(self, data: Mapping[str, Any], source: str) -> None:
        super().__init__(data)
        self.source = source


def load_scenario(
    path: str | Path | None = None,
    overrides: Mapping[str, Any] | Sequence[str] | None = None,
) -> Scenario:
    """Read and validate a scenario file (TOML); without ``path``, the embedded default (the
    paper's manoeuvre 1).

    ``overrides`` set keys by their dotted names, ``{"cable.length_m": 600.0, "tow.mode":
    "jsbsim"}``, or as the CLI's ``--set`` texts, ``["cable.length_m=600"]``. Raises
    ``ScenarioError`` (the CLI's exit 2) naming the key and what is allowed.
    """
    texts = _override_texts(overrides)
    if path is None:
        return Scenario(scenario_io.load_default(texts), "the default scenario")
    return Scenario(scenario_io.load(path, texts), str(path))


def run(
    scenario: Scenario | str | Path,
    out: str | Path | None = None,
    progress: bool = False,
    *,
    observers: Sequence[StepObserver] = (),
    resume: bool = False,
) -> Results:
    """Run a scenario (or a scenario file) and return its ``Results``.

    With ``out`` the results folder is written while the run goes (timeseries.csv, cable/,
    scenario.toml, summary.json, flushed every second: docs/results-format.md) and the
    returned ``Results`` read it on demand; without it the run streams into a temporary
    folder whose contents are held in memory and the folder removed. ``progress`` draws the
    progress bar on a terminal; ``observers`` see every output level (``StepRecord``);
    ``resume`` continues the interrupted run in ``out`` from its checkpoint.
    """
    scenario = _scenario(scenario, "run")
    if out is not None:
        return _run_into(scenario, Path(out), progress, observers, resume)
    if resume:
        raise TowflightError("towflight.run: resume=True needs the results folder, out=...")
    with tempfile.TemporaryDirectory(prefix="towflight-run-") as folder:
        results = _run_into(scenario, Path(folder), progress, observers, resume=False)
        results.load()
    results.folder = None
    return results


def _run_into(
    scenario: Scenario,
    out: Path,
    progress: bool,
    observers: Sequence[StepObserver],
    resume: bool,
) -> Results:
    # imported here so that `import towflight` and `towflight --help` stay instant
    from towflight import assemble
    from towflight.limits import check_disk
    from towflight.outputs import check_results_folder
    from towflight.runner import autopilot_saturations, run_scenario

    # every output checked before any computation
    check_results_folder(out)
    check_disk(scenario, out)
    if resume and not (out / "scenario.toml").is_file():
        raise TowflightError(f"--resume: {out} holds no run to resume (no scenario.toml)")
    try:
        sim = assemble.simulation(scenario)
    except ScenarioError as exc:
        raise ScenarioError(f"{scenario.source}: {exc}") from None
    outcome = run_scenario(sim, scenario, out, list(observers), quiet=not progress, resume=resume)
    return Results(out, outcome=outcome, saturations=autopilot_saturations(sim))


def load_results(folder: str | Path) -> Results:
    """The results of a run from its folder (complete, failed, still running or killed: the
    levels written up to its last flush). Read on demand: opening a long run costs nothing
    until its arrays are asked for."""
    folder = Path(folder)
    require_results_folder(folder)
    return Results(folder)


def solve_steady(
    scenario: Scenario | str | Path,
    turn_rate_rad_s: float = 0.0,
    climb_rate_m_s: float = 0.0,
    out: str | Path | None = None,
) -> SteadyTow:
    """The steady tow of a scenario (or a scenario file), solved directly, as ``towflight
    steady`` does: at the scenario's speed at t = 0, turning at ``turn_rate_rad_s`` (positive
    right) and climbing at ``climb_rate_m_s`` (analysis/steady_tow.py).

    Returns the ``SteadyTow``: ``.summary`` (the keys of steady.json: tensions, orbit radii,
    depth, lag, iterations, times) and ``.cable`` (steady_cable.csv's columns as arrays). With
    ``out``, writes out/steady.json and out/steady_cable.csv (the folder checked before the
    solve). Raises ScenarioError for bad input and SolverError (a ``TowflightError``; the
    CLI's exit 1) with the solver's reason when it finds no steady state.
    """
    from towflight.analysis.steady_tow import steady as solve
    from towflight.outputs import check_results_folder

    scenario = _scenario(scenario, "steady")
    if out is not None:
        check_results_folder(Path(out))
    try:
        result = solve(scenario, turn_rate_rad_s, climb_rate_m_s)
    except ScenarioError as exc:
        raise ScenarioError(f"{scenario.source}: {exc}") from None
    if out is not None:
        result.write(Path(out))
    return result


def sweep(
    sweep_file_or_spec: str | Path | SweepSpec,
    out: str | Path,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    *,
    progress: bool = False,
) -> pandas.DataFrame:
    """Run a parameter sweep (a sweep file, docs/sweeps.md, or its ``load_sweep`` spec) into
    the folder ``out`` on Dask, as ``towflight sweep`` does, and return its table.

    ``scheduler`` ("tcp://host:port") runs it on an existing ``distributed`` cluster, else on
    a local cluster of ``workers`` processes (default one per core); ``resume`` keeps the
    cases already done in ``out``. The table is results.parquet as a DataFrame, one row per
    case (failed cases included: their ``status`` and ``message`` say why); its ``attrs``
    hold sweep.json (wall time, workers, counts). A bad sweep file raises ScenarioError.
    """
    import pandas as pd

    from towflight.analysis.sweep.execute import SWEEP_SUMMARY, run_sweep
    from towflight.analysis.sweep.spec import SweepSpec, load_sweep
    from towflight.analysis.sweep.table import PARQUET_NAME

    spec = (
        sweep_file_or_spec
        if isinstance(sweep_file_or_spec, SweepSpec)
        else load_sweep(Path(sweep_file_or_spec))
    )
    out = Path(out)
    run_sweep(spec, out, scheduler, workers, resume, quiet=not progress)
    frame = pd.read_parquet(out / PARQUET_NAME)
    frame.attrs.update(json.loads((out / SWEEP_SUMMARY).read_text(encoding="utf-8")))
    return frame


def _scenario(scenario: Scenario | str | Path, function: str) -> Scenario:
    """A scenario as given, or read from its file."""
    if isinstance(scenario, Scenario):
        return scenario
    if not isinstance(scenario, str | Path):
        raise TypeError(
            f"towflight.{function}: pass a scenario from towflight.load_scenario(...) or the "
            f"path of a scenario file, not {type(scenario).__name__}"
        )
    return load_scenario(scenario)


def require_results_folder(folder: Path) -> None:
    """Refuse a folder that is not a run's results folder (TowflightError, the CLI's exit 2)."""
    if not folder.is_dir():
        raise TowflightError(
            f"{folder}: no such folder; make a results folder with "
            "`towflight run SCENARIO --out DIR`"
        )
    missing = [] if (folder / "timeseries.csv").is_file() else ["timeseries.csv"]
    if not (folder / CABLE_DIR).is_dir():
        missing.append(f"{CABLE_DIR}/")
    if missing:
        raise TowflightError(
            f"{folder}: not a results folder (no {', '.join(missing)}); "
            "make one with `towflight run SCENARIO --out DIR`"
        )


class Results:
    """One run's results, as its results folder holds them (docs/results-format.md).

    ``timeseries`` (a pandas DataFrame with exactly the columns of timeseries.csv, one row per
    output level), ``summary`` (summary.json), ``scenario`` (scenario.toml: the scenario as
    run) and the per-node fields of cable/, shape (levels,) or (levels, nodes[, 3]) with node
    0 at the body end, NaN past each level's node count where it changes (payout, retrieval):
    ``time``, ``node_count``, ``arc_length`` (m), ``position`` (m, fixed frame), ``tension``
    (N), ``azimuth`` and ``depression`` (rad), ``velocity_tnb`` (u_t, u_n, u_b, m/s) and
    ``velocity`` (fixed frame, m/s).

    ``folder`` is None for a run kept in memory. ``outcome`` (the loop's ``RunOutcome``) and
    ``saturations`` (the autopilot's, or None) are there only for a run just computed.
    """

    def __init__(
        self,
        folder: Path | None,
        outcome: RunOutcome | None = None,
        saturations: list[Any] | None = None,
    ) -> None:
        self.folder = folder
        self.outcome = outcome
        self.saturations = saturations
        self._columns: dict[str, np.ndarray] | None = None
        self._cable: dict[str, np.ndarray] | None = None
        self._summary: dict[str, Any] | None = None
        self._scenario: dict[str, Any] | None = None
        self._timeseries: pandas.DataFrame | None = None

    def __repr__(self) -> str:
        where = self.folder if self.folder is not None else "in memory"
        try:
            name, status = self.summary.get("scenario", "?"), self.status
        except TowflightError:
            name, status = "?", "no summary.json"
        return f"<towflight Results {name!r}: {status}, {where}>"

    def load(self) -> Results:
        """Read everything now (the arrays stay in memory); returns self."""
        _ = self.columns, self.cable, self.summary, self.scenario
        return self

    def _folder_for(self, name: str) -> Path:
        """The folder to read ``name`` from (each file is read once: the results keep it)."""
        if self.folder is None:
            raise TowflightError(f"these results are in memory; {name} was not loaded")
        return self.folder

    # --- the files --------------------------------------------------------------------------
    @property
    def columns(self) -> dict[str, np.ndarray]:
        """timeseries.csv as a dict of float64 columns, in the file's order."""
        if self._columns is None:
            self._columns = load_timeseries(self._folder_for("timeseries.csv"))
        return self._columns

    @property
    def timeseries(self) -> pandas.DataFrame:
        """timeseries.csv as a pandas DataFrame (node_count and solver_iterations as int64)."""
        if self._timeseries is None:
            import pandas

            frame = pandas.DataFrame(self.columns)
            for name in INTEGER_COLUMNS:
                if name in frame:
                    frame[name] = frame[name].astype(np.int64)
            self._timeseries = frame
        return self._timeseries

    @property
    def cable(self) -> dict[str, np.ndarray]:
        """The per-node arrays of cable/ by their file names (``tension_N``, ...), as many
        levels as timeseries.csv has rows."""
        if self._cable is None:
            rows = self.columns["time_s"].size
            self._cable = load_cable(self._folder_for(CABLE_DIR), max_levels=rows)
        return self._cable

    @property
    def summary(self) -> dict[str, Any]:
        """summary.json: status, message, wall time, steps, solver statistics."""
        if self._summary is None:
            self._summary = load_summary(self._folder_for("summary.json"))
        return self._summary

    @property
    def scenario(self) -> dict[str, Any]:
        """scenario.toml: the scenario as run, every default filled in."""
        if self._scenario is None:
            self._scenario = load_scenario_file(self._folder_for("scenario.toml"))
        return self._scenario

    @property
    def status(self) -> str:
        """summary.json's status: completed or failed; running while the run goes, and after
        a kill."""
        return str(self.summary.get("status", "unknown"))

    @property
    def completed(self) -> bool:
        return self.status == "completed"

    @property
    def message(self) -> str:
        """Why the run ended as it did (summary.json's message)."""
        return str(self.summary.get("message", ""))

    # --- the per-node fields ---------------------------------------------------------------
    @property
    def time(self) -> np.ndarray:
        """(levels,) s."""
        return self.cable["time_s"]

    @property
    def node_count(self) -> np.ndarray:
        """(levels,) nodes at each level."""
        return self.cable["node_count"]

    @property
    def arc_length(self) -> np.ndarray:
        """(levels, nodes) unstretched arc length s from the body end, m."""
        return self.cable["arc_length_m"]

    @property
    def position(self) -> np.ndarray:
        """(levels, nodes, 3) node positions in the fixed frame (x ahead, y right, z down), m."""
        return self.cable["position_m"]

    @property
    def tension(self) -> np.ndarray:
        """(levels, nodes) tension T, N."""
        return self.cable["tension_N"]

    @property
    def azimuth(self) -> np.ndarray:
        """(levels, nodes) azimuth theta, rad."""
        return self.cable["azimuth_rad"]

    @property
    def depression(self) -> np.ndarray:
        """(levels, nodes) depression phi, rad."""
        return self.cable["depression_rad"]

    @property
    def velocity_tnb(self) -> np.ndarray:
        """(levels, nodes, 3) u_t, u_n, u_b: velocity along the cable's triad, m/s."""
        return self.cable["velocity_tnb_m_s"]

    @property
    def velocity(self) -> np.ndarray:
        """(levels, nodes, 3) node velocity in the fixed frame, m/s."""
        return self.cable["velocity_m_s"]


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _override_texts(overrides: Mapping[str, Any] | Sequence[str] | None) -> list[str]:
    """Overrides as the CLI's ``--set`` texts (a mapping's values written as TOML)."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        raise TypeError("overrides: a mapping {'cable.length_m': 600.0} or a list of texts")
    if isinstance(overrides, Mapping):
        return [f"{key}={_toml_value(key, value)}" for key, value in overrides.items()]
    return [str(text) for text in overrides]


def _toml_value(key: str, value: Any) -> str:
    """A Python value as a TOML value (inline), for an override of ``key``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return repr(value) if math.isfinite(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, Mapping):
        items = ", ".join(
            f"{k if _BARE_KEY.match(str(k)) else json.dumps(str(k))} = {_toml_value(key, v)}"
            for k, v in value.items()
        )
        return "{" + items + "}"
    if isinstance(value, Sequence | np.ndarray):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    if isinstance(value, np.generic):
        return _toml_value(key, value.item())
    raise ScenarioError(
        f"override {key}: {value!r} ({type(value).__name__}) is not a scenario value (a number, "
        "a string, a boolean, a list or a table)"
    )
