"""``terrainkit report OUT``: one self-contained HTML page from a study's output folder."""

from __future__ import annotations

from pathlib import Path

import click

__all__ = ["report"]


@click.command()
@click.argument("folder", metavar="OUT", type=click.Path(file_okay=False, path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The HTML file (default OUT/report.html); its numbers go beside it as .json.",
)
def report(folder: Path, output: Path | None) -> None:
    """Write the report of the study in OUT: setup, terrains, the paper's Tables 2-4 and
    Figures 4-5 side by side with this study's, Jarque-Bera tests, gaits and the paper's claims.

    A study of terrains that are not the paper's opens with a summary of its own results on
    them (evaluators compared per terrain and m against the exact optimum, stuck runs and why),
    before the paper's claims.

    The page has no scripts and loads nothing: it opens offline and can be mailed as one file.
    """
    from reports import build_report

    written = build_report(folder, output)
    click.echo(f"report: {written.html} (numbers: {written.json})")
