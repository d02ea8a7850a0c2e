"""The curvilinear frame of a path (terrainkit.path): hand-computed values at a corner, the
straight path as the straight walk's rotation, the implied radius, and property-based round
trips (a point maps to (s, n) and back within 1e-6 mm wherever the frame is valid)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from terrainkit import load_terrain
from terrainkit.errors import ParameterError
from terrainkit.path import DENSIFY_ERROR, PathFrame, path_problem
from terrainkit.terrain import Start, Terrain
from tests.core.path_layouts import PATHS, arc

CORNER = PathFrame.of([(0, 0), (100, 0), (100, 100)])


def test_a_point_of_the_path_is_its_arc_length():
    assert CORNER.length == 200.0
    assert CORNER.to_frame([(40, 0), (100, 0), (100, 70)]).tolist() == [
        [40, 0],
        [100, 0],
        [170, 0],
    ]


def test_the_inner_side_of_a_corner_is_shared_along_the_bisector():
    # the first segment's trapezoid at n = 20 runs from (0, 20) to the bisector at (80, 20): 80
    # mm of world for its 100 mm of s, so (50, 20) is 50 / 80 of the way
    assert CORNER.to_frame([(50, 20)])[0].tolist() == [62.5, 20.0]
    # on the bisector (the line x + y = 100 through the corner) s is the corner's, 100
    assert CORNER.to_frame([(70, 30), (130, -30)]).round(12).tolist() == [
        [100, 30],
        [100, -30],
    ]
    # the outer side: the second segment at n = -50 runs from (150, -50) to (150, 100)
    assert CORNER.to_frame([(150, 25)]).round(12).tolist() == [[150, -50]]


def test_behind_the_start_and_past_the_end_the_frame_runs_straight_on():
    assert CORNER.to_frame([(-30, 5), (90, 160)]).round(12).tolist() == [[-30, 5], [260, 10]]


def test_a_straight_path_is_the_straight_walk_rotated():
    heading = 30.0
    t = np.array([math.cos(math.radians(heading)), math.sin(math.radians(heading))])
    frame = PathFrame.of([(10, 20), (10, 20) + 500 * t])
    assert frame.start_heading == pytest.approx(heading, abs=1e-12)
    assert frame.max_offset == math.inf
    straight = Terrain("<t>", Start(10, 20, heading), (), (), np.empty(0, dtype=object), (), ())
    points = np.random.default_rng(0).uniform(-100, 400, (200, 2))
    expected = shapely.get_coordinates(straight.to_local(shapely.points(points)))
    assert np.abs(frame.to_frame(points) - expected).max() < 1e-9


def test_an_arc_drawn_as_chords_has_its_radius_as_implied_radius():
    for radius in (60.0, 300.0, 2000.0):
        frame = PathFrame.of(arc(radius, 90.0))
        # a regular polygon of chords: each chord's c is 2 tan(step/2), L = 2 r sin(step/2)
        step = math.radians(1.0)
        expected = radius * math.sin(step / 2) / math.tan(step / 2)
        assert frame.max_offset == pytest.approx(expected, rel=1e-9)


def test_a_sharp_corner_is_valid_out_to_the_segment_length():
    # one 90 degree corner between segments of 100 mm: c = -1 on each, radius 100 mm
    frame = PathFrame.of([(0, 0), (100, 0), (100, 100)])
    assert frame.max_offset == pytest.approx(100.0)
    assert frame.check(99.0) is None
    assert "bends tighter" in frame.check(100.0)
    # a U of two such corners 100 mm apart: c = -2 on the middle segment, radius 50 mm
    u_turn = PathFrame.of([(0, 0), (100, 0), (100, 100), (0, 100)])
    assert u_turn.max_offset == pytest.approx(50.0)


def test_a_path_that_comes_back_over_itself_is_refused():
    # a wide loop (radius 300 mm, 330 degrees) run on straight for 250 mm: it passes 40 mm to
    # the side of its start
    turned = arc(300.0, 330.0)
    tangent = np.array([math.cos(math.radians(-30)), math.sin(math.radians(-30))])
    loop = np.vstack([turned, turned[-1] + 250 * tangent])
    frame = PathFrame.of(loop)
    assert frame.max_offset > 250  # no bend is tight
    message = frame.check(50.0, -50.0, 50.0)
    assert message is not None and "comes back" in message


@pytest.mark.parametrize(
    ("points", "why"),
    [
        ([(0, 0)], "at least 2 distinct points; it has 1"),
        ([(5, 5), (5, 5), (5, 5)], "at least 2 distinct points; it has 1"),
        ([(0, 0), (10, 0), (0, 0)], "turns back on itself at vertex 1"),
        ([(0, 0), (math.nan, 1)], "finite"),
        ("abc", "list of positions"),
    ],
)
def test_bad_paths_are_refused(points, why):
    assert why in path_problem(points)
    with pytest.raises(ParameterError, match=why.split(";")[0]):
        PathFrame.of(points)


# Property-based: random points where the frame is valid, mapped there and back

VALID = 0.999  # of max_offset: where each point has one trapezoid


@st.composite
def polylines(draw):
    """Random paths: 2 to 8 vertices, each segment 20 to 400 mm, turns up to 100 degrees."""
    count = draw(st.integers(2, 8))
    heading = draw(st.floats(-180, 180))
    points = [np.array([draw(st.floats(-1e4, 1e4)), draw(st.floats(-1e4, 1e4))])]
    for _ in range(count - 1):
        length = draw(st.floats(20, 400))
        step = np.array([math.cos(math.radians(heading)), math.sin(math.radians(heading))])
        points.append(points[-1] + length * step)
        heading += draw(st.floats(-100, 100))
    return np.array(points)


def _valid_reach(frame: PathFrame, beyond: float) -> float:
    """A half-width where the frame is valid: within its implied radius and, where the path
    comes back near itself, narrow enough that its band does not overlap (PathFrame.check),
    with ``beyond`` mm of the straight runs before and after it."""
    reach = min(frame.max_offset * VALID, frame.half_width)
    while frame.check(reach, -beyond, beyond) is not None and reach > 1e-3:
        reach /= 2
    assume(reach > 1e-3)  # a path that crosses itself has no valid band at all
    return reach


@settings(max_examples=150, deadline=None, derandomize=True)
@given(polylines(), st.data())
def test_points_map_to_the_frame_and_back(path, data):
    frame = PathFrame.of(path)
    reach = _valid_reach(frame, 500.0)
    s = data.draw(st.lists(st.floats(-500, frame.length + 500), min_size=1, max_size=20))
    n = data.draw(st.lists(st.floats(-1, 1), min_size=len(s), max_size=len(s)))
    sn = np.column_stack([s, np.asarray(n) * reach])
    world = frame.to_world(sn)
    back = frame.to_frame(world)
    assert np.abs(back - sn).max() < 1e-6
    assert np.abs(frame.to_world(back) - world).max() < 1e-6


@settings(max_examples=100, deadline=None, derandomize=True)
@given(polylines(), st.lists(st.tuples(st.floats(0, 1), st.floats(-1, 1)), max_size=20))
def test_world_points_near_the_path_map_and_back(path, picks):
    # points of the world within the valid band: the frame's to_world of a valid (s, n) is a
    # world point; here they are drawn in the world, at a distance from the path's own line
    frame = PathFrame.of(path)
    line = shapely.LineString(path)
    reach = _valid_reach(frame, 0.0)
    for t, side in picks:
        on = np.array(line.interpolate(t, normalized=True).coords[0])
        world = frame.to_world(frame.to_frame([on]))[0]
        assert np.abs(world - on).max() < 1e-6
        moved = frame.to_world([[frame.to_frame([on])[0, 0], side * reach]])
        assert np.abs(frame.to_world(frame.to_frame(moved)) - moved).max() < 1e-6


@settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(
    st.sampled_from(sorted(PATHS)),
    st.floats(-40, 500),
    st.floats(-45, 40),
    st.floats(1, 60),
    st.floats(1, 10),
    st.floats(0, 90),
)
def test_polygons_map_and_back_within_the_densifying_error(name, s0, n0, ds, dn, turn):
    # a rotated box in (s, n): its oblique edges bend in the world and are densified
    frame = PathFrame.of(PATHS[name])
    box = shapely.affinity.rotate(shapely.box(s0, n0, s0 + ds, n0 + dn), turn)
    world = frame.to_world_geometries(np.array([box]))
    back = frame.to_local(world)[0]
    assert shapely.hausdorff_distance(back, box, densify=0.1) < 4 * DENSIFY_ERROR
    assert abs(back.bounds[0] - box.bounds[0]) < 2 * DENSIFY_ERROR
    assert abs(back.bounds[2] - box.bounds[2]) < 2 * DENSIFY_ERROR


def test_a_polygon_beyond_the_band_maps_to_nothing():
    frame = PathFrame.of(arc(100.0, 90.0))  # valid out to ~100 mm
    far = shapely.box(-2000, 5000, -1900, 5100)
    near = shapely.box(50, 5, 60, 15)
    mapped = frame.to_local(np.array([far, near]))
    assert mapped[0].is_empty and not mapped[1].is_empty


def test_a_terrain_without_path_is_the_straight_walk(paper_terrain_path):
    terrain = load_terrain(paper_terrain_path(3))
    assert terrain.path is None
    local = terrain.to_local(terrain.geometries)
    assert all(a.equals_exact(b, 0) for a, b in zip(local, terrain.geometries, strict=True))
