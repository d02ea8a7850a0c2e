"""Q-learning: eqs. (1)-(3) and one update by hand, determinism, parameters, paper-1."""

from __future__ import annotations

import math
import warnings

import pytest

from planner.model import WalkingModel
from planner.optimal import optimal_values
from planner.qlearning import QLearningEvaluator, _greedy
from planner.schedules import boltzmann, learning_rate, temperature
from terrainkit.errors import ParameterError


def test_learning_rate_eq1():
    # alpha = alpha0 n0 / (n0 + n): 1 * 1 / (1 + 0) = 1, then 1/2, 1/3; 0.5 * 2 / (2 + 2) = 0.25
    assert [learning_rate(1.0, 1.0, n) for n in range(3)] == [1.0, 0.5, 1 / 3]
    assert learning_rate(0.5, 2.0, 2) == 0.25


def test_temperature_eq3():
    # E_{n+1} = E_min + beta (E_n - E_min): 0.9, 0.81, 0.729 with E_min = 0; with E_min = 0.1:
    # 0.9, 0.1 + 0.9 * 0.8 = 0.82, 0.1 + 0.9 * 0.72 = 0.748.
    assert [temperature(0.9, 0.0, 0.9, n) for n in range(3)] == pytest.approx([0.9, 0.81, 0.729])
    assert [temperature(0.9, 0.1, 0.9, n) for n in range(3)] == pytest.approx([0.9, 0.82, 0.748])


def test_boltzmann_eq2_by_hand():
    # Two actions, Q = 0 and 0.012 (a 12 mm advance in metres), E = 0.9:
    # P = 1 / (1 + e^{0.012/0.9}) = 1 / (1 + 1.0134227) = 0.496667 for the first.
    p = boltzmann([0.0, 0.012], 0.9)
    assert p[0] == pytest.approx(1 / (1 + math.exp(0.012 / 0.9)))
    assert p[0] == pytest.approx(0.496667, abs=1e-6)
    assert sum(p) == pytest.approx(1.0)


def test_boltzmann_high_temperature_is_uniform():
    assert boltzmann([0.0, 5.0, 10.0], 1e12) == pytest.approx([1 / 3] * 3)


@pytest.mark.parametrize("e", [0.0, 1e-300, 5e-324, 1e-12])
def test_boltzmann_low_temperature_is_greedy_without_overflow(e):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p = boltzmann([168.0, 167.9, 168.0, -1e300], e)
    assert p == [0.5, 0.0, 0.5, 0.0]
    assert not any(math.isnan(x) for x in p)


def test_boltzmann_huge_values_do_not_overflow():
    # exp(1000 / 0.9) overflows a float; subtracting the maximum first keeps it finite.
    p = boltzmann([1000.0, 999.0], 0.9)
    assert p[0] == pytest.approx(1 / (1 + math.exp(-1 / 0.9)))


def _trace(terrain, robot, m, cycles, seed, **params):
    model = WalkingModel(terrain, robot)
    learner = QLearningEvaluator(cycles=cycles, **params)
    trace = []
    q_table, curve, updates = learner._learn(model, m, model.distance(), seed, None, trace)
    assert updates == len(trace)
    return model, q_table, curve, trace


def test_first_updates_by_hand(flat, robot):
    model, q_table, curve, trace = _trace(flat, robot, m=2, cycles=1, seed=3)
    (s0, _a0, s1, c0, best0, alpha0, q0, q0_new), (s1b, a1, _s2, c1, best1, alpha1, q1, q1_new) = (
        trace
    )
    # Step 1 from the start: every stance foot is at the rear, so c = 0; the Q-table is empty,
    # alpha = 1, and Q <- 0 + 1 * (0 + 0.9 * 0 - 0) = 0.
    assert (s0, c0, best0, alpha0, q0, q0_new) == (model.start, 0.0, 0.0, 1.0, 0.0, 0.0)
    # Step 2: c = the advance in metres; Q <- 0 + 1 * (c + 0.9 * 0 - 0) = c.
    assert s1b == s1
    assert c1 == model.step(s1, a1)[1] / 1000
    assert (best1, alpha1, q1, q1_new) == (0.0, 1.0, 0.0, c1)
    assert q_table[model.observation(s1)][a1] == c1
    assert curve == [c1 * 1000]


def test_every_update_follows_table1(flat, robot):
    gamma, alpha0, n0 = 0.8, 0.7, 2.0
    model, _, _, trace = _trace(
        flat, robot, m=6, cycles=30, seed=1, gamma=gamma, alpha0=alpha0, n0=n0
    )
    calls: dict[tuple[int, int], int] = {}
    for sid, a, _, c, best, alpha, before, after in trace:
        key = (model.observation(sid), a)
        n = calls.get(key, 0)
        calls[key] = n + 1
        # eq. (1), n = earlier updates of this (p, r, t); Table 1 step 5.
        assert alpha == alpha0 * n0 / (n0 + n)
        assert after == pytest.approx(before + alpha * (c + gamma * best - before))
    assert max(calls.values()) > 1


def test_update_uses_max_over_next_state(flat, robot):
    model, _q_table, _, trace = _trace(flat, robot, m=3, cycles=40, seed=0)
    # Replaying the trace against a table rebuilt from it gives the same max Q' at every step.
    table: dict[int, dict[int, float]] = {}
    for sid, a, nxt, _, best, _, before, after in trace:
        row = table.setdefault(model.observation(sid), {})
        assert row.get(a, 0.0) == before
        available = model.transitions(nxt)[0]
        next_row = table.get(model.observation(nxt), {})
        assert best == max(next_row.get(b, 0.0) for b in available)
        row[a] = after


def test_same_seed_same_result_bit_for_bit(make_terrain, robot):
    terrain = make_terrain([("left", 60, 66), ("right", 80, 95)])
    one = QLearningEvaluator(cycles=300).evaluate(terrain, robot, 9, seed=42)
    two = QLearningEvaluator(cycles=300).evaluate(terrain, robot, 9, seed=42)
    assert one == two
    assert one.learning_curve == two.learning_curve


def test_seeds_differ(flat, robot):
    curves = {
        QLearningEvaluator(cycles=50).evaluate(flat, robot, 6, seed=s).learning_curve
        for s in range(4)
    }
    assert len(curves) > 1


def test_learning_cycle_stops_at_l_required_but_the_final_walk_does_not(flat, robot):
    result = QLearningEvaluator(cycles=400, l_required=30.0).evaluate(flat, robot, 9, seed=0)
    # A learning walk stops as soon as it has walked 30 mm or more: at most 36 on flat ground
    # (12 mm strokes).
    assert max(result.learning_curve) <= 36.0
    assert max(result.learning_curve) >= 30.0
    assert len(result.actions) == 9
    assert result.distance > 36.0


def test_cycles_to_max_points_at_first_maximum(flat, robot):
    result = QLearningEvaluator(cycles=200).evaluate(flat, robot, 6, seed=5)
    curve = result.learning_curve
    assert len(curve) == result.cycles == 200
    assert curve[result.cycles_to_max - 1] == max(curve)
    assert max(curve) not in curve[: result.cycles_to_max - 1]


def test_greedy_temperature_zero_runs(flat, robot):
    result = QLearningEvaluator(cycles=50, e0=0.0).evaluate(flat, robot, 6, seed=0)
    assert all(math.isfinite(d) for d in result.learning_curve)


def test_repetitions_update_more(flat, robot):
    model = WalkingModel(flat, robot)
    trace1, trace3 = [], []
    QLearningEvaluator(cycles=5)._learn(model, 4, 140.0, 0, None, trace1)
    QLearningEvaluator(cycles=5, repetitions=3)._learn(model, 4, 140.0, 0, None, trace3)
    assert len(trace3) == 3 * len(trace1) == 3 * 5 * 4


def test_parameter_alternatives_change_the_learning(flat, robot):
    base = QLearningEvaluator(cycles=100).evaluate(flat, robot, 6, seed=0).learning_curve
    for change in ({"reward_unit": "mm"}, {"temperature_schedule": "cycle"}):
        other = QLearningEvaluator(cycles=100, **change).evaluate(flat, robot, 6, seed=0)
        assert other.learning_curve != base


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"gamma": 1.5}, "The 'gamma' parameter of qlearning must be a float in [0, 1); got 1.5"),
        ({"gamma": 1.0}, "The 'gamma' parameter of qlearning must be a float in [0, 1);"),
        ({"cycles": 0}, "The 'cycles' parameter of qlearning must be an int in [1, inf);"),
        ({"cycles": 2.5}, "The 'cycles' parameter of qlearning must be an int"),
        ({"alpha0": 0.0}, "The 'alpha0' parameter of qlearning must be a float in (0, 1];"),
        ({"n0": -1.0}, "The 'n0' parameter of qlearning must be a float in (0, inf);"),
        ({"beta": 1.1}, "The 'beta' parameter of qlearning must be a float in [0, 1];"),
        ({"e0": float("nan")}, "The 'e0' parameter of qlearning must be a float in [0, inf);"),
        ({"e_min": 1.0}, "The 'e_min' parameter of qlearning must be a float in [0, e0]"),
        ({"repetitions": 0}, "The 'repetitions' parameter of qlearning must be an int"),
        ({"reward_unit": "cm"}, "The 'reward_unit' parameter of qlearning must be a str among"),
        ({"temperature_schedule": "x"}, "The 'temperature_schedule' parameter of qlearning"),
        ({"l_required": -5.0}, "The 'l_required' parameter of qlearning must be None or a"),
        ({"gamma": True}, "The 'gamma' parameter of qlearning must be a float"),
    ],
)
def test_bad_parameters_are_named(flat, robot, params, message):
    evaluator = QLearningEvaluator(**params)  # stores only
    with pytest.raises(ParameterError) as info:
        evaluator.evaluate(flat, robot, 3, seed=0)
    assert message in str(info.value)


@pytest.mark.parametrize(("m", "seed"), [(0, 0), (3, -1), (3, 1.5)])
def test_bad_m_or_seed(flat, robot, m, seed):
    with pytest.raises(ParameterError, match="parameter of qlearning"):
        QLearningEvaluator(cycles=1).evaluate(flat, robot, m, seed=seed)


@pytest.mark.parametrize("m", [3, 9, 15])
def test_paper1_reaches_the_optimum_in_most_seeds(paper_terrain_path, robot, m):
    from terrainkit import load_terrain

    terrain = load_terrain(paper_terrain_path(1))
    model = WalkingModel(terrain, robot)
    best = optimal_values(model, m)[0] * model.resolution
    reached = [
        QLearningEvaluator().evaluate(terrain, robot, m, seed=s, model=model).distance == best
        for s in range(10)
    ]
    assert sum(reached) >= 6


def test_result_does_not_depend_on_what_the_model_has_cached(make_terrain, robot):
    # State ids are interned in discovery order; a model warmed by other runs numbers its states
    # differently, and the result must not change.
    terrain = make_terrain([("left", 60, 66), ("right", 80, 95), ("left", 120, 135)])
    fresh = WalkingModel(terrain, robot)
    warm = WalkingModel(terrain, robot)
    for seed in (7, 8):
        QLearningEvaluator(cycles=200).evaluate(terrain, robot, 12, seed=seed, model=warm)
    one = QLearningEvaluator(cycles=300).evaluate(terrain, robot, 9, seed=1, model=fresh)
    two = QLearningEvaluator(cycles=300).evaluate(terrain, robot, 9, seed=1, model=warm)
    assert fresh.state(fresh.start) == warm.state(warm.start)
    assert one == two


def test_progress_is_reported(flat, robot):
    calls = []
    QLearningEvaluator(cycles=250).evaluate(
        flat, robot, 3, seed=0, progress=lambda done, total: calls.append((done, total))
    )
    assert calls[-1] == (250, 250)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    assert len(calls) > 10


def test_terrain_without_a_distance_cuts_no_learning_cycle(make_terrain, robot):
    # No start distance and no obstacle: default_distance is 0, which must not end every
    # learning cycle before its first action.
    terrain = make_terrain([], distance=None)
    learner = QLearningEvaluator(cycles=100)
    assert learner.required_distance(WalkingModel(terrain, robot)) == math.inf
    result = learner.evaluate(terrain, robot, 4, seed=0)
    assert max(result.learning_curve) > 0
    with_obstacle = make_terrain([("left", 100, 110)], distance=None)
    # ... else up to the farthest obstacle: 110 - 46 = 64 mm.
    assert learner.required_distance(WalkingModel(with_obstacle, robot)) == 64.0


# ---------------------------------------------------------------- the compiled kernel

_VARIANTS = [
    {},
    {"reward_unit": "mm"},
    {"temperature_schedule": "cycle"},
    {"reward_unit": "mm", "temperature_schedule": "cycle", "beta": 0.99},
    {"repetitions": 3, "gamma": 0.5, "alpha0": 0.7, "n0": 2.0},
    {"e0": 0.0},
    {"e0": 0.5, "e_min": 0.01, "beta": 1.0},
    {"l_required": 45.0, "beta": 0.0},
]


def _both(model, m, seed, params, cycles=300, progress=None):
    learner = QLearningEvaluator(cycles=cycles, **params)
    required = learner.required_distance(model)
    reference = learner._learn(model, m, required, seed, progress, compiled=False)
    compiled = learner._learn(model, m, required, seed, progress, compiled=True)
    return reference, compiled


def _same_learning(reference, compiled):
    (q_ref, curve_ref, updates_ref), (q_fast, curve_fast, updates_fast) = reference, compiled
    assert curve_fast == curve_ref  # every cycle's distance, bit for bit
    assert updates_fast == updates_ref
    # The compiled table holds the updated rows; the reference also rows only read (all 0).
    assert set(q_fast) <= set(q_ref)
    for observation, row in q_ref.items():
        assert q_fast.get(observation, [0.0] * len(row)) == row


@pytest.mark.parametrize("params", _VARIANTS, ids=lambda p: ",".join(map(str, p.items())) or "0")
def test_compiled_kernel_learns_exactly_what_the_reference_learns(make_terrain, robot, params):
    pytest.importorskip("numba")
    terrain = make_terrain([("left", 60, 66), ("right", 80, 95), ("left", 120, 135)])
    for seed in (0, 11):
        model = WalkingModel(terrain, robot)
        _same_learning(*_both(model, 12, seed, params))


@pytest.mark.parametrize(("n", "m"), [(2, 15), (3, 9), (3, 15)])
def test_compiled_kernel_matches_the_reference_on_the_paper_terrains(
    paper_terrain_path, robot, n, m
):
    # The paper's 2,500 cycles, where the temperature falls low enough for eq. (2) to underflow
    # and the Q-values to tie: the places where two implementations would part first.
    pytest.importorskip("numba")
    from terrainkit import load_terrain

    model = WalkingModel(load_terrain(paper_terrain_path(n)), robot)
    reference, compiled = _both(model, m, 4, {}, cycles=2500)
    _same_learning(reference, compiled)
    # The greedy walk reads a missing row as zeros, as the reference's rows never updated.
    assert _greedy(model, compiled[0], m) == _greedy(model, reference[0], m)


def test_evaluations_are_the_same_with_and_without_the_kernel(monkeypatch, make_terrain, robot):
    pytest.importorskip("numba")
    from planner import _qkernel

    monkeypatch.setattr(_qkernel, "_KERNEL_AFTER", 0)  # no run is too small for the kernel
    terrain = make_terrain([("left", 60, 66), ("right", 80, 95), ("left", 120, 135)])
    default = QLearningEvaluator(cycles=400).evaluate(terrain, robot, 12, seed=3)
    assert _qkernel.loaded()
    monkeypatch.setenv("TERRAINKIT_QLEARNING_KERNEL", "python")
    reference = QLearningEvaluator(cycles=400).evaluate(terrain, robot, 12, seed=3)
    assert default == reference  # distance, actions, advances, cycles_to_max, learning curve


def test_compiled_kernel_resumes_across_progress_calls_and_new_states(make_terrain, robot):
    # A fresh model makes the kernel stop at every new state; progress stops it every 1%.
    pytest.importorskip("numba")
    terrain = make_terrain([("left", 60, 66), ("right", 80, 95)])
    calls: dict[bool, list[tuple[int, int]]] = {False: [], True: []}
    results = {}
    for compiled in (False, True):
        model = WalkingModel(terrain, robot)
        learner = QLearningEvaluator(cycles=250)
        results[compiled] = learner._learn(
            model,
            9,
            140.0,
            5,
            lambda done, total, c=compiled: calls[c].append((done, total)),
            compiled=compiled,
        )
    _same_learning(results[False], results[True])
    assert calls[True] == calls[False]
    assert calls[True][-1] == (250, 250)


def test_compiled_kernel_grows_its_tables_of_temperatures_and_rates(
    monkeypatch, make_terrain, robot
):
    # Tables of eq. (3)'s temperature and eq. (1)'s rate (by the public functions) start with
    # 2 entries here, so the kernel must ask for longer ones many times over.
    pytest.importorskip("numba")
    from planner import _qkernel

    monkeypatch.setattr(_qkernel, "_TABLE_MIN", 2)
    monkeypatch.setattr(_qkernel, "_value_tables", {})
    terrain = make_terrain([("left", 60, 66), ("right", 80, 95)])
    _same_learning(*_both(WalkingModel(terrain, robot), 9, 2, {"repetitions": 2}))
    assert len(_qkernel._value_tables[("temperature", 0.9, 0.0, 0.9)]) >= 600  # 300 cycles x 2


def test_the_kernel_is_loaded_once_enough_learning_has_been_asked_for(monkeypatch):
    from planner import _qkernel

    monkeypatch.setattr(_qkernel, "loaded", lambda: False)
    monkeypatch.setattr(_qkernel, "_reference_steps", 0)
    monkeypatch.setattr(_qkernel, "_KERNEL_AFTER", 50_000)
    # Two runs of 10,000 steps stay below 50,000; a third of 37,500 (2,500 cycles x 15) passes.
    assert [_qkernel.worth_loading(s) for s in (10_000, 10_000, 37_500)] == [False, False, True]
    monkeypatch.setattr(_qkernel, "loaded", lambda: True)
    assert _qkernel.worth_loading(1)


def test_the_kernel_keeps_no_model_alive(make_terrain, robot):
    import gc
    import weakref

    pytest.importorskip("numba")
    from planner import _qkernel

    model = WalkingModel(make_terrain([("left", 60, 66)]), robot)
    QLearningEvaluator(cycles=20)._learn(model, 6, 140.0, 0, None, compiled=True)
    assert model in _qkernel._state_tables
    gone = weakref.ref(model)
    del model
    gc.collect()
    assert gone() is None


def test_environment_variable_selects_the_reference(monkeypatch, flat, robot):
    from planner import _qkernel

    monkeypatch.setenv("TERRAINKIT_QLEARNING_KERNEL", "python")
    assert _qkernel.compiled_kernel() is None
    with pytest.raises(RuntimeError, match="cannot run here"):
        QLearningEvaluator(cycles=1)._learn(
            WalkingModel(flat, robot), 3, 140.0, 0, None, compiled=True
        )
    result = QLearningEvaluator(cycles=20).evaluate(flat, robot, 3, seed=0)
    assert result.distance > 0


def test_a_numba_that_cannot_compile_the_kernel_falls_back_to_the_reference(
    monkeypatch, flat, robot
):
    pytest.importorskip("numba")
    from planner import _qkernel

    def broken(kernel):
        raise TypeError("no such type")

    monkeypatch.setattr(_qkernel, "_compiled", None)
    monkeypatch.setattr(_qkernel, "_failed", False)
    monkeypatch.setattr(_qkernel, "_load", broken)
    monkeypatch.setattr(_qkernel, "_KERNEL_AFTER", 0)
    with pytest.warns(RuntimeWarning, match="no such type"):
        assert _qkernel.compiled_kernel() is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # once is enough
        assert _qkernel.compiled_kernel() is None
    result = QLearningEvaluator(cycles=20).evaluate(flat, robot, 3, seed=0)  # the reference
    assert len(result.learning_curve) == 20


def test_importing_the_planner_does_not_import_numba():
    # numba takes about a second to import: only a process that learns enough pays for it.
    import subprocess
    import sys

    code = "import sys, planner, planner.qlearning; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_a_broken_numba_warns_once_per_kernel_and_leaves_pure_python(monkeypatch) -> None:
    numba = pytest.importorskip("numba")
    from planner import _model_kernel, _qkernel

    def broken(*args, **kwargs):
        raise RuntimeError("broken install")

    monkeypatch.setattr(numba, "njit", broken)
    for module in (_qkernel, _model_kernel):
        monkeypatch.setattr(module, "_compiled", None)
        monkeypatch.setattr(module, "_failed", False)
    monkeypatch.delenv("TERRAINKIT_QLEARNING_KERNEL", raising=False)
    monkeypatch.delenv("TERRAINKIT_MODEL_KERNEL", raising=False)
    with pytest.warns(RuntimeWarning) as caught:
        assert _qkernel.compiled_kernel() is None
        assert _model_kernel.compiled_expand() is None
        assert _qkernel.compiled_kernel() is None  # decided once: no second warning
        assert _model_kernel.compiled_expand() is None
    messages = [str(w.message) for w in caught]
    assert messages == [
        "numba is installed but unusable (broken install); Q-learning runs the (slower) reference",
        "numba is installed but unusable (broken install); the walking model expands its "
        "states in (slower) pure Python",
    ]
    assert all(w.filename == __file__ for w in caught)  # points at the caller
