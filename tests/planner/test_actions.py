"""The action set derived from the leg layout, and the --actions syntax."""

from __future__ import annotations

import itertools
import math

import pytest
import shapely

from planner.actions import (
    TRIPODS,
    action_set,
    format_actions,
    neighbours,
    parse_actions,
    stability_margin,
)
from terrainkit.errors import ParameterError
from terrainkit.robot import LEG_NAMES, LEGS, Leg, Robot, leg_named

# Written out by hand: every set of legs with no two of one pair and no two consecutive on one
# side, in the order singles, pairs, tripods (each in the paper's leg order R1 L1 R2 L2 R3 L3).
EXPECTED = [
    ("R1",), ("L1",), ("R2",), ("L2",), ("R3",), ("L3",),
    ("R1", "L2"), ("R1", "R3"), ("R1", "L3"), ("L1", "R2"),
    ("L1", "R3"), ("L1", "L3"), ("R2", "L3"), ("L2", "R3"),
    ("R1", "L2", "R3"), ("L1", "R2", "L3"),
]  # fmt: skip


def test_default_robot_action_set_is_the_16_non_neighbour_sets():
    assert list(action_set(Robot())) == EXPECTED


def test_both_tripods_are_actions():
    assert set(TRIPODS) <= set(action_set(Robot()))


def test_no_action_swings_neighbours():
    for action in action_set(Robot()):
        for a, b in itertools.combinations(action, 2):
            assert not neighbours(a, b)


@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [("R1", "L1", True), ("R2", "L2", True), ("R1", "R2", True), ("L2", "L3", True),
     ("R1", "R3", False), ("R1", "L2", False), ("L1", "R3", False)],
)  # fmt: skip
def test_neighbours(a, b, expected):
    assert neighbours(a, b) is expected
    assert neighbours(b, a) is expected


def test_tripod_margin_by_hand():
    # Stance L1, R2, L3. The tightest hull edge runs from R2 at (-6, -20) (rear, inner edge of
    # its LW) to L1 at (34, 50) (rear, outer edge): distance of the origin to that line is
    # |(-6)(70) - (-20)(40)| / sqrt(40^2 + 70^2) = 380 / sqrt(6500).
    assert stability_margin(Robot(), ("R1", "L2", "R3")) == pytest.approx(380 / math.sqrt(6500))


def test_single_middle_leg_margin_by_hand():
    # Swinging R2 leaves R1 and R3 on the right; the edge R3-R1 along v = -20 is 20 mm away.
    assert stability_margin(Robot(), ("R2",)) == pytest.approx(20.0)


def test_support_polygon_removes_sets_when_the_layout_is_narrow():
    # Workspaces 12 mm long packed 12 mm apart with the lanes far out: a hull of three feet can
    # then leave the centre outside. Every set still obeys the neighbour rule.
    narrow = Robot(centers=(12.0, 0.0, -12.0), inner=1.0, outer=60.0)
    kept = action_set(narrow)
    assert set(kept) < set(EXPECTED)
    for swing in set(EXPECTED) - set(kept):
        assert stability_margin(narrow, swing) <= 0


def test_fewer_than_three_stance_feet_are_never_stable():
    assert stability_margin(Robot(), ("R1", "R3", "L2", "L1")) == -math.inf


def test_min_margin_filters():
    strict = action_set(Robot(), min_margin=10.0)
    assert strict == (("R2",), ("L2",))


def test_parse_and_format_round_trip():
    text = "R1+L2+R3,L1+R2+L3,R2"
    actions = parse_actions(text)
    assert actions == (("R1", "L2", "R3"), ("L1", "R2", "L3"), ("R2",))
    assert format_actions(actions) == text


def test_parse_sorts_legs_and_ignores_case_and_blanks():
    assert parse_actions(" r3 + L2+r1 ") == (("R1", "L2", "R3"),)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty sequence"),
        ("R1+", "action 1 'R1\\+': empty leg name"),
        ("R1,,R2", "action 2 '': empty leg name"),
        ("R1+X9", "unknown leg 'X9'"),
        ("R1+R1", "named twice"),
    ],
)
def test_bad_action_strings(text, match):
    with pytest.raises(ParameterError, match=match):
        parse_actions(text)


def test_unknown_leg_in_margin():
    with pytest.raises(ParameterError, match="unknown leg 'R4'"):
        stability_margin(Robot(), ("R4",))


def test_legs_order_is_the_papers():
    assert LEG_NAMES == ("R1", "L1", "R2", "L2", "R3", "L3")
    assert [(leg.side, leg.pair) for leg in LEGS] == [
        ("right", 1),
        ("left", 1),
        ("right", 2),
        ("left", 2),
        ("right", 3),
        ("left", 3),
    ]


def test_a_leg_is_a_frozen_value_found_by_name():
    assert leg_named("L2") == Leg("L2", "left", 2)
    assert leg_named("L2") is LEGS[3]
    with pytest.raises(AttributeError):
        leg_named("L2").pair = 1  # type: ignore[misc]
    with pytest.raises(ParameterError, match="unknown leg 'R4'") as error:
        leg_named("R4")
    assert error.value.parameter == "leg"


def test_leg_workspace_is_the_pairs_workspace():
    # Default robot: centres 40, 0, -40 and max_step 12, so each LW is centre -/+ 6.
    robot = Robot()
    assert robot.leg_workspace(leg_named("R1")) == robot.leg_workspace(leg_named("L1")) == (34, 46)
    assert robot.leg_workspace(leg_named("L2")) == (-6, 6)
    assert robot.leg_workspace(leg_named("R3")) == (-46, -34)


@pytest.mark.parametrize("text", ["", "R1+", "R4", "R1+R1", "R1+L2+R3,,L1"])
def test_action_string_errors_name_the_actions_parameter(text):
    with pytest.raises(ParameterError) as error:
        parse_actions(text)
    assert error.value.parameter == "actions"


def _margin_posture_by_posture(robot: Robot, swing: tuple[str, ...]) -> float:
    """The worst-case margin as the docs define it, one support polygon at a time."""
    stance = [leg for leg in LEGS if leg.name not in swing]
    if len(stance) < 3:
        return -math.inf
    boxes = []
    for leg in stance:
        rear, front = robot.leg_workspace(leg)
        sign = 1.0 if leg.side == "left" else -1.0
        boxes.append([(u, sign * v) for u in (rear, front) for v in (robot.inner, robot.outer)])
    centre = shapely.Point(0.0, 0.0)
    worst = math.inf
    for corners in itertools.product(*boxes):
        hull = shapely.MultiPoint(corners).convex_hull
        if hull.geom_type != "Polygon":
            return -math.inf
        distance = hull.exterior.distance(centre)
        worst = min(worst, distance if hull.contains(centre) else -distance)
    return worst


@pytest.mark.parametrize(
    "robot",
    [
        Robot(),
        Robot(max_crossing=20),
        Robot(inner=10, outer=14),
        Robot(max_step=20, max_crossing=30),
    ],
    ids=["default", "crossing-20", "narrow", "long-step"],
)
def test_margin_over_all_postures_at_once_equals_one_posture_at_a_time(robot):
    for size in range(1, len(LEG_NAMES) + 1):
        for swing in itertools.combinations(LEG_NAMES, size):
            assert stability_margin(robot, swing) == _margin_posture_by_posture(robot, swing)
