"""The tidy results table of a sweep: DIR/results.csv and DIR/results.parquet, one row per case.

Columns, in order: ``case`` (the case folder's name), ``index``, one column per parameter by
its dotted key, ``status``, ``message``, ``wall_time_s``, ``worker`` (the Dask worker address
that ran the case), then the metrics (the union over the rows, in first-seen order; a case
without a metric has an empty cell / null).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

CSV_NAME = "results.csv"
PARQUET_NAME = "results.parquet"
FIXED_COLUMNS = ("status", "message", "wall_time_s", "worker")


def columns_of(rows: Sequence[dict[str, Any]], parameters: Sequence[str]) -> list[str]:
    """The table's column order: case, index, parameters, status..worker, then metrics."""
    head = ["case", "index", *parameters, *FIXED_COLUMNS]
    metrics: dict[str, None] = {}
    for row in rows:
        for key in row:
            if key not in head:
                metrics.setdefault(key)
    return head + list(metrics)


def write_table(out_dir: Path, rows: Sequence[dict[str, Any]], parameters: Sequence[str]) -> None:
    """Write results.csv and results.parquet (rows sorted by case index)."""
    rows = sorted(rows, key=lambda row: row["index"])
    names = columns_of(rows, parameters)
    with open(out_dir / CSV_NAME, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        for row in rows:
            writer.writerow([_csv_cell(row.get(name)) for name in names])
    arrays = {name: _arrow_column([row.get(name) for row in rows]) for name in names}
    pq.write_table(pa.table(arrays), out_dir / PARQUET_NAME)


def read_table(out_dir: Path) -> dict[str, list[Any]]:
    """results.parquet of a sweep folder as {column: list of values}."""
    return pq.read_table(Path(out_dir) / PARQUET_NAME).to_pydict()


def write_row(case_dir: Path, row: dict[str, Any]) -> None:
    """A case's own row (case_dir/row.json): what ``--resume`` reads back."""
    text = json.dumps(row, indent=2, allow_nan=True)
    tmp = case_dir / "row.json.tmp"
    tmp.write_text(text + "\n", encoding="utf-8")
    tmp.replace(case_dir / "row.json")  # atomic: a killed worker leaves no half row


def read_row(case_dir: Path) -> dict[str, Any] | None:
    """A case's row, None if it has none (not run, or interrupted)."""
    try:
        return json.loads((case_dir / "row.json").read_text(encoding="utf-8"))
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def _csv_cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def _arrow_column(values: list[Any]) -> pa.Array:
    """Numbers as float64 (or int64 when all integers), the rest as strings; None is null."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.array(values, type=pa.int64())
    if present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return pa.array([None if v is None else float(v) for v in values], type=pa.float64())
    return pa.array([None if v is None else str(v) for v in values], type=pa.string())
