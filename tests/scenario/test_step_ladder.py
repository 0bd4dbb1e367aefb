"""The fallback ladder of the time loop (issue 9): Newton restart, step subdivision, honest
failure messages, and the tow point evaluated at the sub-times.

The rungs are forced to fail here (the globalised Broyden solve rarely lets a benign step
reach them), and the result is checked against an independent run: a step solved by
substeps of dt/k must reproduce the run with dt/k at the common levels, which holds only if
the tow point, its schedules, the winch and the mesh are all evaluated at the sub-times.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.cli import main
from towflight.numerics.broyden import ConvergenceError, QuasiNewtonSolver
from towflight.schedule import Schedule
from towflight.simulation import Run
from towflight.towpoint.base import TowPointState, state_within_step
from towflight.towpoint.prescribed import PrescribedPath
from towflight.winch.base import WinchState, winch_within_step
from towflight.winch.motor import MotorWinch
from towflight.winch.schedule import ScheduleWinch


def manoeuvre(dt: float, body: str = "drogue", duration: float = 2.0) -> dict:
    """A turn entered over 0.5 s and a payout ramped to 5 m/s over 1 s on 300 m, 15 equal
    elements: the tow velocity, the winch and (the payout inserts a node at t = 1.78 s) the
    node count all change within the run."""
    return {
        "name": "ladder",
        "duration_s": duration,
        "dt_s": dt,
        "cable": {"length_m": 300.0, "nodes": 15, "grading_ratio": 1.0},
        "body": {"model": body},
        "tow": {
            "speed_m_s": 150.0,
            "turn_rate_rad_s": {"times_s": [0.2, 0.7], "values": [0.0, 0.08], "interp": "cosine"},
            "payout_speed_m_s": {"times_s": [0.0, 1.0], "values": [0.0, 5.0]},
        },
    }


def run(raw: dict, **solver):
    sim = assemble.simulation(scenario_io.validate(raw))
    for key, value in solver.items():
        setattr(sim.solver, key, value)
    return Run(sim).run()


def fail_steps_longer_than(monkeypatch, longest: float) -> None:
    """Make every (sub)step longer than ``longest`` fail, as a step too hard would."""
    solve = Run._solve

    def solve_or_fail(self, x_old, tow_start, tow_new, winch_new, dt, history, method):
        if dt > longest * (1 + 1e-9):
            raise ConvergenceError(f"forced failure of a {dt:g} s step", 1.0)
        return solve(self, x_old, tow_start, tow_new, winch_new, dt, history, method)

    monkeypatch.setattr(Run, "_solve", solve_or_fail)


def assert_same_levels(coarse, fine, stride: int) -> None:
    assert len(coarse.records) == (len(fine.records) - 1) // stride + 1
    for a, b in zip(coarse.records, fine.records[::stride], strict=True):
        assert a.time == pytest.approx(b.time, abs=1e-12)
        assert a.node_count == b.node_count
        assert np.allclose(a.arc_length, b.arc_length, rtol=0, atol=1e-9)
        # both solved to 1e-10 of the row scales: agreement to ~1e-8 relative
        assert np.allclose(a.tension, b.tension, rtol=1e-7, atol=0.0)
        assert np.allclose(a.position, b.position, rtol=0, atol=1e-5)
        assert np.allclose(a.aircraft_position, b.aircraft_position, rtol=0, atol=1e-9)


@pytest.mark.parametrize(("body", "halvings"), [("drogue", 1), ("drogue", 2), ("module", 1)])
def test_subdivided_steps_reproduce_the_run_with_the_smaller_step(monkeypatch, body, halvings):
    dt = 0.1
    fine = run(manoeuvre(dt / 2**halvings, body))
    assert fine.status == "completed", fine.message
    assert fine.records[-1].node_count > fine.records[0].node_count  # the payout remeshed
    fail_steps_longer_than(monkeypatch, dt / 2**halvings)
    coarse = run(manoeuvre(dt, body))
    assert coarse.status == "completed", coarse.message
    steps = coarse.steps
    assert coarse.fallbacks.subdivided_steps == steps
    assert coarse.fallbacks.substeps == steps * 2**halvings
    assert coarse.fallbacks.smallest_substep == pytest.approx(dt / 2**halvings)
    assert coarse.fallbacks.newton_restarts == 0
    # output levels stay every dt_s
    assert [r.time for r in coarse.records] == [round(n * dt, 10) for n in range(steps + 1)]
    assert_same_levels(coarse, fine, 2**halvings)


@pytest.mark.parametrize("first", ["chord", "broyden"])
def test_newton_restart_solves_the_steps_broyden_cannot(monkeypatch, first):
    """The first rung (the default chord iteration, or Broyden's) forced to fail on every
    step: the Newton restart solves them all, as a Newton run does."""
    reference = run(manoeuvre(0.1), method="newton")
    solve = QuasiNewtonSolver.solve

    def first_rung_fails(self, fun, x0, method=None):
        if (method or self.options.method) == first:
            raise ConvergenceError(f"forced failure of {first}", 1.0)
        return solve(self, fun, x0, method)

    monkeypatch.setattr(QuasiNewtonSolver, "solve", first_rung_fails)
    outcome = run(manoeuvre(0.1), method=first)
    assert outcome.status == "completed", outcome.message
    assert outcome.fallbacks.newton_restarts == outcome.steps
    assert outcome.fallbacks.subdivided_steps == 0
    assert_same_levels(outcome, reference, 1)


def test_a_step_that_nothing_solves_is_the_solvers_failure_not_the_cables(monkeypatch):
    """Everything fails after t = 0.53 s: the message says the solver failed, on which step,
    after which fallbacks, and describes the last converged state (a substep at 0.53 s, taut)
    without blaming the cable."""
    solve = Run._solve

    def fails_late(self, x_old, tow_start, tow_new, winch_new, dt, history, method):
        if tow_new.time > 0.53 + 1e-9:
            raise ConvergenceError("forced failure", 0.5)
        return solve(self, x_old, tow_start, tow_new, winch_new, dt, history, method)

    monkeypatch.setattr(Run, "_solve", fails_late)
    outcome = run(manoeuvre(0.1))
    assert outcome.status == "failed"
    message = outcome.message
    assert message.startswith(
        "the step from t = 0.500 s to 0.600 s (step 6) did not converge: the solver failed"
    )
    for rung in ("Chord with line search", "Newton restart", "subdivided down to dt/64"):
        assert rung in message, rung
    assert "last converged state (t = 0.5297 s) is taut" in message  # 0.5 + 19 dt/64
    assert "slack" not in message and "far from vertical" in message
    assert "Try a smaller dt_s" in message
    # what was computed is kept: the levels up to t = 0.5 s
    assert [r.time for r in outcome.records][-1] == pytest.approx(0.5)


def test_prescribed_path_is_exact_inside_its_last_step():
    def path():
        return PrescribedPath(
            Schedule.constant(150.0),
            Schedule((0.0, 0.5), (0.0, 0.1), "cosine"),
            Schedule((0.0, 0.3), (0.0, 4.0)),
        )

    stepped, direct = path(), path()
    start = stepped.advance(0.2, np.zeros(3))
    end = stepped.advance(0.6, np.zeros(3))
    direct.advance(0.2, np.zeros(3))
    inside = direct.advance(0.45, np.zeros(3))
    sub = state_within_step(stepped, start, end, 0.45)
    assert np.allclose(sub.position, inside.position, rtol=0, atol=1e-10)
    assert np.allclose(sub.velocity, inside.velocity, rtol=0, atol=1e-12)


def test_the_payout_schedule_is_exact_inside_its_last_step():
    """The schedule winch, like the prescribed path, is a function of time: a substep sees
    u_c and the exact integral at its own time, not an interpolation."""
    winch = ScheduleWinch(Schedule((0.0, 0.4), (0.0, 8.0)))
    start = winch.advance(0.2, 1000.0, 0.2)
    end = winch.advance(0.6, 1000.0, 0.4)
    sub = winch_within_step(winch, start, end, 0.45)
    assert sub.payout_speed == pytest.approx(8.0, abs=1e-12)
    assert sub.paid_out == pytest.approx(0.5 * 8.0 * 0.4 + 8.0 * 0.05, abs=1e-12)


def test_a_flown_tow_point_is_interpolated_within_the_step_it_flew():
    """A tow point without ``state_at`` (the JSBSim aircraft) is not flown again for the
    substeps: its motion over the step it flew is interpolated linearly."""

    class Flown:
        pass

    start = TowPointState(1.0, np.array([0.0, 0.0, 0.0]), np.array([150.0, 0.0, 0.0]))
    end = TowPointState(1.1, np.array([15.0, 1.0, 0.0]), np.array([149.0, 2.0, 0.0]))
    sub = state_within_step(Flown(), start, end, 1.025)
    assert np.allclose(sub.position, [3.75, 0.25, 0.0])
    assert np.allclose(sub.velocity, [149.75, 0.5, 0.0])
    assert sub.time == 1.025


def test_a_drum_is_interpolated_within_the_step_it_was_advanced_over():
    """A dynamic winch (the motor's drum) is advanced once per step; a substep sees u_c and
    the paid-out length interpolated linearly between the levels, the rest of the state of
    the step's end."""
    start = WinchState(1.0, 2.0, 5.0, 2.0 / 0.15, 150.0, 1000.0)
    end = WinchState(1.1, 3.0, 5.25, 3.0 / 0.15, 140.0, 990.0, slipping=True)
    sub = winch_within_step(MotorWinch(), start, end, 1.025)
    assert sub.payout_speed == pytest.approx(2.25) and sub.paid_out == pytest.approx(5.0625)
    assert sub.time == 1.025 and sub.slipping and sub.motor_torque == 140.0


def test_summary_and_command_line_report_the_fallbacks(monkeypatch, tmp_path, capsys):
    fail_steps_longer_than(monkeypatch, 0.05)
    path = tmp_path / "ladder.toml"
    path.write_text(
        'name = "ladder"\nduration_s = 0.5\ndt_s = 0.1\n[cable]\nlength_m = 300.0\nnodes = 15\n'
    )
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    assert code == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["fallback_steps_subdivided"] == 5
    assert summary["fallback_substeps"] == 10
    assert summary["fallback_steps_newton"] == 0
    assert summary["fallback_smallest_substep_s"] == pytest.approx(0.05)
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if "fallback" in line]
    assert len(lines) == 1, out
    assert "5 of 5 steps needed a fallback" in lines[0]
