"""The standard atmosphere option: densities against the ISA tables, and the scenario switch."""

import pytest

from towflight import assemble
from towflight.atmosphere import isa_density
from towflight.scenario import validate


@pytest.mark.parametrize(
    "altitude, density",
    # US Standard Atmosphere 1976 at geometric altitudes, kg/m^3, tabulated to 4 digits
    [(0.0, 1.2250), (1000.0, 1.1117), (3000.0, 0.9093), (11000.0, 0.3648), (15000.0, 0.1948)],
)
def test_isa_density_matches_the_table(altitude, density):
    assert isa_density(altitude) == pytest.approx(density, abs=6e-5)  # the table's last digit


def test_isa_switch_sets_the_density_of_the_cable_and_body():
    uniform = assemble.environment(validate({"tow": {"altitude_m": 3000.0}}))
    isa = assemble.environment(
        validate({"environment": {"atmosphere": "isa"}, "tow": {"altitude_m": 3000.0}})
    )
    assert uniform.air_density == 1.22  # the scenario's (paper's) density unless asked
    assert isa.air_density == pytest.approx(0.9093, abs=1e-4)


def test_isa_range_is_checked():
    with pytest.raises(ValueError, match="outside the ISA range"):
        isa_density(30000.0)
