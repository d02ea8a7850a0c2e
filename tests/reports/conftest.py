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

from report_cases import HOSTILE_ID, HOSTILE_NAME, HOSTILE_STUDY, SMALL_REAL  # noqa: E402


def _run(study_text: str, folder: Path, terrains: dict[str, bytes]) -> Path:
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    (folder / "terrains").mkdir(parents=True)
    for name, content in terrains.items():
        (folder / "terrains" / name).write_bytes(content)
    study_file = folder / "study.toml"
    study_file.write_text(study_text, encoding="utf-8")
    out = folder / "out"
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(study_file), out, executor=pool)
    return out


@pytest.fixture(scope="session")
def real_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished small study of the real planner on the paper's three terrains."""
    terrains = {
        f"paper-{n}.geojson": data_path("terrains", f"paper-{n}.geojson").read_bytes()
        for n in (1, 2, 3)
    }
    return _run(SMALL_REAL, tmp_path_factory.mktemp("real"), terrains)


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
    return _run(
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
