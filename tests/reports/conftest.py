"""Study folders to build reports from: a small real study, and one with hostile strings."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

from terrainkit._data import data_path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # report_cases is imported by name from the test modules
    sys.path.insert(0, str(HERE))

from report_cases import (  # noqa: E402
    HOSTILE_ID,
    HOSTILE_NAME,
    HOSTILE_STUDY,
    SMALL_REAL,
    run_study_folder,
)


@pytest.fixture(scope="session")
def real_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished small study of the real planner on the paper's three terrains."""
    terrains = {
        f"paper-{n}.geojson": data_path("terrains", f"paper-{n}.geojson").read_bytes()
        for n in (1, 2, 3)
    }
    return run_study_folder(SMALL_REAL, tmp_path_factory.mktemp("real"), terrains)


@pytest.fixture(scope="session")
def hostile_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A study whose name, terrain file name and obstacle ids are markup."""
    document = json.loads(data_path("terrains", "paper-3.geojson").read_text())
    for feature in document["features"]:
        if feature.get("id") == "rock-01":
            feature["id"] = HOSTILE_ID
    study = f"""
[study]
name = {json.dumps(HOSTILE_STUDY)}
terrains = ["terrains/*.geojson"]
actions = [3, 6]
runs = 2
cycles = 50
evaluators = ["qlearning"]
"""
    return run_study_folder(
        study,
        tmp_path_factory.mktemp("hostile"),
        {f"{HOSTILE_NAME}.geojson": json.dumps(document).encode()},
    )


@pytest.fixture
def copy_out(tmp_path: Path):
    """A private copy of a study folder (so that a test may write into it)."""

    def copy(folder: Path) -> Path:
        target = tmp_path / folder.name
        shutil.copytree(folder, target)
        return target

    return copy


@pytest.fixture(scope="session")
def browser():
    """One headless Chromium for every browser test (tests/reports/browser_checks.py)."""
    from browser_checks import ARGS, chromium

    sync_playwright, executable = chromium()
    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=executable, args=ARGS)
        try:
            yield launched
        finally:
            launched.close()
