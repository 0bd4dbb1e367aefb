"""The autopilot's property traffic in compiled code (towpoint/jsbsim_direct.py) flies the
aircraft exactly as the Python loop through the bindings does, and is refused where the
jsbsim build is not what it assumes."""

from __future__ import annotations

import struct

import jsbsim
import numpy as np
import pytest

from towflight.schedule import Schedule
from towflight.towpoint import jsbsim_direct
from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.jsbsim_aircraft import JSBSimTowPoint
from towflight.towpoint.jsbsim_nodes import PropertyNodes
from towflight.weather.gust import SpatialGust

pytestmark = pytest.mark.integration

#: a cable force of the 1 kN class that grows and swings sideways, so that every input moves
FORCE = np.array([-900.0, 0.0, 450.0])


#: the compiled access is on only for the jsbsim releases whose wrapper layout was checked
#: (``jsbsim_direct.CHECKED_RELEASES``); on another the tests that compare it have nothing to fly
needs_checked_release = pytest.mark.skipif(
    jsbsim_direct.release(jsbsim.__version__) not in jsbsim_direct.CHECKED_RELEASES,
    reason=f"jsbsim {jsbsim.__version__}: its wrapper layout is not checked "
    "(jsbsim_direct.CHECKED_RELEASES), so the flight runs the Python loop",
)


def _flight(
    direct: bool, turn: Schedule, climb: Schedule, wind_field: object = None
) -> tuple[list, JSBSimTowPoint]:
    """8 s of cable steps (a roll into a turn past the bank limit and a climb), each state's
    position, velocity and outputs as bytes, and the tow point."""
    tow = JSBSimTowPoint(
        speed_m_s=Schedule.constant(150.0),
        turn_rate_rad_s=turn,
        climb_rate_m_s=climb,
        wind_field=wind_field,
    )
    tow.start(FORCE)
    if direct:
        assert tow._flight.direct_access is not None, (
            "this jsbsim build was not taken for the compiled property access "
            "(jsbsim_direct.direct_access returned None): the flight runs the Python loop"
        )
    else:
        tow._flight.direct_access = None
    states = []
    for k in range(1, 81):
        force = FORCE * (1.0 + 0.01 * k) + np.array([0.0, 30.0 * np.sin(0.3 * k), 0.0])
        state = tow.advance(0.1 * k, force)
        values = [*state.position, *state.velocity, *state.outputs.values()]
        states.append(struct.pack(f"{len(values)}d", *values))
    return states, tow


@needs_checked_release
def test_compiled_property_traffic_flies_bit_for_bit_as_the_python_loop() -> None:
    # a turn demanding more bank than the limit (the saturation log is written) and a climb
    turn = Schedule((1.0, 3.0), (0.0, 0.2), "cosine")
    climb = Schedule((4.0, 5.0), (0.0, 5.0))
    direct, direct_tow = _flight(True, turn, climb)
    python, python_tow = _flight(False, turn, climb)
    assert direct == python
    assert np.array_equal(direct_tow.autopilot.state, python_tow.autopilot.state)
    assert direct_tow.saturations == python_tow.saturations
    assert any(s.limit == "bank" for s in direct_tow.saturations)  # the log was exercised


@needs_checked_release
def test_with_a_wind_field_too() -> None:
    # the wind is set from Python before each JSBSim step; each step's traffic is compiled
    gust = SpatialGust(8.0, (0.0, 0.6, -0.8), 300.0, 200.0)
    turn, climb = Schedule.constant(0.0), Schedule.constant(0.0)
    direct, direct_tow = _flight(True, turn, climb, gust)
    python, _ = _flight(False, turn, climb, gust)
    assert direct == python
    assert direct_tow._flight.last_fix is not None  # the field's path ran
    assert _flight(True, turn, climb)[0] != direct  # and the gust was felt


@needs_checked_release
def test_a_node_read_and_written_through_the_accessors_is_the_bindings_node() -> None:
    tow = JSBSimTowPoint()
    tow.start(FORCE)
    nodes = tow._flight.nodes
    access = tow._flight.direct_access
    for index, read in enumerate(nodes.measurement, start=jsbsim_direct.MEASUREMENT):
        assert jsbsim_direct.read_node(access, index) == read()
    elevator = nodes.surfaces[0].__self__
    jsbsim_direct.write_node(access, jsbsim_direct.SURFACES, -0.123)
    assert elevator.get_double_value() == -0.123


class _NotAWrapper:
    """Has the bindings' methods but is no ``_jsbsim.FGPropertyNode``."""

    def get_double_value(self) -> float:
        return 1.0

    def set_double_value(self, value: float) -> bool:
        return True


def test_wrappers_of_another_layout_are_refused() -> None:
    tow = JSBSimTowPoint()
    tow.start(FORCE)
    nodes = tow._flight.nodes
    fake = _NotAWrapper()
    nodes.measurement = (fake.get_double_value, *nodes.measurement[1:])
    assert jsbsim_direct.direct_access(nodes, tow.fdm.run) is None


@needs_checked_release
def test_a_release_not_checked_keeps_the_python_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    tow = JSBSimTowPoint()
    tow.start(FORCE)
    nodes = tow._flight.nodes
    assert jsbsim_direct.direct_access(nodes, tow.fdm.run) is not None  # this release: checked
    monkeypatch.setattr(jsbsim_direct.jsbsim, "__version__", "9.0.0")
    assert jsbsim_direct.direct_access(nodes, tow.fdm.run) is None
    assert jsbsim_direct.release("1.3.3") == "1.3"


def test_the_measurement_layout_is_the_property_nodes_order() -> None:
    # autopilot_io reads access[MEASUREMENT + k] as PropertyNodes.MEASUREMENT[k]
    assert PropertyNodes.MEASUREMENT[0] == "velocities/vt-fps"
    assert PropertyNodes.MEASUREMENT[9:] == ("velocities/v-east-fps", "velocities/v-north-fps")
    assert len(PropertyNodes.SURFACES) == jsbsim_direct.FORCE - jsbsim_direct.SURFACES
    assert jsbsim_direct.STATE - jsbsim_direct.FORCE == 3  # x, y, z
    assert len(PropertyNodes.STATE) == jsbsim_direct.THROTTLES - jsbsim_direct.STATE


class _JSBSimError(RuntimeError):
    """What a failing ``fdm.run()`` raises here."""


@needs_checked_release
def test_an_error_of_jsbsims_step_is_raised_as_such_with_the_steps_done_kept() -> None:
    # the compiled loop calls fdm.run() through Python: its exception arrives unchanged
    tow = JSBSimTowPoint()
    tow.start(FORCE)
    flight = tow._flight
    run, calls = flight.fdm.run, []

    def failing_run() -> bool:
        if len(calls) == 17:
            raise _JSBSimError("JSBSim failed")
        calls.append(1)
        return run()

    flight._run = failing_run
    flight.direct_access = jsbsim_direct.direct_access(flight.nodes, flight._run)
    assert flight.direct_access is not None
    tow.advance(0.1, FORCE)  # 12 steps
    with pytest.raises(_JSBSimError, match="JSBSim failed"):
        tow.advance(0.2, FORCE)
    assert flight.steps == 17


@needs_checked_release
def test_the_tow_force_is_written_in_pounds_through_the_accessors() -> None:
    tow = JSBSimTowPoint()
    tow.start(FORCE)
    flight = tow._flight
    assert flight.direct_access is not None
    force = np.array([-1234.5, 67.8, 910.1])
    flight.write_force(force)
    _, x, y, z = (setter.__self__ for setter in flight.nodes.force)
    written = [node.get_double_value() for node in (x, y, z)]
    assert written == [units.newtons_to_pounds(float(f)) for f in force]
