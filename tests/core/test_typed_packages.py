"""PEP 561: every package the wheel ships says it is typed (issue 21 item 6); a subpackage
(planner.study, reports.claims, terrainkit.cli) is covered by its top-level package's marker."""

from __future__ import annotations

import subprocess
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_every_shipped_package_has_a_tracked_py_typed() -> None:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
    packages = config["tool"]["hatch"]["build"]["targets"]["wheel"]["packages"]
    assert set(packages) == {"terrainkit", "planner", "reports"}
    tracked = subprocess.run(
        ["git", "ls-files", "*py.typed"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    for package in packages:
        marker = ROOT / package / "py.typed"
        assert marker.is_file() and marker.read_bytes() == b"", package  # an empty marker
        assert f"{package}/py.typed" in tracked, package  # hatch ships what git tracks
