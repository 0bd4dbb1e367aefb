"""A model's parameters declared once: each dataclass field with its unit, meaning and range.

A model (``CableProperties``, ``ModuleParameters``, ``DrumParameters``, ``TensionLoop``)
declares its fields with ``parameter``: the default, the unit ("" for none), a description in
the model's words, the allowed values (``choices``) or range (``check``). The model validates
itself from that metadata (``check_parameters``, a ``ModelError`` naming the field); the
scenario layer reads the same metadata to declare its keys (``scenario.schema.model_keys``), so
that a key's unit, description, range and field are written in one place. This module knows
nothing of files: it imports only the error type.

The range checks return an error text for a bad value, or "" for a good one.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import field, fields
from typing import Any

from towflight.errors import ModelError

#: a range check: the problem with a value ("must be positive"), or "" when it is allowed
Check = Callable[[Any], str]


def positive(value: float) -> str:
    return "" if value > 0 else "must be positive"


def non_negative(value: float) -> str:
    return "" if value >= 0 else "must be zero or positive"


def at_least(limit: float) -> Check:
    def check(value: float) -> str:
        return "" if value >= limit else f"must be at least {limit}"

    return check


def between_open(low: float, high: float) -> Check:
    """low < value <= high."""

    def check(value: float) -> str:
        if low < value <= high:
            return ""
        lower = "positive" if low == 0.0 else f"above {low}"
        return f"must be {lower}" if value <= low else f"must be at most {high:g}"

    return check


def between(low: float, high: float) -> Check:
    def check(value: float) -> str:
        return "" if low <= value <= high else f"must be between {low} and {high}"

    return check


def parameter(
    default: Any,
    unit: str,
    description: str,
    choices: tuple[str, ...] = (),
    check: Check | None = None,
    note: str = "",
) -> Any:
    """A model field with its metadata: unit ("" for none), description, the allowed values
    (``choices``, for a string) or range (``check``, for a number), and a ``note`` that follows
    the unit where the meaning needs more than a phrase."""
    return field(
        default=default,
        metadata={
            "unit": unit,
            "description": description,
            "choices": choices,
            "check": check,
            "note": note,
        },
    )


def describe(metadata: Any) -> str:
    """A field's meaning as one text: "description, unit note"."""
    text = metadata["description"]
    if metadata["unit"]:
        text = f"{text}, {metadata['unit']}"
    return f"{text} {metadata['note']}" if metadata["note"] else text


def check_parameters(model: Any) -> None:
    """Refuse a dataclass instance whose field is outside its metadata: a string not among
    its ``choices``, a number not finite or refused by its ``check``.

    Raises:
        ModelError: naming the model's class and the field.
    """
    name = type(model).__name__
    for item in fields(model):
        value = getattr(model, item.name)
        meta = item.metadata
        if meta["choices"]:
            if value not in meta["choices"]:
                allowed = ", ".join(meta["choices"])
                raise ModelError(name, item.name, f"= {value!r}: use one of {allowed}")
            continue
        if not (
            isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
        ):
            raise ModelError(name, item.name, f"= {value!r}: must be a finite number")
        problem = meta["check"](value) if meta["check"] else ""
        if problem:
            raise ModelError(name, item.name, f"= {value!r}: {problem}")
