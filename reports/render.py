"""The jinja2 environment of the report (autoescape on: every string from a file is escaped)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import jinja2

__all__ = ["environment", "render"]

TEMPLATES = Path(__file__).with_name("templates")


def _number(value: Any, digits: int = 1) -> str:
    """Numbers for tables: integers as integers, others rounded; None as an en dash."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "–"
        if value.is_integer() and abs(value) < 1e15:
            return str(int(value))
        return f"{value:.{digits}f}"
    return str(value)


def _p_value(value: Any) -> str:
    if value is None:
        return "–"
    return f"{value:.2g}" if value < 0.001 else f"{value:.3f}"


def environment() -> jinja2.Environment:
    """The report's template environment (autoescape on, undefined names are errors)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        autoescape=True,  # every template, whatever its file name
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["num"] = _number
    env.filters["pval"] = _p_value
    env.filters["pretty"] = lambda value: json.dumps(value, indent=1, ensure_ascii=False)
    return env


def render(**context: Any) -> str:
    """Render ``report.html.j2`` with ``context``."""
    return environment().get_template("report.html.j2").render(**context)
