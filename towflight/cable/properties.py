"""Cable properties (section 4 of the paper gives the defaults)."""

from dataclasses import dataclass

from towflight.parameters import (
    between,
    between_open,
    check_parameters,
    non_negative,
    parameter,
    positive,
)

#: how the inertia term of (1)-(6) is written (see docs/derivation.md)
INERTIA_FORMS = {
    # mu dV/dt: momentum balance of a material element of fixed mass mu ds (the derivation)
    "material": 0.0,
    # (1 + eT) d/dt(mu V / (1 + eT)): the printed equations, with the extra mu e T_t terms
    "printed": 1.0,
}


@dataclass(frozen=True)
class CableProperties:
    """A homogeneous elastic cable of constant unstretched diameter (SI units).

    Each field carries its unit, meaning and allowed range as metadata
    (``towflight.parameters.parameter``); the cable checks itself against it at construction
    and the scenario layer declares its ``[cable]`` keys from it.

    Raises:
        ModelError: a field outside its range (at construction).
    """

    length: float = parameter(
        500.0, "m", "unstretched length L at t = 0", check=between_open(0.0, 1e6)
    )
    diameter: float = parameter(
        0.002,
        "m",
        "unstretched diameter d_0",
        check=between_open(0.0, 1.0),
        note="(a thin cable)",
    )
    mass_per_length: float = parameter(
        0.030, "kg/m", "mass per unstretched length mu", check=positive
    )
    compliance: float = parameter(
        1.516e-6, "1/N", "e = 1/(EA)", check=between(0.0, 1e-2), note="(steel: 1.516e-6)"
    )
    drag_coeff_tangential: float = parameter(
        0.01,
        "",
        "tangential drag coefficient c_t",
        check=between(0.0, 10.0),
        note="(skin friction, on the area pi d per unit length)",
    )
    drag_coeff_normal: float = parameter(
        0.5,
        "",
        "normal drag coefficient c_n",
        check=between(0.0, 10.0),
        note="(cross-flow, on the projected diameter d)",
    )
    inertia_form: str = parameter(
        "material",
        "",
        "inertia of (1)-(6): material (mu dV/dt, the derivation) or printed (the paper)",
        choices=tuple(INERTIA_FORMS),
    )
    axial_damping: float = parameter(
        0.0,
        "N s",
        "Kelvin-Voigt material damping c in T = strain/e + c d(strain)/dt (cable/damping.py)",
        check=non_negative,
        note="(0: the paper's elastic cable). A mode of angular frequency w gets the damping "
        "ratio c e w / 2, so c = 2 zeta / (e w) = eta / (e w) for a loss factor eta measured "
        "at w. No published axial damping ratio of steel wire rope or polyester/HMPE rope was "
        "found in the sources searched (docs/derivation.md, 'Material damping'): take eta "
        "from a test of your rope. On the paper's 500 m steel tow (first axial mode 1.0 Hz "
        "with the 31 kg drogue) c = 4500 gives zeta = 2 %",
    )

    def __post_init__(self) -> None:
        check_parameters(self)

    @property
    def extra_inertia(self) -> float:
        """1 to keep the printed mu e dT/dt terms of (1)-(6), 0 to drop them."""
        return INERTIA_FORMS[self.inertia_form]

    def axial_wave_speed(self) -> float:
        """Longitudinal waves: 1/sqrt(e mu), unstretched metres per second.

        From mu v_t = T_s and v_s = e T_t along a straight cable.
        """
        return 1.0 / (self.compliance * self.mass_per_length) ** 0.5

    def transverse_wave_speed(self, tension: float) -> float:
        """Transverse waves: sqrt(T / (mu (1 + eT))), unstretched metres per second.

        From mu y_tt = (T y_s / (1 + eT))_s for a small deflection y of a taut cable.
        """
        return (tension / (self.mass_per_length * (1.0 + self.compliance * tension))) ** 0.5
