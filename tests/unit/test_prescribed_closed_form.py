"""The prescribed path's closed-form displacement on steady pieces (towpoint/prescribed.py).

Where speed, climb rate and turn rate are constant the position is integrated in closed form,
(b - a) h (cos, sin)(psi_a + Delta/2) sinc(Delta/2) with Delta = Omega (b - a); elsewhere by
the 5-point Gauss rule. Checked: the formula against the integral (sympy), the path's steps
against an independent fine quadrature of the same velocity (scipy), the straight-line limit,
and which pieces count as steady.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from towflight.schedule import Schedule
from towflight.towpoint.prescribed import PrescribedPath

ZERO = np.zeros(3)


def test_the_closed_form_is_the_integral_of_the_velocity():
    a, b, h, omega, psi_a = sp.symbols("a b h Omega psi_a", real=True)
    delta = omega * (b - a)
    sinc = sp.sin(delta / 2) / (delta / 2)
    closed_x = h * (b - a) * sp.cos(psi_a + delta / 2) * sinc
    closed_y = h * (b - a) * sp.sin(psi_a + delta / 2) * sinc
    # an antiderivative in b that vanishes at b = a is the integral from a to b: its
    # derivative is the velocity at b, whose heading is psi_a + Omega (b - a)
    for closed, velocity in (
        (closed_x, h * sp.cos(psi_a + delta)),
        (closed_y, h * sp.sin(psi_a + delta)),
    ):
        assert sp.expand(sp.expand_trig(sp.diff(closed, b) - velocity).rewrite(sp.exp)) == 0
        assert sp.limit(closed, b, a) == 0
    # the straight line, Omega -> 0: sinc -> 1
    assert sp.limit(closed_x, omega, 0) == h * (b - a) * sp.cos(psi_a)
    assert sp.limit(closed_y, omega, 0) == h * (b - a) * sp.sin(psi_a)


def _fine_displacement(path: PrescribedPath, t0: float, t1: float) -> np.ndarray:
    """The velocity's integral by scipy's adaptive quadrature, an independent integrator."""
    from scipy.integrate import quad

    breaks = [b for b in path._breaks if t0 < b < t1]
    return np.array(
        [
            quad(lambda t, k=k: path.velocity(t)[k], t0, t1, points=breaks or None, epsabs=1e-12)[0]
            for k in range(3)
        ]
    )


@pytest.mark.parametrize(
    "turn",
    [
        Schedule((3.0, 8.0), (0.0, 0.0748), "cosine"),  # an entry like vs_moordyn.toml's
        Schedule((1.0, 1.0), (0.0, -0.3)),  # a step to a tight left turn
        Schedule((2.0, 2.05), (0.0, 1e-9)),  # a turn too slow to be told from straight
    ],
)
def test_steps_agree_with_an_independent_quadrature(turn, measured):
    climb = Schedule((5.0, 6.0), (0.0, 4.0))
    path = PrescribedPath(Schedule.constant(150.0), turn, climb)
    worst, position = 0.0, np.zeros(3)
    for n in range(1, 101):
        t0, t1 = round(0.1 * (n - 1), 10), round(0.1 * n, 10)
        state = path.advance(t1, ZERO)
        position = position + _fine_displacement(path, t0, t1)
        worst = max(worst, float(np.max(np.abs(state.position - position))))
    measured(f"prescribed path vs quad over 10 s, max |dR| (m), {turn.values[-1]}", worst)
    assert worst < 1e-9  # 1.5 km flown: the quadratures' tolerance, not the model's


def test_straight_and_level_is_exact_and_a_steady_turn_closes_its_circle():
    straight = PrescribedPath(
        Schedule.constant(150.0), Schedule.constant(0.0), Schedule.constant(0.0)
    )
    for n in range(1, 11):
        state = straight.advance(round(0.1 * n, 10), ZERO)
    assert state.position.tolist() == [150.0, 0.0, 0.0]  # no rounding at all
    rate = 2 * math.pi / 84.0
    circle = PrescribedPath(
        Schedule.constant(150.0), Schedule.constant(rate), Schedule.constant(0.0)
    )
    for n in range(1, 841):
        state = circle.advance(round(0.1 * n, 10), ZERO)
    # one full circle of radius V / Omega = 2005 m, 840 steps: back where it started
    assert np.max(np.abs(state.position)) < 1e-9


def test_steady_pieces_are_those_where_all_three_schedules_are_constant():
    path = PrescribedPath(
        Schedule((5.0, 20.0), (150.0, 120.0)),
        Schedule((10.0, 12.0, 93.0, 95.0), (0.0, 0.0748, 0.0748, 0.0), "cosine"),
        Schedule.constant(2.0),
    )
    assert path._breaks == [5.0, 10.0, 12.0, 20.0, 93.0, 95.0]
    steady = [flight is not None for flight in path._steady]
    # (-inf, 5) (5, 10) (10, 12) (12, 20) (20, 93) (93, 95) (95, inf)
    assert steady == [True, False, False, False, True, False, True]
    horizontal, turn_rate, climb = path._steady[4]
    assert (horizontal, turn_rate, climb) == (math.sqrt(120.0**2 - 4.0), 0.0748, 2.0)
