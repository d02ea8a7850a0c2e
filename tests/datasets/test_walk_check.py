"""``terrainkit validate --walk``: the planner's walk check, found by the core through the
entry-point group ``terrainkit.walk_checks``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import planner
from planner.checker import blocked_walk, flat_actions, walk_problems
from planner.model import WalkingModel
from terrainkit import load_robot, load_terrain
from terrainkit import validate as core_validate
from terrainkit.problems import CATALOGUE
from terrainkit.validate import WALK_CHECKS, walk_checks

MAPS = Path(__file__).resolve().parents[1] / "data"


def test_the_planner_registers_its_walk_check() -> None:
    assert walk_checks() == {"optimum": walk_problems}
    assert CATALOGUE["walk-blocked"].severity == "warning"


def test_flat_actions_is_the_flat_optimums_count() -> None:
    robot = load_robot()
    flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
    for distance in (1.0, 12.0, 140.0, 260.0):
        m = flat_actions(robot, distance)
        optimum = planner.get_evaluator("optimal").evaluate(flat, robot, m).distance
        fewer = planner.get_evaluator("optimal").evaluate(flat, robot, m - 1).distance
        assert optimum >= distance > fewer


def test_the_strip_is_blocked_at_94_mm(cli) -> None:
    result = cli("validate", "--walk", "--format", "json", MAPS / "strip.geojson")
    assert result.exit_code == 0  # a warning: the file is valid, the walker does not get through
    (problem,) = json.loads(result.stdout)["files"][0]["problems"]
    assert problem["code"] == "walk-blocked" and problem["severity"] == "warning"
    assert problem["id"] == "rock-08"
    assert "stops at u = 94 mm of the 260 mm path" in problem["message"]
    assert (
        "R1 has no foothold (rock-08, 15 mm large), L1 (rock-07, 11 mm small)"
        in (problem["message"])
    )
    strict = cli("validate", "--walk", "--strict", MAPS / "strip.geojson")
    assert strict.exit_code == 1 and "walk-blocked" in strict.stdout


def test_the_least_blocked_optimum_is_exact() -> None:
    terrain = load_terrain(MAPS / "strip.geojson")
    model = WalkingModel(terrain, load_robot())
    m, u, blockage = blocked_walk(model, 260.0)
    optimal = planner.get_evaluator("optimal")
    # m is the least number of actions whose optimum reaches the blocked point, and the
    # optimum of one more action goes no farther
    assert optimal.evaluate(terrain, model.robot, m).distance == u == blockage.u == 94.0
    assert optimal.evaluate(terrain, model.robot, m - 1).distance < u
    assert optimal.evaluate(terrain, model.robot, m + 1).distance == u


def test_the_barrier_names_the_log(cli) -> None:
    result = cli("validate", "--walk", MAPS / "barrier.geojson")
    assert result.exit_code == 0
    line = next(line for line in result.stdout.splitlines() if "walk-blocked" in line)
    assert '("log")' in line and "L1 has no foothold (log, 24 mm large)" in line
    assert "stops at u = 1 mm of the 120 mm path" in line


@pytest.mark.parametrize("n", [1, 2, 3])
def test_the_paper_terrains_have_no_finding(cli, paper_terrain_path, n) -> None:
    result = cli("validate", "--walk", paper_terrain_path(n))
    assert result.exit_code == 0
    assert result.stdout.splitlines()[0].endswith(": valid")


def test_without_walk_no_walk_check_runs(cli) -> None:
    result = cli("validate", MAPS / "strip.geojson")
    assert result.exit_code == 0 and "walk-blocked" not in result.stdout


def test_a_map_with_path_errors_is_not_walked(cli, tmp_path) -> None:
    # paper-3-table2 has an opposite-workspace violation: the path checks report it, and the
    # walk check stays silent rather than walking a path the robot may not take
    result = cli("validate", "--walk", MAPS / "paper-3-table2.geojson")
    assert result.exit_code == 1
    assert "opposite-workspace" in result.stdout and "walk-blocked" not in result.stdout


def test_no_registered_walk_check_is_one_line(cli, monkeypatch) -> None:
    monkeypatch.setattr("terrainkit.cli.validate.walk_checks", dict)
    result = cli("validate", "--walk", MAPS / "strip.geojson")
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith("terrainkit: error: --walk: no walk check") and WALK_CHECKS in line


def test_the_core_calls_every_registered_check(monkeypatch) -> None:
    calls = []

    def check(terrain, robot, distance):
        calls.append((terrain.name, distance))
        return []

    monkeypatch.setattr(core_validate, "walk_checks", lambda: {"a": check, "b": check})
    report = core_validate.validate_file(MAPS / "barrier.geojson", walk=True, distance=50.0)
    assert report.problems == () and len(calls) == 2 and calls[0][1] == 50.0


def test_the_flat_count_by_hand_and_the_paper_terrains_in_process(paper_terrain_path) -> None:
    # on flat ground the first action walks 0 mm, every later one a whole workspace: a 140 mm
    # path takes ceil(140 / max_step) + 1 actions
    robot = load_robot()
    assert flat_actions(robot, 140.0) == math.ceil(140 / robot.max_step) + 1 == 13
    for n in (1, 2, 3):
        assert walk_problems(load_terrain(paper_terrain_path(n)), robot) == []


_SIDES = {"left": (25.0, 45.0), "right": (-45.0, -25.0)}


@st.composite
def _rocky_maps(draw):
    """A 120 mm path with 3 to 7 rectangular rocks, 4 to 16 mm long, in either lane."""
    features = [
        {
            "type": "Feature",
            "id": "start",
            "properties": {"kind": "start", "heading": 0.0, "distance": 120.0},
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
        }
    ]
    for j in range(draw(st.integers(3, 7))):
        v0, v1 = _SIDES[draw(st.sampled_from(sorted(_SIDES)))]
        u0 = draw(st.floats(40, 150, allow_nan=False))
        u1 = u0 + draw(st.floats(4, 16, allow_nan=False))
        ring = [[u0, v0], [u1, v0], [u1, v1], [u0, v1], [u0, v0]]
        features.append(
            {
                "type": "Feature",
                "id": f"rock-{j}",
                "properties": {"kind": "obstacle"},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            }
        )
    return load_terrain({"type": "FeatureCollection", "features": features}, name="rocky")


@settings(max_examples=25, suppress_health_check=[HealthCheck.too_slow])
@given(_rocky_maps())
def test_a_blocked_point_is_not_passed_by_a_longer_optimum(terrain) -> None:
    from terrainkit.classify import survey

    robot = load_robot()
    if any(p.severity == "error" for p in survey(terrain, robot).classify().findings):
        return  # the path checks refuse it; the walk check does not walk it
    found = blocked_walk(WalkingModel(terrain, robot), 120.0)
    if found is None:
        return
    m, u, blockage = found
    assert blockage.u == u and blockage.no_foothold
    longer = planner.get_evaluator("optimal").evaluate(terrain, robot, m + 3)
    assert longer.distance == u
