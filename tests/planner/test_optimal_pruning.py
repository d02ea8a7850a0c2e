"""The exact optimum's pruning and its bound (issue 22 item 4): the pruned search returns what
the full dynamic programme returns (value, actions and tie-breaking), its trunk bound is a true
upper bound, and a search beyond the ``optimal-states`` limit is refused in one line."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from planner.model import WalkingModel
from planner.optimal import _trunk_bound, optimal_values
from terrainkit import load_terrain
from terrainkit.errors import ParameterError, TerrainFileError
from terrainkit.generate import generate_terrain
from tests.core.cli_checks import one_process_error_line, run
from tests.planner.test_model_equivalence import full_optimum

FEW = settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

obstacle = st.tuples(
    st.sampled_from(["left", "right"]),
    st.floats(-20, 160, allow_nan=False).map(lambda x: round(x, 1)),
    st.floats(0.5, 30, allow_nan=False).map(lambda x: round(x, 1)),
).map(lambda t: (t[0], t[1], t[1] + t[2]))


def _model(terrain, robot) -> WalkingModel:
    try:
        return WalkingModel(terrain, robot)
    except TerrainFileError:
        assume(False)  # a start foot on a rock: not a walkable map
        raise


@FEW
@given(obstacles=st.lists(obstacle, max_size=14), m=st.integers(1, 9))
def test_the_pruned_optimum_is_the_full_programme_on_random_terrains(
    make_terrain, robot, obstacles, m
):
    model = _model(make_terrain(obstacles), robot)
    reference = full_optimum(_model(make_terrain(obstacles), robot), m)
    assert optimal_values(model, m) == reference


@FEW
@given(seed=st.integers(0, 2**16), m=st.integers(6, 14))
def test_the_pruned_optimum_is_the_full_programme_on_crowded_generated_terrains(robot, seed, m):
    data = generate_terrain(
        robot, seed=seed, small_left=6, large_left=1, small_right=6, large_right=1
    )
    value = optimal_values(_model(load_terrain(data, name="g"), robot), m)
    assert value == full_optimum(_model(load_terrain(data, name="g"), robot), m)


@pytest.mark.parametrize("m", [5, 10, 15])
def test_the_pruned_optimum_is_the_full_programme_on_the_strip(robot, m):
    terrain = load_terrain("tests/data/strip.geojson")
    expected = full_optimum(WalkingModel(terrain, robot), m)
    assert optimal_values(WalkingModel(terrain, robot), m) == expected


@FEW
@given(obstacles=st.lists(obstacle, max_size=14), m=st.integers(1, 8))
def test_the_trunk_bound_is_never_below_a_walk(make_terrain, robot, obstacles, m):
    model = _model(make_terrain(obstacles), robot)
    gains = _trunk_bound(model, m + 1)
    value = full_optimum(model, m)[0]
    assert gains[m][0] >= value
    # every state of the optimal walk (the start first) can still gain what the walk gains
    # after it
    walk = model.replay(optimal_values(model, m)[1])
    for k, sid in enumerate(walk.states):
        trunk = model.state(sid)[0]
        assert trunk + gains[m - k][trunk] >= value


def test_the_trunk_bound_is_tighter_than_a_full_stroke_per_action(robot):
    # on the strip, the obstacles keep the bound below 12 mm an action
    model = WalkingModel(load_terrain("tests/data/strip.geojson"), robot)
    gains = _trunk_bound(model, 16)
    assert full_optimum(model, 15)[0] <= gains[15][0] < 15 * max(model.span)


def test_a_search_beyond_its_state_bound_is_refused(robot):
    model = WalkingModel(load_terrain("tests/data/strip.geojson"), robot)
    with pytest.raises(ParameterError, match="optimal-states limit of 50 states") as caught:
        optimal_values(model, 15, max_states=50)
    assert caught.value.parameter == "m"
    # the same model still answers within a bound it fits in
    assert optimal_values(model, 15, max_states=10**6) == full_optimum(model, 15)


def test_plan_refuses_an_optimum_over_the_limit_in_one_line():
    proc = run(
        "plan",
        "tests/data/strip.geojson",
        "-m",
        "15",
        "--evaluator",
        "optimal",
        env={"TERRAINKIT_MAX_OPTIMAL_STATES": "50"},
    )
    line = one_process_error_line(proc)
    assert "optimal-states limit of 50 states" in line
    assert "TERRAINKIT_MAX_OPTIMAL_STATES" in line
