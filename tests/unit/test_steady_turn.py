"""The steady turn solved directly (towflight/steady/turn.py, issue 14): against the straight
solver at W = 0, an analytic limit (a weightless, dragless cable: the drogue's circle), the
dynamic scheme started in the turn (no transient) and settling into it from the straight
state, and the command line."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import fsolve

from towflight import assemble, scenario
from towflight.analysis.steady_tow import steady
from towflight.body.drogue import Drogue
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.cli import main
from towflight.environment import Environment
from towflight.simulation import Run
from towflight.simulation.step_system import StepSystem
from towflight.steady.straight import straight_equilibrium
from towflight.steady.turn import Flight, turn_equilibrium

LEVEL_TURN = str(Path(__file__).resolve().parents[2] / "scenarios" / "level-turn.toml")
W = 0.0748


def system_of(sc):
    env = assemble.environment(sc)
    c = sc["cable"]
    return StepSystem(
        assemble.cable(sc),
        graded_arc_lengths(c["length_m"], c["nodes"], c["grading_ratio"]),
        assemble.body(sc, env),
        env,
        assemble.time_levels(sc),
    )


@pytest.mark.parametrize(
    "overrides, climb",
    [([], 0.0), (["body.model=module"], 0.0), ([], 8.0), (["environment.atmosphere=isa"], 0.0)],
)
def test_zero_turn_rate_is_the_straight_equilibrium(overrides, climb):
    """W = 0 through the turn solver is the straight start's discrete equilibrium (level or
    climbing, drogue or module, uniform or standard atmosphere), to the Newton tolerance. In
    the standard atmosphere the turn solver takes the density where the time step does, at
    the half-step depth predictor z + dt w / 2 (towflight/air.py), and the straight start at
    z: the discrete w of ~1e-3 m/s moves the density by ~4e-9, hence the looser bound."""
    sc = scenario.load(LEVEL_TURN, overrides)
    tow = steady(sc, 0.0, climb)
    system = system_of(sc)
    speed = 150.0
    velocity = np.array([math.sqrt(speed**2 - climb**2), 0.0, -climb])
    _, y = system.split(straight_equilibrium(system, velocity))
    cable = tow.cable
    bound = 1e-7 if system.env.layered else 1e-10
    assert np.max(np.abs(cable["tension_N"] - y[0])) < bound * y[0].max()
    assert np.max(np.abs(cable["azimuth_rad"] - y[1])) < bound
    assert np.max(np.abs(cable["depression_rad"] - y[2])) < bound
    assert tow.summary["aircraft_orbit_radius_m"] is None
    assert tow.summary["residual"] < 1e-12


def test_weightless_dragless_cable_gives_the_drogue_circle():
    """Analytic limit: with a cable of no weight and no drag the cable is straight with one
    tension and the drogue flies a circle: m a = T e + D + m g with a = -W^2 r (centripetal),
    |P_aircraft - P_drogue| = L (1 + e T). Solved here by fsolve in (r, lag, depth, T); the
    scheme's discrete rotation differs by O((W dt)^2) ~ 1e-5."""
    env = Environment(air_density=1.22, gravity=9.81)
    cable = CableProperties(mass_per_length=1e-9, drag_coeff_tangential=0.0, drag_coeff_normal=0.0)
    drogue = Drogue(mass=31.0, drag_area=0.05, env=env)
    system = StepSystem(cable, graded_arc_lengths(500.0, 21, 1.15), drogue, env)
    flight = Flight(150.0, 0.1)
    solution = turn_equilibrium(system, flight, 0.1)
    _, y = system.split(solution.x)
    assert np.ptp(y[0]) < 1e-6 * y[0].max()  # one tension along the cable

    radius_a = 150.0 / 0.1
    centre = np.array([0.0, radius_a, 0.0])  # aircraft at the origin heading x

    def balance(unknowns):
        r, lag, depth, tension = unknowns
        angle = -math.pi / 2 - lag  # the aircraft is at -pi/2 on the orbit, the body behind
        body = centre + np.array([r * math.cos(angle), r * math.sin(angle), depth])
        velocity = 0.1 * r * np.array([-math.sin(angle), math.cos(angle), 0.0])
        accel = -(0.1**2) * (body - centre) * np.array([1.0, 1.0, 0.0])
        chord = -body
        e = chord / np.linalg.norm(chord)
        force = tension * e + drogue.drag(velocity) + np.array([0.0, 0.0, drogue.mass * 9.81])
        return [
            *(force - drogue.mass * accel) / 1000.0,
            np.linalg.norm(chord) - 500.0 * (1.0 + cable.compliance * tension),
        ]

    r, lag, depth, tension = fsolve(balance, [1500.0, 0.3, 100.0, 1000.0], xtol=1e-13)
    assert max(np.abs(balance([r, lag, depth, tension]))) < 1e-9
    summary = steady_summary(system, flight, solution.x)
    assert summary["tension_body_end_N"] == pytest.approx(tension, rel=1e-4)
    assert summary["body_orbit_radius_m"] == pytest.approx(r, rel=1e-5)
    assert summary["body_below_aircraft_m"] == pytest.approx(depth, rel=1e-4)
    assert summary["body_lag_angle_rad"] == pytest.approx(lag, rel=1e-4)


def steady_summary(system, flight, x):
    from towflight.analysis.steady_tow import describe

    return describe(system, flight, x)[0]


def tensions(outcome):
    return np.array([[r.tension[-1], r.tension[0]] for r in outcome.records])


@pytest.mark.parametrize(
    "overrides",
    [
        [],
        ["body.model=module"],
        ["solver.time_scheme=generalized_alpha", "cable.axial_damping_N_s=50.0"],
        ["environment.atmosphere=isa", "tow.altitude_m=3000.0"],
    ],
)
def test_a_run_started_in_the_turn_has_no_transient(overrides):
    """A run whose turn rate is W from t = 0 starts at the steady turn and stays there: both
    end tensions within 1e-4 N of the direct solution over 20 steps, where the straight
    start (the old behaviour, given as a disturbance) is off by tens of newtons."""
    sc = scenario.load(LEVEL_TURN, ["duration_s=2.0", f"tow.turn_rate_rad_s={W}", *overrides])
    direct = steady(sc, W).summary
    target = np.array([direct["tension_aircraft_end_N"], direct["tension_body_end_N"]])
    started = tensions(Run(assemble.simulation(sc)).run())
    assert len(started) == 21
    assert np.max(np.abs(started - target)) < 1e-4

    def straight(system, x):
        velocity = np.array([150.0, 0.0, 0.0])
        return straight_equilibrium(system, velocity)

    old = tensions(Run(assemble.simulation(sc), disturbance=straight).run())
    assert np.max(np.abs(old - target)) > 10.0


def settle(duration, overrides=()):
    """The level-turn scenario's turn (entered over 2 s at t = 10 s, a half-cosine) held to
    ``duration``: the run enters it from the straight state, 146 N below the turn's tension."""
    entry = f"{{ times_s = [10.0, 12.0], values = [0.0, {W}], interp = 'cosine' }}"
    sc = scenario.load(
        LEVEL_TURN, [f"duration_s={duration}", f"tow.turn_rate_rad_s={entry}", *overrides]
    )
    direct = steady(sc, W)
    outcome = Run(assemble.simulation(sc)).run()
    time = np.array([r.time for r in outcome.records])
    deviation = np.abs(
        tensions(outcome)
        - [direct.summary["tension_aircraft_end_N"], direct.summary["tension_body_end_N"]]
    ).max(axis=1)
    return time, deviation, direct, outcome.records[-1]


def test_a_dynamic_run_settles_towards_the_steady_turn():
    """CI version: 50 s in the turn. The deviation of both end tensions from the direct
    solution decays (each 10 s window's peak under half the one before) from the turn
    entry's ~150 N to below 0.5 N, and the body's orbit radius agrees to 5 cm (1.3 cm measured)."""
    time, deviation, direct, last = settle(60.0)
    windows = [deviation[(time >= a) & (time < a + 10.0)].max() for a in (20.0, 30.0, 40.0, 50.0)]
    assert deviation.max() > 100.0
    assert all(b < a / 2 for a, b in zip(windows, windows[1:], strict=False)), windows
    assert windows[-1] < 0.5
    psi = W * (last.time - 11.0)  # the half-cosine entry turns as much as 1 s at W
    centre = last.aircraft_position + 150.0 / W * np.array([-math.sin(psi), math.cos(psi), 0.0])
    radius = np.hypot(*(last.body_position - centre)[:2])
    assert radius == pytest.approx(direct.summary["body_orbit_radius_m"], abs=0.05)


@pytest.mark.slow
def test_a_long_dynamic_run_settles_to_the_steady_turn_to_solver_tolerance():
    """Full version: 190 s in the turn; over the last 20 s both end tensions agree with the
    direct solution to 1e-5 N (1e-8 relative; a run started at the steady turn stays within
    4e-6 N of it for 100 s). With generalised-alpha (rho_inf = 0.5): the paper's centred box
    scheme does not damp its highest, unresolved modes, and the turn entry leaves ~1e-3 N
    of them ringing for good (measured: 0.9-1.2e-3 N from 100 s to 200 s)."""
    time, deviation, _, _ = settle(
        200.0, ["solver.time_scheme=generalized_alpha", "solver.rho_infinity=0.5"]
    )
    assert deviation[time >= 180.0].max() < 1e-5


def test_cli_writes_steady_json_and_csv(tmp_path, capsys):
    out = tmp_path / "st"
    code = main(["steady", LEVEL_TURN, "--out", str(out), "--turn-rate-rad-s", str(W)])
    assert code == 0, capsys.readouterr().err
    summary = json.loads((out / "steady.json").read_text())
    for key in (
        "tension_aircraft_end_N",
        "tension_body_end_N",
        "aircraft_orbit_radius_m",
        "body_orbit_radius_m",
        "body_below_aircraft_m",
        "body_lag_angle_rad",
        "body_lag_distance_m",
        "wall_time_s",
        "solver_iterations",
        "residual",
    ):
        assert key in summary
    assert summary["aircraft_orbit_radius_m"] == pytest.approx(150.0 / W)
    # the drogue flies outside the aircraft's circle, behind it (README's level turn)
    assert summary["body_orbit_radius_m"] > summary["aircraft_orbit_radius_m"]
    assert summary["body_lag_angle_rad"] > 0.0
    rows = np.genfromtxt(out / "steady_cable.csv", delimiter=",", names=True)
    assert len(rows) == 31
    assert rows["tension_N"][-1] == pytest.approx(summary["tension_aircraft_end_N"])
    assert rows["orbit_radius_m"][0] == pytest.approx(summary["body_orbit_radius_m"])
    assert np.allclose([rows["x_m"][-1], rows["y_m"][-1], rows["z_m"][-1]], 0.0)


@pytest.mark.parametrize(
    "arguments, named",
    [
        (["--set", "cable.lenght_m=3"], "lenght_m"),
        (["--climb-rate-m-s", "150"], "--climb-rate-m-s"),
        (["--turn-rate-rad-s", "0.05", "--set", "environment.wind_m_s=[5.0, 0.0, 0.0]"], "wind"),
    ],
)
def test_cli_bad_input_exits_2_naming_the_key(tmp_path, capsys, arguments, named):
    code = main(["steady", LEVEL_TURN, "--out", str(tmp_path / "x"), *arguments])
    assert code == 2
    assert named in capsys.readouterr().err
    assert not (tmp_path / "x" / "steady.json").exists()


def test_turning_the_state_turns_the_triad_and_the_module():
    """The relative equilibrium's premise (towflight/steady/turn.py), symbolically: adding
    alpha to the azimuth turns t, n and b by alpha about the fixed vertical, so the velocity
    components on the triad are those of the turned velocity; adding alpha to the yaw of the
    3-2-1 sequence turns the module's axes the same way."""
    import sympy as sp

    from towflight.rotation import body_to_fixed

    theta, phi, alpha = sp.symbols("theta phi alpha", real=True)
    turn = sp.Matrix(
        [[sp.cos(alpha), -sp.sin(alpha), 0], [sp.sin(alpha), sp.cos(alpha), 0], [0, 0, 1]]
    )

    def triad(az):  # cable/equations.py's (t, n, b)
        t = sp.Matrix([-sp.cos(az) * sp.cos(phi), -sp.sin(az) * sp.cos(phi), sp.sin(phi)])
        n = sp.Matrix([sp.cos(az) * sp.sin(phi), sp.sin(az) * sp.sin(phi), sp.cos(phi)])
        b = sp.Matrix([-sp.sin(az), sp.cos(az), 0])
        return t, n, b

    for turned_vector, vector in zip(triad(theta + alpha), triad(theta), strict=True):
        assert sp.simplify(sp.expand_trig(turned_vector - turn * vector)) == sp.zeros(3, 1)
    from towflight.cable.equations import triad as code_triad

    numeric = [np.asarray(v, float) for v in code_triad(np.array(0.7), np.array(0.3))]
    symbolic = [np.array(v.subs({theta: 0.7, phi: 0.3}), float).ravel() for v in triad(theta)]
    assert np.allclose(numeric, symbolic, atol=1e-15)
    a = 0.37
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    rotation = np.asarray(body_to_fixed(0.2, -0.1, 0.05), float).reshape(3, 3)
    turned_rotation = np.asarray(body_to_fixed(0.2 + a, -0.1, 0.05), float).reshape(3, 3)
    assert np.allclose(turned_rotation, rz @ rotation, atol=1e-14)


def test_the_drogue_rates_are_the_fixed_point_of_the_rate_update():
    """relative_history's drogue rate a solves (gamma R + (1 - gamma) I) a = (R - I) V / dt,
    so TimeLevels.new_rate(R V, V, a, dt) = R a: the rate turns with the state."""
    from towflight.numerics.generalized_alpha import TimeLevels
    from towflight.steady.turn import relative_history

    env = Environment(air_density=1.22, gravity=9.81)
    levels = TimeLevels.generalized_alpha(0.5)
    system = StepSystem(
        CableProperties(), graded_arc_lengths(500.0, 11, 1.15), Drogue(31.0, 0.05, env), env, levels
    )
    flight, dt = Flight(150.0, 0.0748), 0.1
    x = turn_equilibrium(system, flight, dt).x
    _, rates = relative_history(system, x, flight, dt)
    _, velocity = system.end_force_and_velocity(system.split(x)[1])
    c, s = math.cos(0.0748 * dt), math.sin(0.0748 * dt)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    new = levels.new_rate(turn @ velocity, velocity, rates, dt)
    assert np.allclose(new, turn @ rates, rtol=1e-12, atol=1e-12)
    # and it is the continuous centripetal acceleration W k x V to first order in W dt:
    # (e^{i a} - 1) / (gamma e^{i a} + 1 - gamma) = i a (1 + i a (1/2 - gamma) + O(a^2)), the
    # generalised-alpha rates being first order at the levels (second at the alpha levels)
    centripetal = 0.0748 * np.cross([0.0, 0.0, 1.0], velocity)
    error = np.linalg.norm(rates - centripetal) / np.linalg.norm(centripetal)
    expected = 0.0748 * dt * abs(levels.gamma - 0.5)
    assert 0.9 * expected < error < 1.1 * expected
