"""`towflight plot` on a sweep folder: a figure per metric against each parameter, and a map
for two parameters (from a table written by table.py, no cluster)."""

from __future__ import annotations

import numpy as np
import pytest

from towflight import cli
from towflight.analysis.sweep.table import write_table
from towflight.errors import TowflightError
from towflight.viz.sweep_plots import write_sweep_figures


def test_sweep_figures_per_metric_and_map(tmp_path):
    rows = []
    for index, (length, rate) in enumerate(
        (a, b) for a in (300.0, 500.0, 700.0) for b in (0.03, 0.06)
    ):
        ok = index != 4
        rows.append(
            {
                "case": f"case-{index:04d}",
                "index": index,
                "cable.length_m": length,
                "tow.turn_rate_rad_s": rate,
                "status": "completed" if ok else "failed",
                "message": "" if ok else "the step solve failed",
                "wall_time_s": 1.0,
                "worker": "tcp://127.0.0.1:1",
                "tension_aircraft_end_max_N": 2.0 * length + 1e4 * rate if ok else None,
                "body_below_aircraft_m": float(np.sqrt(length)) if ok else None,
            }
        )
    write_table(tmp_path, rows, ["cable.length_m", "tow.turn_rate_rad_s"])
    (tmp_path / "sweep.toml").write_text('base = "x.toml"\n')
    assert cli.main(["plot", str(tmp_path)]) == 0
    names = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert names == [
        "sweep_body_below_aircraft_m.png",
        "sweep_map_body_below_aircraft_m.png",
        "sweep_map_tension_aircraft_end_max_N.png",
        "sweep_tension_aircraft_end_max_N.png",
    ]
    assert all((tmp_path / "figures" / n).stat().st_size > 10_000 for n in names)


def test_sweep_folder_without_its_table_says_so(tmp_path):
    (tmp_path / "sweep.toml").write_text('base = "x.toml"\n')
    with pytest.raises(TowflightError, match="--resume"):
        write_sweep_figures(tmp_path)
