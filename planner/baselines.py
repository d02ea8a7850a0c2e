"""Simple evaluators: a fixed tripod gait, uniformly random actions, and replay of a gait."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from planner import _params
from planner.actions import TRIPODS, Action, format_action, parse_actions
from planner.evaluation import BaseEvaluator, Evaluation, Progress
from planner.model import WalkingModel
from terrainkit.errors import ParameterError
from terrainkit.robot import LEGS

__all__ = ["RandomEvaluator", "ReplayEvaluator", "TripodEvaluator"]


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
        tripods = [model.action_index[t] for t in TRIPODS if t in model.action_index]
        actions: list[int] = []
        advances: list[int] = []
        sid = model.start
        for k in range(m):
            acts, nexts, advs = model.transitions(sid)
            if not acts:
                break
            preferred = tripods[k % len(tripods) :] + tripods[: k % len(tripods)]
            choice = next((acts.index(t) for t in preferred if t in acts), None)
            if choice is None:
                choice = max(range(len(acts)), key=lambda j: (advs[j], -j))
            actions.append(acts[choice])
            advances.append(advs[choice])
            sid = nexts[choice]
        return self._result(model, m, seed, actions, advances)


class RandomEvaluator(BaseEvaluator):
    """Uniformly random choice among the available actions at every step (seeded)."""

    name = "random"
    deterministic = False
    learner = False
    constraints: ClassVar[Mapping[str, Any]] = {}

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        rng = np.random.default_rng(seed)
        draws = rng.random(m).tolist()
        actions: list[int] = []
        advances: list[int] = []
        sid = model.start
        for k in range(m):
            acts, nexts, advs = model.transitions(sid)
            if not acts:
                break
            j = int(draws[k] * len(acts))
            actions.append(acts[j])
            advances.append(advs[j])
            sid = nexts[j]
        return self._result(model, m, seed, actions, advances)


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
        isinstance(a, Sequence) and not isinstance(a, str) and a and all(leg in LEGS for leg in a)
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
        "actions": _params.Custom(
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
        return tuple(tuple(sorted(a, key=LEGS.index)) for a in self.actions)

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        sequence = self.sequence()
        if m != len(sequence):
            raise ParameterError(
                f"The 'm' parameter of replay must equal the number of actions to replay "
                f"({len(sequence)}). Got {m} instead."
            )
        for position, action in enumerate(sequence, start=1):
            if action not in model.action_index:
                raise ParameterError(
                    f"action {position} ({format_action(action)}) is not a static-stable "
                    f"action; allowed: {', '.join(format_action(a) for a in model.actions)}"
                )
        steps = model.walk(sequence)
        q = model.resolution
        return self._result(
            model,
            m,
            seed,
            [model.action_index[s.action] for s in steps],
            [round(s.advance / q) for s in steps],
        )
