"""What a run produces, step by step, and how it is written to a results directory.

Observers (rerun logging, the live viewer, progress) receive one ``StepRecord`` per time level
from the simulation loop; ``RunRecorder`` keeps them all and writes the files described in
docs/results-format.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class StepRecord:
    """The whole system at one time level (fixed frame, SI units).

    Node 0 is the body end (s = 0), the last node the aircraft end (s = L).
    """

    time: float
    arc_length: np.ndarray  # (N,) unstretched s from the body end, m
    position: np.ndarray  # (N, 3) node positions, m
    tension: np.ndarray  # (N,) T, N
    azimuth: np.ndarray  # (N,) theta, rad
    depression: np.ndarray  # (N,) phi, rad
    velocity_tnb: np.ndarray  # (N, 3) u_t, u_n, u_b, m/s
    velocity: np.ndarray  # (N, 3) node velocity in the fixed frame, m/s
    cable_length: float  # unstretched length L, m
    body_position: np.ndarray  # (3,) centre of mass of the body, m
    aircraft_position: np.ndarray  # (3,) tow point, m
    aircraft_velocity: np.ndarray  # (3,) tow point velocity, m/s
    payout_speed: float  # u_c, m/s
    iterations: int  # nonlinear iterations of the step that produced this level
    body_outputs: dict[str, float] = field(default_factory=dict)
    aircraft_outputs: dict[str, float] = field(default_factory=dict)

    @property
    def node_count(self) -> int:
        return int(self.arc_length.shape[0])


class StepObserver(Protocol):
    """Anything that wants to see the run as it goes (called once per time level)."""

    def __call__(self, record: StepRecord) -> None: ...
