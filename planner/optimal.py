"""The exact optimum: the largest distance any sequence of m actions walks, and one that does.

Dynamic programming over the model's states: the states reachable in ``k`` actions are found
layer by layer from the start (the model interns them, so two sequences that lead to the same
feet and trunk positions are one state), then ``V_k(s) = max_t (l(s, t) + V_{k+1}(s'))`` is
computed backwards, with ``V_m = 0`` and ``V = 0`` in a state with no available action.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from planner.evaluation import BaseEvaluator, Evaluation, Progress
from planner.model import WalkingModel

__all__ = ["OptimalEvaluator", "optimal_values"]


def optimal_values(model: WalkingModel, m: int) -> tuple[int, list[int], list[int]]:
    """Exact optimum of ``m`` actions from the start: ``(distance in ticks, action indices,
    advances in ticks)``; ties go to the earlier action of ``model.actions``."""
    layers: list[list[int]] = [[model.start]]
    for _ in range(m):
        seen: dict[int, None] = {}
        for sid in layers[-1]:
            for nxt in model.transitions(sid)[1]:
                seen[nxt] = None
        layers.append(list(seen))
    value: dict[int, int] = dict.fromkeys(layers[m], 0)
    values: list[dict[int, int]] = [{} for _ in range(m)] + [value]
    for k in range(m - 1, -1, -1):
        after = values[k + 1]
        here: dict[int, int] = {}
        for sid in layers[k]:
            _, nexts, advances = model.transitions(sid)
            best = 0
            for nxt, adv in zip(nexts, advances, strict=True):
                v = adv + after[nxt]
                if v > best:
                    best = v
            here[sid] = best
        values[k] = here
    actions: list[int] = []
    advances_taken: list[int] = []
    sid = model.start
    for k in range(m):
        acts, nexts, advances = model.transitions(sid)
        if not acts:
            break
        target = values[k][sid]
        after = values[k + 1]
        for a, nxt, adv in zip(acts, nexts, advances, strict=True):
            if adv + after[nxt] == target:
                actions.append(a)
                advances_taken.append(adv)
                sid = nxt
                break
    return values[0][model.start], actions, advances_taken


class OptimalEvaluator(BaseEvaluator):
    """Exact maximum distance over all sequences of m actions (dynamic programming).

    Deterministic; takes no hyperparameters. Among equally long walks it returns the one
    whose actions come first in the action order (tripod R1+L2+R3 before L1+R2+L3).
    """

    name = "optimal"
    deterministic = True
    learner = False
    constraints: ClassVar[Mapping[str, Any]] = {}

    def __init__(self) -> None:
        pass

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        _, actions, advances = optimal_values(model, m)
        return self._result(model, m, seed, actions, advances)
