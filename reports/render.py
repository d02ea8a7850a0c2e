"""The jinja2 environment of the report (autoescape on: every string from a file is escaped)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup

__all__ = ["ROBOT_ROWS", "environment", "render", "robot_rows"]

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


#: The robot table: key of the robot file, the paper's symbol (HTML), unit and meaning.
ROBOT_ROWS = (
    ("name", "", "", "the robot file's name"),
    (
        "max_step",
        "d<sub>kSmax</sub>",
        "mm",
        "maximum step length: along-track length of every leg workspace (LW); small obstacles "
        "are at most this long",
    ),
    (
        "max_crossing",
        "l<sub>max</sub>",
        "mm",
        "longest obstacle one action can carry a swinging leg across; large obstacles are at "
        "most this long",
    ),
    ("foot_clearance", "", "mm", "distance the feet keep from obstacles"),
    ("inner", "", "mm", "trunk centre line to the inner edge of the LWs (both sides)"),
    ("outer", "", "mm", "trunk centre line to the outer edge of the LWs"),
    ("centers", "", "mm", "LW centres of legs 1 (front), 2, 3 (rear), ahead of the trunk centre"),
)


def robot_rows(robot: Mapping[str, Any] | None) -> list[dict[str, Any]]:
    """The robot table's rows: each quantity of :data:`ROBOT_ROWS` the robot has, then others."""
    if not robot:
        return []
    known = {key for key, *_ in ROBOT_ROWS}
    rows = [
        {
            "key": key,
            "symbol": Markup(symbol),
            "unit": unit,
            "meaning": meaning,
            "value": robot[key],
        }
        for key, symbol, unit, meaning in ROBOT_ROWS
        if key in robot
    ]
    rows += [
        {"key": key, "symbol": "", "unit": "", "meaning": "", "value": value}
        for key, value in robot.items()
        if key not in known
    ]
    return rows
