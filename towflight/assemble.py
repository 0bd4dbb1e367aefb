"""From a validated scenario to the objects of a simulation (the one place that knows both)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from towflight import scenario as scenario_io
from towflight.atmosphere import calibrated_airspeed, speed_of_sound
from towflight.body.base import TowedBody
from towflight.body.drogue import Drogue
from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.cable.mesh import REMOVE_FRACTION, GradedMesh, graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.errors import ModelError, ScenarioError
from towflight.numerics.broyden import SolverOptions
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.results import load_timeseries
from towflight.simulation import Simulation
from towflight.towpoint.base import TowPoint
from towflight.towpoint.prescribed import PrescribedPath
from towflight.towpoint.replay import ReplayPath
from towflight.weather import TurbulenceConfig, WeatherConfigError, WindField, build_wind_field
from towflight.winch.base import Winch
from towflight.winch.constant_tension import ConstantTensionWinch, TensionLoop
from towflight.winch.drum import DrumParameters
from towflight.winch.motor import MotorWinch
from towflight.winch.schedule import PayoutSchedule, ScheduleWinch


def wind_field(sc: dict[str, Any]) -> WindField | None:
    """The wind field of the [environment] weather tables (docs/weather.md), or None when
    the wind is today's uniform ``wind_m_s`` alone (no profile, gust or turbulence). The
    fixed frame's origin (the tow point at t = 0) is at ``tow.altitude_m`` over sea-level
    ground."""
    config = scenario_io.weather(sc["environment"])
    if config.profile is None and not config.gusts and config.turbulence.model == "none":
        return None
    try:
        return build_wind_field(config, origin_altitude_m=sc["tow"]["altitude_m"])
    except WeatherConfigError as exc:
        raise ScenarioError(str(exc)) from None


def environment(sc: dict[str, Any]) -> Environment:
    """The air: uniform, or the standard atmosphere with the fixed frame's origin (the tow
    point at t = 0) at ``tow.altitude_m``; with a wind field its uniform wind is the
    field's mean (profile) wind at the origin."""
    env = sc["environment"]
    field = wind_field(sc)
    wind = np.array(env["wind_m_s"], dtype=float)
    if field is not None:
        config = scenario_io.weather(env)
        if config.profile is not None:
            wind = build_wind_field(
                replace(config, gusts=(), turbulence=TurbulenceConfig()),
                origin_altitude_m=sc["tow"]["altitude_m"],
            ).velocity(np.zeros((1, 3)), 0.0)[0]
    if env["atmosphere"] == "isa":
        air = Environment.standard(sc["tow"]["altitude_m"], env["gravity_m_s2"], wind)
    else:
        air = Environment(
            air_density=env["air_density_kg_m3"], gravity=env["gravity_m_s2"], wind=wind
        )
    return air if field is None else replace(air, wind_field=field)


def cable(sc: dict[str, Any]) -> CableProperties:
    """The cable's properties from its [cable] keys (``scenario.schema.CABLE_FIELDS``)."""
    return scenario_io.build_model(CableProperties, "cable", sc["cable"], scenario_io.CABLE_FIELDS)


def time_levels(sc: dict[str, Any]) -> TimeLevels:
    """The time levels of cable and body ([solver] time_scheme, rho_infinity)."""
    solver = sc["solver"]
    if solver["time_scheme"] == "box":
        return TimeLevels.centred()
    body = sc["body"]
    if body["model"] == "module" and body.get("time_scheme") == "backward_euler":
        raise ScenarioError(
            '[body] time_scheme = "backward_euler" cannot be used with [solver] time_scheme = '
            '"generalized_alpha", which integrates the body as well: remove the body key or '
            'use [solver] time_scheme = "box"'
        )
    return TimeLevels.generalized_alpha(solver["rho_infinity"])


def body(sc: dict[str, Any], env: Environment) -> TowedBody:
    b = sc["body"]
    if b["model"] == "drogue":
        return Drogue(mass=b["mass_kg"], drag_area=b["drag_area_m2"], env=env)
    if b["model"] == "module":
        return ModuleBody(scenario_io.build_model(ModuleParameters, "body", b), env)
    raise ScenarioError(f"[body] model: {b['model']!r} has no builder")


#: the prescribed path's arguments and the [tow] keys that give them
PRESCRIBED_KEYS = {
    "speed": "speed_m_s",
    "turn_rate": "turn_rate_rad_s",
    "climb_rate": "climb_rate_m_s",
}


def winch(sc: dict[str, Any]) -> Winch:
    """The [winch] model, the loop's actor beside the tow point: ``tow.payout_speed_m_s`` is
    u_c (schedule) or the drum's command (motor); constant_tension has no command."""
    w = sc["winch"]
    payout = PayoutSchedule(scenario_io.schedule(sc["tow"]["payout_speed_m_s"]))
    if w["model"] == "schedule":
        return ScheduleWinch(payout)
    drum = scenario_io.build_model(DrumParameters, "winch", w, scenario_io.DRUM_FIELDS)
    if w["model"] == "motor":
        return MotorWinch(payout, drum)
    loop = scenario_io.build_model(TensionLoop, "winch", w, scenario_io.TENSION_LOOP_FIELDS)
    return ConstantTensionWinch(loop, drum)


def tow_point(sc: dict[str, Any]) -> TowPoint:
    """The tow point driver (the aircraft end's motion; the winch is ``winch``)."""
    tow = sc["tow"]
    if tow["mode"] == "prescribed":
        try:
            return PrescribedPath(
                **{name: scenario_io.schedule(tow[key]) for name, key in PRESCRIBED_KEYS.items()}
            )
        except ModelError as exc:
            key = PRESCRIBED_KEYS.get(exc.parameter, exc.parameter)
            raise ScenarioError(f"[tow] {key} {exc.problem}") from None
    if tow["mode"] == "replay":
        replay = replay_path(tow["replay_file"])
        first, last = float(replay.time[0]), float(replay.time[-1])
        if not (first <= 1e-9 and sc["duration_s"] <= last + 1e-9):
            raise ScenarioError(
                f"[tow] replay_file {tow['replay_file']!r} covers {first:g}-{last:g} s, but the "
                f"run needs 0-{sc['duration_s']:g} s (duration_s): shorten duration_s or "
                "record a longer run"
            )
        return replay
    if tow["mode"] == "jsbsim":
        if not flies_in_own_process(tow["jsbsim_process"]):
            return jsbsim_tow_point(sc)
        from towflight.towpoint.process import Recipe, TowPointProcess

        recipe = Recipe(
            jsbsim_tow_point,
            (sc,),
            name=f"the JSBSim aircraft {tow['aircraft']}",
            attributes=JSBSIM_ATTRIBUTES,
        )
        return TowPointProcess(recipe)
    raise ScenarioError(f"[tow] mode: {tow['mode']!r} has no builder")


#: what the outputs read of a JSBSim tow point in its own process (runner: saturations)
JSBSIM_ATTRIBUTES = ("saturations", "frame", "mass_kg", "tow_point_body_m", "trim_report")


def flies_in_own_process(choice: str) -> bool:
    """[tow] jsbsim_process: same (the default) or separate. The results are the same bit
    for bit either way; separate was slower than in-process on every measurement of this
    project's two-core machine, busy or idle (docs/performance.md, "Round 6: coupled"), so
    no choice is made for the user from the machine's state."""
    from towflight.towpoint import process

    if choice == "separate" and not process.AVAILABLE:
        raise ScenarioError(
            '[tow] jsbsim_process = "separate" needs a platform that can fork (Linux, '
            'macOS); use "same"'
        )
    return choice == "separate"


def jsbsim_tow_point(sc: dict[str, Any]) -> TowPoint:
    """The JSBSim aircraft of a jsbsim-mode scenario (built where it flies: in this process,
    or in the child of ``towpoint.process``, which then imports jsbsim, not this one)."""
    tow = sc["tow"]
    # imported here: JSBSim is needed only in this mode
    from towflight.towpoint.jsbsim_aircraft import POD_TOW_POINTS_IN, JSBSimTowPoint

    if tow["tow_point"] != "tail" and tow["aircraft"] not in POD_TOW_POINTS_IN:
        raise ScenarioError(
            f'[tow] tow_point = "{tow["tow_point"]}": {tow["aircraft"]!r} has no reel pods; '
            f'use tow_point = "tail" or aircraft = {", ".join(POD_TOW_POINTS_IN)}'
        )
    check_speed_limits(sc)
    return JSBSimTowPoint(
        tow["aircraft"],
        tow_point_body_m=tow["tow_point_m"] or None,
        altitude_m=tow["altitude_m"],
        speed_m_s=scenario_io.schedule(tow["speed_m_s"]),
        turn_rate_rad_s=scenario_io.schedule(tow["turn_rate_rad_s"]),
        climb_rate_m_s=scenario_io.schedule(tow["climb_rate_m_s"]),
        dt=tow["jsbsim_dt_s"],
        wind_m_s=environment(sc).wind,
        tow_point=tow["tow_point"],
        wind_field=wind_field(sc),
    )


#: the flown aircraft's maximum operating speeds: (V_MO as calibrated airspeed, m/s, M_MO);
#: aircraft/learjet35/README.md gives their sources
SPEED_LIMITS = {"learjet35": (350.0 * 0.514444, 0.81)}


def check_speed_limits(sc: dict[str, Any]) -> None:
    """Refuse a speed schedule that flies the aircraft past its V_MO or M_MO.

    The schedule's speed is the true airspeed; it is checked every dt_s over the run at the
    altitude the climb-rate schedule reaches then (the standard atmosphere).
    """
    tow = sc["tow"]
    limits = SPEED_LIMITS.get(tow["aircraft"])
    if limits is None:
        return
    vmo, mmo = limits
    speed = scenario_io.schedule(tow["speed_m_s"])
    climb = scenario_io.schedule(tow["climb_rate_m_s"])
    steps = int(round(sc["duration_s"] / sc["dt_s"]))
    for t in np.arange(steps + 1) * sc["dt_s"]:
        altitude = tow["altitude_m"] + climb.integral(0.0, float(t))
        v = speed(float(t))
        if not -500.0 <= altitude <= 20000.0:
            raise ScenarioError(
                f"[tow] climb_rate_m_s takes the aircraft to {altitude:.0f} m at t = {t:g} s, "
                "outside the standard atmosphere used here (-500 to 20000 m)"
            )
        mach = v / speed_of_sound(altitude)
        cas = calibrated_airspeed(v, altitude)
        if mach > mmo or cas > vmo:
            raise ScenarioError(
                f"[tow] speed_m_s = {v:g} m/s at t = {t:g} s, {altitude:.0f} m ([tow] "
                f"altitude_m plus the climb) is Mach {mach:.3f}, {cas / 0.514444:.0f} KCAS: "
                f"past {tow['aircraft']}'s M_MO {mmo} / V_MO {vmo / 0.514444:.0f} KCAS; fly "
                "slower or higher"
            )


def replay_path(path: str) -> ReplayPath:
    """The tow point of a recorded run (its timeseries.csv)."""
    try:
        columns = load_timeseries(path)
    except (OSError, ValueError) as exc:
        raise ScenarioError(f"[tow] replay_file {path!r}: cannot be read ({exc})") from None
    needed = [f"aircraft_{c}_m" for c in "xyz"] + [f"aircraft_v{c}_m_s" for c in "xyz"]
    missing = [c for c in ["time_s", *needed] if c not in columns]
    if missing:
        raise ScenarioError(f"[tow] replay_file {path!r}: no column {', '.join(missing)}")
    position = np.column_stack([columns[f"aircraft_{c}_m"] for c in "xyz"])
    velocity = np.column_stack([columns[f"aircraft_v{c}_m_s"] for c in "xyz"])
    try:
        path_model = ReplayPath(columns["time_s"], position, velocity)
    except ModelError as exc:
        raise ScenarioError(
            f"[tow] replay_file {path!r}: the recorded {exc.parameter} {exc.problem}"
        ) from None
    return path_model


def check_cable_length(sc: dict[str, Any], mesh: GradedMesh) -> None:
    """Refuse, before the run, a winch schedule that would leave fewer than two elements
    (a winch model's length is known only as it runs: the loop's mesh checks it then)."""
    if sc["winch"]["model"] != "schedule":
        return
    c = sc["cable"]
    winch = PayoutSchedule(scenario_io.schedule(sc["tow"]["payout_speed_m_s"]))
    steps = int(round(sc["duration_s"] / sc["dt_s"]))
    times = np.arange(steps + 1) * sc["dt_s"]
    lengths = np.array([winch.length(c["length_m"], float(t)) for t in times])
    k = int(np.argmin(lengths))
    shortest = lengths[k]
    if shortest <= 0.0 or mesh.arc_lengths(shortest).size < 3:
        minimum = mesh.ideal(1) * (1.0 + REMOVE_FRACTION * mesh.ratio)
        raise ScenarioError(
            f"[tow] payout_speed_m_s reels the cable in to {shortest:.2f} m at t = {times[k]:g} s, "
            f"which leaves fewer than two elements (the mesh needs more than {minimum:.2f} m); "
            "reel in less, or start with a longer cable"
        )


def simulation(sc: dict[str, Any]) -> Simulation:
    """The simulation a validated scenario describes."""
    env = environment(sc)
    c = sc["cable"]
    solver = sc["solver"]
    mesh = GradedMesh.for_cable(c["length_m"], c["nodes"], c["grading_ratio"])
    check_cable_length(sc, mesh)
    return Simulation(
        cable=cable(sc),
        mesh=mesh,
        arc_length=graded_arc_lengths(c["length_m"], c["nodes"], c["grading_ratio"]),
        body=body(sc, env),
        tow_point=tow_point(sc),
        winch=winch(sc),
        env=env,
        dt=sc["dt_s"],
        duration=sc["duration_s"],
        levels=time_levels(sc),
        output_every=int(round(sc["output_dt_s"] / sc["dt_s"])),
        solver=SolverOptions(
            method=solver["method"],
            tolerance=solver["tolerance"],
            max_iterations=solver["max_iterations"],
        ),
    )
