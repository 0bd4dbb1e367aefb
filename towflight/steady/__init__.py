"""Steady states of the tow: one home for them.

- ``straight``: the discrete equilibrium of straight, level, steady tow (the run's start);
- ``cable_ode``: the independent integration of the steady cable ODE (the straight solver's
  first guess, and the tests' reference for it);
- ``turn``: the steady turn, climb or helix solved directly, in the frame turning with the
  aircraft (the relative equilibrium of the dynamic scheme).

A scenario's steady tow and its files (``towflight steady``) are ``towflight.analysis.steady_tow``:
this package knows the step equations, not scenarios.
"""
