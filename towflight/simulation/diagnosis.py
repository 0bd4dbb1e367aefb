"""Honest messages for a time step the solver could not solve (issue 9).

The physics (a slack or vertical cable) is blamed only from a *converged* state: a substep
that converged, or the last time level. A diverged iterate proves nothing about the cable: a
Newton or Broyden step that overshoots can make any tension negative. So when every fallback
fails, the message says that the solver failed, on which step, after which fallbacks, what
the last converged state looked like, and what to try. ``check_cable_state`` is that check
on a converged state: a slack or vertical cable ends the run with the physics' message.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from towflight.cable.step_kernels import SLACK, VERTICAL, domain_violation
from towflight.errors import CableStateError

#: below this |cos(phi)| the cable counts as vertical: (2), (5), (6) divide by cos(phi)
VERTICAL_COS_LIMIT = 1e-3

#: a converged state whose smallest tension is below this fraction of the run's tension scale
#: is reported as close to slack (the likely reason a smaller step still fails)
NEAR_SLACK_FRACTION = 0.02

#: likewise for |cos(phi)| (the vertical singularity of (2), (5), (6))
NEAR_VERTICAL_COS = 0.02


@dataclass(frozen=True)
class ConvergedState:
    """The last state the solver converged to, for the diagnosis.

    Attributes:
        time: s.
        tension: T at the nodes, N.
        depression: phi at the nodes, rad.
        arc_length: s of the nodes, m.
    """

    time: float
    tension: np.ndarray
    depression: np.ndarray
    arc_length: np.ndarray


@dataclass(frozen=True)
class Attempt:
    """One rung of the fallback ladder that failed, and why."""

    name: str
    reason: str


def describe_state(state: ConvergedState, tension_scale: float) -> str:
    """What the last converged state says about the cable, in one sentence."""
    j = int(np.argmin(state.tension))
    cos_phi = np.abs(np.cos(state.depression))
    k = int(np.argmin(cos_phi))
    t_min, c_min = float(state.tension[j]), float(cos_phi[k])
    where = f"the last converged state (t = {state.time:.4f} s)"
    if t_min < NEAR_SLACK_FRACTION * tension_scale:
        return (
            f"{where} has the tension down to {t_min:.3g} N at node {j} "
            f"(s = {state.arc_length[j]:.1f} m, {100 * t_min / tension_scale:.2g} % of the "
            "starting tension): the cable is probably going slack within the step, where "
            "equations (1)-(6) divide by the tension; a gentler manoeuvre or winch schedule, or "
            "a draggier body, keeps it taut"
        )
    if c_min < NEAR_VERTICAL_COS:
        return (
            f"{where} has the cable nearly vertical at node {k} (s = "
            f"{state.arc_length[k]:.1f} m, |cos phi| = {c_min:.3g}), where equations (2), (5) "
            "and (6) divide by cos(phi): the tow is probably too slow for this cable and body"
        )
    return (
        f"{where} is taut and far from vertical (T >= {t_min:.4g} N at node {j}, |cos phi| >= "
        f"{c_min:.2f}), so the physics does not explain the failure"
    )


def step_failure_message(
    step: int,
    start_time: float,
    end_time: float,
    attempts: list[Attempt],
    last_converged: ConvergedState,
    tension_scale: float,
) -> str:
    """The message for a step that failed every fallback."""
    tried = "; ".join(f"{a.name}: {a.reason}" for a in attempts)
    state = describe_state(last_converged, tension_scale)
    return (
        f"the step from t = {start_time:.3f} s to {end_time:.3f} s (step {step}) did not "
        f"converge: the solver failed after every fallback ({tried}). "
        f"{state[0].upper()}{state[1:]}. Try a "
        'smaller dt_s, a smoother schedule, more nodes, or solver.method = "newton"; if a '
        "taut cable still fails, please report it with the scenario file and summary.json"
    )


def check_cable_state(y: np.ndarray, arc_length: np.ndarray, time: float) -> None:
    """Raise CableStateError if the cable is slack or vertical anywhere."""
    tension, depression = y[0], y[2]
    # one compiled pass over the nodes; the messages below only on a violation
    violation = domain_violation(tension, depression, VERTICAL_COS_LIMIT)
    if violation == SLACK:
        j = int(np.argmin(tension))
        raise CableStateError(
            f"the cable went slack at t = {time:.3f} s, node {j} (s = {arc_length[j]:.1f} m, "
            f"T = {tension[j]:.3g} N): equations (1)-(6) divide by the tension, so a slack cable "
            "is outside the model; a gentler manoeuvre, a slower retrieval or a draggier body "
            "keeps it taut"
        )
    if violation == VERTICAL:
        j = int(np.argmin(np.abs(np.cos(depression))))
        raise CableStateError(
            f"the cable became vertical at t = {time:.3f} s, node {j} (s = {arc_length[j]:.1f} m, "
            f"phi = {np.degrees(depression[j]):.2f} deg): equations (2), (5), (6) divide by "
            "cos(phi); the tow is too slow for this cable and body"
        )
