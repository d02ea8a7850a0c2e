"""Simple evaluators: a fixed tripod gait, uniformly random actions, and replay of a gait."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from planner.actions import TRIPODS, Action, format_action, parse_actions
from planner.evaluation import BaseEvaluator, Evaluation, Progress
from planner.model import Choice, Transitions, WalkingModel
from terrainkit import _validation
from terrainkit.errors import ParameterError
from terrainkit.robot import LEG_NAMES

__all__ = ["RandomEvaluator", "ReplayEvaluator", "TripodEvaluator", "tripod_gait"]


def tripod_gait(model: WalkingModel) -> Choice:
    """The tripod gait as a :meth:`~planner.model.WalkingModel.rollout` choice: the tripod that
    is due (R1+L2+R3 at even steps), else the other one, else the available action that advances
    farthest (earliest in action order on ties)."""
    tripods = [model.action_index[t] for t in TRIPODS if t in model.action_index]

    def choose(k: int, sid: int, transitions: Transitions) -> int:
        acts, _, advances = transitions
        turn = k % len(tripods) if tripods else 0
        for t in tripods[turn:] + tripods[:turn]:
            if t in acts:
                return acts.index(t)
        return max(range(len(acts)), key=lambda j: (advances[j], -j))

    return choose


class TripodEvaluator(BaseEvaluator):
    """The classic alternating tripod gait, R1+L2+R3 first.

    When the tripod that is due is unavailable (an obstacle in the way) it takes the other one;
    when neither is available, the available action that advances farthest (earliest in action
    order on ties). The walk ends early only when no action is available.
    """

    name = "tripod"
    deterministic = True
    learner = False
    constraints: ClassVar[Mapping[str, Any]] = {}

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        walk = model.rollout(tripod_gait(model), m)
        return self._result(model, m, seed, walk.actions, walk.ticks)


class RandomEvaluator(BaseEvaluator):
    """Uniformly random choice among the available actions at every step (seeded)."""

    name = "random"
    deterministic = False
    learner = False
    constraints: ClassVar[Mapping[str, Any]] = {}

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        draws = np.random.default_rng(seed).random(m).tolist()
        walk = model.rollout(lambda k, sid, transitions: int(draws[k] * len(transitions[0])), m)
        return self._result(model, m, seed, walk.actions, walk.ticks)


def _is_action_sequence(value: Any) -> bool:
    if isinstance(value, str):
        try:
            parse_actions(value)
        except ParameterError:
            return False
        return True
    if not isinstance(value, Sequence) or not value:
        return False
    return all(
        isinstance(a, Sequence)
        and not isinstance(a, str)
        and a
        and all(leg in LEG_NAMES for leg in a)
        for a in value
    )


class ReplayEvaluator(BaseEvaluator):
    """Executes a given sequence of actions; ``m`` must be its length.

    Parameters
    ----------
    actions
        The gait: a sequence of actions (each a sequence of swinging leg names) or the
        ``--actions`` string ``"R1+L2+R3,L1+R2+L3"``. Required.
    """

    name = "replay"
    deterministic = True
    learner = False
    constraints: ClassVar[Mapping[str, Any]] = {
        "actions": _validation.Custom(
            _is_action_sequence,
            'a non-empty sequence of actions such as "R1+L2+R3,L1+R2+L3"',
        )
    }

    def __init__(self, *, actions: str | Sequence[Sequence[str]] | None = None) -> None:
        self.actions = actions

    def sequence(self) -> tuple[Action, ...]:
        """The actions to replay, each with its legs in the paper's order."""
        if isinstance(self.actions, str):
            return parse_actions(self.actions)
        assert self.actions is not None
        return tuple(tuple(sorted(a, key=LEG_NAMES.index)) for a in self.actions)

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        sequence = self.sequence()
        if m != len(sequence):
            raise ParameterError(
                _validation.message(
                    self.name,
                    "m",
                    f"the number of actions to replay ({len(sequence)})",
                    m,
                ),
                parameter="m",
            )
        for position, action in enumerate(sequence, start=1):
            if action not in model.action_index:
                raise ParameterError(
                    f"action {position} ({format_action(action)}) is not a static-stable "
                    f"action; allowed: {', '.join(format_action(a) for a in model.actions)}",
                    parameter="actions",
                )
        walk = model.replay(sequence)
        return self._result(model, m, seed, walk.actions, walk.ticks)
