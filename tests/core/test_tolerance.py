"""The one geometric tolerance of the method (``terrainkit.classify.TOLERANCE``, docs/method.md,
"Tolerance"): each on-edge rule computed by hand just inside and just beyond it, and the
classification of three hand-drawn maps unchanged when every vertex moves by less than it."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from terrainkit import Robot, classify, load_terrain, obstacle_class, survey
from terrainkit._data import data_path
from terrainkit.classify import TOLERANCE, Classification
from terrainkit.terrain import Terrain
from tests.core.builders import terrain_of

ROBOT = Robot()
TOL = TOLERANCE
#: The hand-drawn maps of issue 16 and the bundled paper terrain 3.
MAPS = {
    "strip": Path(__file__).resolve().parents[1] / "data" / "strip.geojson",
    "barrier": Path(__file__).resolve().parents[1] / "data" / "barrier.geojson",
    "paper-3": data_path("terrains", "paper-3.geojson"),
}


def intervals_of(terrain: Terrain) -> dict[str, list[tuple[float, float]]]:
    found = survey(terrain, ROBOT).intervals
    return {
        side: list(
            zip(found.side(side).starts.tolist(), found.side(side).ends.tolist(), strict=True)
        )
        for side in ("left", "right")
    }


# ------------------------------------------------------------------ lanes


@pytest.mark.parametrize(
    ("v_lo", "v_hi", "in_lane"),
    [
        (10.0, 20.0, False),  # touches the left lane's inner edge v = 20
        (10.0, 20 + 0.9 * TOL, False),  # crosses it by less than the tolerance
        (10.0, 20 + 1.1 * TOL, True),
        (50 - 0.9 * TOL, 60.0, False),  # crosses the outer edge v = 50 by noise
        (50 - 1.1 * TOL, 60.0, True),
        (30.0, 30 + 0.1 * TOL, True),  # a sliver well inside the lane is in it
    ],
)
def test_an_obstacle_is_in_a_lane_only_beyond_the_tolerance(v_lo, v_hi, in_lane):
    found = intervals_of(terrain_of(box(60, v_lo, 70, v_hi)))
    assert found == {"left": [(60.0, 70.0)] if in_lane else [], "right": []}


def test_the_part_in_the_lane_is_measured_exactly():
    # A triangle with its apex 2 TOL inside the left lane: it counts, and its extent is that of
    # its exact part in v >= 20 (by similar triangles: width 10 * (2 TOL) / (2 TOL + 10)).
    depth = 2 * TOL
    apex = Polygon([(60, 10), (70, 10), (65, 20 + depth)])
    ((start, end),) = intervals_of(terrain_of(apex))["left"]
    half = 5 * depth / (10 + depth)
    assert start == pytest.approx(65 - half, abs=1e-12)
    assert end == pytest.approx(65 + half, abs=1e-12)


def test_one_obstacle_across_a_lane_edge_by_noise_is_measured_in_its_own_lane_only():
    # v from -20 - 0.5 TOL to 45: the right lane sees GIS noise of it, the left lane the rock.
    found = intervals_of(terrain_of(box(60, -20 - 0.5 * TOL, 70, 45)))
    assert found == {"left": [(60.0, 70.0)], "right": []}


@pytest.mark.parametrize(("gap", "merged"), [(0.0, True), (1.9 * TOL, True), (2.1 * TOL, False)])
def test_intervals_closer_than_twice_the_tolerance_are_one(gap, merged):
    # A gap is two positions, each within the tolerance: one obstacle for the side.
    terrain = terrain_of(box(60, 25, 66, 30), box(66 + gap, 25, 74, 30))
    expected = [(60.0, 74.0)] if merged else [(60.0, 66.0), (66 + gap, 74.0)]
    assert intervals_of(terrain)["left"] == expected
    classes = classify(terrain, ROBOT, 100).records["class"].tolist()
    assert classes == (["large"] if merged else ["small", "small"])


# ------------------------------------------------------------------ classes


@pytest.mark.parametrize(
    ("length", "expected"),
    [
        (12.0, "small"),
        (12 + 1.9 * TOL, "small"),  # a length is two positions: its limits are within 2 TOL
        (12 + 2.1 * TOL, "large"),
        (24 + 1.9 * TOL, "large"),
        (24 + 2.1 * TOL, "impassable"),
    ],
)
def test_class_limits_are_within_twice_the_tolerance(length, expected):
    assert obstacle_class(length, ROBOT) == expected
    record = classify(terrain_of(box(60, 25, 60 + length, 30)), ROBOT, 100).records
    assert record["class"].tolist() == [expected]
    assert record["length"].tolist() == [pytest.approx(length, abs=1e-12)]


# ------------------------------------------------------------------ the path section


@pytest.mark.parametrize(("beyond", "on_path"), [(0.9 * TOL, True), (1.1 * TOL, False)])
def test_the_section_ends_are_within_the_tolerance(beyond, on_path):
    # The section of a walk of 100 is u in [-46, 146].
    behind = box(-60, 25, -46 - beyond, 30)
    ahead = box(146 + beyond, -30, 150, -25)
    result = classify(terrain_of(behind, ahead), ROBOT, distance=100)
    assert len(result.records) == (2 if on_path else 0)
    assert result.placements == (("on_path",) * 2 if on_path else ("outside_section",) * 2)
    if on_path:
        assert result.records["enters_at"].tolist() == [0.0, pytest.approx(100 + beyond)]


def test_an_obstacle_within_the_tolerance_of_the_front_reach_enters_at_zero():
    # The front reach at the start is u = 46.
    near, far = box(46 + 0.9 * TOL, 25, 50, 30), box(46 + 1.1 * TOL, -30, 50, -25)
    records = classify(terrain_of(near, far), ROBOT, distance=0).records
    assert records["ids"].tolist() == [("o0",)]
    assert records["enters_at"].tolist() == [0.0]
    assert classify(terrain_of(far), ROBOT, distance=1.1 * TOL).records["enters_at"].tolist() == [
        pytest.approx(1.1 * TOL)
    ]


# ------------------------------------------------------------------ violations


@pytest.mark.parametrize(("gap", "violates"), [(1.9 * TOL, True), (2.1 * TOL, False)])
def test_the_opposite_workspace_gap_is_within_twice_the_tolerance(gap, violates):
    # Left large [100, 115]; right large from 115 + 12 + gap: pair 1's trunk ranges are
    # [54, 81] and [81 + gap, ...], pair 2's [94, 121] and [121 + gap, ...].
    left, right = box(100, 25, 115, 30), box(127 + gap, -30, 140, -25)
    violations = classify(terrain_of(left, right), ROBOT, distance=140).violations
    expected = [(1, 81 + gap), (2, 121 + gap)] if violates else []
    assert [(v.pair, pytest.approx(v.at)) for v in violations] == expected


@pytest.mark.parametrize(("short", "violates"), [(0.9 * TOL, True), (1.1 * TOL, False)])
def test_the_walk_reaches_a_violation_within_the_tolerance(short, violates):
    # Touching left/right large obstacles meet first at trunk u = 81 (pair 1).
    left, right = box(100, 25, 115, 30), box(127, -30, 140, -25)
    violations = classify(terrain_of(left, right), ROBOT, distance=81 - short).violations
    assert [(v.pair, v.at) for v in violations] == ([(1, 81 - short)] if violates else [])


# ------------------------------------------------------------------ the start


@pytest.mark.parametrize(("away", "conflict"), [(0.9 * TOL, True), (1.1 * TOL, False)])
def test_a_start_foot_within_the_tolerance_of_an_obstacle_stands_on_it(away, conflict):
    # L3's foot starts at u = -46 (the rear of its workspace), R1's at u = 34.
    behind = box(-60, 25, -46 - away, 30)
    ahead = box(34 + away, -30, 40, -25)
    found = survey(terrain_of(behind, ahead), ROBOT).start_conflicts
    assert found == ((("R1", ("o1",)), ("L3", ("o0",))) if conflict else ())


# ------------------------------------------------------------------ jitter below the tolerance


def coordinates(doc: dict[str, Any]) -> list[list[float]]:
    """Every distinct vertex of the obstacles of ``doc`` (a ring's closing one is its first)."""
    found = []
    for feature in doc["features"]:
        geometry = feature["geometry"]
        if geometry["type"] not in ("Polygon", "MultiPolygon"):
            continue
        polygons = geometry["coordinates"]
        for polygon in polygons if geometry["type"] == "MultiPolygon" else [polygons]:
            for ring in polygon:
                found.extend(ring[:-1])
    return found


def jittered(doc: dict[str, Any], amounts: list[float]) -> dict[str, Any]:
    """``doc`` with vertex k's x moved by ``amounts[2k]`` and its y by ``amounts[2k + 1]``."""
    moved = copy.deepcopy(doc)
    vertices = coordinates(moved)
    for k, vertex in enumerate(vertices):
        vertex[0] += amounts[2 * k]
        vertex[1] += amounts[2 * k + 1]
    for feature in moved["features"]:  # close the rings again
        geometry = feature["geometry"]
        if geometry["type"] in ("Polygon", "MultiPolygon"):
            polygons = geometry["coordinates"]
            for polygon in polygons if geometry["type"] == "MultiPolygon" else [polygons]:
                for ring in polygon:
                    ring[-1] = list(ring[0])
    return moved


def jitters(doc: dict[str, Any]) -> st.SearchStrategy[list[float]]:
    """Independent moves of every coordinate of every vertex, each less than the tolerance."""
    n = 2 * len(coordinates(doc))
    move = st.floats(-TOL, TOL, exclude_min=True, exclude_max=True, allow_nan=False)
    return st.lists(move, min_size=n, max_size=n)


def described(result: Classification) -> dict[str, Any]:
    """Everything discrete a classification says."""
    records = result.records
    return {
        "counts": result.counts,
        "obstacle_counts": result.obstacle_counts,
        "placements": result.placements,
        "passable": result.passable,
        "records": list(
            zip(
                records["ids"].tolist(),
                records["side"].tolist(),
                records["class"].tolist(),
                strict=True,
            )
        ),
        "violations": [(v.pair, v.left, v.right) for v in result.violations],
        "start": survey(result.terrain, result.robot).start_conflicts,
    }


def document(name: str) -> dict[str, Any]:
    return json.loads(MAPS[name].read_text())


DOCUMENTS = {name: document(name) for name in MAPS}


@pytest.mark.parametrize("name", list(MAPS))
def test_the_maps_have_decisive_values(name):
    # Not vacuous: the maps classify to what the issue describes.
    result = classify(load_terrain(MAPS[name]), ROBOT)
    assert len(result.records) >= 2
    if name == "barrier":  # the 24 mm log lies on the large/impassable limit
        assert "large" in result.records["class"].tolist()
        assert result.records["length"].max() == pytest.approx(24.0, abs=1e-9)


def _check_jitter(name: str, amounts: list[float]) -> None:
    doc = DOCUMENTS[name]
    original = classify(load_terrain(doc, name=f"{name}.geojson"), ROBOT)
    moved = classify(load_terrain(jittered(doc, amounts), name=f"{name}.geojson"), ROBOT)
    assert described(moved) == described(original)
    # The measured values stay continuous: every length moves by less than the two ends do.
    for column in ("length", "u_start", "u_end"):
        change = (moved.records[column] - original.records[column]).abs().max()
        assert change < 10 * TOL, column
    for before, after in zip(original.violations, moved.violations, strict=True):
        assert abs(after.at - before.at) < 10 * TOL


@settings(max_examples=40, deadline=None, derandomize=True)
@given(amounts=jitters(DOCUMENTS["strip"]))
def test_strip_classifies_the_same_under_sub_tolerance_jitter(amounts):
    _check_jitter("strip", amounts)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(amounts=jitters(DOCUMENTS["barrier"]))
def test_barrier_classifies_the_same_under_sub_tolerance_jitter(amounts):
    _check_jitter("barrier", amounts)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(amounts=jitters(DOCUMENTS["paper-3"]))
def test_paper_3_classifies_the_same_under_sub_tolerance_jitter(amounts):
    _check_jitter("paper-3", amounts)


# ------------------------------------------------------------------ the path meets the map


@pytest.mark.parametrize(("beyond", "misses"), [(0.9, False), (1.1, True)])
def test_an_obstacle_beside_the_section_within_the_tolerance_is_not_a_missed_map(beyond, misses):
    """Just outside the outer edge of the left lane (v = outer = 50): within the tolerance the
    section meets the map's box (no path-misses-map, the path is free); beyond it, nothing is
    judged (passable None)."""
    rock = box(60, ROBOT.outer + beyond * TOL, 70, 60)
    result = classify(terrain_of(rock), ROBOT)
    codes = [p.code for p in result.findings]
    assert codes == (["path-misses-map"] if misses else [])
    assert result.passable is (None if misses else True)
    assert result.obstacle_counts["on_path"] == 0


@pytest.mark.parametrize(("beyond", "on_path"), [(0.9, True), (1.1, False)])
def test_the_front_of_the_section_decides_records_and_misses_alike(beyond, on_path):
    """A rock starting just past the section's front (u = front + D = 46 + 10): within the
    tolerance it is a record on the path, and then the map is not missed; beyond it, it is
    neither on the path nor met (path-misses-map). Before the tolerance, the first case gave a
    record and path-misses-map at once."""
    from tests.core.builders import lane_terrain

    front = ROBOT.reach[1]
    terrain = lane_terrain([("left", front + 10 + beyond * TOL, 80.0)], distance=10.0)
    result = classify(terrain, ROBOT)
    assert len(result.records) == (1 if on_path else 0)
    codes = [p.code for p in result.findings]
    assert codes == ([] if on_path else ["path-misses-map"])
    assert result.passable is (True if on_path else None)
