"""Steady states of the tow: one home for them.

- ``straight``: the discrete equilibrium of straight, level, steady tow (the run's start);
- ``cable_ode``: the independent integration of the steady cable ODE (the straight solver's
  first guess, and the tests' reference for it);
- ``turn``: the steady turn, climb or helix solved directly, in the frame turning with the
  aircraft (the relative equilibrium of the dynamic scheme);
- ``tow``: ``steady(scenario, turn_rate_rad_s=..., climb_rate_m_s=...)``, the scenario-level
  entry point behind ``towflight steady``.

``steady`` is imported on first use, so that ``towflight.steady.turn`` can be imported by the
time loop without importing the scenario layer.
"""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    if name in ("steady", "SteadyTow"):
        from towflight.steady import tow

        return getattr(tow, name)
    raise AttributeError(f"module 'towflight.steady' has no attribute {name!r}")
