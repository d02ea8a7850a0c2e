"""The fast walking model and the pruned optimum against plain transcriptions of their definitions.

:class:`Reference` reads the dynamics as ``planner/model.py``'s docstring states them, with no
shortcut: every advance from the largest the stance feet allow downwards, every landing tick
from the front of the window backwards, free ground tested against every obstacle interval.
The model's transitions (actions, next states, advances) and observations must equal it on
hand-made, random and generated terrains; the optimum must equal an exhaustive search over the
reference's walks (small m) and the full, unpruned dynamic programme (larger m), tie-breaking
included.

Each comparison runs the model's three expansions (the ``kernel`` fixture): pure Python
(:class:`planner._model_kernel.Expander`), the array kernel :func:`~planner._model_kernel.
expand_arrays` run as plain Python, and the same kernel compiled by numba (skipped without it).
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from planner import _model_kernel
from planner._model_kernel import CompiledExpander
from planner.model import WalkingModel
from planner.optimal import optimal_values
from terrainkit import load_terrain
from terrainkit.classify import TOLERANCE
from terrainkit.errors import TerrainFileError
from terrainkit.generate import generate_terrain
from terrainkit.robot import LEG_NAMES, LEGS, Robot


class Reference:
    """The documented dynamics over a model's grid, obstacles and action set, computed plainly."""

    def __init__(self, model: WalkingModel) -> None:
        self.q = model.resolution
        self.rear, self.front, self.crossing = model.rear, model.front, model.crossing
        self.actions = model.actions
        self.obstacles = [
            list(
                zip(
                    model.intervals.side(leg.side).starts.tolist(),
                    model.intervals.side(leg.side).ends.tolist(),
                    strict=True,
                )
            )
            for leg in LEGS
        ]

    def free(self, leg: int, tick: int) -> bool:
        u = tick * self.q  # blocked on an interval or within the tolerance of one
        return not any(
            start - TOLERANCE <= u <= end + TOLERANCE for start, end in self.obstacles[leg]
        )

    def execute(self, state: tuple[int, ...], a: int) -> tuple[tuple[int, ...], int] | None:
        trunk, feet = state[0], state[1:]
        swing = [i for i, name in enumerate(LEG_NAMES) if name in self.actions[a]]
        stance = [i for i in range(6) if i not in swing]
        limit = min(feet[i] - (trunk + self.rear[i]) for i in stance)
        for advance in range(limit, -1, -1):
            new_feet = list(feet)
            for i in swing:
                lowest = max(trunk + advance + self.rear[i], feet[i] + 1)
                highest = min(trunk + advance + self.front[i], feet[i] + self.crossing)
                landing = next((t for t in range(highest, lowest - 1, -1) if self.free(i, t)), None)
                if landing is None:
                    break
                new_feet[i] = landing
            else:
                return (trunk + advance, *new_feet), advance
        return None

    def observe(self, state: tuple[int, ...]) -> tuple[int, ...]:
        trunk, feet = state[0], state[1:]
        p, r = [], []
        for i, foot in enumerate(feet):
            front = trunk + self.front[i]
            r.append(front - foot)
            reach = min(front, foot + self.crossing)
            steps = [t - foot for t in range(foot + 1, reach + 1) if self.free(i, t)]
            p.append(max(steps, default=0))
        return (*p, *r)

    def best_walk(self, start: tuple[int, ...], m: int) -> tuple[int, list[int]]:
        """Exhaustive search over every legal walk of at most ``m`` actions (one stops only
        where no action is available): the longest distance, and the first walk in action
        order that walks it."""
        best: list = [-1, []]

        def search(state: tuple[int, ...], left: int, walked: int, actions: list[int]) -> None:
            outcomes = [(a, self.execute(state, a)) for a in range(len(self.actions))]
            outcomes = [(a, result) for a, result in outcomes if result is not None]
            if left == 0 or not outcomes:
                if walked > best[0]:
                    best[:] = [walked, list(actions)]
                return
            for a, (after, advance) in outcomes:
                search(after, left - 1, walked + advance, [*actions, a])

        search(start, m, 0, [])
        return best[0], best[1]


KERNELS = ["python", "arrays", "compiled"]


def use_kernel(model: WalkingModel, kernel: str) -> WalkingModel:
    """Make ``model`` expand its states with ``kernel`` (one of :data:`KERNELS`) from now on."""
    model._python_expansions = -1  # decided: no switch behind the test's back
    if kernel == "python":
        model._compiled = None
    elif kernel == "arrays":
        model._compiled = CompiledExpander(model._expander, _model_kernel.expand_arrays)
    else:
        compiled = _model_kernel.compiled_expand()
        if compiled is None:
            pytest.skip("numba is not installed (or TERRAINKIT_MODEL_KERNEL=python)")
        model._compiled = CompiledExpander(model._expander, compiled)
    return model


@pytest.fixture(params=KERNELS)
def kernel(request):
    return request.param


def assert_same_dynamics(model: WalkingModel, n_states: int = 150) -> None:
    """Breadth-first over the model's states from the start: every state's transitions and
    observation equal the reference's."""
    reference = Reference(model)
    frontier, seen, checked = [model.start], {model.start}, 0
    observations: dict[tuple[int, ...], int] = {}
    while frontier and checked < n_states:
        sid = frontier.pop(0)
        checked += 1
        state = model.state(sid)
        acts, nexts, ticks = model._moves(sid)
        expected = [(a, reference.execute(state, a)) for a in range(len(model.actions))]
        expected = [(a, result) for a, result in expected if result is not None]
        assert acts == tuple(a for a, _ in expected), state
        assert [model.state(n) for n in nexts] == [after for _, (after, _) in expected], state
        assert ticks == tuple(advance for _, (_, advance) in expected), state
        advances = model.transitions(sid)[2]
        assert advances == tuple(t * model.resolution for t in ticks)
        vector = reference.observe(state)
        assert model.observation_vector(sid) == vector
        assert observations.setdefault(vector, model.observation(sid)) == model.observation(sid)
        for nxt in nexts:
            if nxt not in seen:
                seen.add(nxt)
                frontier.append(nxt)
    assert len(set(observations.values())) == len(observations)


def full_optimum(model: WalkingModel, m: int) -> tuple[int, list[int], list[int]]:
    """The dynamic programme over every state reachable in ``k <= m`` actions, no bound: the
    value, and the walk that takes the first action (in action order) reaching it each time."""
    layers = [[model.start]]
    for _ in range(m):
        layers.append(list(dict.fromkeys(n for sid in layers[-1] for n in model._moves(sid)[1])))
    values: list[dict[int, int]] = [{} for _ in range(m)] + [dict.fromkeys(layers[m], 0)]
    for k in range(m - 1, -1, -1):
        for sid in layers[k]:
            _, nexts, ticks = model._moves(sid)
            values[k][sid] = max(
                (t + values[k + 1][n] for n, t in zip(nexts, ticks, strict=True)), default=0
            )
    sid, actions, advances = model.start, [], []
    for k in range(m):
        acts, nexts, ticks = model._moves(sid)
        if not acts:
            break
        j = next(
            j for j in range(len(acts)) if ticks[j] + values[k + 1][nexts[j]] == values[k][sid]
        )
        actions.append(acts[j])
        advances.append(ticks[j])
        sid = nexts[j]
    return values[0][model.start], actions, advances


# Robots other than the default (each new robot's action set costs a stability computation).
ROBOTS = [
    Robot(max_step=20.0, max_crossing=30.0, centers=(50.0, 0.0, -50.0)),
    Robot(max_step=10.0, max_crossing=12.5, centers=(30.0, 0.0, -30.0)),
]


HAND_MADE = [
    [],
    [("left", 40, 50)],  # stepped over
    [("left", 55, 60)],  # shortens the landing
    [("left", 44, 58)],  # reduces the advance
    [("left", 36, 57)],  # crossed
    [("left", 36, 61)],  # impassable: L1 is blocked
    [("left", 47, 80), ("right", 47, 80)],  # stuck
    [("left", 44, 58), ("right", 50, 55), ("left", 70, 71.5), ("right", 9.3, 12.7)],
    [("right", 20.5, 33.2), ("left", 60, 72), ("left", 74, 86), ("right", 90, 91)],
]


@pytest.mark.parametrize("obstacles", HAND_MADE)
def test_transitions_equal_the_reference_on_hand_made_terrains(
    make_terrain, robot, obstacles, kernel
):
    assert_same_dynamics(use_kernel(WalkingModel(make_terrain(obstacles), robot), kernel))


@pytest.mark.parametrize("obstacles", HAND_MADE[3:])
def test_transitions_equal_the_reference_on_a_half_millimetre_grid(
    make_terrain, robot, obstacles, kernel
):
    model = WalkingModel(make_terrain(obstacles), robot, resolution=0.5)
    assert_same_dynamics(use_kernel(model, kernel), 60)


def test_transitions_equal_the_reference_for_another_robot(make_terrain, kernel):
    wide = ROBOTS[0]
    assert_same_dynamics(use_kernel(WalkingModel(make_terrain(HAND_MADE[-1]), wide), kernel))


def test_transitions_equal_the_reference_for_a_subset_of_actions(make_terrain, robot, kernel):
    full = WalkingModel(make_terrain(HAND_MADE[-2]), robot).actions
    subset = [a for a in full if len(a) != 2]
    model = WalkingModel(make_terrain(HAND_MADE[-2]), robot, actions=subset)
    assert_same_dynamics(use_kernel(model, kernel))


def test_transitions_equal_the_reference_on_the_paper_terrains(paper_terrain_path, robot, kernel):
    for n in (2, 3):
        model = WalkingModel(load_terrain(paper_terrain_path(n)), robot)
        assert_same_dynamics(use_kernel(model, kernel), 100)


obstacle = st.tuples(
    st.sampled_from(["left", "right"]),
    st.floats(-60, 170, allow_nan=False).map(lambda x: round(x, 2)),
    st.floats(0.5, 30, allow_nan=False).map(lambda x: round(x, 2)),
).map(lambda t: (t[0], t[1], t[1] + t[2]))
FEW = settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _model(terrain, robot, resolution=1.0):
    try:
        return WalkingModel(terrain, robot, resolution=resolution)
    except TerrainFileError:
        assume(False)  # a start foot on a rock: not a walkable map
        raise


@FEW
@given(
    obstacles=st.lists(obstacle, max_size=10),
    resolution=st.sampled_from([1.0, 0.5]),
    kernel=st.sampled_from(KERNELS),
)
def test_transitions_equal_the_reference_on_random_terrains(
    make_terrain, robot, obstacles, resolution, kernel
):
    assert_same_dynamics(use_kernel(_model(make_terrain(obstacles), robot, resolution), kernel), 80)


counts = st.fixed_dictionaries(
    {
        "small_left": st.integers(0, 8),
        "large_left": st.integers(0, 2),
        "small_right": st.integers(0, 8),
        "large_right": st.integers(0, 2),
    }
)


@FEW
@given(wanted=counts, seed=st.integers(0, 2**16), kernel=st.sampled_from(KERNELS))
def test_transitions_equal_the_reference_on_generated_terrains(robot, wanted, seed, kernel):
    terrain = load_terrain(generate_terrain(robot, seed=seed, **wanted), name="generated")
    assert_same_dynamics(use_kernel(_model(terrain, robot), kernel), 80)


# The optimum


@pytest.mark.parametrize("obstacles", HAND_MADE)
@pytest.mark.parametrize("m", [1, 2, 3])
def test_optimum_equals_an_exhaustive_search(make_terrain, robot, obstacles, m):
    model = WalkingModel(make_terrain(obstacles), robot)
    value, actions, advances = optimal_values(model, m)
    assert (value, actions) == Reference(model).best_walk(model.state(model.start), m)
    assert sum(advances) == value


@FEW
@given(obstacles=st.lists(obstacle, max_size=8), m=st.integers(1, 3))
def test_optimum_equals_an_exhaustive_search_on_random_terrains(make_terrain, robot, obstacles, m):
    model = _model(make_terrain(obstacles), robot)
    value, actions, _ = optimal_values(model, m)
    assert (value, actions) == Reference(model).best_walk(model.state(model.start), m)


def _generated(robot, seed, **wanted):
    return load_terrain(generate_terrain(robot, seed=seed, **wanted), name=f"generated-{seed}")


@pytest.mark.parametrize("m", [4, 7, 10, 12])
def test_optimum_equals_the_full_dynamic_programme_on_the_paper_terrains(
    paper_terrain_path, robot, m
):
    for n in (1, 2, 3):
        terrain = load_terrain(paper_terrain_path(n))
        got = optimal_values(WalkingModel(terrain, robot), m)
        assert got == full_optimum(use_kernel(WalkingModel(terrain, robot), "python"), m)


@pytest.mark.parametrize(
    "wanted",
    [
        {"small_left": 12, "large_left": 2, "small_right": 12, "large_right": 3},  # crowded
        {"small_left": 6, "large_left": 1, "small_right": 4, "large_right": 2},  # mixed
        {"large_left": 4, "large_right": 3},
        {"small_left": 10, "large_left": 3},  # one side only
    ],
)
def test_optimum_equals_the_full_dynamic_programme_on_generated_terrains(robot, wanted, kernel):
    for seed, m in [(1, 8), (2, 11)]:
        terrain = _generated(robot, seed, **wanted)
        got = optimal_values(use_kernel(WalkingModel(terrain, robot), kernel), m)
        assert got == full_optimum(use_kernel(WalkingModel(terrain, robot), "python"), m)


@FEW
@given(obstacles=st.lists(obstacle, max_size=8), m=st.integers(4, 9))
def test_optimum_equals_the_full_dynamic_programme_on_random_terrains(
    make_terrain, robot, obstacles, m
):
    model = _model(make_terrain(obstacles), robot)
    expected = full_optimum(use_kernel(WalkingModel(model.survey), "python"), m)
    assert optimal_values(model, m) == expected


def test_optimum_of_no_action_is_nothing(flat, robot):
    assert optimal_values(WalkingModel(flat, robot), 0) == (0, [], [])


def test_a_large_model_switches_to_the_compiled_kernel_once_numba_runs(make_terrain, robot):
    if _model_kernel.compiled_expand() is None:
        pytest.skip("numba is not installed (or TERRAINKIT_MODEL_KERNEL=python)")
    model = WalkingModel(make_terrain(HAND_MADE[-1]), robot)
    model._moves(model.start)
    assert model._compiled is None  # small: pure Python
    python = use_kernel(WalkingModel(make_terrain(HAND_MADE[-1]), robot), "python")
    assert optimal_values(model, 12) == optimal_values(python, 12)
    assert model.n_states > _model_kernel.COMPILED_AFTER
    assert model._compiled is not None  # large, and this process has loaded the kernel
    assert [model.state(sid) for sid in range(model.n_states)] == [
        python.state(sid) for sid in range(python.n_states)
    ]
    assert [model.observation(sid) for sid in range(model.n_states)] == [
        python.observation(sid) for sid in range(python.n_states)
    ]


def test_the_environment_keeps_the_model_in_pure_python(make_terrain, robot, monkeypatch):
    monkeypatch.setenv(_model_kernel.ENVIRONMENT, "python")
    model = WalkingModel(make_terrain(HAND_MADE[-1]), robot)
    optimal_values(model, 12)
    assert model.n_states > _model_kernel.COMPILED_AFTER
    assert model._compiled is None


def test_a_side_too_long_for_one_array_stays_in_pure_python(make_terrain, robot, monkeypatch):
    if _model_kernel.compiled_expand() is None:
        pytest.skip("numba is not installed (or TERRAINKIT_MODEL_KERNEL=python)")
    monkeypatch.setattr(_model_kernel, "_DENSE_LIMIT", 50)  # the obstacles reach past 91 mm
    model = WalkingModel(make_terrain(HAND_MADE[-1]), robot)
    python = use_kernel(WalkingModel(make_terrain(HAND_MADE[-1]), robot), "python")
    assert optimal_values(model, 12) == optimal_values(python, 12)
    assert model._compiled is None and model._python_expansions == -1


@settings(
    max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    robot=st.sampled_from(ROBOTS),
    obstacles=st.lists(obstacle, max_size=8),
    kernel=st.sampled_from(KERNELS),
)
def test_transitions_equal_the_reference_for_other_robots(make_terrain, robot, obstacles, kernel):
    assert_same_dynamics(use_kernel(_model(make_terrain(obstacles), robot), kernel), 60)
