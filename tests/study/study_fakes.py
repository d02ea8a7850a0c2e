"""Tiny evaluators for the study tests: fast, seeded, importable by worker processes.

They stand in for the planner's evaluators so that the study machinery (seeds, storage, resume,
executors) is tested on its own. ``delay`` (seconds per run) makes a study slow enough to kill.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planner.evaluation import Evaluation
from planner.model import WalkingModel
from terrainkit.errors import EvaluatorNotFound, ParameterError

TRIPODS = (("R1", "L2", "R3"), ("L1", "R2", "L3"))


@dataclass(frozen=True)
class FakeSpec:
    name: str
    deterministic: bool
    learner: bool
    parameters: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""


@dataclass(frozen=True)
class FakeEvaluation:
    evaluator: str
    m: int
    seed: int | None
    distance: float
    actions: tuple[tuple[str, ...], ...]
    advances: tuple[float, ...]
    cycles: int | None
    cycles_to_max: int | None
    learning_curve: tuple[float, ...] | None


@dataclass(frozen=True)
class FakeLearner:
    """A walk the model can take, each action drawn from the seed among the available ones;
    distance = their advances' sum; cycles_to_max drawn in [1, cycles]."""

    cycles: int = 50
    delay: float = 0.0
    name: str = "fake-learner"

    def evaluate(
        self,
        terrain: Any,
        robot: Any,
        m: int,
        seed: int | None = None,
        *,
        model: Any = None,
        progress: Any = None,
    ) -> Evaluation:  # the evaluator protocol (planner.evaluation.Evaluator)
        time.sleep(self.delay)
        rng = np.random.default_rng(seed)
        model = WalkingModel(terrain, robot) if model is None else model
        # a walk the model can take (hosts check results): an available action drawn per step
        walk = model.rollout(lambda k, sid, options: int(rng.integers(len(options[0]))), m)
        curve = tuple(float(c) for c in np.maximum.accumulate(rng.random(self.cycles)))
        return Evaluation(
            self.name,
            m,
            seed,
            float(sum(walk.advances)),
            tuple(model.actions[a] for a in walk.actions),
            tuple(walk.advances),
            self.cycles,
            int(rng.integers(1, self.cycles + 1)),
            curve,
        )


@dataclass(frozen=True)
class FakeOptimal:
    """Alternating tripods where available, else the largest advance (on flat ground 0 mm,
    then 12 mm per action: the flat terrain's optimum)."""

    name: str = "optimal"

    def evaluate(
        self,
        terrain: Any,
        robot: Any,
        m: int,
        seed: int | None = None,
        *,
        model: Any = None,
        progress: Any = None,
    ) -> Evaluation:  # the evaluator protocol (planner.evaluation.Evaluator)
        model = WalkingModel(terrain, robot) if model is None else model
        tripods = [model.action_index[t] for t in TRIPODS]

        def choose(k: int, sid: int, options: Any) -> int:
            # the alternating tripod where it is available, else the largest advance
            wanted = tripods[k % 2]
            if wanted in options[0]:
                return options[0].index(wanted)
            return int(np.argmax(options[2]))

        walk = model.rollout(choose, m)  # on flat ground 0 mm, then 12 mm per action
        return Evaluation(
            self.name,
            m,
            seed,
            float(sum(walk.advances)),
            tuple(model.actions[a] for a in walk.actions),
            tuple(walk.advances),
        )


_SPECS = {
    "fake-learner": FakeSpec("fake-learner", False, True, {"cycles": 50, "delay": 0.0}),
    "optimal": FakeSpec("optimal", True, False, {}),
}
_FACTORIES = {"fake-learner": FakeLearner, "optimal": FakeOptimal}


@dataclass(frozen=True)
class FakeSource:
    """An EvaluatorSource over the fakes above."""

    def names(self) -> tuple[str, ...]:
        return tuple(_SPECS)

    def spec(self, name: str) -> FakeSpec:
        if name not in _SPECS:
            raise EvaluatorNotFound(f"unknown evaluator {name!r}")
        return _SPECS[name]

    def create(self, name: str, params: Mapping[str, Any]) -> Any:
        spec = self.spec(name)
        for key, value in params.items():
            if key not in spec.parameters:
                raise ParameterError(f"{key!r} is not a parameter of {name}")
            if key == "delay" and not (isinstance(value, int | float) and value >= 0):
                raise ParameterError(
                    f"The 'delay' parameter of {name} must be >= 0. Got {value!r}."
                )
        return _FACTORIES[name](**params)


#: A small study over the paper's terrains (in a folder laid out by the ``study_dir`` fixture).
SMALL = """
[study]
name = "small"
terrains = ["terrains/paper-*.geojson"]
actions = [3, 6]
runs = 3
cycles = 20
evaluators = ["fake-learner"]
seed = 7
"""
