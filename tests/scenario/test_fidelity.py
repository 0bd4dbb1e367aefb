"""Issue 10's edges: material damping, numerical dissipation, the module's order, the payout
boundary. Each test measures a property the code does not set by construction."""

import numpy as np
import pytest

from towflight.analysis.metrics import tension_ripple
from towflight.body.drogue import Drogue
from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.cable.mesh import GradedMesh, graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath
from towflight.winch.schedule import ScheduleWinch

ENV = Environment()
STILL = Schedule.constant(0.0)
TURN_ENTRY = Schedule((1.0, 3.0), (0.0, 0.0748), "cosine")
SPEED_STEP = Schedule((0.5, 0.5), (150.0, 152.0))  # a 2 m/s step at t = 0.5 s


def run(dt, duration, body=None, cable=None, levels=None, speed=None, turn=STILL, payout=STILL):
    tow = PrescribedPath(speed or Schedule.constant(150.0), turn, STILL)
    sim = Simulation(
        cable or CableProperties(),
        graded_arc_lengths(500.0, 31, 1.15),
        body or Drogue(31.0, 0.05, ENV),
        tow,
        ENV,
        dt,
        duration,
        mesh=GradedMesh.for_cable(500.0, 31, 1.15),
        levels=levels or TimeLevels.centred(),
        winch=ScheduleWinch(payout),
    )
    outcome = simulate(sim)
    assert outcome.status == "completed", outcome.message
    return outcome


def series(outcome, name):
    if name == "body":
        return np.array([r.body_position for r in outcome.records])
    return np.array([r.tension[-1] for r in outcome.records])


def orders_in_dt(make_run, names):
    """Orders of the max error over the run against dt/32, for dt = 0.2, 0.1, 0.05, of each
    named series: {name: (orders per halving, errors)}."""
    fine = 0.2 / 32
    reference = make_run(fine)
    errors = {name: [] for name in names}
    for dt in (0.2, 0.1, 0.05):
        stride = int(round(dt / fine))
        coarse = make_run(dt)
        for name in names:
            difference = series(coarse, name) - series(reference, name)[::stride]
            flat = difference.reshape(len(difference), -1)
            errors[name].append(np.max(np.linalg.norm(flat, axis=1)))
    return {name: (np.log2(np.array(e[:-1]) / np.array(e[1:])), e) for name, e in errors.items()}


def test_module_is_second_order_by_default_on_a_turn(measured):
    """The default module scheme (trapezoidal, centred with the box scheme): body position."""
    assert ModuleParameters().time_scheme == "trapezoidal"

    def make(dt):
        return run(dt, 6.0, body=ModuleBody(ModuleParameters(), ENV), turn=TURN_ENTRY)

    orders, errors = orders_in_dt(make, ["body"])["body"]
    measured("module turn, body position order, dt 0.2 -> 0.1", float(orders[0]))
    measured("module turn, body position order, dt 0.1 -> 0.05", float(orders[1]))
    measured("module turn, body position error at dt 0.1, m", float(errors[1]))
    assert np.all(orders >= 1.8), (orders, errors)


def test_generalized_alpha_keeps_second_order_on_a_turn(measured):
    levels = TimeLevels.generalized_alpha(0.5)

    def make(dt):
        return run(dt, 6.0, levels=levels, turn=TURN_ENTRY)

    for name, (orders, errors) in orders_in_dt(make, ["T(L)", "body"]).items():
        measured(f"generalised-alpha 0.5, drogue turn, order in dt, {name}", float(orders[1]))
        assert np.all(orders >= 1.8), (name, orders, errors)


def nyquist_rms(outcome, start, end):
    """RMS of the 2-step sawtooth in T(L): its second difference / 4 (exact for (-1)^n)."""
    time, tension = np.array([r.time for r in outcome.records]), series(outcome, "T(L)")
    sawtooth = (tension[2:] - 2 * tension[1:-1] + tension[:-2]) / 4
    used = (time[1:-1] >= start) & (time[1:-1] < end)
    return float(np.sqrt(np.mean(sawtooth[used] ** 2)))


def test_generalized_alpha_damps_the_nyquist_ringing(measured):
    box = run(0.1, 10.5, speed=SPEED_STEP)
    alpha = run(0.1, 10.5, speed=SPEED_STEP, levels=TimeLevels.generalized_alpha(0.5))
    late_box, late_alpha = nyquist_rms(box, 5.5, 10.0), nyquist_rms(alpha, 5.5, 10.0)
    measured("Nyquist sawtooth rms 5-9.5 s after a speed step, box, N", late_box)
    measured("the same, generalised-alpha 0.5, N", late_alpha)
    # the box scheme keeps it (it loses < 40 % in 5 s), generalised-alpha removes it
    assert late_box > 0.6 * nyquist_rms(box, 1.0, 5.5)
    assert late_alpha < 0.1 * late_box
    # both oscillate about the same new tension: the dissipation leaves the slow physics alone
    late = slice(-46, None)  # the last 4.5 s
    assert np.mean(series(alpha, "T(L)")[late]) == pytest.approx(
        np.mean(series(box, "T(L)")[late]), rel=5e-3
    )


def fast_ripple(outcome, start, length):
    time = np.array([r.time for r in outcome.records])
    return tension_ripple(time, series(outcome, "T(L)"), start, length, 1.0)[0]


def test_material_damping_kills_the_ringing_after_a_speed_step(measured):
    """Kelvin-Voigt c = 4500 N s (zeta 2 % on the first axial mode, 1.0 Hz with the drogue)."""
    elastic = run(0.1, 10.5, speed=SPEED_STEP)
    damped = run(0.1, 10.5, speed=SPEED_STEP, cable=CableProperties(axial_damping=4500.0))
    ratios = {}
    for name, outcome in (("c = 0", elastic), ("c = 4500 N s", damped)):
        early, late = fast_ripple(outcome, 1.0, 4.5), fast_ripple(outcome, 5.5, 4.5)
        measured(f"fast ripple after a 2 m/s step, {name}: 5-9.5 s, N", late)
        ratios[name] = late / early
    measured("fast ripple late/early, c = 0", ratios["c = 0"])
    measured("fast ripple late/early, c = 4500 N s", ratios["c = 4500 N s"])
    assert ratios["c = 4500 N s"] < 0.4 * ratios["c = 0"]
    # the steady state before the step is untouched by damping (it acts on strain rates)
    assert damped.records[0].tension == pytest.approx(elastic.records[0].tension, rel=1e-12)
    late = slice(-46, None)
    assert np.mean(series(damped, "T(L)")[late]) == pytest.approx(
        np.mean(series(elastic, "T(L)")[late]), rel=5e-3
    )


@pytest.mark.parametrize("damping", [0.0, 3000.0])
def test_body_position_from_the_shape_matches_its_velocity_with_payout(damping, measured):
    """Body position from the cable shape minus its start against the time integral of the
    body's own velocity: a compliant line (e = 3e-5 1/N) paid out at 10 m/s for 35 s. The
    shape integrates (1 + strain) t from the tow point; the velocity comes from the cable
    equations and the payout boundary. Dropping the stretch from the boundary (the paper's
    u_c alone) makes them differ by 12 m here; the payout starts with a 2 s cosine ramp so
    that the comparison measures the scheme, not a jump."""
    dt = 0.1
    outcome = run(
        dt,
        35.0,
        cable=CableProperties(compliance=3e-5, axial_damping=damping),
        payout=Schedule((0.0, 2.0), (0.0, 10.0), "cosine"),
    )
    records = outcome.records
    assert records[-1].cable_length == pytest.approx(500.0 + 340.0, abs=1e-6)
    position = np.array([r.body_position for r in records])
    velocity = np.array([r.velocity[0] for r in records])
    integral = np.concatenate(
        [np.zeros((1, 3)), np.cumsum(0.5 * dt * (velocity[1:] + velocity[:-1]), 0)]
    )
    error = float(np.max(np.linalg.norm(position - position[0] - integral, axis=1)))
    measured(f"payout conservation, body shape vs integral of velocity, c = {damping:g}, m", error)
    assert error < 0.05


@pytest.mark.slow
def test_generalized_alpha_and_damping_keep_second_order_with_payout(measured):
    """Turn and payout ramp across a node insertion, compliant damped line (e = 3e-5 1/N,
    c = 3000 N s), generalised-alpha 0.5: the carried rates and strains follow the moving end
    cell and the inserted node. (The box scheme's T(L) converges only at order 0.5-1.6 here:
    the insertion excites its undamped 2-step sawtooth, which generalised-alpha removes.)"""
    levels = TimeLevels.generalized_alpha(0.5)
    cable = CableProperties(compliance=3e-5, axial_damping=3000.0)
    ramp = Schedule((1.0, 3.0), (0.0, 10.0), "cosine")

    def make(dt):
        outcome = run(dt, 8.0, cable=cable, levels=levels, turn=TURN_ENTRY, payout=ramp)
        assert outcome.records[-1].node_count == 32  # the insertion happened
        return outcome

    bounds = {"body": 1.8, "T(L)": 1.7}
    for name, (orders, errors) in orders_in_dt(make, list(bounds)).items():
        bound = bounds[name]
        measured(
            f"generalised-alpha 0.5, payout + insertion, damped, order, {name}", float(orders[1])
        )
        assert np.all(orders >= bound), (name, orders, errors)
