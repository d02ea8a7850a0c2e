"""Fixtures shared by the whole suite."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest
from click.testing import CliRunner, Result
from hypothesis import settings

from terrainkit._data import data_path
from terrainkit.cli import main

# No per-example deadline (a busy 2-core CI machine is not a slow implementation); in CI the
# examples are derived from the test itself, so a run is reproducible and never flaky.
settings.register_profile("terrainkit", deadline=None, derandomize=bool(os.environ.get("CI")))
settings.load_profile("terrainkit")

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
