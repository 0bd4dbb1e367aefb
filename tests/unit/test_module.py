"""The six-degree-of-freedom towed module: modes, equilibrium, residual, time schemes."""

import dataclasses
import math

import numpy as np
import pytest
import scipy.optimize
from scipy.integrate import solve_ivp

from towflight.body.base import TowedBody
from towflight.body.linear_analysis import free_body_matrices, oscillatory_mode
from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.environment import Environment
from towflight.errors import ModelError, TowflightError
from towflight.rotation import body_to_fixed

RHO = 1.22
G = 9.81
U1 = 150.0
LEVEL = np.array([U1, 0.0, 0.0])


def _dimensional(params: ModuleParameters) -> dict[str, float]:
    """Etkin's dimensional derivatives from the coefficients, written out independently of
    LinearAerodynamics.from_coefficients."""
    s, l_ref, u1 = params.reference_area_m2, params.reference_length_m, params.reference_speed_m_s
    q_bar = 0.5 * RHO * u1**2
    return {
        "drag": q_bar * s * params.drag_coefficient,
        "x_u": -RHO * u1 * s * params.drag_coefficient,
        "z_w": q_bar * s * params.cz_alpha_per_rad / u1,
        "m_w": q_bar * s * l_ref * params.cm_alpha_per_rad / u1,
        "z_q": q_bar * s * l_ref * params.cz_q * l_ref / (2 * u1) / l_ref,
        "m_q": q_bar * s * l_ref * params.cm_q * l_ref / (2 * u1),
        "y_v": q_bar * s * params.cy_beta_per_rad / u1,
        "n_v": q_bar * s * l_ref * params.cn_beta_per_rad / u1,
        "y_r": q_bar * s * params.cy_r * l_ref / (2 * u1),
        "n_r": q_bar * s * l_ref * params.cn_r * l_ref / (2 * u1),
        "l_p": q_bar * s * l_ref * params.cl_p * l_ref / (2 * u1),
        "z_wdot": -params.added_mass_kg,
    }


def test_module_satisfies_the_body_protocol():
    body: TowedBody = ModuleBody()
    assert body.n_states == 9
    assert body.state_scales().shape == (9,)
    outputs = body.outputs(np.arange(9.0))
    assert outputs == {
        "body_roll_rad": 8.0,
        "body_pitch_rad": 7.0,
        "body_yaw_rad": 6.0,
        "body_p_rad_s": 3.0,
        "body_q_rad_s": 4.0,
        "body_r_rad_s": 5.0,
    }


def test_default_module_is_statically_stable_and_damped():
    d = ModuleBody().aerodynamics.derivatives
    assert d.m_w < 0 and d.n_v > 0  # static stability in pitch and yaw (Etkin's signs)
    assert d.m_q < 0 and d.n_r < 0 and d.l_p < 0  # damping in pitch, yaw and roll
    a_long, a_lat = free_body_matrices()
    # every mode decays or is neutral (the attitude integrators have zero eigenvalues)
    assert np.all(np.linalg.eigvals(a_long).real < 1e-9)
    assert np.all(np.linalg.eigvals(a_lat).real < 1e-9)


def test_default_module_drag_dominates_the_cable_drag():
    """The paper's 500 m cable at 150 m/s has nearly equal end tensions, so the module's drag
    must be several times the cable's. The long cable lies near its critical angle, where
    the normal drag balances the normal component of the cable weight."""
    diameter, c_n, c_t, mu, length = 0.002, 0.5, 0.01, 0.030, 500.0
    q_bar = 0.5 * RHO * U1**2
    critical = scipy.optimize.brentq(
        lambda phi: mu * G * math.cos(phi) - q_bar * diameter * c_n * math.sin(phi) ** 2, 1e-6, 1.5
    )
    normal = q_bar * diameter * c_n * math.sin(critical) ** 2 * length
    tangential = q_bar * math.pi * diameter * c_t * math.cos(critical) ** 2 * length
    body_drag = -ModuleBody().aerodynamics.steady_force_x
    assert body_drag / (normal + tangential) > 3.0
    # and the tension gain along the cable (tangential load) stays below a quarter of the
    # body-end tension: "only slightly higher at the aircraft end"
    tension = math.hypot(body_drag, 31.0 * G)
    assert (tangential + mu * G * math.sin(critical) * length) / tension < 0.25


def test_free_body_matrices_are_etkins_short_period_and_dutch_roll_matrices():
    """The finite-difference linearisation against Etkin's analytic matrices (speed held):
    with the apparent mass, m' = m - Z_wdot divides the heave equation."""
    params = ModuleParameters()
    d = _dimensional(params)
    m, iyy = params.mass_kg, params.iyy_kg_m2
    m_heave = m - d["z_wdot"]
    a_long, a_lat = free_body_matrices(params)
    short_period = np.array(
        [
            [d["z_w"] / m_heave, (d["z_q"] + m * U1) / m_heave],
            [d["m_w"] / iyy, d["m_q"] / iyy],  # M_wdot = 0 for the default module
        ]
    )
    # central differences of a nearly linear function: relative error ~1e-8
    np.testing.assert_allclose(a_long[1:3, 1:3], short_period, rtol=1e-6)
    assert a_long[0, 0] == pytest.approx(d["x_u"] / m, rel=1e-6)
    dutch_roll = np.array(
        [
            [d["y_v"] / m_heave, (d["y_r"] - m * U1) / m_heave],
            [d["n_v"] / params.izz_kg_m2, d["n_r"] / params.izz_kg_m2],
        ]
    )
    np.testing.assert_allclose(a_lat[np.ix_([0, 2], [0, 2])], dutch_roll, rtol=1e-6)
    assert a_lat[1, 1] == pytest.approx(d["l_p"] / params.ixx_kg_m2, rel=1e-6)


def _zero_crossings(sol, t_end: float, component: int) -> np.ndarray:
    grid = np.linspace(0.0, t_end, 20001)
    values = sol.sol(grid)[component]
    roots = []
    for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
        roots.append(
            scipy.optimize.brentq(lambda t: sol.sol(t)[component], grid[k], grid[k + 1], xtol=1e-13)
        )
    return np.array(roots)


@pytest.mark.parametrize(
    ("disturbed", "observed", "matrix_index"),
    [(2, 4, 0), (1, 5, 1)],  # w -> q: short period; v -> r: Dutch roll
    ids=["short_period", "dutch_roll"],
)
def test_free_flight_oscillation_matches_the_eigenvalues(disturbed, observed, matrix_index):
    """Release the free module (no gravity, thrust holding the speed) with a 1 m/s incidence
    disturbance (0.4 deg) and time the response's zero crossings: half the damped period."""
    body = ModuleBody(environment=Environment(gravity=0.0))
    thrust = np.array([-body.aerodynamics.steady_force_x, 0.0, 0.0])
    state0 = np.zeros(9)
    state0[0] = U1
    state0[disturbed] = 1.0
    t_end = 1.5  # about 4.5 periods; the amplitude decays by e^-4 and stays well resolved
    sol = solve_ivp(
        lambda _t, y: body.state_derivative(y, extra_body_force=thrust),
        (0.0, t_end),
        state0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-12,
        dense_output=True,
    )
    assert sol.success
    crossings = _zero_crossings(sol, t_end, observed)
    assert crossings.size >= 6
    measured_damped = math.pi / np.mean(np.diff(crossings))
    # the decay rate from successive extrema (log decrement over half periods)
    grid = np.linspace(0.0, t_end, 20001)
    values = sol.sol(grid)[observed]
    # the largest |value| between successive zero crossings: one extremum per half period
    peaks = [
        np.max(np.abs(values[(grid > a) & (grid < b)]))
        for a, b in zip(crossings[:-1], crossings[1:], strict=True)
    ]
    half_period = np.mean(np.diff(crossings))
    measured_decay = -np.polyfit(np.arange(len(peaks)) * half_period, np.log(peaks), 1)[0]

    matrix = free_body_matrices()[matrix_index]
    natural, damping = oscillatory_mode(matrix)
    damped = natural * math.sqrt(1 - damping**2)
    # a 0.4 deg disturbance shifts the frequency by O(alpha^2) ~ 1e-5 (the nonlinear
    # kinematics) and the integration error is ~1e-9; 1e-4 still catches a wrong derivative
    # or inertia (a 1 % change in M_w moves the frequency by 0.5 %)
    assert measured_damped == pytest.approx(damped, rel=1e-4)
    # peaks are read off a 75 us grid: relative error (omega dt)^2 / 2 ~ 1e-6 per peak, plus
    # the O(alpha^2) nonlinearity; 1e-3 on the fitted decay rate is ample for both
    assert measured_decay == pytest.approx(damping * natural, rel=1e-3)


@pytest.mark.parametrize(
    "case",
    [
        {"velocity": LEVEL},
        {"velocity": np.array([148.0, 10.0, -5.0])},  # climbing, heading right of x
        {"velocity": LEVEL, "wind": np.array([-5.0, 8.0, 1.0])},
        {"velocity": LEVEL, "attachment": (0.3, 0.0, -0.05)},
    ],
    ids=["level", "climbing_turned", "wind", "offset_attachment"],
)
def test_fixed_point_and_newton_equilibria_agree_and_zero_the_residual(case):
    params = ModuleParameters()
    if "attachment" in case:
        x, y, z = case["attachment"]
        params = dataclasses.replace(params, attachment_x_m=x, attachment_y_m=y, attachment_z_m=z)
    env = Environment(wind=case.get("wind", np.zeros(3)))
    velocity = case["velocity"]
    for scheme in ("backward_euler", "trapezoidal"):
        body = ModuleBody(dataclasses.replace(params, time_scheme=scheme), env)
        fixed = body.equilibrium(velocity, method="fixed_point")
        newton = body.equilibrium(velocity, method="newton")
        # both converge to 1e-13 rad in attitude; 1e-10 leaves room for rounding in the moments
        np.testing.assert_allclose(fixed.state, newton.state, atol=1e-10)
        np.testing.assert_allclose(fixed.cable_force, newton.cable_force, rtol=1e-9, atol=1e-8)
        # steady flight: the residual of the step vanishes with the equilibrium cable force
        # and the steady end velocity (the cable end moves with the body); force balance to
        # rounding of ~1e3 N loads over 31 kg, times dt: ~1e-12
        state, force = fixed.state, fixed.cable_force
        end_velocity = body_to_fixed(*state[6:]) @ (
            state[:3] + np.cross(state[3:6], params.attachment)
        )
        np.testing.assert_allclose(end_velocity, velocity, atol=1e-10)
        residual = body.residual(state, state, force, force, velocity, velocity, 0.1)
        np.testing.assert_allclose(residual, 0.0, atol=1e-10)


def test_default_equilibrium_is_the_papers_level_tow():
    """Attachment at the centre of mass: no incidence, the cable carries the weight and the
    drag, T cos(theta(0) - vartheta) = 1/2 rho U1^2 S C_D1 (the paper's X)."""
    params = ModuleParameters()
    eq = ModuleBody().equilibrium(LEVEL)
    drag = _dimensional(params)["drag"]
    np.testing.assert_allclose(eq.state, [U1, 0, 0, 0, 0, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(eq.cable_force, [drag, 0.0, -params.mass_kg * G], rtol=1e-12)


def test_offset_attachment_gives_the_moment_balance_pitch():
    """Attachment 0.3 m ahead of and 0.02 m above the centre of mass: the cable's upward pull
    ahead of the centre of mass (x_a m g = 91 N m) outweighs its forward pull above it
    (z_a D = -45 N m), so the nose goes up. In level flight the pitch equals the incidence
    alpha; the expected alpha solves the pitching-moment balance about the centre of mass,
    written here from the derivatives:

        M_w U sin(alpha) + M_u du + z_a F_x' - x_a F_z' = 0,

    with the cable force in body axes F' = -(aerodynamic force) - weight (force balance)."""
    x_a, z_a = 0.3, -0.02
    params = dataclasses.replace(ModuleParameters(), attachment_x_m=x_a, attachment_z_m=z_a)
    d = _dimensional(params)
    weight = params.mass_kg * G

    def moment(alpha: float) -> float:
        u, w = U1 * math.cos(alpha), U1 * math.sin(alpha)
        aero_x = -d["drag"] + d["x_u"] * (u - U1)
        aero_z = d["z_w"] * w
        cable_x = -aero_x + weight * math.sin(alpha)  # weight in body axes: (-sin, 0, cos) mg
        cable_z = -aero_z - weight * math.cos(alpha)
        return d["m_w"] * w + z_a * cable_x - x_a * cable_z

    expected = scipy.optimize.brentq(moment, -0.3, 0.3, xtol=1e-15)
    assert expected > 0.0  # nose up, as the lever arms say
    for method in ("fixed_point", "newton"):
        eq = ModuleBody(params).equilibrium(LEVEL, method=method)
        # both solvers converge to 1e-13 rad; brentq to 1e-15
        assert eq.state[7] == pytest.approx(expected, abs=1e-11)
        assert eq.state[6] == pytest.approx(0.0, abs=1e-12)
        assert eq.state[2] == pytest.approx(U1 * math.sin(expected), abs=1e-9)
    # linearised in alpha the balance reads
    #   M_w U alpha + z_a (D + m g alpha) + x_a (Z_w U alpha + m g) = 0
    # (the lift Z_w U alpha relieves the cable's upward pull): the closed form must agree to
    # the neglected O(alpha) relative terms, alpha ~ 0.005 (1 %)
    estimate = -(z_a * d["drag"] + x_a * weight) / (
        d["m_w"] * U1 + z_a * weight + x_a * d["z_w"] * U1
    )
    assert expected == pytest.approx(estimate, rel=1e-2)


def test_lateral_attachment_offset_has_no_wings_level_equilibrium():
    params = dataclasses.replace(ModuleParameters(), attachment_y_m=0.05)
    with pytest.raises(TowflightError, match="roll moment"):
        ModuleBody(params).equilibrium(LEVEL)


def test_matching_rows_and_position_with_an_offset_attachment():
    params = dataclasses.replace(
        ModuleParameters(), attachment_x_m=0.4, attachment_y_m=-0.1, attachment_z_m=0.2
    )
    body = ModuleBody(params)
    rng = np.random.default_rng(3)
    state = np.concatenate([[140.0, 3.0, -2.0], rng.normal(size=3), [0.4, -0.2, 0.7]])
    end_velocity = rng.normal(size=3) * 10
    residual = body.residual(
        state, state * 0.99, np.ones(3), np.ones(3), end_velocity, end_velocity, 0.1
    )
    rot = body_to_fixed(0.4, -0.2, 0.7)
    attachment = np.array([0.4, -0.1, 0.2])
    expected = rot @ (state[:3] + np.cross(state[3:6], attachment)) - end_velocity
    np.testing.assert_allclose(residual[9:], expected, atol=1e-12)
    end_position = np.array([100.0, -20.0, 30.0])
    np.testing.assert_allclose(
        body.position(state, end_position), end_position - rot @ attachment, atol=1e-12
    )


def _step(body: ModuleBody, state: np.ndarray, dt: float) -> np.ndarray:
    """One free-flight step: the nine body rows of the residual solved by Newton."""
    zero = np.zeros(3)

    def rows(x):
        return body.residual(x, state, zero, zero, zero, zero, dt)[:9]

    x = state + dt * body.state_derivative(state)
    for _ in range(30):
        value = rows(x)
        jac = np.empty((9, 9))
        for k in range(9):
            h = 1e-7 * max(1.0, abs(x[k]))
            shifted = x.copy()
            shifted[k] += h
            jac[:, k] = (rows(shifted) - value) / h
        delta = np.linalg.solve(jac, -value)
        x = x + delta
        if np.max(np.abs(delta / body.state_scales())) < 1e-14:
            break
    return x


@pytest.mark.parametrize(
    ("scheme", "order", "wind"),
    [
        ("backward_euler", 1, 0.0),
        ("trapezoidal", 2, 0.0),
        ("backward_euler", 1, 20.0),
        ("trapezoidal", 2, 20.0),
    ],
)
def test_time_scheme_order_on_free_flight(scheme, order, wind):
    """A free module released with an incidence, a sideslip and a roll rate (every mode and
    gravity): the error at t = 0.4 s against a tight solve_ivp reference must halve (BE) or
    quarter (trapezoidal) with dt. With wind, the residual's difference quotient of the
    air-relative velocity and state_derivative's rotating-wind term must describe the same
    apparent-mass force, or the schemes converge to something else."""
    env = Environment(wind=np.array([0.3, 1.0, -0.2]) * wind)
    body = ModuleBody(dataclasses.replace(ModuleParameters(), time_scheme=scheme), env)
    state0 = np.array([U1, 2.0, 3.0, 1.0, 0.0, 0.0, 0.1, 0.05, 0.2])
    t_end = 0.4
    reference = solve_ivp(
        lambda _t, y: body.state_derivative(y),
        (0.0, t_end),
        state0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    ).y[:, -1]
    errors = []
    for n_steps in (200, 400, 800):  # omega dt = 0.04 ... 0.01 for the 19 rad/s short period
        x = state0.copy()
        for _ in range(n_steps):
            x = _step(body, x, t_end / n_steps)
        errors.append(np.max(np.abs((x - reference) / body.state_scales())))
    measured = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # in the asymptotic range the measured order is within ~0.15 of the nominal one (the
    # next term of the error expansion is one power of dt smaller); the Newton solve and the
    # reference are ~1e-12 accurate, far below the smallest error (~1e-6)
    np.testing.assert_allclose(measured, order, atol=0.15)


def test_parameters_are_checked_in_the_models_words():
    with pytest.raises(ModelError, match="time_scheme = 'rk4': use one of") as info:
        ModuleParameters(time_scheme="rk4")
    assert info.value.parameter == "time_scheme" and "[body]" not in str(info.value)
    with pytest.raises(ValueError, match="mass_kg = -1.0: must be a positive number"):
        ModuleParameters(mass_kg=-1.0)  # a ModelError is a ValueError
    with pytest.raises(ModelError, match="ixz"):
        ModuleParameters(ixz_kg_m2=10.0)
    with pytest.raises(ModelError, match="cz_q = nan: must be a finite number"):
        ModuleParameters(cz_q=float("nan"))
    with pytest.raises(TowflightError, match="statically stable"):
        ModuleBody(ModuleParameters(cm_alpha_per_rad=1.0)).equilibrium(LEVEL)


def _steady_body_jacobian(params: ModuleParameters) -> np.ndarray:
    """d(residual)/d(state) of the body rows with the old level equal to the new (the
    solver's steady system), cable force and end velocity held at the equilibrium."""
    body = ModuleBody(params)
    eq = body.equilibrium(LEVEL)

    def rows(x):
        return body.residual(x, x, eq.cable_force, eq.cable_force, LEVEL, LEVEL, 1.0)

    base = rows(eq.state)
    jac = np.empty((12, 9))
    for k in range(9):
        shifted = eq.state.copy()
        shifted[k] += 1e-6
        jac[:, k] = (rows(shifted) - base) / 1e-6
    return jac


def test_roll_stiffness_makes_the_steady_state_determinate_and_is_dynamically_negligible():
    """Without roll stiffness the symmetric module's roll angle is neutral: the steady body
    rows do not depend on varphi (a zero singular value, ~1e-11 from finite-difference
    noise). The default regularisation makes it k / |L_p| = 0.0057: the restoring moment
    k varphi is balanced by the roll damping through (10) and (15)."""
    neutral = dataclasses.replace(ModuleParameters(), roll_stiffness_n_m_per_rad=0.0)
    singular = np.linalg.svd(_steady_body_jacobian(neutral), compute_uv=False)
    assert singular[-1] < 1e-7
    singular = np.linalg.svd(_steady_body_jacobian(ModuleParameters()), compute_uv=False)
    # k / |L_p| = 0.0057, eight orders above the neutral case's noise
    assert singular[-1] == pytest.approx(0.01 / 1.7466, rel=2e-2)
    # dynamically: the roll-angle mode's eigenvalue is -k / |L_p| (~ -0.006 1/s, a 175 s
    # time constant) and the Dutch roll is untouched to rounding
    params = ModuleParameters()
    _, a_lat = free_body_matrices(params)
    l_p = _dimensional(params)["l_p"]
    eigenvalues = np.linalg.eigvals(a_lat)
    roll_angle_mode = eigenvalues[np.argmin(np.abs(eigenvalues + 0.01))]
    # the mode is the slow root of I_xx s^2 - L_p s + k = 0: -k / |L_p| to (k I_xx / L_p^2)
    # ~ 5e-4 relative
    assert roll_angle_mode.real == pytest.approx(params.roll_stiffness_n_m_per_rad / l_p, rel=1e-3)
    _, a_lat_neutral = free_body_matrices(neutral)
    assert oscillatory_mode(a_lat) == pytest.approx(oscillatory_mode(a_lat_neutral), rel=1e-9)


class _QuadraticDrag:
    """A nonlinear stand-in for a coefficient table: the linear model with its drag replaced
    by the full 1/2 rho |V|^2 S C_D along -x'."""

    def __init__(self, linear, drag_area: float) -> None:
        self.linear, self.drag_area = linear, drag_area

    def forces_and_moments(self, velocity, rates, velocity_rate):
        loads = list(self.linear.forces_and_moments(velocity, rates, velocity_rate))
        speed_sq = velocity[0] ** 2 + velocity[1] ** 2 + velocity[2] ** 2
        loads[0] = -0.5 * RHO * speed_sq * self.drag_area
        return tuple(loads)


def test_another_aerodynamic_model_plugs_in():
    """The module only needs forces_and_moments: at 120 m/s the quadratic law's drag (not the
    linear model's tangent, 6 % lower here) must appear in the equilibrium cable force."""
    params = ModuleParameters()
    drag_area = params.drag_coefficient * params.reference_area_m2
    aero = _QuadraticDrag(params.linear_aerodynamics(RHO), drag_area)
    body = ModuleBody(params, Environment(), aero)
    velocity = np.array([120.0, 0.0, 0.0])
    for method in ("fixed_point", "newton"):
        eq = body.equilibrium(velocity, method=method)
        # exact arithmetic on ~1e3 N: rounding only
        assert eq.cable_force[0] == pytest.approx(0.5 * RHO * 120.0**2 * drag_area, rel=1e-12)
        residual = body.residual(
            eq.state, eq.state, eq.cable_force, eq.cable_force, velocity, velocity, 0.1
        )
        np.testing.assert_allclose(residual, 0.0, atol=1e-10)
