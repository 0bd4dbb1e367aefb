"""Broyden's method (the paper's per-step solver) and Newton, on banded Jacobians, globalised.

Broyden's "good" update of the Jacobian, J+ = J + (dF - J s) s^T / (s^T s), is applied to
its inverse through Sherman-Morrison:

    H+ = H + (s - H y) (s^T H) / (s^T H y) = (I + w s^T) H,     y = dF, s = dx,

with w = (s - H y) / (s^T H y), kept in product form, H_k = (I + w_{k-1} s_{k-1}^T) ...
(I + w_0 s_0^T) H_0, with H_0 the banded LU of the last finite-difference Jacobian. Each
iteration costs one banded solve and O(k n) for the k stored steps: O(nodes), never a dense
solve (numerics/broyden_kernel.py). Newton rebuilds the Jacobian every iteration. The chord
iteration keeps H = H_0 (the kept LU, no update): the same safeguards and refresh rules, each
direction one banded solve and nothing else (docs/performance.md, round 7: on the cable's
steps it needs no more iterations than Broyden's).

Safeguards (issue 9), none of which changes an iteration that converges normally:
- a step is accepted only if it lowers the scaled residual norm (``line_search.backtrack``):
  along a quasi-Newton direction a few shorter steps are tried, then the Jacobian is rebuilt
  at the current (good) point, never at a rejected one; along a fresh Newton direction the
  search backtracks further, and if even that finds no decrease the solve fails honestly;
- the rank-one update is skipped when |s^T H y| is tiny against |s| |H y| (the update's
  denominator: it would blow up the approximate inverse);
- the Jacobian is rebuilt when Broyden has run ``refresh_after`` iterations without it.

The iteration itself is compiled (numerics/broyden_kernel.py, a state machine that asks for
residuals and Jacobians); ``QuasiNewtonSolver.solve`` drives it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from towflight.numerics import broyden_kernel as kernel
from towflight.numerics.banded import BandedLU, BandedPattern, finite_difference_jacobian

METHODS = ("broyden", "chord", "newton")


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
        method: "chord" (default: the kept LU without rank-one updates; on the cable's
            steps no more iterations than Broyden's, docs/performance.md round 7),
            "broyden" (the paper's) or "newton".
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

    method: str = "chord"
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


def start_iteration(
    vectors: np.ndarray,
    counts: np.ndarray,
    reals: np.ndarray,
    x0: np.ndarray,
    options: SolverOptions,
    fresh: bool,
    newton: bool,
    chord: bool = False,
) -> None:
    """Put a solve's start into the kernel's workspace (numerics/broyden_kernel.py): the
    first iterate, zeroed counters, the options' limits; ``fresh``: the kept LU is the
    Jacobian at x0 (or there is none yet), ``newton``: Newton's method instead of Broyden's,
    ``chord``: the chord iteration (the kept LU, no rank-one updates)."""
    vectors[kernel.X] = x0
    counts[:] = 0
    counts[kernel.FRESH] = fresh
    counts[kernel.NEWTON] = newton
    counts[kernel.CHORD] = chord
    counts[kernel.MAX_ITERATION_COUNT] = options.max_iterations
    counts[kernel.MAX_JACOBIAN_COUNT] = options.max_jacobians
    counts[kernel.REFRESH_AFTER] = options.refresh_after
    counts[kernel.QUASI_NEWTON_TRIALS] = options.quasi_newton_trials
    counts[kernel.NEWTON_TRIALS] = options.newton_trials
    reals[kernel.TOLERANCE] = options.tolerance
    reals[kernel.SAFEGUARD_SQUARED] = options.update_safeguard**2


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
    _work: tuple | None = field(default=None, repr=False)

    def invalidate(self) -> None:
        """Force a fresh Jacobian at the next solve (e.g. after the mesh or dt changed)."""
        self._stale = True

    def save_state(self) -> dict[str, np.ndarray]:
        """What the next solve depends on: the kept LU, its staleness, the rebuild count
        (copies: the next Jacobian is built in the kept LU's storage, ``_refresh``)."""
        state = {
            "stale": np.array(self._stale),
            "total_jacobians": np.array(self.total_jacobians),
        }
        if self._lu is not None:
            state |= {"lu": self._lu.lu.copy(order="F"), "piv": self._lu.piv.copy()}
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

    def _refresh(self, fun: Callable, x: np.ndarray, f: np.ndarray) -> None:
        # the retiring LU's storage takes the new Jacobian and its narrowed factors: a
        # megabyte's fresh pages at 1000 nodes cost more to fault in (~1.6 ms here, a
        # virtual machine) than the factorisation (docs/performance.md, round 6). Until the
        # new LU stands there is none (a failure below leaves the next solve to rebuild).
        retired, self._lu, self._stale = self._lu, None, True
        storage = narrow = None
        if retired is not None:
            storage, narrow = retired.lu, retired.narrow[0]
        # a residual may bring its own banded Jacobian (the step system's compiled one)
        jacobian = getattr(fun, "banded_jacobian", None)
        if jacobian is not None:
            ab = jacobian(x, f, self.unknown_scales, storage)
        else:
            ab = finite_difference_jacobian(fun, x, f, self.pattern, self.unknown_scales)
        # the Jacobian is this solver's own: factored in its storage
        self._lu = BandedLU(ab, self.pattern.kl, self.pattern.ku, overwrite=True, narrow=narrow)
        self.total_jacobians += 1
        self._stale = False

    def _workspace(self, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The iteration's arrays (numerics/broyden_kernel.py), kept between solves."""
        capacity = max(self.options.refresh_after, 1)
        work = self._work
        if work is None or work[0].shape[1] != size or work[1].shape[1] != capacity:
            work = self._work = kernel.workspace(size, self.options.refresh_after)
        return work

    def _factors(self) -> tuple[np.ndarray, np.ndarray, int, int]:
        """(lu, piv, kl, ku) of the kept LU for the kernel (placeholders when there is none:
        the kernel asks for a Jacobian before it uses them)."""
        lu = self._lu
        if lu is None:
            return _NO_LU, _NO_PIVOTS, 0, 0
        return lu.narrow  # the factors in the fewest rows (numerics/banded.py)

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

        The iteration is ``broyden_kernel.advance``; this drives it: it evaluates ``fun`` when
        asked and builds the Jacobian (``fun.banded_jacobian`` if the residual has one, else
        coloured finite differences). A residual that offers ``fun.compiled_driver`` (a
        compiled residual with its own compiled loop around ``advance``: the step of a drogue
        on the centred scheme, simulation/drogue_step.py) runs every evaluation itself, and
        the solve returns to Python only for Jacobians and at the end.
        """
        opts = self.options
        method = method or opts.method
        newton = method == "newton"
        x0 = np.asarray(x0, dtype=float)
        vectors, terms, counts, reals = self._workspace(x0.shape[0])
        fresh = self._stale or self._lu is None or newton
        start_iteration(vectors, counts, reals, x0, opts, fresh, newton, method == "chord")
        row_scales = _floats(self.row_scales)
        drive = getattr(fun, "compiled_driver", None) or kernel.advance
        lu, piv, kl, ku = self._factors()
        while True:
            action = drive(vectors, terms, lu, piv, kl, ku, row_scales, counts, reals)
            if action == kernel.EVALUATE:
                # a copy: the caller's function may keep what it is given
                vectors[kernel.F_TRIAL] = fun(vectors[kernel.X_TRIAL].copy())
            elif action == kernel.REFRESH:
                self._refresh(fun, vectors[kernel.X], vectors[kernel.F])
                lu, piv, kl, ku = self._factors()
            else:
                break
        stats = SolveStats(
            iterations=int(counts[kernel.ITERATIONS]),
            jacobians=int(counts[kernel.JACOBIANS]),
            residual=float(reals[kernel.NORM]),
            backtracks=int(counts[kernel.BACKTRACKS]),
            rejected=int(counts[kernel.REJECTED]),
            skipped_updates=int(counts[kernel.SKIPPED_UPDATES]),
        )
        x = vectors[kernel.X].copy()
        if action == kernel.CONVERGED:
            if counts[kernel.MARK_STALE]:
                self._stale = True
            return x, stats
        reason = counts[kernel.REASON]
        if reason == kernel.NONFINITE_START:
            raise ConvergenceError(
                "the residual at the initial guess is not finite", stats.residual, None, stats
            )
        if reason == kernel.MAX_ITERATIONS:
            message = f"no convergence in {stats.iterations} iterations"
        elif reason == kernel.NEWTON_DIRECTION:
            message = (
                "no step along the Newton direction lowers the residual (the guess is "
                "outside the root's basin)"
            )
        else:
            message = f"no convergence after {stats.jacobians} Jacobian rebuilds"
        raise ConvergenceError(message, stats.residual, x, stats)

    # --- the approximate inverse on lists of terms (tests and diagnostics) --------------
    def _update(
        self, s: np.ndarray, f_new: np.ndarray, z_old: np.ndarray, w_list: list, s_list: list
    ) -> tuple[np.ndarray, bool]:
        """``broyden_kernel.broyden_update`` on H = (I + w_k s_k^T) ... (I + w_0 s_0^T) H_0
        kept as lists of the w_i and s_i: appends the new factor's (w, s) and returns
        (H+ F_new, False), or (H F_new, True) when the safeguard skipped the update."""
        count = len(w_list)
        terms = _terms(w_list, s_list, s.shape[0], count + 1)
        z = _floats(z_old).copy()
        lu = self._lu
        skipped = kernel.broyden_update(
            *lu.narrow,
            terms,
            count,
            _floats(s),
            _floats(f_new),
            z,
            self.options.update_safeguard**2,
            np.empty_like(z),
        )
        if not skipped:
            w_list.append(terms[kernel.DIRECTIONS, count].copy())
            s_list.append(terms[kernel.STEPS, count].copy())
        return z, bool(skipped)

    def _apply(self, v: np.ndarray, w_list: list, s_list: list) -> np.ndarray:
        """H v for H kept as lists (``_update``)."""
        terms = _terms(w_list, s_list, v.shape[0], len(w_list))
        lu = self._lu
        return kernel.apply_inverse(*lu.narrow, terms, len(w_list), _floats(v))


#: the kernel's placeholders for "no LU yet" (the layouts of dgbtrf's output)
_NO_LU = np.zeros((2, 2), order="F")
_NO_PIVOTS = np.zeros(2, dtype=np.int32)


def _terms(w_list: list, s_list: list, size: int, capacity: int) -> np.ndarray:
    """The factors' (s_i, w_i) as the kernel's (2, capacity, size) array."""
    terms = np.zeros((2, max(capacity, 1), size))
    for i, (w, s) in enumerate(zip(w_list, s_list, strict=True)):
        terms[kernel.STEPS, i], terms[kernel.DIRECTIONS, i] = s, w
    return terms
