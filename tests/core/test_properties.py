"""Invariants of the method, over random terrains (hypothesis)."""

from __future__ import annotations

import json
import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from terrainkit import Robot, Survey, classify, load_terrain, survey
from tests.core.builders import collection, feature, start

ROBOT = Robot()


@st.composite
def terrains(draw):
    """Up to 12 random convex obstacles (4-8 points) around a path along +x from the origin."""
    n = draw(st.integers(0, 12))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    features = []
    for i in range(n):
        cu, cv = rng.uniform(-60, 220), rng.uniform(-65, 65)
        size = rng.uniform(0.5, 15)
        points = np.c_[cu, cv] + rng.uniform(-size, size, (int(rng.integers(4, 9)), 2))
        hull = shapely.convex_hull(shapely.multipoints(points))
        if hull.geom_type == "Polygon":
            features.append(feature(hull, f"o{i}"))
    distance = draw(st.floats(0, 200))
    return features, distance


def moved(features, angle, dx, dy):
    """The same features rotated by ``angle`` degrees about the origin, then shifted."""
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))

    def move(xy):
        return xy @ np.array([[c, s], [-s, c]]) + [dx, dy]

    out = []
    for f in features:
        g = shapely.transform(shapely.from_geojson(json.dumps(f["geometry"])), move)
        out.append(feature(g, f["id"]))
    return out


def summary(result):
    records = result.records.sort_values(["side", "u_start"])
    return (
        result.counts,
        [tuple(ids) for ids in records["ids"]],
        records[["length", "u_start", "u_end", "enters_at"]].to_numpy(),
        [(v.pair, v.left, v.right, v.at) for v in result.violations],
    )


@settings(max_examples=60, deadline=None)
@given(terrains(), st.floats(0, 360), st.floats(-1e4, 1e4), st.floats(-1e4, 1e4))
def test_rotating_and_translating_everything_changes_no_count_and_no_length(case, angle, dx, dy):
    features, distance = case
    here = load_terrain(collection(start(), *features))
    there = load_terrain(collection(start(dx, dy, heading=angle), *moved(features, angle, dx, dy)))
    counts_a, ids_a, numbers_a, viol_a = summary(classify(here, ROBOT, distance))
    counts_b, ids_b, numbers_b, viol_b = summary(classify(there, ROBOT, distance))
    assert counts_a == counts_b
    assert ids_a == ids_b
    np.testing.assert_allclose(numbers_a, numbers_b, atol=1e-6, rtol=0)
    assert [v[:3] for v in viol_a] == [v[:3] for v in viol_b]
    np.testing.assert_allclose([v[3] for v in viol_a], [v[3] for v in viol_b], atol=1e-6)


@settings(max_examples=60, deadline=None)
@given(terrains(), st.floats(0, 100), st.floats(0, 100))
def test_counts_never_drop_as_the_distance_grows(case, d1, extra):
    features, _ = case
    terrain = load_terrain(collection(start(), *features))
    shorter = classify(terrain, ROBOT, d1).counts
    longer = classify(terrain, ROBOT, d1 + extra).counts
    assert all(longer[k] >= shorter[k] for k in shorter)


@settings(max_examples=40, deadline=None)
@given(terrains(), st.floats(0, 360))
def test_geojson_output_read_back_classifies_the_same(case, heading):
    features, distance = case
    terrain = load_terrain(collection(start(3, -7, heading=heading), *features))
    result = classify(terrain, Robot(foot_clearance=0.5), distance)
    again = load_terrain(json.loads(json.dumps(result.to_geojson())))
    assert summary(classify(again, Robot(foot_clearance=0.5), distance))[:2] == summary(result)[:2]
    np.testing.assert_array_equal(
        summary(classify(again, Robot(foot_clearance=0.5), distance))[2], summary(result)[2]
    )


@settings(max_examples=30, deadline=None)
@given(terrains(), st.lists(st.floats(0, 200), min_size=1, max_size=4), st.floats(0, 1))
def test_one_survey_at_any_distance_describes_as_a_fresh_measurement(case, distances, clearance):
    features, _ = case
    terrain = load_terrain(collection(start(), *features))
    robot = Robot(foot_clearance=clearance)
    measured = survey(terrain, robot)
    for distance in distances:
        fresh = Survey(load_terrain(collection(start(), *features)), robot).classify(distance)
        result = measured.classify(distance)
        assert summary(result)[:2] == summary(fresh)[:2]
        np.testing.assert_array_equal(summary(result)[2], summary(fresh)[2])
        assert summary(result)[3] == summary(fresh)[3]
    assert survey(terrain, robot) is measured
