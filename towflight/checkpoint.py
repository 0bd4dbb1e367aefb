"""Checkpoints: what a run needs to continue, written with every flush of its results.

A results folder's ``checkpoint/`` holds ``tow_forces.f64`` (the force on the tow point at
every step, three float64 each, appended) and ``state.bin`` (replaced atomically after the
flush it belongs to; one line of JSON, then the arrays' bytes: ``write_state``): the loop's
state (``simulation.LoopState``: unknowns, the predictor's past levels, the mesh, the
solver's scales, the statistics), the solver's kept LU and staleness
(``QuasiNewtonSolver.save_state``), the cable's and body's history (strain and carried rates),
the winch's state (``Winch.save_state``: drum speed, reference, integrals; JSON, whose floats
round-trip exactly) and where the results files stood (levels, bytes of
timeseries.csv). A resumed run re-flies the tow point from t = 0 with the recorded forces
(every driver is deterministic), restores the rest, truncates the files to the checkpoint and
continues: it ends with the same files, byte for byte, as a run never interrupted.
A completed run removes its checkpoint.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from towflight.cable.history import CableHistory
from towflight.errors import TowflightError
from towflight.results import CHECKPOINT_DIR
from towflight.results.writer import append_bytes, atomic_write_bytes
from towflight.simulation import FallbackCounts, LoopState

FORCES = "tow_forces.f64"
STATE = "state.bin"
#: the state file of formats 1-3 (an .npz: 2 ms of zip members at every flush)
OLD_STATE = "state.npz"
FORMAT = 5  # 3: the winch's state; 4: state.bin; 5: the predictor's levels (past_level_k)


def write_state(path: Path, arrays: dict[str, np.ndarray], header: dict[str, Any]) -> None:
    """``header`` and where each array lies as one line of JSON, then the arrays' bytes (C
    order, little-endian), written atomically. A tenth of an .npz's cost for ~20 small
    arrays: no zip member and no .npy header for each."""
    index, pieces, offset = {}, [], 0
    for name, value in arrays.items():
        value = np.asarray(value, dtype=value.dtype.newbyteorder("<"), order="C")
        index[name] = [value.dtype.str, list(value.shape), offset]
        pieces.append(value.tobytes())
        offset += value.nbytes
    line = json.dumps({**header, "arrays": index}).encode() + b"\n"
    atomic_write_bytes(path, line + b"".join(pieces))


def read_state(path: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The arrays and the header of a ``write_state`` file."""
    data = path.read_bytes()
    end = data.index(b"\n") + 1
    header = json.loads(data[:end])
    arrays = {}
    for name, (dtype, shape, offset) in header.pop("arrays").items():
        count = int(np.prod(shape, dtype=np.int64))
        values = np.frombuffer(data, dtype=dtype, count=count, offset=end + offset)
        arrays[name] = values.reshape(shape).astype(np.dtype(dtype).newbyteorder("="))
    return arrays, header


class Checkpointer:
    """Appends the tow forces and replaces the state file (called after each flush)."""

    def __init__(self, out: Path) -> None:
        self.folder = Path(out) / CHECKPOINT_DIR
        self.folder.mkdir(parents=True, exist_ok=True)
        self.forces_written = 0

    def resume_from(self, forces: int) -> None:
        """Continue a checkpoint that holds ``forces`` forces (drop any written after it)."""
        # a checkpoint at t = 0 has no force yet, and no file
        fd = os.open(self.folder / FORCES, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            os.ftruncate(fd, forces * 24)
        finally:
            os.close(fd)
        self.forces_written = forces

    def save(
        self,
        state: LoopState,
        tow_forces: list[np.ndarray],
        solver_state: dict[str, np.ndarray],
        files: dict[str, Any],
    ) -> None:
        if tow_forces:
            data = np.ascontiguousarray(np.array(tow_forces, dtype="<f8")).tobytes()
            append_bytes(self.folder / FORCES, data)
            self.forces_written += len(tow_forces)
        if self.forces_written != state.step:
            raise TowflightError(
                f"checkpoint: {self.forces_written} tow forces for {state.step} steps"
            )
        arrays: dict[str, np.ndarray] = {
            "x": state.x,
            "arc_length": state.arc_length,
            "numbers": np.array(
                [state.tension_scale, state.speed, state.solver_dt], dtype=float
            ),  # exact: float64 round trip
            "counts": np.array(
                [state.step, state.iterations_sum, state.iterations_max, state.jacobians],
                dtype=np.int64,
            ),
        }
        for k, level in enumerate(state.past_levels):
            arrays[f"past_level_{k}"] = level
        if state.history is not None:
            history = state.history
            arrays |= {
                "history_strain": history.strain,
                "history_strain_rate": history.strain_rate,
                "history_node_rates": history.node_rates,
                "history_end_speed": np.array(history.end_speed, dtype=float),
            }
        if state.body_rates is not None:
            arrays["body_rates"] = state.body_rates
        arrays |= {f"solver_{k}": np.asarray(v) for k, v in solver_state.items()}
        header = {
            "format": FORMAT,
            "files": files,
            "fallbacks": vars(state.fallbacks),
            "winch": state.winch,  # JSON: its floats round-trip exactly
        }
        write_state(self.folder / STATE, arrays, header)

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def _count(arrays: dict[str, np.ndarray], prefix: str) -> int:
    """How many of prefix0, prefix1, ... ``arrays`` holds (the first missing ends them)."""
    count = 0
    while f"{prefix}{count}" in arrays:
        count += 1
    return count


def load(out: Path) -> tuple[LoopState, np.ndarray, dict[str, np.ndarray], dict[str, Any]]:
    """The last checkpoint of a results folder: (loop state, tow forces, solver state, files).

    Raises TowflightError when there is none (never written, or the run completed).
    """
    folder = Path(out) / CHECKPOINT_DIR
    path = folder / STATE
    if not path.is_file() and (folder / OLD_STATE).is_file():
        raise TowflightError(
            f"{folder / OLD_STATE}: a checkpoint of an earlier towflight (format 1-3); run "
            "again without --resume"
        )
    if not path.is_file():
        raise TowflightError(
            f"{out}: no checkpoint to resume from (the run completed, or stopped before its "
            "first flush); run it again without --resume"
        )
    try:
        arrays, header = read_state(path)
        files = header["files"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise TowflightError(f"{path}: unreadable checkpoint ({exc})") from None
    if header.get("format") != FORMAT:
        raise TowflightError(
            f"{path}: a checkpoint of format {header.get('format')}, written by another "
            f"towflight (this one reads format {FORMAT}); run again without --resume"
        )
    step, iterations_sum, iterations_max, jacobians = (int(v) for v in arrays["counts"])
    tension_scale, speed, solver_dt = (float(v) for v in arrays["numbers"])
    history = None
    if "history_strain" in arrays:
        history = CableHistory(
            strain=arrays["history_strain"],
            strain_rate=arrays["history_strain_rate"],
            node_rates=arrays["history_node_rates"],
            end_speed=float(arrays["history_end_speed"]),
        )
    state = LoopState(
        step=step,
        x=arrays["x"],
        past_levels=tuple(arrays[f"past_level_{k}"] for k in range(_count(arrays, "past_level_"))),
        arc_length=arrays["arc_length"],
        history=history,
        body_rates=arrays.get("body_rates"),
        solver_dt=solver_dt,
        tension_scale=tension_scale,
        speed=speed,
        iterations_sum=iterations_sum,
        iterations_max=iterations_max,
        jacobians=jacobians,
        fallbacks=FallbackCounts(**header["fallbacks"]),
        winch=header["winch"],
    )
    solver_state = {k[len("solver_") :]: v for k, v in arrays.items() if k.startswith("solver_")}
    raw = np.fromfile(folder / FORCES, dtype="<f8") if (folder / FORCES).is_file() else []
    raw = np.asarray(raw, dtype=float)
    if raw.size < 3 * step:
        raise TowflightError(f"{folder / FORCES}: {raw.size // 3} tow forces for {step} steps")
    forces = raw[: 3 * step].reshape(step, 3)
    return state, forces, solver_state, files
