"""Every Q-learner parameter under a limit (issue 22 item 4): cycles, repetitions and the work
they multiply to are refused before learning starts, in one line, and the output says what ran."""

from __future__ import annotations

import time

import pytest

from planner import get_evaluator
from planner.model import WalkingModel
from terrainkit import load_robot, load_terrain
from terrainkit.errors import ParameterError
from terrainkit.limits import limit
from tests.core.cli_checks import one_process_error_line, run

PAPER_3 = "data/terrains/paper-3.geojson"


@pytest.fixture(scope="module")
def model() -> WalkingModel:
    return WalkingModel(load_terrain(PAPER_3), load_robot())


def _evaluate(model: WalkingModel, m: int, **params):
    learner = get_evaluator("qlearning", **params)
    return learner.evaluate(model.terrain, model.robot, m, seed=1, model=model)


@pytest.mark.parametrize(
    ("params", "words"),
    [
        ({"repetitions": 10**12}, "repetitions = 1000000000000: over the repetitions limit of 100"),
        ({"cycles": 10**7}, "cycles = 10000000: over the cycles limit of 1,000,000"),
    ],
)
def test_a_parameter_over_its_limit_is_refused_before_learning(model, params, words):
    states = model.n_states
    with pytest.raises(ParameterError, match=words):
        _evaluate(model, 15, **params)
    assert model.n_states == states  # nothing was expanded, nothing learnt


def test_the_work_of_cycles_m_and_repetitions_together_is_bounded(model):
    cycles, m, repetitions = 10_000, 100, 100  # each within its own limit
    assert cycles * m * repetitions > limit("learning-updates")
    with pytest.raises(ParameterError) as caught:
        _evaluate(model, m, cycles=cycles, repetitions=repetitions)
    assert f"{cycles} × {m} × {repetitions} = {cycles * m * repetitions:,} Q-updates" in str(
        caught.value
    )
    assert "TERRAINKIT_MAX_UPDATES" in str(caught.value)


def test_a_raised_limit_lets_the_work_run(model, monkeypatch):
    monkeypatch.setenv("TERRAINKIT_MAX_REPETITIONS", "200")
    result = _evaluate(model, 3, cycles=2, repetitions=150)
    assert result.cycles == 2 and result.params["repetitions"] == 150


def test_plan_refuses_repetitions_of_10_to_the_12_in_one_line():
    began = time.monotonic()
    proc = run(
        "plan", PAPER_3, "-m", "15", "--cycles", "10", "--param", "repetitions=1000000000000"
    )
    line = one_process_error_line(proc)
    assert "over the repetitions limit of 100 repetitions" in line
    assert time.monotonic() - began < 120  # refused, not run (the subprocess timeout is 120 s)


def test_plan_refuses_too_much_learning_in_one_line():
    proc = run("plan", PAPER_3, "-m", "1000", "--cycles", "1000", "--param", "repetitions=100")
    line = one_process_error_line(proc)
    assert "1000 × 1000 × 100 = 100,000,000 Q-updates" in line
    assert "learning-updates limit of 50,000,000 updates" in line


def test_the_table_says_how_many_repetitions_ran(model):
    proc = run(
        "plan", PAPER_3, "-m", "6", "--cycles", "4", "--seed", "2", "--param", "repetitions=3"
    )
    assert proc.returncode == 0, proc.stderr
    last = proc.stdout.decode().splitlines()[-1]
    assert last.startswith("learning: 4 cycles of 3 repetitions per state;")
    plain = run("plan", PAPER_3, "-m", "6", "--cycles", "4", "--seed", "2")
    assert plain.stdout.decode().splitlines()[-1].startswith("learning: 4 cycles;")
