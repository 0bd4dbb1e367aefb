"""The winch models (towflight/winch/) against their equations and analytic cases.

The closed loops are derived here with sympy from the drum equation
J d(omega)/dt = T r - tau - c omega (u_c = omega r) and the control laws written in
docs/winch.md; the models are then run standalone against a given tension, a dashpot cable
T = T_0 - Z u_c (the cable's wave impedance Z = sqrt(EA mu): its instantaneous answer to a
change of payout speed) and a spring cable T = k (D - L).
"""

import json
import math

import numpy as np
import pytest
import sympy as sp

from towflight.winch.constant_tension import ConstantTensionWinch, TensionLoop
from towflight.winch.drum import Drum, DrumParameters
from towflight.winch.motor import MotorWinch

#: the paper's cable: EA = 1 / 1.516e-6 N, mu = 0.030 kg/m
IMPEDANCE = math.sqrt(0.030 / 1.516e-6)


class Command:
    """A payout command: ``start`` at t = 0, ``then`` after (a step at the first step)."""

    def __init__(self, start: float, then: float) -> None:
        self.start, self.then = start, then

    def payout_speed(self, time: float) -> float:
        return self.start if time == 0.0 else self.then


def _speed_loop_error_ode():
    """e = u_ref - u for a constant reference with the law of docs/winch.md, unsaturated."""
    t = sp.symbols("t", nonnegative=True)
    J, r, c, T, wn, zeta = sp.symbols("J r c T omega_n zeta", positive=True)
    u = sp.Function("u")(t)
    integral = sp.Function("I")(t)
    u_ref = sp.symbols("u_ref", real=True)
    e = u_ref - u
    accel = 2 * zeta * wn * e + wn**2 * integral  # du_ref/dt = 0
    tau = T * r - c * u / r - J * accel / r  # tension and friction fed forward
    drum = sp.Eq(u.diff(t), r * (T * r - tau - c * u / r) / J)  # J domega/dt, omega = u/r
    return t, u, integral, u_ref, wn, zeta, drum


def test_speed_loop_linearisation_gives_the_chosen_frequency_and_damping():
    t, u, integral, u_ref, wn, zeta, drum = _speed_loop_error_ode()
    s = sp.symbols("s")
    # state (u, I), I' = u_ref - u: the characteristic polynomial of the closed loop
    rhs = sp.Matrix([sp.simplify(drum.rhs), u_ref - u])
    x = sp.Matrix([u, integral])
    A = rhs.jacobian(x)
    char = sp.expand((s * sp.eye(2) - A).det())
    assert sp.simplify(char - (s**2 + 2 * zeta * wn * s + wn**2)) == 0
    # the tension and the friction are cancelled: the drum follows the reference whatever T is
    assert not (rhs.free_symbols & set(sp.symbols("T c J r")))


def test_drum_free_response_matches_the_analytic_second_order_solution():
    """A speed perturbation decays as e'' + 2 zeta omega_n e' + omega_n^2 e = 0 predicts."""
    params = DrumParameters(max_acceleration=1e3, friction=3.0)
    wn, zeta = params.speed_loop_frequency, params.speed_loop_damping
    drum = Drum(params)
    drum.speed = 0.01  # reference 0: e(0) = -0.01, I(0) = 0, so e'(0) = -2 zeta wn e(0)
    ts = sp.symbols("t")
    e = sp.Function("e")
    e0 = -0.01
    sol = sp.dsolve(
        e(ts).diff(ts, 2) + 2 * zeta * wn * e(ts).diff(ts) + wn**2 * e(ts),
        ics={e(0): e0, e(ts).diff(ts).subs(ts, 0): -2 * zeta * wn * e0},
    )
    analytic = sp.lambdify(ts, sol.rhs, "numpy")
    dt, worst = 0.01, 0.0
    for n in range(1, 101):
        drum.advance(0.0, 1500.0, dt)
        worst = max(worst, abs((0.0 - drum.speed) - float(np.real(analytic(n * dt)))))
    print(f"[measured] drum free response: largest error {worst:.2e} m/s of |e0| = 0.01 m/s")
    assert worst < 0.01 * 0.02  # the substeps' Euler error (h = 0.05 / omega_n)
    assert abs(drum.speed) < 1e-4  # and it has decayed


def test_a_step_command_ramps_at_exactly_the_acceleration_limit():
    params = DrumParameters(max_acceleration=2.0)
    winch = MotorWinch(Command(0.0, 10.0), params)
    winch.start(1192.0)
    dt, speeds, paid = 0.1, [0.0], [0.0]
    for n in range(1, 101):
        state = winch.advance(n * dt, 1192.0, dt)
        speeds.append(state.payout_speed)
        paid.append(state.paid_out)
        assert not state.torque_limited and not state.slipping
    rates = np.diff(speeds) / dt
    ramp = np.array(speeds) < 10.0 - 0.1
    assert np.allclose(rates[ramp[1:]], 2.0, rtol=0, atol=1e-9)  # exactly the limit
    assert rates.max() <= 2.0 + 1e-9
    # settles on the command; overshoot of the PI after the ramp below 1 mm/s
    assert max(speeds) < 10.0 + 1e-3 and abs(speeds[-1] - 10.0) < 1e-6
    # paid out: the ramp's 10^2 / (2 a) = 25 m in 5 s, then 10 m/s for 5 s
    assert paid[-1] == pytest.approx(25.0 + 10.0 * (10.0 - 5.0), abs=1e-9)


def test_the_jerk_limit_rounds_the_steps_corners_into_an_s_curve():
    """A step command 0 -> 10 m/s with a_max = 2 m/s^2 and j_max = 4 m/s^3: the reference's
    acceleration rises at j_max for a_max / j_max = 0.5 s, holds a_max, and falls along the
    braking curve a = sqrt(2 j_max (u_cmd - u_ref)) at j_max, so that the reference arrives
    without overshoot after u/a_max + a_max/j_max = 5.5 s (the time-optimal S-curve), having
    paid out 10 (5.5 - 2.75) = 27.5 m (the S-curve is symmetric about its midpoint)."""
    params = DrumParameters(max_acceleration=2.0, max_jerk=4.0)
    drum = Drum(params)
    h = params.substep
    references, rates = [0.0], [0.0]
    for _ in range(int(round(8.0 / h))):
        drum._substep(10.0, 1192.0, h)
        references.append(drum.reference)
        rates.append(drum.reference_rate)
    references, rates = np.array(references), np.array(rates)
    jerk = np.diff(rates) / h
    arrived = h * int(np.argmax(references > 10.0 - 1e-3))
    print(
        f"[measured] S-curve: largest |jerk| {np.abs(jerk).max():.6f} m/s^3, largest rate "
        f"{rates.max():.6f} m/s^2, within 1 mm/s of the command at {arrived:.3f} s, overshoot "
        f"{references.max() - 10.0:.2e} m/s, paid out {drum.paid_out:.4f} m at 8 s"
    )
    assert np.abs(jerk).max() <= 4.0 * (1 + 1e-9)
    assert rates.max() <= 2.0 + 1e-12
    assert arrived == pytest.approx(5.5, abs=0.03)
    assert references.max() <= 10.0 + 1e-9 and references[-1] == pytest.approx(10.0, abs=1e-9)
    # the drum follows the reference (its acceleration fed forward): paid out 27.5 m by
    # 5.5 s, then 10 m/s; the discrete reference leads the continuous curve by one to two
    # substeps (h = 5 ms: the rate is raised before the speed), 10 m/s x 2 h = 0.1 m
    assert drum.paid_out == pytest.approx(27.5 + 10.0 * 2.5, abs=10.0 * 2 * h)


def test_with_a_jerk_limit_a_ramp_is_followed_with_the_lag_of_its_corner():
    """The command ramps at a = 1 m/s^2 (manoeuvre 1's payout ramp) with j_max = 2 m/s^3:
    the reference's acceleration rises to a over a / j_max = 0.5 s and the reference then
    follows the ramp a^2 / (2 j_max) = 0.25 m/s behind it (the braking curve's gap at rate a),
    its acceleration continuous; without the limit it follows at once."""
    for j_max, lag in ((2.0, 0.25), (0.0, 0.0)):
        params = DrumParameters(max_acceleration=2.0, max_jerk=j_max)
        drum, h = Drum(params), params.substep
        jumps = [0.0]  # at rest before the ramp
        for k in range(1, int(round(4.0 / h)) + 1):
            before = drum.reference
            drum._substep(1.0 * k * h, 1000.0, h)
            jumps.append((drum.reference - before) / h)
        # to a h / 2 = 2.5 mm/s (the command is sampled at the substep's end)
        assert 1.0 * 4.0 - drum.reference == pytest.approx(lag, abs=0.51 * 1.0 * h)
        largest = np.abs(np.diff(jumps)).max() / h
        print(
            f"[measured] ramp, j_max {j_max}: lag {4.0 - drum.reference:.5f} m/s, "
            f"largest |jerk| {largest:.3g} m/s^3"
        )
        if j_max:
            assert largest <= j_max * (1 + 1e-9)
        else:
            assert largest > 100.0  # the acceleration switches within one substep


def test_the_drum_state_round_trips_through_a_checkpoint():
    """save_state/restore_state: a winch restored mid-run continues identically (the
    reference's rate under a jerk limit included)."""
    params = DrumParameters(max_acceleration=2.0, max_jerk=3.0)
    first = MotorWinch(Command(0.0, 10.0), params)
    first.start(1192.0)
    for n in range(1, 8):
        first.advance(n * 0.1, 1192.0 - 5.0 * n, 0.1)
    saved = json.loads(json.dumps(first.save_state()))  # as the checkpoint stores it
    second = MotorWinch(Command(0.0, 10.0), params)
    second.start(1192.0)
    assert second.restore_state(saved) == first.current
    for n in range(8, 30):
        assert first.advance(n * 0.1, 1100.0, 0.1) == second.advance(n * 0.1, 1100.0, 0.1)
    loop = ConstantTensionWinch(TensionLoop(), params)
    loop.start(1192.0)
    for n in range(1, 8):
        loop.advance(n * 0.1, 1192.0 + 10.0 * n, 0.1)
    again = ConstantTensionWinch(TensionLoop(), params)
    again.restore_state(json.loads(json.dumps(loop.save_state())))
    for n in range(8, 30):
        assert loop.advance(n * 0.1, 1250.0, 0.1) == again.advance(n * 0.1, 1250.0, 0.1)


def test_the_torque_limit_caps_the_reel_in_acceleration():
    """Reeling in against 1000 N with tau_max = 300 N m: J du/dt / r = T r - tau_max."""
    params = DrumParameters(max_acceleration=1e3, motor_torque_limit=300.0, max_tension=1e4)
    winch = MotorWinch(Command(0.0, -10.0), params)
    winch.start(1000.0)
    r, J = params.radius, params.inertia
    expected = r * (1000.0 * r - 300.0) / J  # -22.5 m/s^2
    state = winch.advance(0.1, 1000.0, 0.1)
    assert state.torque_limited and state.motor_torque == pytest.approx(300.0)
    assert state.payout_speed == pytest.approx(expected * 0.1, rel=1e-12)


@pytest.mark.parametrize("friction", [0.0, 2.0])
def test_above_the_clutch_tension_the_cable_runs_out_where_the_clutch_balances(friction):
    """Dashpot cable T = T_0 - Z u: slipping at T_max, the drum settles where
    T_0 - Z u_s = T_max + (c / r^2) u_s (the clutch torque and friction balance T r)."""
    params = DrumParameters(friction=friction)
    winch = MotorWinch(params=params)
    tension0 = 4000.0
    state = winch.start(tension0)
    dt = 0.01
    for n in range(1, 1001):
        tension = tension0 - IMPEDANCE * state.payout_speed  # the last accepted level
        state = winch.advance(n * dt, tension, dt)
    r = params.radius
    slip_speed = (tension0 - params.max_tension) / (IMPEDANCE + friction / r**2)
    print(f"[measured] slip speed {state.payout_speed:.6f} m/s, analytic {slip_speed:.6f} m/s")
    assert state.slipping
    assert state.motor_torque == pytest.approx(params.clutch_torque)
    assert state.payout_speed == pytest.approx(slip_speed, rel=1e-9)
    # below the clutch tension the drum holds
    winch.start(2900.0)
    held = winch.advance(0.1, 2900.0, 0.1)
    assert not held.slipping and held.payout_speed == pytest.approx(0.0, abs=1e-12)


def test_explicit_staggering_limit_while_slipping():
    """With the tension of the last level, u_{n+1} = u_n + dt (T_0 - Z u_n - T_max) / M:
    the error is multiplied by 1 - dt Z / M per step, stable for dt < 2 M / Z."""
    M, Z, dt = sp.symbols("M Z dt", positive=True)
    factor = 1 - dt * Z / M
    limit = sp.solve(sp.Eq(factor, -1), dt)[0]
    assert sp.simplify(limit - 2 * M / Z) == 0
    params = DrumParameters(inertia=0.1)
    dt_limit = float(limit.subs({M: params.equivalent_mass, Z: IMPEDANCE}))
    slip_speed = (4000.0 - params.max_tension) / IMPEDANCE
    swing = {}
    for ratio in (0.9, 1.1):
        winch = MotorWinch(params=params)
        state = winch.start(4000.0)
        step = ratio * dt_limit
        speeds = []
        for n in range(1, 301):
            tension = 4000.0 - IMPEDANCE * state.payout_speed
            state = winch.advance(n * step, tension, step)
            speeds.append(state.payout_speed)
        swing[ratio] = float(np.ptp(speeds[-50:]))  # the oscillation over the last 50 steps
        if ratio < 1.0:
            assert state.payout_speed == pytest.approx(slip_speed, rel=1e-6)
    print(
        f"[measured] staggering limit 2M/Z = {dt_limit:.4f} s; u_c swing over the last 50 "
        f"steps at 0.9x and 1.1x the limit: {swing[0.9]:.2e}, {swing[1.1]:.3f} m/s"
    )
    assert swing[0.9] < 1e-6
    # past the limit the oscillation grows until the clutch re-engages on each swing: a
    # limit cycle, slipping and holding in turn, that never settles
    assert swing[1.1] > 1e-2


def test_a_tracking_drum_is_deaf_to_the_stale_tension():
    """Tension fed forward: while nothing saturates u_c follows the reference whatever the
    (dashpot) tension does, at a step 5 times the slipping limit."""
    params = DrumParameters()
    dt = 5 * 2 * params.equivalent_mass / IMPEDANCE
    winch = MotorWinch(Command(2.0, 2.0), params)
    state = winch.start(1192.0)
    for n in range(1, 41):
        tension = 1192.0 - IMPEDANCE * state.payout_speed
        state = winch.advance(n * dt, tension, dt)
        assert not state.slipping and not state.torque_limited
    assert state.payout_speed == pytest.approx(2.0, abs=1e-6)


def _tension_loop_polynomial():
    """The closed loop against the damper cable, from the state equations: x = L - L_0,
    x' = u (ideal drum), e = T - T_set = c + a x - b u, the low-pass
    e_f'' + 2 zeta_f w_f e_f' + w_f^2 e_f = w_f^2 e, I' = e_f and u = K_i I."""
    s, a, b, Ki, wf, zf, c = sp.symbols("s a b K_i omega_f zeta_f c", positive=True)
    x, integral, ef, rate = sp.symbols("x I e_f r")
    u = Ki * integral
    e = c + a * x - b * u
    rhs = sp.Matrix([u, ef, rate, wf**2 * (e - ef) - 2 * zf * wf * rate])
    state = sp.Matrix([x, integral, ef, rate])
    char = sp.expand((s * sp.eye(4) - rhs.jacobian(state)).det())
    return char, (s, a, b, Ki, wf, zf, c), rhs, state


def test_tension_loop_linearisation_against_a_damper_cable():
    """T = T_s(L) - b u_c with T_s' = a: the tension error closes at about omega_T, stable
    for omega_T < 2 zeta_f omega_f, and one real root in (0, a/b) is the length's drift (the
    zero dynamics of holding T = T_set), which no gain removes."""
    char, (s, a, b, Ki, wf, zf, c), rhs, state = _tension_loop_polynomial()
    expected = s**2 * (s**2 + 2 * zf * wf * s + wf**2) + Ki * wf**2 * (b * s - a)
    assert sp.simplify(char - sp.expand(expected)) == 0
    # a = 0 (a pure damper): s times a cubic; Hurwitz: A B > C with omega_T = b K_i
    wT = sp.symbols("omega_T", positive=True)
    cubic = sp.Poly(sp.expand((char.subs(a, 0) / s).subs(Ki, wT / b)), s)
    A3, A2, A1, A0 = cubic.all_coeffs()
    assert A3 == 1 and sp.simplify(A2 * A1 - A3 * A0 - wf**2 * (2 * zf * wf - wT)) == 0
    # a > 0: the polynomial is -K_i w_f^2 a < 0 at s = 0 and s^2 (s^2 + ...) > 0 at a/b
    assert sp.simplify(char.subs(s, 0) + Ki * wf**2 * a) == 0
    at_drift = sp.factor(char.subs(s, a / b))
    assert sp.simplify(at_drift - (a / b) ** 2 * ((a / b) ** 2 + 2 * zf * wf * a / b + wf**2)) == 0
    # on the drift mode the tension error is small: e = (a - b s) x at s -> a/b vanishes
    # the defaults against the 500 m drogue tow at 150 m/s (a = 0.89 N/m, b = 15 N s/m)
    loop = TensionLoop()
    values = {
        a: 0.89,
        b: 15.0,
        Ki: loop.integral_gain,
        wf: loop.rolloff,
        zf: loop.damping,
    }
    roots = np.roots([float(co) for co in sp.Poly(char.subs(values), s).all_coeffs()])
    drift = roots[roots.real > 0]
    others = roots[roots.real <= 0]
    lam = 0.89 / 15.0
    print(f"[measured] tension loop roots against the damper: {np.round(roots, 4)}; a/b = {lam}")
    assert len(drift) == 1 and abs(drift[0].imag) < 1e-12 and 0.75 * lam < drift[0].real < lam
    assert others.real.max() < -0.35  # the tension error: time constant under 3 s
    assert loop.frequency < 2 * loop.damping * loop.rolloff


def _lumped_cable_roots(integral_gain, proportional_gain=0.0, rolloff=None, damping=0.7):
    """The closed loop with the lumped cable of docs/winch.md, T/u_c = -k (m s + b) /
    (m s^2 + b s + k) + a/s (k = EA/L = 1320 N/m on 500 m, m = 46 kg, b = 15 N s/m, a =
    0.89 N/m: the stretching mode at 5.4 rad/s, damping ratio 0.03), and the drum's own speed
    loop (10 rad/s, 0.7): the characteristic polynomial's roots."""
    k, m, b, a = 1320.0, 46.0, 15.0, 0.89
    plant_num = np.polysub(np.polymul([k * m, k * b], [1.0, 0.0]), a * np.array([m, b, k]))
    plant_den = np.polymul([1.0, 0.0], [m, b, k])
    drum_num, drum_den = [100.0], [1.0, 14.0, 100.0]
    ctrl_num, ctrl_den = [proportional_gain, integral_gain], [1.0, 0.0]
    if rolloff is not None:
        ctrl_num = np.polymul(ctrl_num, [rolloff**2])
        ctrl_den = np.polymul(ctrl_den, [1.0, 2 * damping * rolloff, rolloff**2])
    num = np.polymul(np.polymul(ctrl_num, drum_num), plant_num)
    den = np.polymul(np.polymul(ctrl_den, drum_den), plant_den)
    return np.roots(np.polyadd(den, num))


def test_the_roll_off_keeps_the_stretching_mode_damped():
    """Against the lumped cable the defaults keep every root but the drift stable and damp
    the stretching mode more than the cable does alone (Re <= -b/(2m)); the same integral
    without its roll-off makes the stretching mode grow."""
    loop = TensionLoop()
    roots = _lumped_cable_roots(loop.integral_gain, rolloff=loop.rolloff, damping=loop.damping)
    unstable = roots[roots.real > 0]
    assert len(unstable) == 1 and unstable[0].real < 0.89 / 15.0 and unstable[0].imag == 0
    stretching = roots[np.abs(roots.imag) > 4.0]
    stretching = stretching[np.abs(stretching.imag) < 6.0]
    print(f"[measured] lumped cable, default loop: {np.round(roots, 3)}")
    assert len(stretching) == 2 and stretching.real.max() < -15.0 / (2 * 46.0)
    bare = _lumped_cable_roots(loop.integral_gain)
    assert ((bare.real > 0) & (np.abs(bare.imag) > 4.0)).sum() == 2


def _run_on_a_damper_cable(setpoint, steady, slope, damper, dt=0.1, duration=40.0):
    """The winch (default drum) on T = T_s(500 m) + a (L - 500 m) - b u_c, advanced as the
    loop advances it (with the last step's tension)."""
    winch = ConstantTensionWinch(TensionLoop(tension_setpoint=setpoint), DrumParameters())
    state = winch.start(steady)
    times, tensions, limited = [], [], []
    for n in range(1, int(round(duration / dt)) + 1):
        tension = steady + slope * (state.paid_out - 0.0) - damper * state.payout_speed
        state = winch.advance(n * dt, tension, dt)
        times.append(n * dt)
        tensions.append(tension)
        limited.append(state.speed_limited)
    return np.array(times), np.array(tensions), np.array(limited), state


def test_constant_tension_holds_until_the_speed_limit_as_the_formula_says():
    """1300 N from T_s = 1192 N (a = 0.89 N/m, b = 15 N s/m): the tension comes within 2 % of
    the set-point within a few seconds, holds it, and the speed limit is reached after
    ln(u_max b / |T_s - T_set|) / (a/b) (a perfect controller's hold time) plus the loop's lag."""
    a, b, u_max = 0.89, 15.0, 15.0
    t, tension, limited, state = _run_on_a_damper_cable(1300.0, 1192.0, a, b)
    inside = np.abs(tension - 1300.0) <= 0.02 * 1300.0
    reached = t[inside][0]
    stop = t[limited][0]
    formula = math.log(u_max * b / 108.0) / (a / b)
    print(
        f"[measured] damper cable: within 2 % at t = {reached:.1f} s, speed limit at "
        f"{stop:.1f} s (formula {formula:.1f} s), held within 2 % over "
        f"{inside[(t >= reached) & (t < stop)].mean():.0%} of it, largest error "
        f"{np.abs(tension[(t >= reached) & (t < stop)] - 1300.0).max():.1f} N"
    )
    assert reached < 8.0
    # an integral following a speed growing at lambda lags by e = b u lambda / omega_T
    # (33 N at u_max): the 2 % band plus that lag bounds the error until the limit
    lag = b * u_max * (a / b) / TensionLoop().frequency
    held = (t >= reached) & (t < stop)
    assert np.abs(tension[held] - 1300.0).max() < 0.02 * 1300.0 + lag
    assert inside[held].mean() > 0.8
    assert formula < stop < formula + reached + 2.0
    assert state.payout_speed == pytest.approx(-u_max, abs=1e-6)  # reeling in


def test_constant_tension_stops_at_its_speed_limit():
    loop = TensionLoop(tension_setpoint=1300.0, max_speed=5.0)
    winch = ConstantTensionWinch(loop, DrumParameters(max_acceleration=20.0))
    state = winch.start(2500.0)
    for n in range(1, 101):
        state = winch.advance(n * 0.1, 2500.0, 0.1)  # a tension it cannot pay out of
    assert state.speed_limited and state.payout_speed == pytest.approx(5.0, abs=1e-9)
