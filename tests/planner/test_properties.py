"""Invariants over random terrains (hypothesis)."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from planner import get_evaluator
from planner.checker import check_walk
from planner.model import WalkingModel
from planner.optimal import optimal_values
from terrainkit.errors import TerrainFileError
from terrainkit.robot import LEGS, leg_named

obstacle = st.tuples(
    st.sampled_from(["left", "right"]),
    st.floats(-60, 170, allow_nan=False).map(lambda x: round(x, 2)),
    st.floats(0.5, 30, allow_nan=False).map(lambda x: round(x, 2)),
).map(lambda t: (t[0], t[1], t[1] + t[2]))

terrains = st.lists(obstacle, max_size=8)
PROPERTY = settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _model(make_terrain, robot, obstacles):
    try:
        return WalkingModel(make_terrain(obstacles), robot)
    except TerrainFileError:
        assume(False)  # a start foot on a rock: not a walkable map
        raise


def _evaluations(model, m, seed):
    terrain, robot = model.terrain, model.robot
    results = [
        get_evaluator(name, **params).evaluate(terrain, robot, m, seed=seed, model=model)
        for name, params in [
            ("optimal", {}),
            ("tripod", {}),
            ("random", {}),
            ("qlearning", {"cycles": 40}),
        ]
    ]
    replay = get_evaluator("replay", actions=results[1].actions or [("R1",)])
    if results[1].actions:
        results.append(replay.evaluate(terrain, robot, len(results[1].actions), model=model))
    return results


@PROPERTY
@given(obstacles=terrains, m=st.integers(1, 8), seed=st.integers(0, 2**16))
def test_no_evaluator_beats_optimal_and_every_walk_is_legal(
    make_terrain, robot, obstacles, m, seed
):
    model = _model(make_terrain, robot, obstacles)
    results = _evaluations(model, m, seed)
    best = results[0].distance
    for result in results:
        check_walk(model, result, result.m)
        assert result.distance <= best


@PROPERTY
@given(obstacles=terrains, m=st.integers(1, 8), seed=st.integers(0, 2**16))
def test_no_foot_on_a_rock_and_no_long_rock_crossed(make_terrain, robot, obstacles, m, seed):
    model = _model(make_terrain, robot, obstacles)
    for result in _evaluations(model, m, seed):
        for step in model.walk(result.actions):
            for leg, take_off, landing in step.swings:
                side = leg_named(leg).side
                intervals = model.intervals.side(side)
                assert not model.intervals.foot_conflicts(side, landing)
                between = (intervals.starts > take_off) & (intervals.ends < landing)
                assert np.all(intervals.lengths[between] <= robot.max_crossing)
            for i, leg in enumerate(LEGS):
                assert not model.intervals.foot_conflicts(leg.side, step.feet_after[i])


@PROPERTY
@given(obstacles=terrains, m=st.integers(1, 8), seed=st.integers(0, 2**16))
def test_replaying_an_evaluators_actions_gives_its_distance(
    make_terrain, robot, obstacles, m, seed
):
    model = _model(make_terrain, robot, obstacles)
    for result in _evaluations(model, m, seed):
        if not result.actions:
            continue
        again = get_evaluator("replay", actions=result.actions).evaluate(
            model.terrain, robot, len(result.actions)
        )
        assert again.distance == result.distance
        assert again.advances == result.advances


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(obstacles=terrains)
def test_optimum_never_drops_as_m_grows(make_terrain, robot, obstacles):
    model = _model(make_terrain, robot, obstacles)
    values = [optimal_values(model, m)[0] for m in range(1, 9)]
    assert values == sorted(values)
    assert values[-1] <= 12 * 7  # a 12 mm stroke per action at most, none for the first


def _unpruned_optimum(model, m):
    """Plain memoised recursion over every reachable state, no bound."""
    memo = {}

    def best(sid, left):
        if left == 0:
            return 0
        key = (sid, left)
        if key not in memo:
            _, nexts, advances = model.transitions(sid)
            memo[key] = max(
                (adv + best(nxt, left - 1) for nxt, adv in zip(nexts, advances, strict=True)),
                default=0,
            )
        return memo[key]

    return best(model.start, m)


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(obstacles=terrains, m=st.integers(1, 10))
def test_branch_and_bound_loses_nothing(make_terrain, robot, obstacles, m):
    model = _model(make_terrain, robot, obstacles)
    value, actions, advances = optimal_values(model, m)
    assert value == _unpruned_optimum(model, m)
    assert sum(advances) == value
    assert sum(s.advance for s in model.walk(actions)) == value * model.resolution
