"""Fixtures shared by the whole suite."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from click.testing import CliRunner, Result

from terrainkit._data import data_path
from terrainkit.cli import main

DATA = data_path()
TERRAINS = data_path("terrains")


@pytest.fixture
def cli() -> Callable[..., Result]:
    """Run ``terrainkit ARGS...`` in-process; returns click's Result (exit_code, stdout, stderr)."""
    runner = CliRunner()

    def run(*args: str | Path, input: str | None = None) -> Result:
        return runner.invoke(main, [str(a) for a in args], input=input, catch_exceptions=False)

    return run


@pytest.fixture
def paper_terrain_path() -> Callable[[int], Path]:
    """Path of the bundled paper terrain 1, 2 or 3."""
    return lambda n: TERRAINS / f"paper-{n}.geojson"
