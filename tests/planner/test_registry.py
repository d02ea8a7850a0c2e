"""The evaluator registry: built-ins, entry points, lazy loading, hints, duplicates."""

from __future__ import annotations

import json
from importlib.metadata import EntryPoint

import pytest

import planner.registry as registry
from planner import evaluator_names, evaluator_spec, get_evaluator, register
from planner.evaluation import BaseEvaluator, Evaluation
from planner.registry import RegistrationWarning
from terrainkit.errors import EvaluatorNotFound, ParameterError

BUILTINS = {"qlearning", "optimal", "tripod", "random", "replay"}


class StandStill(BaseEvaluator):
    """Never moves (a plugin for the tests)."""

    name = "stand-still"
    deterministic = True

    def __init__(self, *, patience: int = 3) -> None:
        self.patience = patience

    def _evaluate(self, model, m, seed, progress) -> Evaluation:
        return self._result(model, m, seed, [], [])


@pytest.fixture
def fresh_registry(monkeypatch):
    """An empty registry that discovers again, with the given fake entry points."""

    def install(*entry_points: EntryPoint) -> None:
        monkeypatch.setattr(registry, "_registry", {})
        monkeypatch.setattr(registry, "_discovered", False)
        monkeypatch.setattr(
            registry,
            "entry_points",
            lambda group: [ep for ep in entry_points if ep.group == group],
        )

    install()
    return install


def test_builtins_are_registered():
    assert set(evaluator_names()) >= BUILTINS


@pytest.mark.parametrize(
    ("name", "learner", "deterministic"),
    [("qlearning", True, False), ("optimal", False, True), ("tripod", False, True),
     ("random", False, False), ("replay", False, True)],
)  # fmt: skip
def test_specs(name, learner, deterministic):
    spec = evaluator_spec(name)
    assert (spec.name, spec.learner, spec.deterministic) == (name, learner, deterministic)
    assert spec.description
    assert spec.origin == "builtin"
    json.dumps(spec.parameters)


def test_qlearning_parameters_are_the_papers():
    params = evaluator_spec("qlearning").parameters
    assert {k: params[k] for k in ("alpha0", "n0", "gamma", "e0", "e_min", "beta")} == {
        "alpha0": 1.0, "n0": 1.0, "gamma": 0.9, "e0": 0.9, "e_min": 0.0, "beta": 0.9,
    }  # fmt: skip
    assert params["cycles"] == 2500
    assert params["repetitions"] == 1


def test_unknown_name_suggests_the_closest():
    with pytest.raises(
        EvaluatorNotFound, match=r"no evaluator named 'optimall'\. Did you mean 'optimal'"
    ):
        get_evaluator("optimall")


def test_unknown_name_without_close_match():
    with pytest.raises(EvaluatorNotFound) as info:
        get_evaluator("zzzzzz")
    assert "Did you mean" not in str(info.value)
    assert isinstance(info.value, LookupError)


def test_unknown_parameter_is_named_with_a_hint():
    with pytest.raises(
        ParameterError, match=r"qlearning has no parameter 'gama'\. Did you mean 'gamma'"
    ):
        get_evaluator("qlearning", gama=0.5)


def test_bad_value_fails_at_get_evaluator():
    with pytest.raises(ParameterError, match="The 'beta' parameter of qlearning"):
        get_evaluator("qlearning", beta=2.0)


def test_entry_point_plugin_is_discovered_and_loaded_lazily(fresh_registry):
    fresh_registry(
        EntryPoint("stand-still", f"{__name__}:StandStill", "terrainkit.evaluators"),
        EntryPoint("broken", "no_such_module_xyz:Thing", "terrainkit.evaluators"),
        EntryPoint("elsewhere", "x:y", "some.other.group"),
    )
    names = evaluator_names()
    assert {"stand-still", "broken"} <= set(names)
    assert "elsewhere" not in names
    assert set(names) >= BUILTINS
    # Listing names imports nothing; only using the broken one fails.
    with pytest.raises(EvaluatorNotFound, match="cannot load 'no_such_module_xyz:Thing'"):
        evaluator_spec("broken")
    spec = evaluator_spec("stand-still")
    assert spec.origin == "entry point"
    assert spec.parameters == {"patience": 3}
    assert spec.description == "Never moves (a plugin for the tests)."


def test_plugin_evaluates(fresh_registry, flat, robot):
    fresh_registry(EntryPoint("stand-still", f"{__name__}:StandStill", "terrainkit.evaluators"))
    result = get_evaluator("stand-still", patience=5).evaluate(flat, robot, 3)
    assert result.distance == 0.0
    assert result.params == {"patience": 5}


def test_plugin_shows_up_in_the_cli(fresh_registry, cli):
    fresh_registry(EntryPoint("stand-still", f"{__name__}:StandStill", "terrainkit.evaluators"))
    result = cli("evaluators")
    assert result.exit_code == 0
    assert "stand-still" in result.stdout
    assert "patience=3" in result.stdout


def test_entry_point_overriding_a_builtin_warns(fresh_registry):
    with pytest.warns(RegistrationWarning, match="'tripod' is registered twice"):
        fresh_registry(EntryPoint("tripod", f"{__name__}:StandStill", "terrainkit.evaluators"))
        evaluator_names()
    assert evaluator_spec("tripod").entry_point == f"{__name__}:StandStill"


def test_register_twice_warns_and_replaces(fresh_registry):
    register("mine", StandStill)
    with pytest.warns(RegistrationWarning, match="'mine' is registered twice"):
        register("mine", f"{__name__}:StandStill")
    assert evaluator_spec("mine").entry_point == f"{__name__}:StandStill"


def test_register_callable(fresh_registry):
    register("mine", StandStill)
    assert evaluator_spec("mine").entry_point.endswith(":StandStill")
    assert get_evaluator("mine").params == {"patience": 3}


@pytest.mark.parametrize("target", ["no-colon", "a:b:c"])
def test_register_rejects_bad_entry_points(fresh_registry, target):
    with pytest.raises(ParameterError) as error:
        register("bad", target)
    assert str(error.value) == (
        f"The 'entry_point' parameter of register must be a factory or a str "
        f"'module:attribute'; got {target!r} instead."
    )
    assert error.value.parameter == "entry_point"


def test_an_entry_point_without_a_colon_is_named_with_its_evaluator(fresh_registry):
    fresh_registry(EntryPoint("broken", "no-colon", "terrainkit.evaluators"))
    with pytest.raises(ParameterError, match="evaluator 'broken': entry point must look like"):
        evaluator_names()


def test_repr_shows_changed_parameters():
    assert repr(get_evaluator("qlearning", gamma=0.5, cycles=10)) == (
        "QLearningEvaluator(cycles=10, gamma=0.5)"
    )


class Undeclared(BaseEvaluator):
    """Says nothing about determinism (a plugin for the tests)."""

    name = "undeclared"

    def _evaluate(self, model, m, seed, progress) -> Evaluation:
        return self._result(model, m, seed, [], [])


class Bare:
    """A plugin that is not a BaseEvaluator and declares nothing."""

    name = "bare"
    params: dict = {}  # noqa: RUF012

    def evaluate(self, terrain, robot, m, seed=None, *, model=None, progress=None):
        raise NotImplementedError  # never run


def test_deterministic_has_one_default_for_the_base_class_and_the_registry(fresh_registry):
    from planner.evaluation import DEFAULT_DETERMINISTIC

    assert DEFAULT_DETERMINISTIC is False
    assert Undeclared.deterministic is DEFAULT_DETERMINISTIC
    register("undeclared", Undeclared)
    register("bare", Bare)
    assert evaluator_spec("undeclared").deterministic is DEFAULT_DETERMINISTIC
    assert evaluator_spec("bare").deterministic is DEFAULT_DETERMINISTIC
    register("stand-still", StandStill)
    assert evaluator_spec("stand-still").deterministic is True
