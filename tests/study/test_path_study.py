"""A study of terrains walked along curved paths, through real processes: ``terrainkit study``
and ``terrainkit report`` exit 0, and the study folder keeps what the report needs to draw the
path (the path feature in each classified copy, lanes bent along it, positions measured in s).

The maps are ``examples/curved-path/*.geojson``; their rocks are laid by ``(s, n)`` on the exact
curve (``make_maps.py``), so the expected classes, sides and lengths come from the rock tables
there, not from the code under test.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

from planner.study.meta import classified_terrain
from terrainkit.classify import survey
from terrainkit.robot import Robot

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "curved-path"
_spec = importlib.util.spec_from_file_location("make_maps", EXAMPLES / "make_maps.py")
assert _spec is not None and _spec.loader is not None
make_maps = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_maps)

STUDY = """
[study]
name = "curved paths"
terrains = ["s-curve.geojson", "arc-left.geojson"]
actions = [3, 6]
runs = 2
cycles = 50
evaluators = ["qlearning", "optimal"]
seed = 3
"""
ROCKS = {"s-curve": make_maps.S_ROCKS, "arc-left": make_maps.ARC_ROCKS}


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    command = [sys.executable, "-m", "terrainkit", *args]
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, subprocess.CompletedProcess]:
    folder = tmp_path_factory.mktemp("curved-study")
    for name in ROCKS:
        shutil.copy(EXAMPLES / f"{name}.geojson", folder)
    (folder / "study.toml").write_text(STUDY, encoding="utf-8")
    return folder, _run("study", "study.toml", "-o", "out", cwd=folder)


def _path(document: dict) -> list[list[float]]:
    (path,) = [f for f in document["features"] if (f.get("properties") or {}).get("kind") == "path"]
    return path["geometry"]["coordinates"]


def _largest_turn(coordinates: list[list[float]]) -> float:
    """The largest turn (radians) at a vertex of a polyline."""
    d = np.diff(np.asarray(coordinates, dtype=float), axis=0)
    heading = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    return float(np.abs(np.diff(heading)).max())


def test_study_and_report_of_curved_paths_exit_0(study) -> None:
    folder, run = study
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr
    report = _run("report", "out", cwd=folder)
    assert report.returncode == 0, report.stderr
    page = (folder / "out" / "report.html").read_text(encoding="utf-8")
    assert page.count('<polyline class="path"') == len(ROCKS)


@pytest.mark.parametrize("name", sorted(ROCKS))
def test_the_classified_copy_keeps_the_path(study, name: str) -> None:
    folder, run = study
    assert run.returncode == 0, run.stderr
    given = json.loads((EXAMPLES / f"{name}.geojson").read_text())
    copy = json.loads((folder / "out" / "terrains" / f"{name}.geojson").read_text())
    assert _path(copy) == _path(given)
    terrain = classified_terrain(folder / "out", name)  # read back by the core's reader
    assert terrain.path is not None
    assert terrain.path.length == pytest.approx(shapely.LineString(_path(given)).length, abs=1e-9)


@pytest.mark.parametrize("name", sorted(ROCKS))
def test_the_copys_lanes_follow_the_path(study, name: str) -> None:
    folder, run = study
    assert run.returncode == 0, run.stderr
    copy = json.loads((folder / "out" / "terrains" / f"{name}.geojson").read_text())
    line = shapely.LineString(_path(copy))
    robot = Robot()
    lanes = [f for f in copy["features"] if (f.get("properties") or {}).get("kind") == "lane"]
    assert len(lanes) == 2
    for lane in lanes:
        points = shapely.points(shapely.get_coordinates(shapely.geometry.shape(lane["geometry"])))
        along = shapely.line_locate_point(line, points)
        inside = (along > 1.0) & (along < line.length - 1.0)  # off the straight extensions
        assert inside.sum() > 50  # bent: many vertices, not a box's four
        # on a polyline's outside, the nearest point of a bisector's point n from the path may
        # be the vertex, n / cos(turn / 2) away
        distance = shapely.distance(line, points[inside])
        assert distance.min() >= robot.inner - 1e-6
        assert distance.max() <= robot.outer / math.cos(_largest_turn(_path(copy)) / 2) + 1e-6


@pytest.mark.parametrize("name", sorted(ROCKS))
def test_obstacles_are_measured_along_the_path(study, name: str) -> None:
    """Each rock's side, class and interval in s are those it was laid with: a rock ``length``
    long in s measures that long, to the chords' departure from the exact curve."""
    folder, run = study
    assert run.returncode == 0, run.stderr
    copy = json.loads((folder / "out" / "terrains" / f"{name}.geojson").read_text())
    robot = Robot()
    by_id = {f.get("id"): f["properties"] for f in copy["features"]}
    given = json.loads((EXAMPLES / f"{name}.geojson").read_text())
    distance = copy["terrainkit"]["distance"]
    assert distance == given["features"][0]["properties"]["distance"]
    records = survey(classified_terrain(folder / "out", name), robot).classify(distance).records
    starts = {ids[0]: u for ids, u in zip(records["ids"], records["u_start"], strict=True)}
    for ident, s, n, length, _width in ROCKS[name]:
        properties = by_id[ident]
        if abs(n) < robot.inner:  # between the lanes: on no side
            assert properties["records"] == []
            continue
        (record,) = properties["records"]
        assert record["side"] == ("left" if n > 0 else "right")
        assert record["class"] == ("small" if length <= robot.max_step else "large")
        # measured 1.3e-3 and 0.018 mm: the chords' s runs short of the exact curve's (the
        # s-curve's polyline is 0.021 mm shorter than its two arcs and two lines)
        assert record["length"] == pytest.approx(length, abs=0.005)
        assert starts[ident] == pytest.approx(s - length / 2, abs=0.03)
