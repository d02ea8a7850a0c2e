"""A start written as a one-point MultiPoint (a GIS point layer's habit, issue 21 item 2) reads as
the Point it holds, with the same verdict from the reader, the schema check and every command."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from terrainkit import classify, default_robot, load_terrain
from terrainkit.errors import TerrainFileError
from terrainkit.validate import validate_file

PAPER_3 = Path(__file__).resolve().parents[2] / "data" / "terrains" / "paper-3.geojson"


def _with_start(tmp_path: Path, points: list[list[float]], name: str) -> Path:
    document = json.loads(PAPER_3.read_text(encoding="utf-8"))
    (start,) = [f for f in document["features"] if f["properties"].get("kind") == "start"]
    start["geometry"] = {"type": "MultiPoint", "coordinates": points}
    path = tmp_path / name
    path.write_text(json.dumps(document), encoding="utf-8")
    return path


def _start_point() -> list[float]:
    document = json.loads(PAPER_3.read_text(encoding="utf-8"))
    (start,) = [f for f in document["features"] if f["properties"].get("kind") == "start"]
    return start["geometry"]["coordinates"]


def test_a_one_point_multipoint_start_is_that_point(tmp_path: Path) -> None:
    path = _with_start(tmp_path, [_start_point()], "one.geojson")
    multi, point = load_terrain(path), load_terrain(PAPER_3)
    assert multi.start == point.start
    robot = default_robot()
    assert classify(multi, robot).counts == classify(point, robot).counts
    assert validate_file(path).valid()


def test_a_multipoint_start_of_two_points_is_refused_naming_the_feature(tmp_path: Path) -> None:
    x, y = _start_point()
    path = _with_start(tmp_path, [[x, y], [x + 1.0, y]], "two.geojson")
    with pytest.raises(TerrainFileError, match=r'feature 0 \("start"\).*one point \(2 points\)'):
        load_terrain(path)
    report = validate_file(path)
    assert not report.valid()
    assert [p.code for p in report.problems if p.severity == "error"] == ["kind-geometry"]


def test_every_command_gives_the_multipoint_start_one_verdict(tmp_path: Path) -> None:
    one = _with_start(tmp_path, [_start_point()], "one.geojson")
    x, y = _start_point()
    two = _with_start(tmp_path, [[x, y], [x, y + 1.0]], "two.geojson")

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-m", "terrainkit", *args], capture_output=True, text=True
        )

    same = run("classify", str(one), "--format", "json")
    original = run("classify", str(PAPER_3), "--format", "json")
    assert same.returncode == original.returncode == 0
    assert json.loads(same.stdout)["counts"] == json.loads(original.stdout)["counts"]
    refused = run("classify", str(two))
    assert refused.returncode == 2
    assert refused.stderr.count("\n") == 1 and "Traceback" not in refused.stderr
    assert "two.geojson" in refused.stderr and "one point (2 points)" in refused.stderr
    checked = run("validate", str(one), str(two))
    assert checked.returncode == 1  # one valid, one invalid file
    assert "one.geojson: valid" in checked.stdout
    assert "one point (2 points)" in checked.stdout
