"""Complexity measures on hand-computed terrains."""

from __future__ import annotations

import pytest
import shapely

from terrainkit import classify, load_robot
from terrainkit.complexity import MEASURES, complexity
from tests.core.builders import terrain_of

ROBOT = load_robot()  # d_kSmax = 12 mm, lanes 20-50 mm either side, reach -46 ... 46 mm


def test_hand_computed_section() -> None:
    terrain = terrain_of(
        shapely.box(30, 25, 35, 30),  # left, 5 mm: small
        shapely.box(40, -30, 54, -25),  # right, 14 mm: large
        shapely.box(60, 25, 74, 30),  # left, 14 mm: large, 6 mm past the right one's end
    )
    assert ROBOT.reach == (-46.0, 46.0)
    got = complexity(classify(terrain, ROBOT, 100))
    section = 46 + 100 + 46
    assert got == pytest.approx(
        {
            "small_left": 1,
            "large_left": 1,
            "small_right": 0,
            "large_right": 1,
            "small": 1,
            "large": 2,
            "obstacles": 3,
            "large_share": 2 / 3,
            "length_per_mm": (5 + 14 + 14) / (2 * section),
            "imbalance": (2 - 1) / 3,
            "near_violations": 1,
            "step_shortfall": 5**2 / 24 + (6 + 2) + (6 + 2),
        }
    )
    assert list(got) == [m.name for m in MEASURES]


def test_far_apart_large_obstacles_are_no_near_violation() -> None:
    terrain = terrain_of(shapely.box(40, -30, 54, -25), shapely.box(66, 25, 80, 30))
    assert complexity(classify(terrain, ROBOT, 100))["near_violations"] == 0  # gap 12 mm


def test_flat_ground_is_all_zero() -> None:
    got = complexity(classify(terrain_of(), ROBOT, 100))
    assert set(got.values()) == {0.0}


def test_only_the_section_counts() -> None:
    terrain = terrain_of(shapely.box(30, 25, 35, 30), shapely.box(200, 25, 205, 30))
    assert complexity(classify(terrain, ROBOT, 100))["obstacles"] == 1
    assert complexity(classify(terrain, ROBOT, 160))["obstacles"] == 2
