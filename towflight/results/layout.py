"""The names of a results folder (docs/results-format.md), shared by its writer and reader."""

from __future__ import annotations

from pathlib import Path

#: the first columns of timeseries.csv, in this order, in every run
CONTRACT_COLUMNS = (
    "time_s",
    "tension_aircraft_end_N",
    "tension_body_end_N",
    "cable_length_m",
    "node_count",
    "aircraft_x_m",
    "aircraft_y_m",
    "aircraft_z_m",
    "body_x_m",
    "body_y_m",
    "body_z_m",
)

#: the per-node arrays of cable/ (besides time_s and node_count)
CABLE_ARRAYS = (
    "arc_length_m",
    "position_m",
    "tension_N",
    "azimuth_rad",
    "depression_rad",
    "velocity_tnb_m_s",
    "velocity_m_s",
)
#: the per-node arrays with three components per node
VECTOR_ARRAYS = ("position_m", "velocity_tnb_m_s", "velocity_m_s")
#: the folder of per-node chunks in a results folder
CABLE_DIR = "cable"
#: the files a run writes into its folder (and a fresh run clears)
RUN_FILES = ("timeseries.csv", "scenario.toml", "summary.json")
#: the folder of the checkpoint a run continues from (checkpoint.py)
CHECKPOINT_DIR = "checkpoint"


def chunk_path(results_dir: Path | str, index: int) -> Path:
    return Path(results_dir) / CABLE_DIR / f"chunk-{index:06d}.npz"


def chunk_paths(results_dir: Path | str) -> list[Path]:
    """The chunk files of a results folder, in time order."""
    return sorted((Path(results_dir) / CABLE_DIR).glob("chunk-[0-9]*.npz"))
