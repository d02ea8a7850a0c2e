"""The jinja2 environment of the report (autoescape on: every string from a file is escaped)."""

from __future__ import annotations

import functools
import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup

__all__ = ["DASH_NOTES", "ROBOT_ROWS", "environment", "explain_dashes", "render", "robot_rows"]

TEMPLATES = Path(__file__).with_name("templates")

#: What "–" means in each table that can show one (the note is put under the table when it does).
DASH_NOTES = {
    "summary-table": "no value: the study has no exact optimum for that terrain and m.",
    "claims-table": "no replicate studies and no bootstrap: the claims on best walks are not "
    "resampled (data/studies/replicates.toml decides them on 10 replicate studies), and a claim "
    "that is not testable is not resampled.",
    "terrain-table": "not known: the study folder holds no classified copy of the terrain.",
    "version-table": "not recorded: the study records the versions it ran with and the report "
    "those it is made with, each for its own list of packages; a package that one side does not "
    "list, or that was not installed then, has no version on that side.",
    "table2-table": "no best run of that terrain and m in the study.",
    "crossing-table": "none: every obstacle counted for that walk was crossed.",
    "table3-table": "no value: that evaluator did not run on that terrain and m, the study has no "
    "exact optimum there, or the paper gives no value for that m.",
    "table4-table": "no value: the paper gives none for that terrain and m, no run has a cycle "
    "count there, or the statistic needs runs that do not exist.",
    "table4-paper-table": "no value: the learning walks are cut before Table 3's distance, or "
    "no run file records a learning curve there; cut: none when nothing cuts the walks.",
    "complexity-table": "no runs at that m.",
    "sensitivity-table": "no value: the variant ran on no terrain and m the paper has.",
    "complexity-model-table": "not defined: too few test rows, or a constant outcome, at that m.",
    "reproduction-table": "no value: the paper gives none for that terrain and m, no ensemble "
    "terrain has a run of that evaluator there, or the study did not run the fitted terrain.",
}
#: An en dash standing for a missing value: not between two parts of a range ("1–3",
#: "Jarque–Bera", "101.5–115.5 mm").
_PLACEHOLDER = re.compile(r"(?<![\w.])–(?![\w.])")
_MARKER = re.compile(r"<!--dash-note:([\w-]+)-->\n?")


def _dash_note(table_id: str) -> Markup:
    """Where the note explaining "–" goes under a table (see :func:`explain_dashes`)."""
    if table_id not in DASH_NOTES:
        raise KeyError(f"no note for the dashes of table {table_id!r} (reports.render.DASH_NOTES)")
    return Markup(f"<!--dash-note:{table_id}-->")


def explain_dashes(html: str) -> str:
    """Put each table's note on "–" (:data:`DASH_NOTES`) under it when the table shows one, and
    drop the notes of tables that show none.

    Examples
    --------
    >>> page = '<table id="table2-table"><tr><td>–</td></tr></table><!--dash-note:table2-table-->'
    >>> explain_dashes(page).endswith('</table><p class="muted dash-note" data-for="table2-table">'
    ...     '–: no best run of that terrain and m in the study.</p>\\n')
    True
    >>> explain_dashes('<table id="table2-table"><tr><td>1–3</td></tr></table>'
    ...     '<!--dash-note:table2-table-->')
    '<table id="table2-table"><tr><td>1–3</td></tr></table>'
    """

    def note(match: re.Match[str]) -> str:
        table_id = match[1]
        table = re.search(
            rf'<table[^>]*\bid="{re.escape(table_id)}"[^>]*>(.*?)</table>', html, re.S
        )
        text = re.sub(r"<[^>]*>", " ", table[1]) if table else ""
        if not _PLACEHOLDER.search(text):
            return ""
        return f'<p class="muted dash-note" data-for="{table_id}">–: {DASH_NOTES[table_id]}</p>\n'

    return _MARKER.sub(note, html)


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


@functools.cache
def _bytecode_cache() -> jinja2.BytecodeCache | None:
    """jinja2's own per-user cache of compiled templates (a private directory it creates and
    checks, in the system's temporary directory): compiling the report's templates is about a
    third of a second of every report, loading them a few milliseconds. None where jinja2
    cannot make or trust that directory: the templates are then compiled each time."""
    try:
        return jinja2.FileSystemBytecodeCache()
    except (OSError, RuntimeError):
        return None


def environment() -> jinja2.Environment:
    """The report's template environment (autoescape on, undefined names are errors)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        bytecode_cache=_bytecode_cache(),
        autoescape=True,  # every template, whatever its file name
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["num"] = _number
    env.filters["pval"] = _p_value
    env.filters["pretty"] = lambda value: json.dumps(value, indent=1, ensure_ascii=False)
    env.globals["dash_note"] = _dash_note
    return env


def render(**context: Any) -> str:
    """Render ``report.html.j2`` with ``context``; every "–" in a table explained under it."""
    return explain_dashes(environment().get_template("report.html.j2").render(**context))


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
