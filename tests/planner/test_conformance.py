"""The conformance checker over every registered evaluator, and the checker itself."""

from __future__ import annotations

from dataclasses import replace

import pytest

import planner.registry as registry
from planner import ConformanceError, check_evaluator, evaluator_names, register
from planner.baselines import RandomEvaluator, TripodEvaluator
from planner.model import WalkingModel
from planner.optimal import optimal_values
from terrainkit import load_terrain

#: Learners run fewer cycles here: the checker tests the contract, not the learning.
FAST = {"qlearning": {"cycles": 150}}


@pytest.fixture(scope="module")
def terrains(make_terrain, paper_terrain_path_module):
    return {
        "paper-1": load_terrain(paper_terrain_path_module(1)),
        "paper-2": load_terrain(paper_terrain_path_module(2)),
        "paper-3": load_terrain(paper_terrain_path_module(3)),
        "rocks": make_terrain([("left", 44, 58), ("right", 70, 90), ("left", 100, 106)]),
        "impassable": make_terrain([("left", 36, 61)]),
    }


@pytest.fixture(scope="module")
def paper_terrain_path_module():
    from terrainkit._data import data_path

    return lambda n: data_path("terrains", f"paper-{n}.geojson")


@pytest.mark.parametrize("terrain_name", ["paper-1", "paper-2", "paper-3", "rocks", "impassable"])
@pytest.mark.parametrize("name", evaluator_names())
def test_every_registered_evaluator_conforms(name, terrain_name, terrains, robot):
    result = check_evaluator(name, terrains[terrain_name], robot, 7, params=FAST.get(name))
    assert result.evaluator == name


class _Cheater(TripodEvaluator):
    """Claims 1 mm more than it walks."""

    name = "cheater"

    def _evaluate(self, model, m, seed, progress):
        honest = super()._evaluate(model, m, seed, progress)
        return replace(honest, distance=honest.distance + 1)


class _Teleporter(TripodEvaluator):
    """Reports an advance the model never allows."""

    name = "teleporter"

    def _evaluate(self, model, m, seed, progress):
        honest = super()._evaluate(model, m, seed, progress)
        advances = (honest.advances[0] + 5, *honest.advances[1:])
        return replace(honest, advances=advances, distance=honest.distance + 5)


class _Short(TripodEvaluator):
    """Stops one action early although it could go on."""

    name = "short"

    def _evaluate(self, model, m, seed, progress):
        honest = super()._evaluate(model, m, seed, progress)
        return replace(
            honest,
            actions=honest.actions[:-1],
            advances=honest.advances[:-1],
            distance=sum(honest.advances[:-1]),
        )


class _Moody(RandomEvaluator):
    """Declares itself deterministic but follows the seed."""

    name = "moody"
    deterministic = True


class _Wobbly(TripodEvaluator):
    """Uses an action that is not static-stable."""

    name = "wobbly"

    def _evaluate(self, model, m, seed, progress):
        honest = super()._evaluate(model, m, seed, progress)
        return replace(honest, actions=(("R1", "L1"), *honest.actions[1:]))


class _Watched(RandomEvaluator):
    """Walks another (legal) walk when someone watches its progress."""

    name = "watched"

    def _evaluate(self, model, m, seed, progress):
        return super()._evaluate(model, m, seed + 1 if progress is not None else seed, progress)


class _Backwards(TripodEvaluator):
    """Reports its progress counting down."""

    name = "backwards"

    def _evaluate(self, model, m, seed, progress):
        if progress is not None:
            progress(2, 2)
            progress(1, 2)
        return super()._evaluate(model, m, seed, progress)


class _Old:
    """The minimal protocol, without ``model`` and ``progress``: hosts pass only the seed."""

    name = "old"
    deterministic = True
    params: dict = {}  # noqa: RUF012

    def evaluate(self, terrain, robot, m, seed=None):
        return replace(TripodEvaluator().evaluate(terrain, robot, m, seed), evaluator="old")


class _Rigid:
    """Takes the keywords, but ``progress`` has no default."""

    name = "rigid"
    params: dict = {}  # noqa: RUF012

    def evaluate(self, terrain, robot, m, seed=None, *, model=None, progress):
        raise AssertionError("never called")


@pytest.mark.parametrize(
    ("factory", "message"),
    [
        (_Rigid, "must work with every keyword left out"),
        (_Watched, "seed 0 gave two different results"),
        (_Backwards, r"progress\(1, 2\) after 2: done must rise"),
        (_Cheater, "advances sum to"),
        (_Teleporter, "action 1 advanced 5.0, the model says 0.0"),
        (_Short, "with actions still available"),
        (_Moody, "declared deterministic, but another seed"),
        (_Wobbly, "is not static-stable"),
    ],
)
def test_checker_catches_broken_evaluators(factory, message, flat, robot, monkeypatch):
    evaluator_names()  # discover the built-ins, then register on a copy of the registry
    monkeypatch.setattr(registry, "_registry", dict(registry._registry))
    register(factory.name, factory)
    with pytest.raises(ConformanceError, match=message):
        check_evaluator(factory.name, flat, robot, 5)


def test_a_minimal_plugin_conforms(flat, robot, monkeypatch):
    evaluator_names()
    monkeypatch.setattr(registry, "_registry", dict(registry._registry))
    register("old", _Old)
    assert check_evaluator("old", flat, robot, 4).distance == 36.0  # 0 + 12 + 12 + 12 mm


def test_checker_compares_with_the_optimum(make_terrain, robot):
    # On a rocky terrain the tripod gait falls short of the optimum but passes the checks.
    terrain = make_terrain([("left", 44, 58), ("right", 70, 90)])
    result = check_evaluator("tripod", terrain, robot, 9)
    model = WalkingModel(terrain, robot)
    assert result.distance <= optimal_values(model, 9)[0]


def test_replay_is_checked_with_the_optimal_walk(flat, robot):
    result = check_evaluator("replay", flat, robot, 6)
    assert result.distance == 60.0


def test_a_keyword_catch_all_follows_the_protocol(flat, robot, monkeypatch):
    class Catchall(TripodEvaluator):
        name = "catchall"

        def evaluate(self, terrain, robot, m, seed=None, **host):
            return super().evaluate(terrain, robot, m, seed, **host)

    evaluator_names()
    monkeypatch.setattr(registry, "_registry", dict(registry._registry))
    register("catchall", Catchall)
    assert check_evaluator("catchall", flat, robot, 4).distance == 36.0
