"""The per-step flight of a trimmed JSBSim aircraft: the autopilot at JSBSim's rate, the tow
force in, the tow point's state out.

Each cable step the tow point (``jsbsim_aircraft.JSBSimTowPoint``) writes the cable force
(``write_force``), flies JSBSim's steps up to the cable step's end (``fly_to_step``: before each
one the compiled autopilot, ``autopilot_kernel.autopilot_step``, on the measurement read through
cached property nodes) and reads the tow point's state (``state``), on plain floats: a 3x3
numpy product costs a microsecond, more than its arithmetic. Where this jsbsim build allows it
(``jsbsim_direct.direct_access``) the three run in compiled code, the properties read and
written through JSBSim's own accessors: ``jsbsim_direct.fly_steps``, ``write_force`` and
``read_motion``, the same arithmetic (the kinematics are ``register_jitable`` Python functions
that both paths call), the same floats.

Frames (``jsbsim_units``): the fixed frame is the local NED axes at the start, origin at the tow
point at t = 0, on a flat earth as the cable model assumes. The horizontal position is the
start's NED projection of the point, the vertical is its altitude change (a level flight stays
at z = const instead of sinking by x^2 / 2R below the start's tangent plane), and the velocity
is taken in the local NED axes: the earth's curvature over a run (a few tenths of a degree of
the vertical) is below what the cable model resolves.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence

import jsbsim
import numpy as np
from numba import njit
from numba.extending import register_jitable

from towflight.rotation import body_to_fixed_rows
from towflight.towpoint import jsbsim_direct
from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.autopilot import Autopilot
from towflight.towpoint.autopilot_kernel import autopilot_step
from towflight.towpoint.base import TowPointState
from towflight.towpoint.jsbsim_nodes import PropertyNodes
from towflight.weather.field import WindField

#: the number of ``PropertyNodes.STATE`` properties, read before the measurement's
STATE_SIZE = len(PropertyNodes.STATE)


def write_tow_force(nodes: PropertyNodes, force_fixed_n: np.ndarray) -> None:
    """The cable force (N, fixed frame) as JSBSim's tow force. On the flat earth of the cable
    model the fixed frame's axes are the local NED axes wherever the aircraft is, so it goes
    to JSBSim's LOCAL frame unrotated: magnitude 1 and the components in lbf (JSBSim scales
    by both)."""
    magnitude, x, y, z = nodes.force
    magnitude(1.0)
    x(units.newtons_to_pounds(float(force_fixed_n[0])))
    y(units.newtons_to_pounds(float(force_fixed_n[1])))
    z(units.newtons_to_pounds(float(force_fixed_n[2])))


@register_jitable
def tow_point_motion(
    state: Sequence[float],
    measurement: Sequence[float],
    tow_point_body_m: tuple[float, float, float],
) -> tuple[tuple[float, float, float], float, tuple[float, float, float]]:
    """The tow point's ECEF position (m), its offset below the CG along the local down (m),
    and its velocity relative to the earth in the local NED axes (m/s), from the properties
    (``PropertyNodes.STATE`` and ``MEASUREMENT``, in their order) and the tow point's offset
    from the CG in body axes (m).

    The offset is the body-axis one rotated by the 3-2-1 attitude (``rotation``) into the
    local NED axes, then by the transpose of ``ecef_to_ned`` at the aircraft into ECEF; the
    velocity is the CG's (local NED) plus omega x r, omega the body rates relative to the
    earth (JSBSim's p, q, r).
    """
    lat, lon, psi, theta, x_ft, y_ft, z_ft, _ = state
    _, _, v_down, phi, p, q, r, _, _, v_east, v_north = measurement
    c0, c1, c2, c3, c4, c5, c6, c7, c8 = body_to_fixed_rows(psi, theta, phi)
    rx, ry, rz = tow_point_body_m
    north = c0 * rx + c1 * ry + c2 * rz
    east = c3 * rx + c4 * ry + c5 * rz
    down = c6 * rx + c7 * ry + c8 * rz
    e0, e1, e2, e3, e4, e5, e6, e7, e8 = units.ecef_to_ned_rows(lat, lon)
    ft = units.METRES_PER_FOOT
    point = (
        ft * x_ft + (e0 * north + e3 * east + e6 * down),
        ft * y_ft + (e1 * north + e4 * east + e7 * down),
        ft * z_ft + (e2 * north + e5 * east + e8 * down),
    )
    wx, wy, wz = q * rz - r * ry, r * rx - p * rz, p * ry - q * rx  # omega x r, body axes
    velocity = (
        ft * v_north + (c0 * wx + c1 * wy + c2 * wz),
        ft * v_east + (c3 * wx + c4 * wy + c5 * wz),
        ft * v_down + (c6 * wx + c7 * wy + c8 * wz),
    )
    return point, down, velocity


@register_jitable
def fixed_motion(
    state: Sequence[float], measurement: Sequence[float], frame: Sequence[float]
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The tow point's position and velocity in the fixed frame (m, m/s) from the properties
    (as ``tow_point_motion``) and ``frame`` = (the tow point's offset from the CG in body
    axes, m; the fixed frame's origin in ECEF, m; the first two rows of its ECEF-to-fixed
    rotation; the origin's altitude, m): the horizontal position is the origin's offset
    rotated into the start's axes, the vertical the altitude change (module docstring)."""
    tow_point = (frame[0], frame[1], frame[2])
    point, offset_down, velocity = tow_point_motion(state, measurement, tow_point)
    x, y, z = point[0] - frame[3], point[1] - frame[4], point[2] - frame[5]
    f0, f1, f2, f3, f4, f5 = frame[6], frame[7], frame[8], frame[9], frame[10], frame[11]
    altitude = measurement[1] - offset_down
    position = (f0 * x + f1 * y + f2 * z, f3 * x + f4 * y + f5 * z, frame[12] - altitude)
    return position, velocity


@njit(cache=True)
def read_motion(
    access: np.ndarray, frame: np.ndarray
) -> tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, ...]]:
    """``fixed_motion`` on the properties read through JSBSim's accessors (``jsbsim_direct``),
    and the outputs' properties: roll, pitch, yaw (rad), true airspeed (ft/s), throttle."""
    s, m = jsbsim_direct.STATE, jsbsim_direct.MEASUREMENT
    state = (
        jsbsim_direct.read_node(access, s),
        jsbsim_direct.read_node(access, s + 1),
        jsbsim_direct.read_node(access, s + 2),
        jsbsim_direct.read_node(access, s + 3),
        jsbsim_direct.read_node(access, s + 4),
        jsbsim_direct.read_node(access, s + 5),
        jsbsim_direct.read_node(access, s + 6),
        jsbsim_direct.read_node(access, s + 7),
    )
    measurement = (
        jsbsim_direct.read_node(access, m),
        jsbsim_direct.read_node(access, m + 1),
        jsbsim_direct.read_node(access, m + 2),
        jsbsim_direct.read_node(access, m + 3),
        jsbsim_direct.read_node(access, m + 4),
        jsbsim_direct.read_node(access, m + 5),
        jsbsim_direct.read_node(access, m + 6),
        jsbsim_direct.read_node(access, m + 7),
        jsbsim_direct.read_node(access, m + 8),
        jsbsim_direct.read_node(access, m + 9),
        jsbsim_direct.read_node(access, m + 10),
    )
    position, velocity = fixed_motion(state, measurement, frame)
    return position, velocity, (measurement[3], state[3], state[2], measurement[0], state[7])


class Flight:
    """JSBSim's steps from the trimmed start on, and the tow point's state after them.

    Args:
        fdm: the trimmed model.
        nodes: its property nodes.
        autopilot: reset at the trimmed start.
        tow_point_body_m: the tow point's offset from the CG, body axes, m.
        dt: JSBSim's time step, s.
        wind_field: a wind varying in space and time set in JSBSim before each step, or None.
        direct: fly, write the force and read the state in compiled code (``jsbsim_direct``)
            when this jsbsim build allows it; False: through the Python bindings (the same
            floats, slower).
    """

    def __init__(
        self,
        fdm: jsbsim.FGFDMExec,
        nodes: PropertyNodes,
        autopilot: Autopilot,
        tow_point_body_m: np.ndarray,
        dt: float,
        wind_field: WindField | None,
        direct: bool = True,
    ) -> None:
        self.fdm = fdm
        self.nodes = nodes
        self.autopilot = autopilot
        self.dt = dt
        self.steps = 0
        self.wind_field = wind_field
        self._tow_point = tuple(float(v) for v in tow_point_body_m)
        self._getters = nodes.state + nodes.measurement
        self._run = fdm.run  # the bound method ``direct_access`` holds the address of
        #: the nodes' C++ accessors for ``jsbsim_direct``'s compiled loop, force and state;
        #: None: through the Python bindings
        self.direct_access = jsbsim_direct.direct_access(nodes, self._run) if direct else None
        self._progress = np.zeros(2, dtype=np.int64)
        #: the cable force held over the step (N, fixed frame), as floats
        self._force = (0.0, 0.0, 0.0)
        # the fixed frame: the start's local NED axes, origin at the tow point now
        state, measurement = self._read()
        lat0, lon0 = state[0], state[1]
        point, offset_down, _ = tow_point_motion(state, measurement, self._tow_point)
        self.frame = units.FixedFrame(np.array(point), lat0, lon0)
        ecef_to_fixed = units.ecef_to_ned_rows(lat0, lon0)[:6]
        #: ``fixed_motion``'s frame, as floats and as the compiled ``read_motion`` takes it
        self._frame = (*self._tow_point, *point, *ecef_to_fixed, measurement[1] - offset_down)
        self._frame_array = np.array(self._frame)
        #: the last state's (time, position, velocity), for the wind within a cable step
        self.last_fix: tuple[float, np.ndarray, np.ndarray] | None = None

    @property
    def force_fixed(self) -> np.ndarray:
        """The cable force held over the step, N, fixed frame."""
        return np.array(self._force)

    @force_fixed.setter
    def force_fixed(self, force_fixed_n: np.ndarray) -> None:
        """Record the force JSBSim already has (the trim's), without writing it again."""
        self._force = (float(force_fixed_n[0]), float(force_fixed_n[1]), float(force_fixed_n[2]))

    def write_force(self, force_fixed_n: np.ndarray) -> None:
        """The cable force (N, fixed frame), held until the next call: its three components
        in lbf (``write_tow_force``'s arithmetic; the magnitude 1 it wrote at the trim stays)."""
        self.force_fixed = force_fixed_n
        fx, fy, fz = self._force
        if self.direct_access is not None:
            jsbsim_direct.write_force(self.direct_access, fx, fy, fz)
            return
        _, x, y, z = self.nodes.force
        to_pounds = units.newtons_to_pounds
        x(to_pounds(fx))
        y(to_pounds(fy))
        z(to_pounds(fz))

    def fly_to_step(self, target_steps: int) -> None:
        """JSBSim's steps up to step number ``target_steps``, the autopilot before each one.

        This runs at the flight model's rate (12 times a 0.1 s cable step): the measurement
        is read through the cached property nodes, the autopilot is the compiled kernel on
        the autopilot's own state (the saturation log is written only when a limit's state
        changes). With ``direct_access`` the reads, the autopilot, the writes and the calls of
        ``fdm.run()`` are one compiled call (``jsbsim_direct.fly_steps``), the same floats.
        """
        if self.direct_access is not None:
            self._fly_direct(target_steps)
            return
        autopilot = self.autopilot
        state, program = autopilot.state, autopilot.program
        run = self.fdm.run
        nodes = self.nodes
        vt, h_sl, v_down, phi, p, q, r, psidot, beta, v_east, v_north = nodes.measurement
        throttles, (elevator, aileron, rudder) = nodes.throttles, nodes.surfaces
        metres_per_foot = units.METRES_PER_FOOT
        atan2 = math.atan2
        dt = self.dt
        steps = self.steps
        set_wind = self._set_wind if self.wind_field is not None else None
        try:
            while steps < target_steps:
                if set_wind is not None:  # the field's wind at the aircraft, mid-step
                    set_wind((steps + 0.5) * dt)
                time = steps * dt
                throttle, elevator_cmd, aileron_cmd, rudder_cmd, changed = autopilot_step(
                    state,
                    program,
                    time,
                    vt() * metres_per_foot,
                    h_sl(),
                    -v_down() * metres_per_foot,
                    phi(),
                    p(),
                    q(),
                    r(),
                    psidot(),
                    beta(),
                    # the start heads north: the track angle from north is the one from the start
                    atan2(v_east(), v_north()),
                    True,
                )
                if changed:
                    autopilot.note_saturations(time, changed)
                for set_throttle in throttles:
                    set_throttle(throttle)
                elevator(elevator_cmd)
                aileron(aileron_cmd)
                rudder(rudder_cmd)
                run()
                steps += 1
        finally:
            self.steps = steps

    def _fly_direct(self, target_steps: int) -> None:
        """``fly_to_step`` compiled: the property traffic, the autopilot and the calls of
        ``fdm.run()`` in ``jsbsim_direct.fly_steps``, back in Python only to log a
        saturation. With a wind field (set from Python before each step) each step's
        property traffic and autopilot are one compiled call."""
        autopilot = self.autopilot
        state, program, access = autopilot.state, autopilot.program, self.direct_access
        dt = self.dt
        if self.wind_field is not None:
            steps = self.steps
            try:
                while steps < target_steps:
                    self._set_wind((steps + 0.5) * dt)  # the field's wind at the aircraft
                    changed = jsbsim_direct.autopilot_io(state, program, steps * dt, access)
                    if changed:
                        autopilot.note_saturations(steps * dt, changed)
                    self._run()
                    steps += 1
            finally:
                self.steps = steps
            return
        progress = self._progress
        fly_steps = jsbsim_direct.fly_steps
        while self.steps < target_steps:
            try:
                fly_steps(state, program, access, self.steps, target_steps, dt, progress)
            except SystemError as error:  # fdm.run() raised: its own exception, as it raised it
                self.steps = int(progress[jsbsim_direct.STEPS])
                if error.__cause__ is None:
                    raise
                raise error.__cause__ from None
            self.steps = int(progress[jsbsim_direct.STEPS])
            changed = int(progress[jsbsim_direct.CHANGED])
            if changed:
                autopilot.note_saturations((self.steps - 1) * dt, changed)

    def _set_wind(self, time: float) -> None:
        """JSBSim's wind for its next step: the field's at the aircraft at ``time``."""
        assert self.wind_field is not None and self.last_fix is not None
        fix_time, position, velocity = self.last_fix
        where = position + (time - fix_time) * velocity
        wind_fps = units.metres_to_feet(self.wind_field.velocity(where.reshape(1, 3), time)[0])
        north, east, down = self.nodes.wind
        north(float(wind_fps[0]))
        east(float(wind_fps[1]))
        down(float(wind_fps[2]))

    def _read(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The state's and the measurement's properties, now (one pass over the getters)."""
        values = tuple(map(operator.call, self._getters))
        return values[:STATE_SIZE], values[STATE_SIZE:]

    def state(self, time: float) -> TowPointState:
        """The tow point's state now, labelled ``time`` (s)."""
        if self.direct_access is not None:
            motion, velocity, values = read_motion(self.direct_access, self._frame_array)
            roll, pitch, yaw, airspeed_fps, throttle = values
        else:
            state, measurement = self._read()
            motion, velocity = fixed_motion(state, measurement, self._frame)
            roll, pitch, yaw = measurement[3], state[3], state[2]
            airspeed_fps, throttle = measurement[0], state[7]
        position = np.array(motion)
        velocity_array = np.array(velocity)
        if self.wind_field is not None:  # only the wind within the next step uses the fix
            self.last_fix = (float(time), position.copy(), velocity_array.copy())
        fx, fy, fz = self._force
        outputs = {
            "aircraft_roll_rad": roll,
            "aircraft_pitch_rad": pitch,
            # heading in (-pi, pi], continuous through the start's heading (north)
            "aircraft_yaw_rad": math.remainder(yaw, 2.0 * math.pi),
            "aircraft_airspeed_m_s": airspeed_fps * units.METRES_PER_FOOT,
            "aircraft_throttle": throttle,
            "tow_force_x_N": fx,
            "tow_force_y_N": fy,
            "tow_force_z_N": fz,
        }
        return TowPointState(
            time=float(time), position=position, velocity=velocity_array, outputs=outputs
        )
