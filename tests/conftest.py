"""Shared test fixtures: ``measured`` records the numbers the validation ladder quotes.

Each validation test calls ``measured(name, value)``; the values are listed at the end of the
pytest run (and in the JUnit XML as properties), so `python -m pytest -q` reproduces every
number of docs/validation.md.
"""

from __future__ import annotations

import pytest

_MEASURED: list[tuple[str, str, str]] = []


@pytest.fixture
def measured(request, record_property):
    def record(name: str, value) -> None:
        text = f"{value:.4g}" if isinstance(value, float) else str(value)
        record_property(name, text)
        _MEASURED.append((request.node.nodeid, name, text))

    return record


def pytest_terminal_summary(terminalreporter):
    if not _MEASURED:
        return
    terminalreporter.section("measured (docs/validation.md)")
    for nodeid, name, text in _MEASURED:
        terminalreporter.write_line(f"{name:<48} {text:>12}   {nodeid.split('::')[-1]}")
