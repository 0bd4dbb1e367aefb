"""The towed module's parameters: Chin, May and Connell's 31 kg body, made concrete.

The defaults describe a finned cylindrical target with a drag skirt; docs/module-default.md
derives every number. Each field carries its unit and meaning as dataclass metadata
(``towflight.parameters.parameter``), which the scenario layer reads to declare the ``[body]``
keys of the module; the model itself validates its arguments here and knows nothing of files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from towflight.body.aerodynamics import LinearAerodynamics
from towflight.body.rigid_body import Inertia
from towflight.errors import ModelError
from towflight.parameters import check_parameters, parameter

#: the module's time integration with the box scheme
TIME_SCHEMES = ("backward_euler", "trapezoidal")


@dataclass(frozen=True)
class ModuleParameters:
    """Physical and aerodynamic parameters of the towed module (SI, angles in rad).

    The defaults are a 31 kg finned cylinder, 2.8 m long and 0.2 m in diameter, with a 0.5 m
    drag skirt at the tail (docs/module-default.md). The fields are independent: changing
    ``length_m`` does not recompute the inertia or the coefficients derived from it.

    Aerodynamic coefficients are Etkin's body-axis coefficients on ``reference_area_m2`` and
    ``reference_length_m`` (the length serves as both chord and span); rate coefficients are
    per unit of (rate) l / (2 U1). Dimensional derivatives are formed at
    ``reference_speed_m_s`` and the environment's air density (``LinearAerodynamics``). Each
    field's metadata gives its unit and meaning.

    Raises:
        ModelError: a parameter outside what the model allows (at construction).
    """

    mass_kg: float = parameter(31.0, "kg", "mass m (the paper's 31 kg)")
    length_m: float = parameter(2.8, "m", "overall length (informative, used by viewers)")
    diameter_m: float = parameter(0.2, "m", "overall diameter (informative, used by viewers)")
    ixx_kg_m2: float = parameter(0.155, "kg m^2", "moment of inertia about x', centre of mass")
    iyy_kg_m2: float = parameter(20.33, "kg m^2", "moment of inertia about y', centre of mass")
    izz_kg_m2: float = parameter(20.33, "kg m^2", "moment of inertia about z', centre of mass")
    ixz_kg_m2: float = parameter(
        0.0, "kg m^2", "product of inertia (integral of x z dm), zero for the symmetric body"
    )
    reference_area_m2: float = parameter(
        0.031416, "m^2", "reference area S (body cross-section pi d^2 / 4)"
    )
    reference_length_m: float = parameter(2.8, "m", "reference length l")
    reference_speed_m_s: float = parameter(
        150.0, "m/s", "U1, the steady speed of the linear aerodynamic model"
    )
    drag_coefficient: float = parameter(5.19, "", "C_D1 on S at U1")
    cz_alpha_per_rad: float = parameter(
        -19.72, "1/rad", "C_Z_alpha (minus the normal-force slope), < 0"
    )
    cm_alpha_per_rad: float = parameter(
        -6.12, "1/rad", "C_m_alpha, < 0 for static stability in pitch (M_w < 0)"
    )
    cz_q: float = parameter(-12.24, "", "C_Z_q (pitch-rate derivative)")
    cm_q: float = parameter(-6.34, "", "C_m_q (pitch-rate derivative)")
    cy_beta_per_rad: float = parameter(-19.72, "1/rad", "C_Y_beta, < 0")
    cn_beta_per_rad: float = parameter(
        6.12, "1/rad", "C_n_beta, > 0 for static stability in yaw (N_v > 0)"
    )
    cy_r: float = parameter(12.24, "", "C_Y_r (yaw-rate derivative)")
    cn_r: float = parameter(-6.34, "", "C_n_r (yaw-rate derivative)")
    cl_p: float = parameter(-0.155, "", "C_l_p, roll damping")
    added_mass_kg: float = parameter(
        0.177, "kg", "apparent mass of the body in cross-flow (-Z_wdot = -Y_vdot)"
    )
    cm_alpha_dot: float = parameter(
        0.0, "", "C_m_alphadot (downwash lag; zero: no lifting surface ahead of the fins)"
    )
    roll_stiffness_n_m_per_rad: float = parameter(
        0.01,
        "N m/rad",
        "k in a restoring roll moment -k sin(varphi). The symmetric body has no roll "
        "stiffness of its own, so its roll angle is neutral and the steady equations (old "
        "level = new level) leave varphi undetermined: the solver's steady Jacobian is "
        "singular. The default 0.01 N m/rad fixes varphi = 0 there while being dynamically "
        "negligible (it is the pendulum stiffness of a centre of mass 0.03 mm below the "
        "attachment; against L_p it returns the roll angle with a time constant of ~3 "
        "minutes). 0 gives the pure model",
    )
    attachment_x_m: float = parameter(
        0.0, "m", "cable attachment point relative to the centre of mass, body x (forward)"
    )
    attachment_y_m: float = parameter(
        0.0, "m", "cable attachment point relative to the centre of mass, body y (right)"
    )
    attachment_z_m: float = parameter(
        0.0, "m", "cable attachment point relative to the centre of mass, body z (down)"
    )
    time_scheme: str = parameter(
        "trapezoidal",
        "",
        "trapezoidal (the default: second order, centred like the box scheme) or "
        "backward_euler (the paper's section 3, first order). Used with the box scheme; "
        "generalised-alpha integrates the body itself",
        choices=TIME_SCHEMES,
    )

    def __post_init__(self) -> None:
        def refuse(name: str, problem: str) -> ModelError:
            return ModelError("ModuleParameters", name, problem)

        check_parameters(self)  # the choices, and every number finite
        positive = (
            "mass_kg",
            "length_m",
            "diameter_m",
            "ixx_kg_m2",
            "iyy_kg_m2",
            "izz_kg_m2",
            "reference_area_m2",
            "reference_length_m",
            "reference_speed_m_s",
        )
        for name in positive:
            value = getattr(self, name)
            if not value > 0:
                raise refuse(name, f"= {value!r}: must be a positive number")
        if self.ixx_kg_m2 * self.izz_kg_m2 <= self.ixz_kg_m2**2:
            raise refuse(
                "ixz_kg_m2",
                "too large: the inertia tensor must be positive definite "
                "(ixx_kg_m2 * izz_kg_m2 > ixz_kg_m2^2)",
            )
        if self.roll_stiffness_n_m_per_rad < 0:
            raise refuse("roll_stiffness_n_m_per_rad", "must be >= 0")
        if self.added_mass_kg < 0 or self.added_mass_kg >= self.mass_kg:
            raise refuse("added_mass_kg", "must lie in [0, mass_kg)")

    @property
    def inertia(self) -> Inertia:
        """The inertia as used by (10)-(12)."""
        return Inertia(self.ixx_kg_m2, self.iyy_kg_m2, self.izz_kg_m2, self.ixz_kg_m2)

    @property
    def attachment(self) -> np.ndarray:
        """r_att, the attachment point relative to the centre of mass, body axes, m."""
        return np.array([self.attachment_x_m, self.attachment_y_m, self.attachment_z_m])

    def linear_aerodynamics(self, air_density: float) -> LinearAerodynamics:
        """The paper's linear aerodynamic model for these coefficients at ``air_density``."""
        return LinearAerodynamics.from_coefficients(
            air_density=air_density,
            reference_speed=self.reference_speed_m_s,
            reference_area=self.reference_area_m2,
            reference_length=self.reference_length_m,
            drag_coefficient=self.drag_coefficient,
            cz_alpha=self.cz_alpha_per_rad,
            cm_alpha=self.cm_alpha_per_rad,
            cz_q=self.cz_q,
            cm_q=self.cm_q,
            cy_beta=self.cy_beta_per_rad,
            cn_beta=self.cn_beta_per_rad,
            cy_r=self.cy_r,
            cn_r=self.cn_r,
            cl_p=self.cl_p,
            added_mass=self.added_mass_kg,
            cm_alpha_dot=self.cm_alpha_dot,
        )
