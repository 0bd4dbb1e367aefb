"""The JSBSim properties the flight reads and writes at its own rate, as cached property nodes.

A property read by name costs about 1.1 us (the name is looked up each time), through its
``FGPropertyNode``, looked up once per model, 0.35-0.46 us: the per-step loop reads 11 and
writes 4-5 each JSBSim step (120 Hz), the tow point's state reads 12 more once a cable step.
The values are JSBSim's own units; ``jsbsim_units`` converts them.
"""

from __future__ import annotations

from collections.abc import Callable

import jsbsim

from towflight.towpoint.jsbsim_model import TOW, AircraftModelError


class PropertyNodes:
    """Bound getters and setters of one model's cached property nodes.

    Attributes:
        fdm: the model they belong to (a second start loads a fresh one).
        measurement: the autopilot's inputs, in ``Autopilot.update_values``' order (airspeed,
            height, down velocity, roll, p, q, r, turn rate, sideslip) then the north and east
            velocities (the ground track, atan2(east, north)).
        state: what the tow point's state needs besides them (``STATE``).
        throttles, surfaces: the setters of each engine's throttle and of the elevator,
            aileron and rudder commands.
        force: the setters of the tow force's magnitude and x, y, z components (LOCAL, lbf).
        wind: the setters of the atmosphere's wind, north, east, down (ft/s).
    """

    MEASUREMENT = (
        "velocities/vt-fps",
        "position/h-sl-meters",
        "velocities/v-down-fps",
        "attitude/phi-rad",
        "velocities/p-rad_sec",
        "velocities/q-rad_sec",
        "velocities/r-rad_sec",
        "velocities/psidot-rad_sec",
        "aero/beta-rad",
        "velocities/v-east-fps",
        "velocities/v-north-fps",
    )
    STATE = (
        "position/lat-geod-rad",
        "position/long-gc-rad",
        "attitude/psi-rad",
        "attitude/theta-rad",
        "position/ecef-x-ft",
        "position/ecef-y-ft",
        "position/ecef-z-ft",
        "fcs/throttle-cmd-norm",
    )
    SURFACES = ("fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/rudder-cmd-norm")
    FORCE = (f"{TOW}/magnitude", f"{TOW}/x", f"{TOW}/y", f"{TOW}/z")
    WIND = ("atmosphere/wind-north-fps", "atmosphere/wind-east-fps", "atmosphere/wind-down-fps")

    def __init__(self, fdm: jsbsim.FGFDMExec, engine_count: int) -> None:
        self.fdm = fdm
        manager = fdm.get_property_manager()

        def node(name: str) -> jsbsim.FGPropertyNode:
            found = manager.get_node(name)
            if found is None:
                raise AircraftModelError(f"the model has no property {name!r}")
            return found

        def getters(names: tuple[str, ...]) -> tuple[Callable[[], float], ...]:
            return tuple(node(name).get_double_value for name in names)

        def setters(names: tuple[str, ...]) -> tuple[Callable[[float], None], ...]:
            return tuple(node(name).set_double_value for name in names)

        self.measurement = getters(self.MEASUREMENT)
        self.state = getters(self.STATE)
        self.throttles = setters(tuple(f"fcs/throttle-cmd-norm[{i}]" for i in range(engine_count)))
        self.surfaces = setters(self.SURFACES)
        self.force = setters(self.FORCE)
        self.wind = setters(self.WIND)
