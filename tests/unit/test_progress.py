"""The progress bar: silent unless on a terminal and not quiet."""

from __future__ import annotations

import io
from types import SimpleNamespace

import pytest

from towflight.progress import Progress


@pytest.fixture
def synthetic_records() -> list[SimpleNamespace]:
    """Output levels every 0.1 s to 6 s (the bar reads a record's time only)."""
    return [SimpleNamespace(time=0.1 * k) for k in range(61)]


class FakeTerminal(io.StringIO):
    """A text stream that claims to be a terminal."""

    def isatty(self) -> bool:
        return True


def _run(progress: Progress, records) -> None:
    for record in records:
        progress(record)
    progress.close()


def test_silent_when_the_stream_is_not_a_terminal(synthetic_records) -> None:
    stream = io.StringIO()
    # No delay: only the terminal check can keep it quiet.
    _run(Progress(4.9, stream=stream, delay_s=0.0), synthetic_records)
    assert stream.getvalue() == ""


def test_silent_when_quiet(synthetic_records) -> None:
    stream = FakeTerminal()
    _run(Progress(4.9, quiet=True, stream=stream, delay_s=0.0), synthetic_records)
    assert stream.getvalue() == ""


def test_silent_on_short_runs(synthetic_records) -> None:
    stream = FakeTerminal()
    _run(Progress(4.9, stream=stream), synthetic_records)  # default: shown after 1 s of wall
    assert stream.getvalue() == ""


def test_shows_simulated_time_and_speed_on_a_terminal(synthetic_records) -> None:
    stream = FakeTerminal()
    _run(Progress(4.9, stream=stream, delay_s=0.0, min_interval_s=0.0), synthetic_records)
    text = stream.getvalue()
    assert "simulating" in text
    assert "t = 4.9 / 4.9 s" in text
    assert "x real time" in text
    assert "100%" in text
