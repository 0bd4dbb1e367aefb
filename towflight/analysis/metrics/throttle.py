"""What the tow costs the aircraft: the coupled flight against the same flight untowed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from towflight.analysis.metrics.columns import Columns, column, max_or_nan
from towflight.analysis.metrics.paths import horizontal_distance


@dataclass
class ThrottleCost:
    """What towing costs the aircraft: the coupled flight against the same flight untowed.

    The reference is a JSBSim flight of the same schedules with the same autopilot and the tow
    force held at zero (no cable), rather than JSBSim's trim throttle without the tow: the trim
    is a straight-flight value, while a turn or a climb raises the throttle whatever the tow,
    so only the same manoeuvre flown untowed isolates what the cable costs. (It is cheap: the
    untowed flight needs no cable solve.)

    Attributes:
        mean_towed, mean_untowed: mean throttle command (0-1) over the run.
        trim_towed, trim_untowed: JSBSim's trim throttle at t = 0 with and without the
            steady cable force.
        mean_airspeed_towed, mean_airspeed_untowed, min_airspeed_towed, min_airspeed_untowed:
            true airspeed, m/s.
        aircraft_path_difference_max: largest horizontal distance between the towed and the
            untowed tow-point paths, m (what the force feedback does to the path).
    """

    mean_towed: float
    mean_untowed: float
    trim_towed: float
    trim_untowed: float
    mean_airspeed_towed: float
    mean_airspeed_untowed: float
    min_airspeed_towed: float
    min_airspeed_untowed: float
    aircraft_path_difference_max: float

    @property
    def cost(self) -> float:
        """Mean throttle towed minus untowed (throttle units, 0-1)."""
        return self.mean_towed - self.mean_untowed


def throttle_cost(
    towed: Columns, untowed: Columns, trim_towed: float, trim_untowed: float
) -> ThrottleCost:
    """The ``ThrottleCost`` of a towed flight against the untowed one (both need the columns
    ``aircraft_throttle`` and ``aircraft_airspeed_m_s``); the untowed flight is measured over
    as many levels as the towed one recorded (a towed run may stop early)."""
    common = min(len(column(towed, "time_s")), len(column(untowed, "time_s")))
    _, path_change = horizontal_distance(towed, untowed, "aircraft")
    throttle = column(towed, "aircraft_throttle")
    airspeed = column(towed, "aircraft_airspeed_m_s")
    throttle_untowed = column(untowed, "aircraft_throttle")[:common]
    airspeed_untowed = column(untowed, "aircraft_airspeed_m_s")[:common]
    return ThrottleCost(
        mean_towed=float(np.mean(throttle)),
        mean_untowed=float(np.mean(throttle_untowed)),
        trim_towed=trim_towed,
        trim_untowed=trim_untowed,
        mean_airspeed_towed=float(np.mean(airspeed)),
        mean_airspeed_untowed=float(np.mean(airspeed_untowed)),
        min_airspeed_towed=float(np.min(airspeed)),
        min_airspeed_untowed=float(np.min(airspeed_untowed)),
        aircraft_path_difference_max=max_or_nan(path_change),
    )
