"""Aerodynamic loads on the towed module, in body axes.

The paper (section 2, after (15)) computes the forces and moments "by adding perturbations to
the steady state values" with "a linear approximation (see [6])", [6] being Etkin, Dynamics of
Atmospheric Flight; its X = f_Ax - 1/2 rho U1^2 S C_D1 + (cable) shows the steady drag term.
``LinearAerodynamics`` is that model with Etkin's dimensional stability derivatives. The
module only talks to an ``AerodynamicModel``, so a nonlinear coefficient table can replace the
linear model without touching the rigid-body or residual code.

Loads here are aerodynamic only: weight is in (7)-(9) and the cable force is added by the
module.
"""

from dataclasses import dataclass
from typing import Protocol

Vector3 = tuple[float, float, float]
Loads = tuple[float, float, float, float, float, float]


class AerodynamicModel(Protocol):
    """What the module needs from an aerodynamic model."""

    def forces_and_moments(
        self, velocity: Vector3, rates: Vector3, velocity_rate: Vector3
    ) -> Loads:
        """Aerodynamic (X, Y, Z, L, M, N) in body axes, N and N m, about the centre of mass.

        Args:
            velocity: (u, v, w) of the centre of mass relative to the air, body axes, m/s.
            rates: (p, q, r), rad/s.
            velocity_rate: time derivative of ``velocity`` (udot, vdot, wdot), m/s^2, for the
                unsteady (apparent-mass, downwash-lag) terms such as Z_wdot and M_wdot. Plain
                floats throughout: this is called inside the solver's Jacobians.
        """
        ...


@dataclass(frozen=True)
class StabilityDerivatives:
    """Etkin's dimensional stability derivatives in body axes, about steady flight at U1.

    Units: force / velocity derivatives N s/m, moment / velocity N s, force / rate N s/rad,
    moment / rate N m s/rad, force / acceleration kg (N s^2/m), moment / acceleration kg m.
    Derivatives absent from a symmetric, cruciform body default to zero.
    """

    x_u: float = 0.0
    x_w: float = 0.0
    z_u: float = 0.0
    z_w: float = 0.0
    z_q: float = 0.0
    z_wdot: float = 0.0
    m_u: float = 0.0
    m_w: float = 0.0
    m_q: float = 0.0
    m_wdot: float = 0.0
    y_v: float = 0.0
    y_p: float = 0.0
    y_r: float = 0.0
    y_vdot: float = 0.0
    l_v: float = 0.0
    l_p: float = 0.0
    l_r: float = 0.0
    n_v: float = 0.0
    n_p: float = 0.0
    n_r: float = 0.0
    n_vdot: float = 0.0


@dataclass(frozen=True)
class LinearAerodynamics:
    """Steady-flight loads plus linear perturbations (Etkin), the paper's model.

    X = X1 + X_u du + X_w w, Y = Y_v v + Y_p p + Y_r r + Y_vdot vdot,
    Z = Z1 + Z_u du + Z_w w + Z_q q + Z_wdot wdot, L = L_v v + L_p p + L_r r,
    M = M1 + M_u du + M_w w + M_q q + M_wdot wdot, N = N_v v + N_p p + N_r r + N_vdot vdot,
    with du = u - U1. X1 = -1/2 rho U1^2 S C_D1 is the paper's steady drag; Z1 (minus the steady
    lift) and M1 are the trim values, zero for a symmetric body at zero incidence.

    Attributes:
        reference_speed: U1, m/s, the steady flight speed the derivatives belong to.
        steady_force_x: X1, N (negative: drag).
        steady_force_z: Z1, N.
        steady_moment_m: M1, N m.
        derivatives: the dimensional stability derivatives.
    """

    reference_speed: float
    steady_force_x: float
    derivatives: StabilityDerivatives
    steady_force_z: float = 0.0
    steady_moment_m: float = 0.0

    def forces_and_moments(
        self, velocity: Vector3, rates: Vector3, velocity_rate: Vector3
    ) -> Loads:
        """Aerodynamic (X, Y, Z, L, M, N), body axes; see ``AerodynamicModel``."""
        d = self.derivatives
        u, v, w = velocity
        p, q, r = rates
        _, v_dot, w_dot = velocity_rate
        du = u - self.reference_speed
        force_x = self.steady_force_x + d.x_u * du + d.x_w * w
        force_y = d.y_v * v + d.y_p * p + d.y_r * r + d.y_vdot * v_dot
        force_z = self.steady_force_z + d.z_u * du + d.z_w * w + d.z_q * q + d.z_wdot * w_dot
        moment_l = d.l_v * v + d.l_p * p + d.l_r * r
        moment_m = self.steady_moment_m + d.m_u * du + d.m_w * w + d.m_q * q + d.m_wdot * w_dot
        moment_n = d.n_v * v + d.n_p * p + d.n_r * r + d.n_vdot * v_dot
        return force_x, force_y, force_z, moment_l, moment_m, moment_n

    @classmethod
    def from_coefficients(
        cls,
        *,
        air_density: float,
        reference_speed: float,
        reference_area: float,
        reference_length: float,
        drag_coefficient: float,
        cz_alpha: float,
        cm_alpha: float,
        cz_q: float,
        cm_q: float,
        cy_beta: float,
        cn_beta: float,
        cy_r: float,
        cn_r: float,
        cl_p: float,
        added_mass: float = 0.0,
        cm_alpha_dot: float = 0.0,
    ) -> "LinearAerodynamics":
        """Dimensional derivatives from non-dimensional coefficients (Etkin's definitions).

        Body-axis coefficients on the reference area S and length l (l is used for both the
        longitudinal chord and the lateral span of Etkin's formulas). Angles in rad; rate
        derivatives per unit of q l / (2 U1) etc. With Q1 = 1/2 rho U1^2:

        X1 = -Q1 S C_D1; X_u = -rho U1 S C_D1 (drag proportional to U^2, no thrust, low Mach);
        Z_w = 1/2 rho U1 S C_Zalpha (C_Zalpha = -(C_Lalpha + C_D) = minus the normal-force
        slope); M_w = 1/2 rho U1 S l C_malpha; Z_q = 1/4 rho U1 S l C_Zq;
        M_q = 1/4 rho U1 S l^2 C_mq; Y_v = 1/2 rho U1 S C_Ybeta; N_v = 1/2 rho U1 S l C_nbeta;
        Y_r = 1/4 rho U1 S l C_Yr; N_r = 1/4 rho U1 S l^2 C_nr; L_p = 1/4 rho U1 S l^2 C_lp;
        Z_wdot = Y_vdot = -added_mass (apparent mass of the body, kg);
        M_wdot = 1/4 rho S l^2 C_malphadot and N_vdot = -M_wdot (cruciform symmetry).
        """
        half_rho_u_s = 0.5 * air_density * reference_speed * reference_area
        quarter_rho_u_s = 0.5 * half_rho_u_s
        length = reference_length
        m_wdot = 0.25 * air_density * reference_area * length**2 * cm_alpha_dot
        derivatives = StabilityDerivatives(
            x_u=-2.0 * half_rho_u_s * drag_coefficient,
            z_w=half_rho_u_s * cz_alpha,
            z_q=quarter_rho_u_s * length * cz_q,
            z_wdot=-added_mass,
            m_w=half_rho_u_s * length * cm_alpha,
            m_q=quarter_rho_u_s * length**2 * cm_q,
            m_wdot=m_wdot,
            y_v=half_rho_u_s * cy_beta,
            y_r=quarter_rho_u_s * length * cy_r,
            y_vdot=-added_mass,
            n_v=half_rho_u_s * length * cn_beta,
            n_r=quarter_rho_u_s * length**2 * cn_r,
            n_vdot=-m_wdot,
            l_p=quarter_rho_u_s * length**2 * cl_p,
        )
        steady_drag = half_rho_u_s * reference_speed * drag_coefficient
        return cls(
            reference_speed=reference_speed,
            steady_force_x=-steady_drag,
            derivatives=derivatives,
        )
