"""The exact optimum: the paper's Table 3 first row, brute force, obstacles."""

from __future__ import annotations

import itertools

import pytest

from planner.actions import TRIPODS
from planner.model import WalkingModel
from planner.optimal import OptimalEvaluator, optimal_values
from terrainkit import load_terrain


def brute_force(model: WalkingModel, m: int) -> int:
    """Largest distance over every sequence of m actions (a walk stops where it gets stuck)."""
    best = 0
    for sequence in itertools.product(range(len(model.actions)), repeat=m):
        sid, walked = model.start, 0.0
        for a in sequence:
            step = model.step(sid, a)
            if step is None:
                if model.available(sid):
                    walked = -1.0  # an illegal sequence; stuck walks keep their distance
                break
            sid, advance = step
            walked += advance
        best = max(best, walked)
    return best


@pytest.mark.parametrize("m", [3, 6, 9, 12, 15])
def test_table3_first_row_on_paper1(paper_terrain_path, robot, m):
    terrain = load_terrain(paper_terrain_path(1))
    result = OptimalEvaluator().evaluate(terrain, robot, m)
    # 0 for the first action (every stance foot at the rear), then a 12 mm stroke per action.
    assert result.distance == 12.0 * (m - 1)
    assert result.distance == {3: 24, 6: 60, 9: 96, 12: 132, 15: 168}[m]


def test_paper1_optimum_is_the_alternating_tripod_gait(paper_terrain_path, robot):
    result = OptimalEvaluator().evaluate(load_terrain(paper_terrain_path(1)), robot, 15)
    assert set(result.actions) == set(TRIPODS)
    assert all(a != b for a, b in itertools.pairwise(result.actions))
    assert result.advances == (0.0,) + (12.0,) * 14


def test_without_tripods_the_optimum_no_longer_matches_table3(flat, robot):
    # The paper's "15 states" cannot be the 15 sets of at most two legs: without the tripods
    # moving all six feet forward takes at least three swings per stroke, and the optimum for
    # m = 3, 6, 9, 12, 15 falls to 12, 24, 48, 60, 84 mm: not Table 3's 24, 60, 96, 132, 168.
    model = WalkingModel(flat, robot)
    at_most_two = [a for a in model.actions if len(a) <= 2]
    small = WalkingModel(flat, robot, actions=at_most_two)
    got = [optimal_values(small, m)[0] for m in (3, 6, 9, 12, 15)]
    assert got == [12, 24, 48, 60, 84]


def test_dropping_one_single_or_pair_keeps_table3(flat, robot):
    full = WalkingModel(flat, robot).actions
    for dropped in (("R1",), ("L2", "R3")):
        model = WalkingModel(flat, robot, actions=[a for a in full if a != dropped])
        assert [optimal_values(model, m)[0] for m in (3, 6, 9)] == [24, 60, 96]


@pytest.mark.parametrize(
    "obstacles",
    [
        [],
        [("left", 44, 58)],
        [("left", 40, 50), ("right", 52, 66)],
        [("right", 47, 70), ("left", 10, 15)],
        [("left", 36, 61)],
    ],
)
@pytest.mark.parametrize("m", [1, 2, 3])
def test_optimal_equals_brute_force(make_terrain, robot, obstacles, m):
    model = WalkingModel(make_terrain(obstacles), robot)
    assert optimal_values(model, m)[0] == brute_force(model, m)


def test_optimal_equals_brute_force_m4(make_terrain, robot):
    model = WalkingModel(make_terrain([("left", 44, 58), ("right", 50, 55)]), robot)
    assert optimal_values(model, 4)[0] == brute_force(model, 4)


def test_returned_sequence_walks_the_optimum(make_terrain, robot):
    model = WalkingModel(make_terrain([("left", 60, 75), ("right", 90, 99)]), robot)
    value, actions, advances = optimal_values(model, 10)
    steps = model.walk(actions)
    assert sum(s.advance for s in steps) == value == sum(advances)


def test_impassable_obstacle_caps_the_optimum(make_terrain, robot):
    # A 25 mm rock at [36, 61] on the left: L1 never gets past 35, and a stance L1 must stay
    # inside [T + 34, T + 46], so the trunk never gets beyond T = 35 - 34 = 1 mm.
    result = OptimalEvaluator().evaluate(make_terrain([("left", 36, 61)]), robot, 8)
    assert result.distance == 1.0


def test_optimum_never_drops_with_m(paper_terrain_path, robot):
    model = WalkingModel(load_terrain(paper_terrain_path(2)), robot)
    values = [optimal_values(model, m)[0] for m in range(1, 16)]
    assert values == sorted(values)


def test_the_lower_bound_is_a_legal_walk_no_longer_than_the_optimum(paper_terrain_path, robot):
    from planner.baselines import tripod_gait
    from planner.optimal import _lower_bound

    for n in (1, 2, 3):
        model = WalkingModel(load_terrain(paper_terrain_path(n)), robot)
        for m in (1, 5, 9, 15):
            bound = _lower_bound(model, m)
            tripod = sum(model.rollout(tripod_gait(model), m).ticks)
            assert tripod <= bound <= optimal_values(model, m)[0]
