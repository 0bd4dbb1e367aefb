"""Steady states of the tow: one home for them.

- ``straight``: the discrete equilibrium of straight, level, steady tow (the run's start);
- ``cable_ode``: the independent integration of the steady cable ODE (the straight solver's
  first guess, and the tests' reference for it).
"""
