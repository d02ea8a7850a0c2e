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
    """Advances drawn from the seed; distance = their sum; cycles_to_max drawn in [1, cycles]."""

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
    ) -> FakeEvaluation:  # the evaluator protocol (planner.evaluation.Evaluator)
        time.sleep(self.delay)
        rng = np.random.default_rng(seed)
        advances = tuple(float(a) for a in rng.choice([0.0, 6.0, 12.0], size=m))
        actions = tuple(TRIPODS[int(i)] for i in rng.integers(0, 2, size=m))
        curve = tuple(float(c) for c in np.maximum.accumulate(rng.random(self.cycles)))
        return FakeEvaluation(
            self.name,
            m,
            seed,
            float(sum(advances)),
            actions,
            advances,
            self.cycles,
            int(rng.integers(1, self.cycles + 1)),
            curve,
        )


@dataclass(frozen=True)
class FakeOptimal:
    """First action 0 mm, then 12 mm per alternating tripod (the flat terrain's optimum)."""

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
    ) -> FakeEvaluation:  # the evaluator protocol (planner.evaluation.Evaluator)
        advances = (0.0,) + (12.0,) * (m - 1)
        actions = tuple(TRIPODS[i % 2] for i in range(m))
        return FakeEvaluation(
            self.name, m, seed, float(sum(advances)), actions, advances, None, None, None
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
