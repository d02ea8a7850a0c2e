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


@pytest.mark.parametrize(
    ("gap", "near", "violation"),
    [
        (11.5, 1, True),  # within d_kSmax: one leg pair has both in its workspaces at once
        (12.5, 1, False),  # no violation, but less than one workspace length more than one
        (23.5, 1, False),
        (24.5, 0, False),  # 2 d_kSmax and more apart: far
    ],
)
def test_near_violation_is_one_workspace_length_short_of_a_violation(
    gap: float, near: int, violation: bool
) -> None:
    start = 54.0 + gap  # the right one ends at 54 mm
    terrain = terrain_of(shapely.box(40, -30, 54, -25), shapely.box(start, 25, start + 14, 30))
    result = classify(terrain, ROBOT, 100)
    assert result.counts["large_left"] == result.counts["large_right"] == 1
    assert bool(result.violations) is violation
    assert complexity(result)["near_violations"] == near


def test_near_violations_count_pairs_and_only_large_obstacles() -> None:
    terrain = terrain_of(
        shapely.box(40, 25, 54, 30),  # left large, 40-54
        shapely.box(80, 25, 94, 30),  # left large, 80-94
        shapely.box(58, -30, 63, -25),  # right small, 4 mm past the first: never counts
        shapely.box(70, -30, 84, -25),  # right large, 70-84: gaps 16 and overlap with the 2nd
        shapely.box(120, -30, 134, -25),  # right large, 120-134: gaps 66 and 26 -> far
    )
    result = classify(terrain, ROBOT, 100)
    assert result.counts["large_left"] == result.counts["large_right"] == 2
    assert result.counts["small_right"] == 1
    assert complexity(result)["near_violations"] == 2


def test_generated_terrains_hold_near_violations_but_no_violation() -> None:
    # Large obstacles on both sides, as the complexity study's "near" set asks: the generator
    # keeps opposite large obstacles more than d_kSmax apart (no violation), not 2 d_kSmax.
    from terrainkit.generate import generate_terrains
    from terrainkit.io import load_terrain

    near = []
    for data in generate_terrains(
        4, ROBOT, counts={"large_left": (3, 4), "large_right": (3, 4)}, seed=1206
    ):
        result = classify(load_terrain(data, name="generated.geojson"), ROBOT, 140)
        assert not result.violations
        near.append(complexity(result)["near_violations"])
    assert sum(near) > 0


def test_an_impassable_obstacle_counts_in_obstacles_and_lengths_only() -> None:
    terrain = terrain_of(
        shapely.box(30, -30, 38, -25),  # right, 8 mm: small
        shapely.box(50, 25, 55, 30),  # left, 5 mm: small
        shapely.box(100, 25, 126, 30),  # left, 26 mm > max_crossing 24: impassable
    )
    result = classify(terrain, ROBOT, 100)
    assert result.counts["impassable_left"] == 1
    section = 46 + 100 + 46
    assert complexity(result) == pytest.approx(
        {
            "small_left": 1,
            "large_left": 0,
            "small_right": 1,
            "large_right": 0,
            "small": 2,
            "large": 0,
            "obstacles": 3,
            "large_share": 0,  # of small and large only
            "length_per_mm": (8 + 5 + 26) / (2 * section),
            "imbalance": (2 - 1) / 3,
            "near_violations": 0,  # no large obstacle on the right
            "step_shortfall": 8**2 / 24 + 5**2 / 24 + (12**2 / 24 + 14),
        }
    )


def test_flat_ground_is_all_zero() -> None:
    got = complexity(classify(terrain_of(), ROBOT, 100))
    assert set(got.values()) == {0.0}


def test_only_the_section_counts() -> None:
    terrain = terrain_of(shapely.box(30, 25, 35, 30), shapely.box(200, 25, 205, 30))
    assert complexity(classify(terrain, ROBOT, 100))["obstacles"] == 1
    assert complexity(classify(terrain, ROBOT, 160))["obstacles"] == 2
