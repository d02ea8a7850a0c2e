"""Helpers shared by the CLI commands: options, output, exit codes."""

from __future__ import annotations

import os
from pathlib import Path

import click

from terrainkit._io import write_atomic
from terrainkit.errors import ParameterError

__all__ = ["emit", "robot_option"]

robot_option = click.option(
    "--robot",
    "robot_path",
    metavar="FILE",
    default=None,
    help="Robot geometry (TOML). Default: the bundled data/robots/default.toml.",
)


def emit(text: str, output: str | None, *, inputs: tuple[str | os.PathLike[str], ...] = ()) -> None:
    """Print ``text``, or write it atomically to ``output`` (never over one of ``inputs``)."""
    if output is None or output == "-":
        click.echo(text, nl=not text.endswith("\n"))
        return
    target = Path(output)
    for given in inputs:
        if target.exists() and Path(given).exists() and target.samefile(given):
            raise ParameterError(f"-o {output}: is an input file; refusing to overwrite it")
    write_atomic(target, text)
