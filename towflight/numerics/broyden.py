"""Broyden's method (the paper's per-step solver) and Newton, on banded Jacobians, globalised.

Broyden's "good" update of the Jacobian, J+ = J + (dF - J s) s^T / (s^T s), is applied to
its inverse through Sherman-Morrison:

    H+ = H + (s - H y) (s^T H) / (s^T H y),     y = dF, s = dx,

kept as H_k = H_0 + sum_i p_i q_i^T with H_0 the banded LU of the last finite-difference
Jacobian. Each iteration costs one banded solve, one transposed solve and O(k n) for the k
stored rank-one terms: O(nodes), never a dense solve. Newton rebuilds the Jacobian every
iteration.

Safeguards (issue 9), none of which changes an iteration that converges normally:
- a step is accepted only if it lowers the scaled residual norm (``line_search.backtrack``):
  along a quasi-Newton direction a few shorter steps are tried, then the Jacobian is rebuilt
  at the current (good) point, never at a rejected one; along a fresh Newton direction the
  search backtracks further, and if even that finds no decrease the solve fails honestly;
- the rank-one update is skipped when |s^T H y| is tiny against |s| |H y| (the update's
  denominator: it would blow up the approximate inverse);
- the Jacobian is rebuilt when Broyden has run ``refresh_after`` iterations without it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from towflight.numerics.banded import BandedLU, BandedPattern, finite_difference_jacobian
from towflight.numerics.line_search import backtrack
from towflight.numerics.vector_kernels import add_scaled, dot, scaled_norms

METHODS = ("broyden", "newton")


def _floats(v: np.ndarray) -> np.ndarray:
    """v as a contiguous float64 array for the compiled kernels (no copy when it is one)."""
    return np.ascontiguousarray(v, dtype=np.float64)


class ConvergenceError(Exception):
    """The iteration did not reach the tolerance. Carries the last accepted scaled residual
    and the last accepted iterate (never a rejected trial point)."""

    def __init__(
        self,
        message: str,
        residual: float,
        iterate: np.ndarray | None = None,
        stats: SolveStats | None = None,
    ) -> None:
        super().__init__(message)
        self.residual = residual
        self.iterate = iterate
        self.stats = stats


@dataclass
class SolverOptions:
    """Settings of the per-step nonlinear solve and of the time loop's fallbacks.

    Attributes:
        method: "broyden" (default, the paper's) or "newton".
        tolerance: converged when every residual, divided by its row scale, is below this.
        max_iterations: residual evaluations allowed per solve (Jacobian evaluations aside),
            line-search trials included.
        refresh_after: Broyden iterations after which the Jacobian is rebuilt.
        max_jacobians: Jacobian rebuilds allowed per Broyden solve.
        quasi_newton_trials: trial steps along a Broyden direction before the Jacobian is
            rebuilt at the current point instead.
        newton_trials: trial steps along a fresh Newton direction before the solve fails.
        update_safeguard: the rank-one update is skipped when |s^T H y| < this |s| |H y|.
        newton_restart: on failure, restart the step with a fresh Jacobian and Newton.
        max_halvings: then subdivide the step down to dt / 2^max_halvings (0: never).
    """

    method: str = "broyden"
    tolerance: float = 1e-10
    max_iterations: int = 60
    refresh_after: int = 8
    max_jacobians: int = 4
    quasi_newton_trials: int = 2
    newton_trials: int = 12
    update_safeguard: float = 1e-6
    newton_restart: bool = True
    max_halvings: int = 6

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method = {self.method!r}: must be one of {', '.join(METHODS)}")


@dataclass
class SolveStats:
    iterations: int = 0
    jacobians: int = 0
    residual: float = float("inf")
    backtracks: int = 0  # trial steps shorter than the full one
    rejected: int = 0  # directions given up for a Jacobian rebuilt at the current point
    skipped_updates: int = 0  # rank-one updates left out by the safeguard


@dataclass
class QuasiNewtonSolver:
    """Solves F(x) = 0 repeatedly (one call per time step), keeping the LU between calls.

    Attributes:
        pattern: sparsity and colouring of the Jacobian.
        unknown_scales: typical magnitudes of the unknowns (finite-difference steps).
        row_scales: typical magnitudes of the residual rows (convergence test).
        options: see ``SolverOptions``.
        total_jacobians: Jacobians built over the solver's life.
    """

    pattern: BandedPattern
    unknown_scales: np.ndarray
    row_scales: np.ndarray
    options: SolverOptions = field(default_factory=SolverOptions)
    total_jacobians: int = 0
    _lu: BandedLU | None = None
    _stale: bool = True

    def invalidate(self) -> None:
        """Force a fresh Jacobian at the next solve (e.g. after the mesh or dt changed)."""
        self._stale = True

    def save_state(self) -> dict[str, np.ndarray]:
        """What the next solve depends on: the kept LU, its staleness, the rebuild count."""
        state = {
            "stale": np.array(self._stale),
            "total_jacobians": np.array(self.total_jacobians),
        }
        if self._lu is not None:
            state |= {"lu": self._lu.lu, "piv": self._lu.piv}
        return state

    def restore_state(self, state: dict[str, np.ndarray]) -> None:
        """Undo ``save_state`` (on a solver built for the same pattern and scales)."""
        self._stale = bool(state["stale"])
        self.total_jacobians = int(state["total_jacobians"])
        self._lu = None
        if "lu" in state:
            self._lu = BandedLU.from_factors(
                np.array(state["lu"]), np.array(state["piv"]), self.pattern.kl, self.pattern.ku
            )

    def _refresh(self, fun: Callable, x: np.ndarray, f: np.ndarray, stats: SolveStats) -> None:
        # a residual may bring its own banded Jacobian (the step system's compiled one)
        jacobian = getattr(fun, "banded_jacobian", None)
        if jacobian is not None:
            ab = jacobian(x, f, self.unknown_scales)
        else:
            ab = finite_difference_jacobian(fun, x, f, self.pattern, self.unknown_scales)
        self._lu = BandedLU(ab, self.pattern.kl, self.pattern.ku)
        stats.jacobians += 1
        self.total_jacobians += 1
        self._stale = False

    def _norm(self, f: np.ndarray) -> float:
        """The convergence measure: the largest scaled residual."""
        return scaled_norms(_floats(f), _floats(self.row_scales))[0]

    def _merit(self, f: np.ndarray) -> float:
        """The line search's measure: the 2-norm of the scaled residual (smooth in x)."""
        return scaled_norms(_floats(f), _floats(self.row_scales))[1]

    def solve(
        self,
        fun: Callable[[np.ndarray], np.ndarray],
        x0: np.ndarray,
        method: str | None = None,
    ) -> tuple[np.ndarray, SolveStats]:
        """Iterate from x0; returns the solution and the iteration counts.

        ``method`` overrides the options' method for this solve (the loop's Newton restart).
        Raises ConvergenceError (with the last accepted scaled residual and iterate) when the
        tolerance is not reached within the allowed iterations and Jacobian rebuilds, when no
        step along a fresh Newton direction lowers the residual, or on a non-finite start.
        """
        opts = self.options
        newton = (method or opts.method) == "newton"
        stats = SolveStats()
        x = x0.copy()
        f = fun(x)
        norm, merit = self._norm(f), self._merit(f)
        stats.residual = norm
        if not np.isfinite(norm):
            raise ConvergenceError(
                "the residual at the initial guess is not finite", norm, None, stats
            )
        if norm < opts.tolerance:
            return x, stats
        # fresh: the LU is the Jacobian at x itself, with no rank-one terms
        fresh = self._stale or self._lu is None or newton
        if fresh:
            self._refresh(fun, x, f, stats)
        p_list: list[np.ndarray] = []
        q_list: list[np.ndarray] = []
        z = self._lu.solve(f)  # H F at x
        since_refresh = 0
        while True:
            trials = opts.newton_trials if fresh else opts.quasi_newton_trials
            trials = min(trials, opts.max_iterations - stats.iterations)
            search = backtrack(fun, self._merit, x, -z, merit, trials)
            stats.iterations += search.evaluations
            stats.backtracks += search.evaluations - 1
            if not search.accepted:
                if stats.iterations >= opts.max_iterations:
                    raise ConvergenceError(
                        f"no convergence in {stats.iterations} iterations", norm, x, stats
                    )
                if fresh:
                    raise ConvergenceError(
                        "no step along the Newton direction lowers the residual (the guess is "
                        "outside the root's basin)",
                        norm,
                        x,
                        stats,
                    )
                if stats.jacobians >= opts.max_jacobians:
                    raise ConvergenceError(
                        f"no convergence after {stats.jacobians} Jacobian rebuilds", norm, x, stats
                    )
                # the quasi-Newton direction is poor: rebuild at the current, good point
                stats.rejected += 1
                self._refresh(fun, x, f, stats)
                fresh, since_refresh = True, 0
                p_list.clear()
                q_list.clear()
                z = self._lu.solve(f)
                continue
            s = search.x - x
            x, f, merit = search.x, search.f, search.merit
            norm = self._norm(f)
            stats.residual = norm
            since_refresh += 1
            if norm < opts.tolerance:
                if since_refresh > opts.refresh_after // 2:
                    self._stale = True  # converging slowly: start the next step afresh
                return x, stats
            if stats.iterations >= opts.max_iterations:
                raise ConvergenceError(
                    f"no convergence in {stats.iterations} iterations", norm, x, stats
                )
            if newton or since_refresh >= opts.refresh_after:
                if stats.jacobians >= opts.max_jacobians and not newton:
                    raise ConvergenceError(
                        f"no convergence after {stats.jacobians} Jacobian rebuilds", norm, x, stats
                    )
                self._refresh(fun, x, f, stats)
                fresh, since_refresh = True, 0
                p_list.clear()
                q_list.clear()
                z = self._lu.solve(f)
                continue
            z, skipped = self._update(s, f, z, p_list, q_list)  # z = H_{k+1} F at the new x
            stats.skipped_updates += skipped
            fresh = False

    def _update(
        self, s: np.ndarray, f_new: np.ndarray, z_old: np.ndarray, p_list: list, q_list: list
    ) -> tuple[np.ndarray, bool]:
        """Broyden's good update of H for the step s just taken (any length, so damped steps
        too): H+ = H + (s - H y)(s^T H) / (s^T H y), with H y = H F_new - H F_old and
        z_old = H F_old. Appends the rank-one term to (p_list, q_list) and returns
        (H+ F_new, False), or (H F_new, True) when the safeguard skipped the update:
        |s^T H y| < update_safeguard |s| |H y|, where the term would blow up the inverse."""
        z_new = self._apply(f_new, p_list, q_list)  # H F_new
        hy = z_new - z_old
        denom = dot(s, hy)
        # |s^T H y| > c |s| |H y|, squared (dot products: this runs every iteration)
        limit = self.options.update_safeguard**2 * dot(s, s) * dot(hy, hy)
        if not (math.isfinite(denom) and denom * denom > limit):
            return z_new, True
        q = self._apply_transposed(s, p_list, q_list)  # H^T s
        p = (s - hy) / denom
        p_list.append(p)
        q_list.append(q)
        return z_new + p * dot(q, f_new), False

    def _apply(self, v: np.ndarray, p_list: list, q_list: list) -> np.ndarray:
        out = self._lu.solve(v)
        for p, q in zip(p_list, q_list, strict=True):
            add_scaled(out, p, dot(q, v))
        return out

    def _apply_transposed(self, v: np.ndarray, p_list: list, q_list: list) -> np.ndarray:
        out = self._lu.solve(v, transposed=True)
        for p, q in zip(p_list, q_list, strict=True):
            add_scaled(out, q, dot(p, v))
        return out
