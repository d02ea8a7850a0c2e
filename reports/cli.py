"""``terrainkit report OUT``: one self-contained HTML page from a study's output folder."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import click

from terrainkit.cli._common import summary_format_option

__all__ = ["report", "summary"]


@click.command()
@click.argument("folder", metavar="OUT", type=click.Path(file_okay=False, path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The HTML file (default OUT/report.html); its numbers go beside it as .json. `-`: "
    "the page on standard output (its numbers are embedded in it).",
)
@summary_format_option(
    "What is printed once the page is written: table, one line naming the files; json, a "
    "summary (the files, each claim's verdict, each terrain and m's best walk per evaluator; "
    "data/schema/report-summary.schema.json)."
)
def report(folder: Path, output: Path | None, fmt: str) -> None:
    """Write the report of the study in OUT: setup, terrains, the paper's Tables 2-4 and
    Figures 4-5 side by side with this study's, Jarque-Bera tests, gaits and the paper's claims.

    A study of terrains that are not the paper's opens with a summary of its own results on
    them (evaluators compared per terrain and m against the exact optimum, stuck runs and why),
    before the paper's claims.

    The page has no scripts and loads nothing: it opens offline and can be mailed as one file.
    """
    from reports import build_report

    if output is not None and str(output) == "-":
        _page_to_stdout(folder, fmt)
        return
    written = build_report(folder, output)
    if fmt == "json":
        from terrainkit.cli._common import dumps_json

        click.echo(dumps_json(summary(written.html, written.json, written.numbers), indent=2))
        return
    click.echo(f"report: {written.html} (numbers: {written.json})")


def _page_to_stdout(folder: Path, fmt: str) -> None:
    """``-o -``: the page written in a temporary folder, then its bytes on standard output."""
    import sys
    import tempfile

    from reports import build_report
    from terrainkit.errors import ParameterError

    if fmt == "json":
        raise ParameterError("-o - puts the page on standard output; --format json cannot go there")
    with tempfile.TemporaryDirectory(prefix="terrainkit-report-") as tmp:
        written = build_report(folder, Path(tmp) / "report.html")
        page = written.html.read_bytes()
    sys.stdout.buffer.write(page)
    sys.stdout.flush()


def summary(html: Path, numbers_path: Path, numbers: Mapping[str, Any]) -> dict[str, Any]:
    """``report --format json``: the files written, the study, each claim's verdict (and how
    many of each), and Table 3's best walks per terrain, m and evaluator, one row each.

    >>> numbers = {"study": {"name": "s", "primary_evaluator": "q"}, "claims": [
    ...     {"key": "k", "verdict": "holds", "statement": "S."}], "table3": [
    ...     {"terrain": "t", "cells": {"3": {"max": {"q": 24.0}, "optimum": 24.0}}}]}
    >>> out = summary(Path("r.html"), Path("r.json"), numbers)
    >>> out["verdicts"], out["best"][0]["distance"], out["best"][0]["m"]
    ({'holds': 1}, 24.0, 3)
    """
    from terrainkit import __version__

    claims = [
        {"key": c["key"], "verdict": c["verdict"], "statement": c["statement"]}
        for c in numbers.get("claims") or []
    ]
    verdicts: dict[str, int] = {}
    for claim in claims:
        verdicts[claim["verdict"]] = verdicts.get(claim["verdict"], 0) + 1
    best = [
        {
            "terrain": row["terrain"],
            "m": int(m),
            "evaluator": evaluator,
            "distance": distance,
            "optimum": cell.get("optimum"),
            "units": "mm",
        }
        for row in numbers.get("table3") or []
        for m, cell in sorted((row.get("cells") or {}).items(), key=lambda item: int(item[0]))
        for evaluator, distance in (cell.get("max") or {}).items()
    ]
    study = numbers.get("study") or {}
    return {
        "terrainkit_version": __version__,
        "html": str(html),
        "json": str(numbers_path),
        "study": study.get("name"),
        "primary_evaluator": study.get("primary_evaluator"),
        "verdicts": verdicts,
        "claims": claims,
        "best": best,
    }
