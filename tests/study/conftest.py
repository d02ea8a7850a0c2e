"""Fixtures of the study tests: small studies over copies of the paper's terrains."""

from __future__ import annotations

import shutil
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from terrainkit._data import data_path

HERE = Path(__file__).resolve().parent
# The fake evaluators must be importable by name in worker processes (spawned workers inherit
# sys.path), so their folder goes on sys.path rather than being imported as a test module.
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from study_fakes import SMALL, FakeSource  # noqa: E402

__all__ = ["SMALL"]


@pytest.fixture
def source() -> FakeSource:
    return FakeSource()


@pytest.fixture
def study_dir(tmp_path: Path) -> Path:
    """A folder with ``terrains/paper-{1,2,3}.geojson`` copied from the bundled data."""
    folder = tmp_path / "studies"
    (folder / "terrains").mkdir(parents=True)
    for n in (1, 2, 3):
        shutil.copy(data_path("terrains", f"paper-{n}.geojson"), folder / "terrains")
    return folder


@pytest.fixture
def write_study(study_dir: Path) -> Callable[..., Path]:
    """Write a study TOML into ``study_dir``; returns its path."""

    def write(text: str, name: str = "study.toml") -> Path:
        path = study_dir / name
        path.write_text(text, encoding="utf-8")
        return path

    return write
