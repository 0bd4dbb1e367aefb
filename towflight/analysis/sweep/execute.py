"""Run the cases of a sweep on Dask and collect the results table.

By default a local cluster of worker processes, one single-threaded worker per core (the
solver is single-threaded; processes keep the cases from sharing the interpreter lock); with
``scheduler="tcp://host:port"`` an existing ``distributed`` cluster. Each case runs in a worker
through the same in-process path as ``towflight run`` (scenario.load with the case's
overrides, assemble.simulation, runner.run_scenario) into DIR/case-NNNN/, beside its
``case.json`` (index, parameters, overrides) and, once done, its ``row.json``. The workers write
the case folders themselves, so on a cluster of several machines DIR must be on a file system
they all share (and the base scenario path must be valid on them).

A case that fails (an override out of range, a solver failure, an exception) is a row with
its status and reason; the sweep goes on. ``resume`` keeps the cases that have a row.json and
runs the rest.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sys
import time
import traceback
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from towflight.analysis.sweep import table
from towflight.analysis.sweep.spec import Case, SweepSpec
from towflight.errors import TowflightError

SWEEP_RECORD = "sweep.toml"  # the sweep file as run (for --resume)
SWEEP_SUMMARY = "sweep.json"
CASE_FILE = "case.json"
#: rewrite the table at most this often while the sweep goes (it is complete at the end)
TABLE_EVERY_S = 5.0
#: how long to try reaching a --scheduler before giving up
CONNECT_TIMEOUT_S = 15.0

MISSING_DASK = (
    "towflight sweep needs dask and distributed: pip install 'towflight[sweep]' "
    "(or pip install 'dask[distributed]')"
)


@dataclass
class SweepOutcome:
    rows: list[dict[str, Any]]
    wall_time_s: float
    workers: list[str]
    resumed: int

    @property
    def failed(self) -> int:
        return sum(1 for row in self.rows if row["status"] != "completed")


# ------------------------------------------------------------------ in the worker
def run_case(
    case_dir: str,
    base: str,
    kind: str,
    overrides: list[str],
    steady_inputs: dict[str, float],
    row_head: dict[str, Any],
) -> dict[str, Any]:
    """Compute one case (in a Dask worker) and return its row; never raises for the case's
    own failures (they are the row's status and message)."""
    started = time.perf_counter()
    out = Path(case_dir)
    status, message, metrics = "error", "", {}
    try:
        from towflight import assemble
        from towflight import scenario as scenario_io

        sc = scenario_io.load(base, overrides)
        if kind == "run":
            status, message, metrics = _run(sc, out, assemble)
        else:
            status, message, metrics = _steady(sc, out, steady_inputs)
    except TowflightError as exc:  # ScenarioError: a value out of range for this case
        status, message = "bad input", str(exc)
    except Exception as exc:  # noqa: BLE001 - any failure is this case's row, not the sweep's end
        status = "error"
        message = f"{type(exc).__name__}: {exc}"
        (out / "traceback.txt").write_text(traceback.format_exc(), encoding="utf-8")
    row = {
        **row_head,
        "status": status,
        "message": message,
        "wall_time_s": round(time.perf_counter() - started, 4),
        "worker": _worker_address(),
        **metrics,
    }
    table.write_row(out, row)
    return row


def _run(sc: dict[str, Any], out: Path, assemble: Any) -> tuple[str, str, dict[str, float]]:
    """A transient run, measured by ``analysis.metrics.run_summary`` (the measures that
    ``compare`` takes too)."""
    from towflight.analysis.metrics import run_summary
    from towflight.results import load_timeseries
    from towflight.runner import run_scenario

    sim = assemble.simulation(sc)
    outcome = run_scenario(sim, sc, out, quiet=True)
    # a run that failed part-way keeps its metrics over what it computed
    try:
        metrics = run_summary(load_timeseries(out)).as_dict()
    except (OSError, ValueError, KeyError):
        metrics = {}
    return outcome.status, outcome.message, metrics


def _steady(
    sc: dict[str, Any], out: Path, inputs: dict[str, float]
) -> tuple[str, str, dict[str, Any]]:
    """The steady tow (``analysis.steady_tow.steady``, as ``towflight steady`` solves it) into
    the case folder; the row holds steady.json's numbers (its lists and texts left out). No
    steady state found (SolverError) is a failed row with the solver's reason."""
    from towflight.analysis.steady_tow import steady
    from towflight.errors import ScenarioError

    try:
        result = steady(sc, **inputs)
    except ScenarioError:
        raise  # bad input for this case: run_case's "bad input" row
    except TowflightError as exc:
        return "failed", str(exc), {}
    result.write(out)
    metrics = {
        key: value
        for key, value in result.summary.items()
        if value is None or (isinstance(value, int | float) and not isinstance(value, bool))
    }
    metrics.pop("wall_time_s", None)  # the row's own wall time covers the case
    return "completed", "", metrics


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "in-process"


# ------------------------------------------------------------------ in the client
def run_sweep(
    spec: SweepSpec,
    out_dir: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    quiet: bool = False,
) -> SweepOutcome:
    """Run every case of ``spec`` into ``out_dir`` and write results.csv/.parquet and
    sweep.json; returns the rows (all cases, resumed ones included)."""
    if scheduler and workers:
        raise TowflightError(
            "--workers sizes the local cluster; with --scheduler the cluster's own workers run "
            "the cases (leave out one of the two)"
        )
    started = time.perf_counter()
    out_dir = Path(out_dir).resolve()
    _prepare_folder(spec, out_dir, resume)
    rows: list[dict[str, Any]] = []
    todo: list[Case] = []
    for case in spec.cases:
        row = table.read_row(out_dir / case.name) if resume else None
        if row is not None and row.get("index") == case.index:
            rows.append(row)
        else:
            todo.append(case)
    resumed = len(rows)
    addresses: list[str] = []
    if todo:  # (a resumed sweep with every case done starts no cluster)
        with _client(scheduler, workers) as client:
            addresses = sorted(client.scheduler_info(n_workers=-1)["workers"])
            if not addresses:
                raise TowflightError(f"--scheduler {scheduler}: the cluster has no workers")
            tasks = [_task(spec, out_dir, case) for case in todo]
            futures = {client.submit(*t, pure=False): c for t, c in zip(tasks, todo, strict=True)}
            rows += _collect(futures, spec, out_dir, rows, resumed, quiet)
    table.write_table(out_dir, rows, spec.parameters)
    outcome = SweepOutcome(rows, time.perf_counter() - started, addresses, resumed)
    _write_summary(spec, out_dir, outcome, scheduler)
    return outcome


def _task(spec: SweepSpec, out_dir: Path, case: Case) -> tuple[Any, ...]:
    case_dir = out_dir / case.name
    shutil.rmtree(case_dir, ignore_errors=True)  # an interrupted case starts again
    case_dir.mkdir(parents=True)
    overrides = spec.overrides(case)
    record = {"index": case.index, "kind": spec.kind, "parameters": case.parameters}
    record["overrides"] = overrides
    (case_dir / CASE_FILE).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    head = {"case": case.name, "index": case.index, **case.parameters}
    steady_inputs = spec.steady_inputs(case) if spec.kind == "steady" else {}
    return (run_case, str(case_dir), str(spec.base), spec.kind, overrides, steady_inputs, head)


def _collect(
    futures: dict[Any, Case],
    spec: SweepSpec,
    out_dir: Path,
    done: list[dict[str, Any]],
    resumed: int,
    quiet: bool,
) -> list[dict[str, Any]]:
    from distributed import as_completed
    from tqdm import tqdm

    rows: list[dict[str, Any]] = []
    shown = not quiet and bool(getattr(sys.stderr, "isatty", lambda: False)())
    last_table = time.perf_counter()
    with tqdm(
        total=resumed + len(futures),
        initial=resumed,
        unit="case",
        desc="sweep ",
        disable=not shown,
        dynamic_ncols=True,
    ) as bar:
        for future in as_completed(futures):
            case = futures[future]
            try:
                row = future.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker: this case's row, no row.json
                row = {
                    "case": case.name,
                    "index": case.index,
                    **case.parameters,
                    "status": "error",
                    "message": f"the worker running it failed: {type(exc).__name__}: {exc}",
                    "wall_time_s": float("nan"),
                    "worker": "",
                }
            rows.append(row)
            bar.set_postfix_str(f"{sum(r['status'] != 'completed' for r in rows)} failed")
            bar.update(1)
            if time.perf_counter() - last_table > TABLE_EVERY_S:
                table.write_table(out_dir, done + rows, spec.parameters)
                last_table = time.perf_counter()
    return rows


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise TowflightError(MISSING_DASK) from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise TowflightError(
                f"--scheduler {scheduler}: cannot connect ({exc}); start one with "
                "`dask scheduler` and workers with `dask worker ADDRESS`"
            ) from None
        with client:
            yield client
        return
    count = workers or os.cpu_count() or 1
    with warnings.catch_warnings():
        # the scheduler's HTTP server moves to a free port when another cluster holds 8787
        # (the dashboard itself is off): nothing the user has to act on
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        cluster = LocalCluster(
            n_workers=count,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=40,  # logging.ERROR: the sweep's own bar and rows say what happens
        )
    with cluster, Client(cluster) as client:
        yield client


def _prepare_folder(spec: SweepSpec, out_dir: Path, resume: bool) -> None:
    record = out_dir / SWEEP_RECORD
    current = tomli_w.dumps({**spec.raw, "base": str(spec.base)})
    if resume:
        if not record.is_file():
            raise TowflightError(
                f"--resume: {out_dir} holds no sweep to resume (no {SWEEP_RECORD})"
            )
        if record.read_text(encoding="utf-8") != current:
            raise TowflightError(
                f"--resume: the sweep file differs from the one {out_dir} was run with "
                f"({record}); resume with the same sweep file, or use another --out"
            )
        return
    if record.exists():
        raise TowflightError(
            f"--out {out_dir}: holds a sweep already; add --resume to finish it, or choose "
            "another folder"
        )
    if out_dir.is_file():
        raise TowflightError(f"--out {out_dir}: is a file, where the sweep's folder goes")
    out_dir.mkdir(parents=True, exist_ok=True)
    record.write_text(current, encoding="utf-8")


def _write_summary(
    spec: SweepSpec, out_dir: Path, outcome: SweepOutcome, scheduler: str | None
) -> None:
    summary = {
        "sweep_file": str(spec.path),
        "base": str(spec.base),
        "kind": spec.kind,
        "design": spec.design,
        "parameters": list(spec.parameters),
        "cases": len(outcome.rows),
        "completed": len(outcome.rows) - outcome.failed,
        "failed": outcome.failed,
        "resumed": outcome.resumed,
        "wall_time_s": round(outcome.wall_time_s, 3),
        "case_wall_time_sum_s": round(
            sum(r["wall_time_s"] for r in outcome.rows if r["wall_time_s"] == r["wall_time_s"]), 3
        ),
        "scheduler": scheduler or "local cluster",
        "workers": outcome.workers,
    }
    (out_dir / SWEEP_SUMMARY).write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")


def is_sweep_folder(folder: Path) -> bool:
    """A sweep's output folder (what ``towflight plot`` draws differently)."""
    return (Path(folder) / SWEEP_RECORD).is_file() and (Path(folder) / table.PARQUET_NAME).is_file()
