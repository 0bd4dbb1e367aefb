"""The simulation: the step equations, the time loop and its fallback ladder.

- ``step_system``: the equations of one time step (``StepSystem``: body, box-scheme cells,
  aircraft-end rows);
- ``loop``: the time loop (``Simulation``, ``Run``, ``simulate``), its outcome and its state
  for checkpoints;
- ``ladder``: what the loop does with a step the plain solve fails (issue 9);
- ``diagnosis``: honest messages for a step nothing solves, and the slack/vertical check.
"""

from towflight.simulation.ladder import FallbackCounts
from towflight.simulation.loop import LoopState, Run, RunOutcome, Simulation, simulate
from towflight.simulation.step_system import StepSystem

__all__ = [
    "FallbackCounts",
    "LoopState",
    "Run",
    "RunOutcome",
    "Simulation",
    "StepSystem",
    "simulate",
]
