"""Schedules: constants, breakpoints, jumps, the half-cosine blend and exact integrals."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from towflight.schedule import Schedule


def test_constant_everywhere():
    s = Schedule.constant(150.0)
    assert s(-5.0) == s(0.0) == s(1e6) == 150.0
    assert s.breakpoints == ()


def test_constant_outside_range_and_linear_between():
    s = Schedule((10.0, 20.0), (0.0, 10.0))
    assert s(0.0) == 0.0 and s(25.0) == 10.0
    assert s(12.5) == pytest.approx(2.5, abs=1e-12)


def test_repeated_time_is_a_right_continuous_jump():
    turn = Schedule((10.0, 10.0, 94.0, 94.0), (0.0, 0.0748, 0.0748, 0.0))
    assert turn(10.0 - 1e-9) == 0.0
    assert turn(10.0) == 0.0748  # the value after the jump holds at the jump time
    assert turn(50.0) == 0.0748
    assert turn(94.0 - 1e-9) == 0.0748
    assert turn(94.0) == 0.0
    # a full circle: 84 s at 2 pi / 84 rad/s
    assert turn.integral(0.0, 150.0) == pytest.approx(0.0748 * 84.0, rel=1e-14)


def test_cosine_gives_the_papers_retrieval_profile_exactly():
    retrieval = Schedule((10.0, 20.0, 30.0, 40.0), (0.0, -15.0, -15.0, 0.0), "cosine")

    def paper(t):  # section 4 of the paper
        if 10 <= t < 20:
            return -7.5 * (1 - math.cos(math.pi * (t - 10) / 10))
        if 20 <= t < 30:
            return -15.0
        if 30 <= t < 40:
            return -7.5 * (1 - math.cos(math.pi * (t - 40) / 10))
        return 0.0

    for t in np.linspace(0.0, 50.0, 1001):
        assert retrieval(t) == pytest.approx(paper(t), abs=1e-12)
    # 300 m reeled in: 75 + 150 + 75
    assert retrieval.integral(0.0, 50.0) == pytest.approx(-300.0, rel=1e-14)


@pytest.mark.parametrize("interp", ["linear", "cosine"])
def test_integral_matches_quadrature(interp):
    s = Schedule((2.0, 5.0, 5.0, 9.0, 11.0), (1.0, -3.0, 4.0, 4.0, 0.5), interp)
    for a, b in [(0.0, 12.0), (3.0, 4.0), (4.5, 10.2), (-2.0, 1.0), (7.0, 3.0)]:
        lo, hi = min(a, b), max(a, b)
        expected, _ = quad(s, lo, hi, points=[2.0, 5.0, 9.0, 11.0], limit=200, epsabs=1e-13)
        expected = expected if b >= a else -expected
        # quad's own error is ~1e-13; the closed forms are exact to rounding
        assert s.integral(a, b) == pytest.approx(expected, abs=1e-10)


@pytest.mark.parametrize(
    "times, values, interp, message",
    [
        ((1.0, 0.5), (0.0, 1.0), "linear", "non-decreasing"),
        ((1.0, 2.0), (0.0,), "linear", "equal length"),
        ((), (), "linear", "non-empty"),
        ((1.0, 2.0), (0.0, 1.0), "cubic", "interp"),
        ((1.0, float("nan")), (0.0, 1.0), "linear", "finite"),
    ],
)
def test_invalid_schedules_are_refused(times, values, interp, message):
    with pytest.raises(ValueError, match=message):
        Schedule(times, values, interp)


@pytest.mark.parametrize("interp", ["linear", "cosine"])
def test_piece_integral_is_the_integral_of_the_piece_sympy(interp):
    """schedule_kernels.piece_integral against sympy's integral of the piece's value formula."""
    import sympy as sp

    from towflight.schedule_kernels import piece_integral

    t, t0, t1, v0, v1, x = sp.symbols("t t0 t1 v0 v1 x", real=True)
    w = (t - t0) / (t1 - t0)
    if interp == "cosine":
        w = (1 - sp.cos(sp.pi * w)) / 2
    exact = sp.lambdify((t0, t1, v0, v1, x), sp.integrate(v0 + (v1 - v0) * w, (t, t0, x)))
    code = 1.0 if interp == "cosine" else 0.0
    for a, b, va, vb, at in [(10.0, 12.0, 0.0, 0.0748, 11.3), (0.0, 30.0, 5.0, -2.0, 29.0),
                             (-4.0, 7.5, -15.0, 15.0, 0.25)]:  # fmt: skip
        assert piece_integral(code, a, b, va, vb, at) == pytest.approx(
            exact(a, b, va, vb, at), rel=1e-13, abs=1e-13
        )
