"""``towflight keys``: every scenario key with its default and meaning (unit included)."""

from __future__ import annotations

import argparse
import textwrap
from typing import Any

HELP = "list every scenario key with its default"


def add_arguments(keys: argparse.ArgumentParser) -> None:
    """None: the command takes no arguments."""


def _show(section: str, fields: dict[str, Any]) -> None:
    print(f"[{section}]" if section else "(top level)")
    for key, spec in fields.items():
        default = spec.default if spec.default != "" else '""'
        default = "(not set)" if spec.default is None else default
        listed = ", ".join(c or '""' for c in spec.choices)
        choices = f" (one of: {listed})" if spec.choices else ""
        print(f"  {key} = {default}")
        print(textwrap.indent(textwrap.fill(spec.doc + choices, 88), "      "))


def main(args: argparse.Namespace) -> int:
    from towflight import scenario as scenario_io

    _show("", scenario_io.TOP_LEVEL)
    for section, fields in scenario_io.SECTIONS.items():
        _show(section, fields)
    for model, fields in scenario_io.BODY_MODELS.items():
        _show(f'body]  (model = "{model}"', fields)
    return 0
