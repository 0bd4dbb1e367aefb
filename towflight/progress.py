"""A progress bar for the time loop: simulated time, speed-up against real time, time left.

The bar only appears once a run has lasted ``delay_s`` of wall time (one second by default), so
short runs and tests print nothing, and never when the stream is not a terminal (logs, pipes,
CI) or when ``quiet`` is set.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from tqdm import tqdm

from towflight.results import StepRecord


class Progress:
    """Observer drawing a tqdm bar of simulated time (``__call__`` once per time level)."""

    def __init__(
        self,
        duration_s: float,
        quiet: bool = False,
        stream: TextIO | None = None,
        delay_s: float = 1.0,
        min_interval_s: float = 0.2,
    ) -> None:
        self.duration_s = float(duration_s)
        self.stream = sys.stderr if stream is None else stream
        is_terminal = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = not quiet and is_terminal
        self._started = time.perf_counter()
        self._shown_time = 0.0
        self._bar: tqdm | None = None
        if self.enabled:
            self._bar = tqdm(
                total=self.duration_s,
                file=self.stream,
                delay=delay_s,
                mininterval=min_interval_s,
                unit="s",
                dynamic_ncols=True,
                leave=True,
                # n and total are simulated seconds; elapsed and remaining are wall time.
                bar_format=(
                    "{desc}{percentage:3.0f}%|{bar}| t = {n:.1f} / {total:.1f} s "
                    "[{elapsed} elapsed, ETA {remaining}{postfix}]"
                ),
                desc="simulating ",
            )

    def __call__(self, record: StepRecord) -> None:
        """Advance the bar to the record's simulated time."""
        if self._bar is None:
            return
        now = min(float(record.time), self.duration_s)
        advance = now - self._shown_time
        if advance <= 0.0:
            return
        self._shown_time = now
        wall = time.perf_counter() - self._started
        if wall > 0.0:
            # Only formatted when tqdm redraws (at most every min_interval_s): cheap per step.
            self._bar.set_postfix_str(f"{now / wall:,.1f}x real time", refresh=False)
        self._bar.update(advance)

    def close(self) -> None:
        """Finish the bar (leaves the last line on the terminal)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
