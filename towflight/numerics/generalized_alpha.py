"""Time levels of a one-step scheme for first-order systems M(y) y' = f(y).

The generalised-alpha method of Jansen, Whiting and Hulbert (2000, Comput. Methods Appl. Mech.
Engrg. 190, 305-319), the first-order form of Chung and Hulbert's method that WHOI Cable applies
to the box scheme, carries the rate v = y' of every unknown from step to step and solves

    M(y_a) v_m = f(y_a),
    y_a = y_n + alpha_f (y_{n+1} - y_n),   v_m = v_n + alpha_m (v_{n+1} - v_n),
    y_{n+1} = y_n + dt ((1 - gamma) v_n + gamma v_{n+1}).

Eliminating v_{n+1} with the last line, v_m = (alpha_m / gamma) (y_{n+1} - y_n) / dt
+ (1 - alpha_m / gamma) v_n: the unknowns stay y_{n+1}, and the rates are a history updated
after each step. On y' = lambda y the amplification factor tends to -rho_inf as
|lambda dt| -> infinity (the Nyquist-limit modes lose a factor rho_inf per step) and the
method is second order when gamma = 1/2 + alpha_m - alpha_f; with

    alpha_m = (3 - rho_inf) / (2 (1 + rho_inf)),   alpha_f = 1 / (1 + rho_inf)

it is A-stable and damps the low frequencies least for the chosen rho_inf (tests/unit/
test_generalized_alpha.py measures all three properties). rho_inf = 1 gives
alpha_f = alpha_m = gamma = 1/2: the centred (box, trapezoidal-midpoint) scheme, in which the
old rates drop out.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TimeLevels:
    """Where a step evaluates its states and rates.

    Attributes:
        alpha_f: weight of the new level in the state y_a.
        alpha_m: weight of the new level in the rate v_m.
        gamma: weight of the new rate in the update of y.
    """

    alpha_f: float = 0.5
    alpha_m: float = 0.5
    gamma: float = 0.5

    @classmethod
    def centred(cls) -> TimeLevels:
        """The paper's box scheme: every equation centred in the middle of the step."""
        return cls()

    @classmethod
    def generalized_alpha(cls, rho_infinity: float) -> TimeLevels:
        """Second-order generalised-alpha with spectral radius ``rho_infinity`` at dt -> inf."""
        if not 0.0 <= rho_infinity <= 1.0:
            raise ValueError(f"rho_infinity = {rho_infinity}: must lie in [0, 1]")
        alpha_m = 0.5 * (3.0 - rho_infinity) / (1.0 + rho_infinity)
        alpha_f = 1.0 / (1.0 + rho_infinity)
        return cls(alpha_f=alpha_f, alpha_m=alpha_m, gamma=0.5 + alpha_m - alpha_f)

    @property
    def uses_rates(self) -> bool:
        """False when the old rates drop out of ``rate`` (the centred scheme)."""
        return self.alpha_m != self.gamma

    def value(self, new: np.ndarray, old: np.ndarray) -> np.ndarray:
        """y_a, the state at which the equations are evaluated."""
        return old + self.alpha_f * (new - old)

    def rate(self, new: np.ndarray, old: np.ndarray, rate_old: np.ndarray, dt: float) -> np.ndarray:
        """v_m, the rate at which the equations are evaluated."""
        ratio = self.alpha_m / self.gamma
        if not self.uses_rates:
            return (new - old) / dt
        return ratio * (new - old) / dt + (1.0 - ratio) * rate_old

    def new_rate(
        self, new: np.ndarray, old: np.ndarray, rate_old: np.ndarray, dt: float
    ) -> np.ndarray:
        """v_{n+1}, the rate carried to the next step (compiled: ``level_kernels.new_rate``)."""
        return _compiled_new_rate()(new, old, rate_old, self.gamma, dt)


@functools.cache
def _compiled_new_rate():  # noqa: ANN202
    """``level_kernels.new_rate``, imported at the first step (numba is not needed before)."""
    from towflight.numerics.level_kernels import new_rate

    return new_rate
