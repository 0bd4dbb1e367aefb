"""What the two comparisons (``comparison``: tow-point modes; ``winch_comparison``: winch
models) share: each measures every run after every change and over the whole run, and finds
a row again by its run and change."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, ClassVar

from towflight.analysis.changes import Change
from towflight.analysis.metrics import NO_WINDOW, TIME_EPS, WindowMetrics, window_metrics
from towflight.analysis.runs import ModeRun


def change_window(run: ModeRun, change: Change) -> WindowMetrics:
    """The window measures of ``run`` after ``change`` (``NO_WINDOW`` if it recorded nothing)."""
    return window_metrics(run.columns, change.time) if run.columns else NO_WINDOW


def whole_run_window(run: ModeRun) -> WindowMetrics:
    """The window measures of ``run`` over all it recorded (``NO_WINDOW`` if nothing)."""
    if not run.columns:
        return NO_WINDOW
    time = run.columns["time_s"]
    return window_metrics(run.columns, float(time[0]), float(time[-1] - time[0]) + 1.0)


class StudyResult:
    """A comparison's result: its ``runs`` by label and its ``rows``, each with ``scope``
    ("change" or "run"), ``change_time`` and the run's label in the attribute ``LABEL``."""

    LABEL: ClassVar[str]
    runs: dict[str, ModeRun]
    rows: Iterable[Any]

    def row(self, label: str, change_time: float | None = None) -> Any:
        """The row of the run ``label`` for the change at ``change_time`` (None: the whole
        run's row)."""
        for r in self.rows:
            if getattr(r, self.LABEL) != label:
                continue
            if change_time is None and r.scope == "run":
                return r
            if (
                change_time is not None
                and r.scope == "change"
                and abs(r.change_time - change_time) < TIME_EPS
            ):
                return r
        raise KeyError(f"no row for {self.LABEL} {label!r} at {change_time!r}")

    @property
    def completed(self) -> bool:
        """Every run completed."""
        return all(run.status == "completed" for run in self.runs.values())
