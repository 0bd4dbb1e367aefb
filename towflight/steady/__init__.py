"""Steady states of the tow: straight flight (``straight``, now ``towflight.equilibrium``) and
the steady turn, climb or helix solved directly (``turn``).

``steady(scenario, turn_rate_rad_s=..., climb_rate_m_s=...)`` (``towflight.steady.tow``) is
imported on first use, so that ``towflight.steady.turn`` can be imported by the time loop
without importing the scenario layer.
"""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    if name in ("steady", "SteadyTow"):
        from towflight.steady import tow

        return getattr(tow, name)
    raise AttributeError(f"module 'towflight.steady' has no attribute {name!r}")
