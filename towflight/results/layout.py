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

#: the payout speed u_c column (every run; with a winch model it is the drum's)
PAYOUT_SPEED = "payout_speed_m_s"

#: the winch's columns (winch/base.py ``WinchState.outputs``), in runs with a winch model
WINCH_DRUM_SPEED = "winch_drum_speed_rad_s"
WINCH_MOTOR_TORQUE = "winch_motor_torque_N_m"
WINCH_TENSION = "winch_tension_N"
WINCH_SLIPPING = "winch_slipping"
WINCH_TORQUE_LIMITED = "winch_torque_limited"
WINCH_SPEED_LIMITED = "winch_speed_limited"
WINCH_COLUMNS = (
    WINCH_DRUM_SPEED,
    WINCH_MOTOR_TORQUE,
    WINCH_TENSION,
    WINCH_SLIPPING,
    WINCH_TORQUE_LIMITED,
    WINCH_SPEED_LIMITED,
)

#: the wind (fixed frame, m/s) where the aircraft and the body are, in runs with a wind field:
#: the one spelling of those columns (``at`` is "aircraft" or "body", ``axis`` x, y or z)
WIND_COLUMN = "{at}_wind_{axis}_m_s"
WIND_AIRCRAFT_COLUMNS = tuple(WIND_COLUMN.format(at="aircraft", axis=a) for a in "xyz")
WIND_BODY_COLUMNS = tuple(WIND_COLUMN.format(at="body", axis=a) for a in "xyz")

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


#: the file names' endings of cable/'s chunk files and parts, by format: 1 the node tables in
#: an .npz (towflight before round 7, and records made with their tables), 2 the node states
#: (results/states.py)
SUFFIXES = {1: ".npz", 2: ".bin"}


def chunk_path(results_dir: Path | str, index: int, chunk_format: int = 1) -> Path:
    return Path(results_dir) / CABLE_DIR / f"chunk-{index:06d}{SUFFIXES[chunk_format]}"


def whole_chunk(results_dir: Path | str, index: int) -> Path | None:
    """Chunk ``index``'s whole file, of either format, or None."""
    for chunk_format in SUFFIXES:
        path = chunk_path(results_dir, index, chunk_format)
        if path.is_file():
            return path
    return None


def chunk_format_of(path: Path) -> int:
    """The format of a chunk file or part, by its name's ending."""
    return 2 if path.suffix == SUFFIXES[2] else 1


def chunk_paths(results_dir: Path | str) -> list[Path]:
    """The chunk files of a results folder, in time order."""
    folder = Path(results_dir) / CABLE_DIR
    return sorted(p for suffix in SUFFIXES.values() for p in folder.glob(f"chunk-[0-9]*{suffix}"))


#: the folder (inside cable/) of the open chunk's parts: each flush adds the levels new since
#: the last as one part, so a flush's cost does not grow with the chunk's levels
OPEN_DIR = "open"


def part_path(results_dir: Path | str, index: int, start: int, chunk_format: int = 1) -> Path:
    """The part of chunk ``index`` that starts at the chunk's level ``start``."""
    name = f"chunk-{index:06d}-{start:06d}{SUFFIXES[chunk_format]}"
    return Path(results_dir) / CABLE_DIR / OPEN_DIR / name


def part_paths(results_dir: Path | str) -> list[Path]:
    """The open chunks' parts of a results folder, in time order."""
    folder = Path(results_dir) / CABLE_DIR / OPEN_DIR
    return sorted(
        p for suffix in SUFFIXES.values() for p in folder.glob(f"chunk-[0-9]*-[0-9]*{suffix}")
    )


def part_position(path: Path) -> tuple[int, int]:
    """(chunk index, start level within the chunk) of a part, from its name."""
    _, index, start = path.stem.split("-")
    return int(index), int(start)
