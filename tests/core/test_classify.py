"""The method, rule by rule, against hand-computed expectations.

Default robot: left lane v in [20, 50], right lane v in [-50, -20]; workspaces 12 mm long centred
40, 0, -40 mm ahead of the trunk, so a walk of D sweeps u in [-46, 46 + D].
"""

from __future__ import annotations

import copy
import gc
import importlib
import pickle
import weakref

import pytest
import shapely
from shapely.geometry import MultiPolygon, Polygon, box

from terrainkit import ParameterError, Robot, Survey, classify, obstacle_class, survey
from terrainkit.classify import TOLERANCE
from tests.core.builders import start, terrain_of

ROBOT = Robot()


def intervals_of(terrain, robot=ROBOT, side="left"):
    s = survey(terrain, robot).intervals.side(side)
    return [(round(a, 9), round(b, 9)) for a, b in zip(s.starts, s.ends, strict=True)], list(s.ids)


def test_rectangle_inside_the_left_lane():
    result = classify(terrain_of(box(60, 25, 70, 45)), ROBOT, distance=140)
    (record,) = result.records.to_dict("records")
    assert record["side"] == "left"
    assert (record["u_start"], record["u_end"], record["length"]) == (60, 70, 10)
    assert record["class"] == "small"
    assert record["enters_at"] == 60 - 46
    assert result.counts == {
        "small_left": 1,
        "large_left": 0,
        "small_right": 0,
        "large_right": 0,
        "impassable_left": 0,
        "impassable_right": 0,
    }


def test_convex_polygon_only_partly_inside_a_lane_counts_its_part_inside():
    # Triangle (0, 0), (40, 40), (40, 0): inside v >= 20 its part is u in [20, 40].
    triangle = Polygon([(0, 0), (40, 0), (40, 40)])
    assert intervals_of(terrain_of(triangle)) == ([(20, 40)], [("o0",)])


def test_polygon_reaching_past_the_outer_edge():
    # v from 40 to 80: only v in [40, 50] is in the lane, the u-extent is unchanged: [10, 30].
    tilted = Polygon([(10, 40), (30, 40), (30, 80), (10, 80)])
    assert intervals_of(terrain_of(tilted)) == ([(10, 30)], [("o0",)])
    # A slanted edge: (0, 40) (20, 40) (40, 80) (0, 80); inside v <= 50 the right edge reaches
    # u = 20 + (50 - 40) / 2 = 25.
    slanted = Polygon([(0, 40), (20, 40), (40, 80), (0, 80)])
    assert intervals_of(terrain_of(slanted)) == ([(0, 25)], [("o0",)])


def test_non_convex_polygon_projects_to_two_intervals():
    # A "U" open towards +v: two arms u in [0, 5] and [15, 20] reach into the lane (v 20..40),
    # the bottom (v 0..10) is between the lanes.
    u_shape = Polygon([(0, 0), (20, 0), (20, 40), (15, 40), (15, 10), (5, 10), (5, 40), (0, 40)])
    assert intervals_of(terrain_of(u_shape)) == ([(0, 5), (15, 20)], [("o0",), ("o0",)])


def test_hole_across_the_whole_lane_splits_the_obstacle():
    ring = [(0, 10), (10, 10), (10, 60), (0, 60)]
    hole = [(4, 15), (6, 15), (6, 55), (4, 55)]
    assert intervals_of(terrain_of(Polygon(ring, [hole]))) == ([(0, 4), (6, 10)], [("o0",)] * 2)
    # A hole that leaves ground in the lane on both sides of it does not split it.
    small_hole = [(4, 30), (6, 30), (6, 40), (4, 40)]
    assert intervals_of(terrain_of(Polygon(ring, [small_hole]))) == ([(0, 10)], [("o0",)])


def test_multipolygon_parts_are_measured_separately_and_merged_when_they_overlap():
    apart = MultiPolygon([box(0, 25, 5, 30), box(20, 40, 28, 45)])
    assert intervals_of(terrain_of(apart)) == ([(0, 5), (20, 28)], [("o0",), ("o0",)])
    overlapping = MultiPolygon([box(0, 25, 5, 30), box(4, 40, 9, 45)])
    assert intervals_of(terrain_of(overlapping)) == ([(0, 9)], [("o0",)])


def test_obstacle_spanning_both_lanes_counts_on_both_sides():
    result = classify(terrain_of(box(60, -45, 66, 45)), ROBOT, distance=100)
    assert result.counts["small_left"] == 1
    assert result.counts["small_right"] == 1
    assert sorted(result.records["side"]) == ["left", "right"]


def test_obstacles_between_the_lanes_or_beyond_them_are_not_counted():
    between = box(60, -19, 80, 19.5)
    beyond = box(60, 51, 80, 90)
    touching_edge = box(100, 10, 110, 20)  # shares only the line v = 20 with the lane
    result = classify(terrain_of(between, beyond, touching_edge), ROBOT, distance=140)
    assert len(result.records) == 0
    assert all(v == 0 for v in result.counts.values())


def test_overlapping_projections_on_one_side_merge_and_keep_every_id():
    # Different v, overlapping u: one obstacle of length 15 for the left side (large).
    terrain = terrain_of(box(60, 22, 70, 30), box(65, 40, 75, 48), box(90, 22, 95, 30))
    assert intervals_of(terrain) == ([(60, 75), (90, 95)], [("o0", "o1"), ("o2",)])
    result = classify(terrain, ROBOT, distance=140)
    assert result.counts["large_left"] == 1 and result.counts["small_left"] == 1
    # Touching projections merge too: no foot can stand on the shared point.
    touching = terrain_of(box(60, 22, 70, 30), box(70, 40, 75, 48))
    assert intervals_of(touching) == ([(60, 75)], [("o0", "o1")])


def test_clearance_grows_obstacles_and_merges_close_ones():
    terrain = terrain_of(box(60, 30, 65, 40), box(66, 30, 70, 40))
    assert intervals_of(terrain) == ([(60, 65), (66, 70)], [("o0",), ("o1",)])
    careful = Robot(foot_clearance=0.6)
    (interval,), (ids,) = intervals_of(terrain, careful)
    assert ids == ("o0", "o1")
    assert interval == pytest.approx((59.4, 70.6), abs=1e-9)
    # Growing moves an obstacle below the lane into it: its top edge v = 19.5 grown by 1 mm
    # crosses v = 20 with rounded corners, reaching sqrt(1 - 0.5**2) beyond u = 10 and u = 20
    # (the round outline is approximated by 64 segments a quarter: within 1e-3 mm here).
    near = terrain_of(box(10, 0, 20, 19.5))
    reach = (1 - 0.5**2) ** 0.5
    grown = intervals_of(near, Robot(foot_clearance=1.0))[0][0]
    assert grown == pytest.approx((10 - reach, 20 + reach), abs=1e-3)
    # 0.5 mm is not enough: the grown outline only touches the lane edge.
    assert intervals_of(near, Robot(foot_clearance=0.5)) == ([], [])


def test_section_start_and_end_are_inclusive():
    behind = box(-60, 25, -46, 30)  # ends exactly at the rear of the rear workspace
    too_far_behind = box(-60, -30, -46 - 2 * TOLERANCE, -25)  # beyond the tolerance
    ahead = box(146, 25, 150, 30)  # starts exactly where a walk of 100 reaches
    result = classify(terrain_of(behind, too_far_behind, ahead), ROBOT, distance=100)
    records = result.records.to_dict("records")
    assert [r["ids"] for r in records] == [("o0",), ("o2",)]
    assert [r["enters_at"] for r in records] == [0.0, 100.0]
    just_short = classify(terrain_of(ahead), ROBOT, distance=100 - 2 * TOLERANCE)
    assert len(just_short.records) == 0


def test_distance_cut_keeps_the_whole_length_of_an_obstacle_reaching_past_the_end():
    result = classify(terrain_of(box(80, 25, 100, 30)), ROBOT, distance=40)  # section ends at 86
    (record,) = result.records.to_dict("records")
    assert record["length"] == 20 and record["class"] == "large"


def test_classes_at_their_boundaries():
    assert obstacle_class(12.0, ROBOT) == "small"
    # A length is two positions, each within the tolerance: the limits are within 2 TOLERANCE.
    assert obstacle_class(12 + 3 * TOLERANCE, ROBOT) == "large"
    assert obstacle_class(24.0, ROBOT) == "large"
    assert obstacle_class(24 + 3 * TOLERANCE, ROBOT) == "impassable"
    result = classify(terrain_of(box(60, 25, 90, 30)), ROBOT, distance=100)
    assert result.counts["impassable_left"] == 1
    assert not result.passable


def test_robot_overrides_change_lanes_and_classes():
    terrain = terrain_of(box(60, 25, 75, 30))  # 15 mm long, v 25..30
    assert classify(terrain, ROBOT, 100).counts["large_left"] == 1
    assert classify(terrain, Robot(max_step=16, max_crossing=30), 100).counts["small_left"] == 1
    assert classify(terrain, Robot(max_step=7, max_crossing=14), 100).counts["impassable_left"] == 1
    narrow = Robot(inner=31, outer=60)  # the obstacle is now between the lanes
    assert len(classify(terrain, narrow, 100).records) == 0
    # Workspaces further ahead reach the obstacle sooner: enters_at = 60 - (60 + 6).
    ahead = Robot(centers=(60, 20, -20))
    assert classify(terrain, ahead, 0).records["enters_at"].tolist() == [0.0]
    assert classify(terrain, ROBOT, 0).records.empty


def test_opposite_workspace_violation_and_near_miss():
    # Left large [100, 115]; a right large obstacle within max_step (12) of it along u meets it
    # in the same pair's workspaces. Pair 1 (centre 40): left in LW at trunk u in [54, 81].
    left = box(100, 25, 115, 30)
    right_touching = box(127, -30, 140, -25)  # trunk range for pair 1: [81, 106]
    result = classify(terrain_of(left, right_touching), ROBOT, distance=140)
    assert [(v.pair, v.left, v.right, v.at) for v in result.violations] == [
        (1, ("o0",), ("o1",), 81.0),
        (2, ("o0",), ("o1",), 121.0),
    ]
    assert not result.passable
    # Pair 3 would meet them at trunk u = 161, beyond the walk of 140.
    right_apart = box(127 + 3 * TOLERANCE, -30, 140, -25)  # beyond 2 TOLERANCE
    assert classify(terrain_of(left, right_apart), ROBOT, distance=140).violations == ()
    # A small obstacle opposite a large one is no violation.
    right_small = box(100, -30, 110, -25)
    assert classify(terrain_of(left, right_small), ROBOT, distance=140).violations == ()
    # The walk must reach the position: a walk of 80 stops before trunk u = 81.
    assert classify(terrain_of(left, right_touching), ROBOT, distance=80).violations == ()


def test_distance_must_be_a_finite_non_negative_number():
    terrain = terrain_of(box(60, 25, 70, 30))
    for bad in (-1, float("nan"), float("inf"), "10", True):
        with pytest.raises(ParameterError) as error:
            classify(terrain, ROBOT, bad)
        assert str(error.value) == (
            f"The 'distance' parameter of classify must be None or a float in [0, inf); "
            f"got {bad!r} instead."
        )
        assert error.value.parameter == "distance"


def test_default_distance_is_the_start_distance_else_the_farthest_obstacle():
    obstacle = box(150, 25, 160, 30)
    assert classify(terrain_of(obstacle), ROBOT).distance == 160 - 46
    with_start = terrain_of(obstacle, start_feature=start(distance=50))
    assert classify(with_start, ROBOT).distance == 50
    assert classify(terrain_of(), ROBOT).distance == 0


def test_heading_and_start_define_the_walking_frame():
    # Heading 90: walking along +y from (100, 100); the left lane is at x in [50, 80].
    obstacle = box(60, 200, 70, 210)  # u = 100..110, v = 30..40
    terrain = terrain_of(obstacle, start_feature=start(100, 100, heading=90))
    (record,) = classify(terrain, ROBOT, 100).records.to_dict("records")
    assert (record["side"], record["u_start"], record["u_end"]) == ("left", 100, 110)


def test_start_conflicts_name_the_feet_on_obstacles():
    # Rear of the front workspace is u = 34, of the middle -6, of the rear -46.
    terrain = terrain_of(box(30, 25, 35, 30), box(-10, -40, -6, -30))
    assert survey(terrain, ROBOT).start_conflicts == (("L1", ("o0",)), ("R2", ("o1",)))
    assert survey(terrain_of(box(35, 25, 40, 30)), ROBOT).start_conflicts == ()


# The survey: one measurement per terrain object and robot


def test_survey_is_one_object_per_terrain_object_and_equal_robot():
    terrain = terrain_of(box(60, 25, 70, 45))
    measured = survey(terrain, ROBOT)
    assert isinstance(measured, Survey)
    assert (measured.terrain, measured.robot) == (terrain, ROBOT)
    assert survey(terrain, Robot()) is measured  # an equal robot, another object
    other_robot = survey(terrain, Robot(max_crossing=20))
    assert other_robot is not measured and other_robot.robot == Robot(max_crossing=20)
    twin = terrain_of(box(60, 25, 70, 45))  # the same content, another terrain object
    assert survey(twin, ROBOT) is not measured
    assert classify(terrain, ROBOT, 10).survey is measured
    assert classify(terrain, ROBOT, 99).survey is measured


def test_survey_values_by_hand():
    # Left lane: a rock at u 60..70 (10 mm, small) and one at 100..114 (14 mm, large); right
    # lane: a foot-sized rock under R2's start foot (rear of the middle LW: u = -6).
    terrain = terrain_of(box(60, 25, 70, 45), box(100, 25, 114, 45), box(-8, -40, -4, -30))
    measured = survey(terrain, ROBOT)
    left, right = measured.intervals.left, measured.intervals.right
    assert (left.starts.tolist(), left.ends.tolist(), left.ids) == (
        [60, 100],
        [70, 114],
        (("o0",), ("o1",)),
    )
    assert (right.starts.tolist(), right.ends.tolist()) == ([-8], [-4])
    # No start distance: the farthest end (114) wholly in the front LW (front at 46).
    assert measured.default_distance == 114 - 46
    assert measured.start_conflicts == (("R2", ("o2",)),)
    # D = 20 sweeps u in [-46, 66]: o0 (it starts at 60) and o2; o1 starts past 66.
    counts = measured.classify(20).counts
    assert (counts["small_left"], counts["large_left"], counts["small_right"]) == (1, 0, 1)
    assert measured.classify().distance == 68
    assert measured.classify().counts["large_left"] == 1


def test_classify_through_the_survey_equals_a_fresh_measurement():
    terrain = terrain_of(
        box(60, 25, 70, 45),
        Polygon([(0, 0), (40, 0), (40, 40)]),
        box(80, -45, 105, -25),
        start_feature=start(3, -2, heading=17),
    )
    robot = Robot(foot_clearance=0.5)
    for distance in (None, 0, 10, 37.5, 200):
        fresh = Survey(terrain, robot).classify(distance)  # measured again, not memoised
        for result in (
            classify(terrain, robot, distance),
            survey(terrain, robot).classify(distance),
        ):
            assert result.distance == fresh.distance
            assert result.records.equals(fresh.records)
            assert result.violations == fresh.violations
            assert result.to_dict() == fresh.to_dict()


def test_the_terrain_is_measured_once_for_every_use(monkeypatch):
    # The attribute terrainkit.classify is the function; the module is found by its name.
    module = importlib.import_module("terrainkit.classify")
    measured = []
    real = module._measure

    def counting(terrain, robot):
        measured.append(robot)
        return real(terrain, robot)

    monkeypatch.setattr(module, "_measure", counting)
    terrain = terrain_of(box(60, 25, 70, 45))
    for distance in (None, 0, 50, 140):
        classify(terrain, ROBOT, distance)
    assert survey(terrain, ROBOT).start_conflicts == ()
    assert survey(terrain, ROBOT).default_distance == 24
    assert measured == [ROBOT]
    classify(terrain, Robot(foot_clearance=1))
    assert measured == [ROBOT, Robot(foot_clearance=1)]


def test_surveys_are_freed_with_their_terrain():
    terrain = terrain_of(box(60, 25, 70, 45))
    measured = weakref.ref(survey(terrain, ROBOT))
    classify(terrain, ROBOT, 20)
    alive = weakref.ref(terrain)
    del terrain
    gc.collect()
    assert alive() is None and measured() is None


def test_a_terrain_keeps_surveys_for_its_last_eight_robots():
    terrain = terrain_of(box(60, 25, 70, 45))
    robots = [Robot(foot_clearance=k / 8) for k in range(9)]
    first = survey(terrain, robots[0])
    for robot in robots[1:8]:
        survey(terrain, robot)
    assert survey(terrain, robots[0]) is first  # 8 robots: all kept, robots[0] used last
    for robot in robots[1:]:
        survey(terrain, robot)  # the 9th pushes out the least recently used, robots[0]
    assert survey(terrain, robots[0]) is not first


def test_a_pickled_or_copied_terrain_carries_no_survey_of_the_original():
    terrain = terrain_of(box(60, 25, 70, 45))
    size = len(pickle.dumps(terrain))
    measured = survey(terrain, ROBOT)
    assert len(pickle.dumps(terrain)) <= size + 64  # the measurement is not shipped
    for other in (pickle.loads(pickle.dumps(terrain)), copy.copy(terrain)):
        again = survey(other, ROBOT)
        assert again is not measured and again.terrain is other
        assert again.intervals.left.starts.tolist() == [60]


def test_survey_refuses_what_is_not_a_terrain_or_a_robot():
    terrain = terrain_of()
    with pytest.raises(ParameterError, match=r"^The 'robot' parameter of survey must be a Robot"):
        survey(terrain, "default")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"^The 'terrain' parameter of survey must be a "):
        survey("map.geojson", ROBOT)  # type: ignore[arg-type]


def test_geometry_array_is_not_modified_by_classification():
    terrain = terrain_of(box(60, 25, 70, 30), start_feature=start(5, 5, heading=33))
    before = shapely.to_wkb(terrain.geometries).tolist()
    classify(terrain, Robot(foot_clearance=1.0), 100)
    assert shapely.to_wkb(terrain.geometries).tolist() == before
