"""The columns the measures read, and what they share.

The columns are those of ``timeseries.csv`` (``time_s``, ``tension_aircraft_end_N``,
``body_x_m``, ...), as a dict of arrays (``results.load_timeseries``) or anything indexable by
column name (a pandas DataFrame). SI units throughout; z points down, so a depth is a positive
z difference.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

#: a tolerance on times (the runs' times are multiples of dt, computed as n * dt)
TIME_EPS = 1e-9

Columns = Mapping[str, Any]


def column(columns: Columns, name: str) -> np.ndarray:
    """The column ``name`` as an array of floats."""
    return np.asarray(columns[name], dtype=float)


def max_or_nan(values: np.ndarray) -> float:
    """The largest of ``values``; NaN if there are none."""
    return float(np.max(values)) if np.size(values) else math.nan
