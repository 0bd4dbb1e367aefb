"""The step's predictor (simulation/predictor.py): Lagrange extrapolation from the last levels.

It must reproduce exactly the polynomials of its degree (equal and unequal steps), converge at
its order on a smooth solution, keep the round-4 linear predictor bit for bit, choose the
quadratic in hindsight only where it would have predicted the newest level better, and never
mix levels of another mesh (another node count) into the guess.
"""

from __future__ import annotations

import numpy as np
import pytest

from towflight.simulation import predictor


def _levels(f, t_new: float, times: list[float]):
    """(x_n, past, dt) for levels at ``times`` (newest first) and the new level at t_new."""
    past = tuple((f(t), times[k] - t) for k, t in enumerate(times[1:]))
    return f(times[0]), past, t_new - times[0]


@pytest.mark.parametrize("times", [[0.3, 0.2, 0.1], [0.3, 0.25, 0.05]], ids=["equal", "unequal"])
def test_quadratics_are_extrapolated_exactly(times):
    def f(t):
        return np.array([1.0 + 2.0 * t - 3.0 * t * t, -0.5 * t * t, 7.0])

    x_old, past, dt = _levels(f, 0.42, times)
    np.testing.assert_allclose(predictor.extrapolate(x_old, past, dt), f(0.42), rtol=0, atol=1e-14)
    # with a third level the hindsight keeps the quadratic: it predicted x_n exactly
    x_old, past, dt = _levels(f, 0.42, [*times, times[-1] - 0.07])
    guess = predictor.extrapolate(x_old, past, dt, np.ones(3))
    np.testing.assert_allclose(guess, f(0.42), rtol=0, atol=1e-14)


def test_equal_steps_give_three_minus_three_plus_one():
    rng = np.random.default_rng(1)
    x2, x1, x0 = rng.normal(size=(3, 12))
    guess = predictor.extrapolate(x2, ((x1, 0.1), (x0, 0.1)), 0.1)
    np.testing.assert_allclose(guess, 3 * x2 - 3 * x1 + x0, rtol=1e-13, atol=1e-14)


def test_measured_order_is_three_for_the_quadratic_and_two_for_the_linear():
    """Extrapolating sin(t) one step: the error falls as dt^3 with three levels, dt^2 with
    two (the round-4 predictor)."""

    def error(dt: float, levels: int) -> float:
        times = [1.0 - k * dt for k in range(levels)]
        x_old, past, _ = _levels(lambda t: np.array([np.sin(t)]), 1.0 + dt, times)
        return abs(predictor.extrapolate(x_old, past, dt)[0] - np.sin(1.0 + dt))

    for levels, order in ((3, 3.0), (2, 2.0)):
        e1, e2 = error(0.02, levels), error(0.01, levels)
        assert np.log2(e1 / e2) == pytest.approx(order, abs=0.05)


def test_the_linear_predictor_is_round_fours_bit_for_bit():
    rng = np.random.default_rng(2)
    x_old, x_prev = rng.normal(size=(2, 30))
    guess = predictor.extrapolate(x_old, ((x_prev, 0.1),), 0.05)
    assert guess.tobytes() == (x_old + (0.05 / 0.1) * (x_old - x_prev)).tobytes()


def test_levels_of_another_mesh_are_left_out():
    """A level with another node count ends the history there: the guess uses only the
    levels before it (newest first), and none at all when the newest is another mesh's."""
    x_old, x1, x0 = np.ones(12), np.zeros(12), np.full(12, -1.0)
    other = np.zeros(18)
    assert predictor.extrapolate(x_old, ((other, 0.1), (x0, 0.1)), 0.1) is x_old
    linear = predictor.extrapolate(x_old, ((x1, 0.1), (other, 0.1)), 0.1)
    np.testing.assert_array_equal(linear, np.full(12, 2.0))
    assert predictor.extrapolate(x_old, (), 0.1) is x_old
    # three levels in line: the quadratic term is zero, the guess is the next in line
    np.testing.assert_array_equal(
        predictor.extrapolate(x_old, ((x1, 0.1), (x0, 0.1)), 0.1), np.full(12, 2.0)
    )


def test_the_degree_is_chosen_in_hindsight():
    """A smooth motion keeps the quadratic; one that alternates from step to step (what the
    quadratic amplifies twice as much as the linear guess) gets the linear guess."""
    dt, scales = 0.1, np.array([1.0, 2.0])

    def smooth(t):
        return np.array([np.cos(t), 3.0 * np.sin(2.0 * t)])

    times = [1.0 - k * dt for k in range(4)]
    x_old, past, _ = _levels(smooth, 1.0 + dt, times)
    quadratic = x_old + (x_old - past[0][0]) + ((x_old - past[0][0]) - (past[0][0] - past[1][0]))
    np.testing.assert_allclose(
        predictor.extrapolate(x_old, past, dt, scales), quadratic, rtol=1e-14
    )

    def alternating(t):
        return smooth(t) + 0.05 * np.cos(np.pi * round(t / dt)) * np.array([1.0, -1.0])

    x_old, past, _ = _levels(alternating, 1.0 + dt, times)
    guess = predictor.extrapolate(x_old, past, dt, scales)
    assert guess.tobytes() == (x_old + (dt / dt) * (x_old - past[0][0])).tobytes()
    # the chosen guess is the closer one here: the quadratic would be further off
    new = alternating(1.0 + dt)
    third = x_old + 2.0 * (x_old - past[0][0]) - (past[0][0] - past[1][0])
    assert np.max(np.abs(guess - new)) < np.max(np.abs(third - new))
