"""The exact optimum: the largest distance any sequence of m actions walks, and one that does.

Dynamic programming over the model's states: the states reachable in ``k`` actions are found
layer by layer from the start (the model interns them, so two sequences that lead to the same
feet and trunk positions are one state), then ``V_k(s) = max_t (l(s, t) + V_{k+1}(s'))`` is
computed backwards, with ``V_m = 0`` and ``V = 0`` in a state with no available action. States
that provably cannot beat a known legal walk are not expanded (branch and bound).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from planner.baselines import tripod_gait
from planner.evaluation import BaseEvaluator, Evaluation, Progress
from planner.model import Transitions, WalkingModel

__all__ = ["OptimalEvaluator", "optimal_values"]


def _lower_bound(model: WalkingModel, m: int) -> int:
    """Distance (ticks) of a quick legal walk, the tripod gait's. Any legal walk bounds the
    optimum from below."""
    return sum(model.rollout(tripod_gait(model), m).ticks)


def optimal_values(model: WalkingModel, m: int) -> tuple[int, list[int], list[int]]:
    """Exact optimum of ``m`` actions from the start: ``(distance in ticks, action indices,
    advances in ticks)``; ties go to the earlier action of ``model.actions``.

    A state's trunk position is the distance walked to reach it, and no action advances more
    than one workspace length ``S``, so a state ``k`` actions in whose trunk is more than
    ``(m - k) S`` behind a known legal walk cannot lie on an optimal walk and is not expanded.
    """
    stroke = max(model.span)
    origin = model.state(model.start)[0]
    bound = _lower_bound(model, m)
    layers: list[list[int]] = [[model.start]]
    for k in range(m):
        reach = bound - (m - k - 1) * stroke  # a state k + 1 actions in must be at least here
        seen: dict[int, None] = {}
        for sid in layers[-1]:
            for nxt in model._moves(sid)[1]:
                if model.state(nxt)[0] - origin >= reach:
                    seen[nxt] = None
        layers.append(list(seen))
    values: list[dict[int, int]] = [{} for _ in range(m)] + [dict.fromkeys(layers[m], 0)]
    missing = -(10**18)  # pruned states: no optimal walk passes them
    for k in range(m - 1, -1, -1):
        after = values[k + 1]
        here: dict[int, int] = {}
        for sid in layers[k]:
            acts, nexts, advances = model._moves(sid)
            if not acts:
                here[sid] = 0
                continue
            best = missing
            for nxt, adv in zip(nexts, advances, strict=True):
                v = adv + after.get(nxt, missing)
                if v > best:
                    best = v
            here[sid] = best
        values[k] = here

    def best(k: int, sid: int, transitions: Transitions) -> int:
        # The first action whose advance plus the best value after it is this state's value
        # (in ticks, exact: the same moves as ``transitions``, whose advances are in mm).
        _, nexts, advances = model._moves(sid)
        target, after = values[k][sid], values[k + 1]
        return next(
            j
            for j, (nxt, adv) in enumerate(zip(nexts, advances, strict=True))
            if adv + after.get(nxt, missing) == target
        )

    walk = model.rollout(best, m)
    return values[0][model.start], list(walk.actions), list(walk.ticks)


class OptimalEvaluator(BaseEvaluator):
    """Exact maximum distance over all sequences of m actions (dynamic programming).

    Deterministic; takes no hyperparameters. Among equally long walks it returns the one
    whose actions come first in the action order (tripod R1+L2+R3 before L1+R2+L3).
    """

    name = "optimal"
    deterministic = True
    learner = False
    constraints: ClassVar[Mapping[str, Any]] = {}

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        _, actions, advances = optimal_values(model, m)
        return self._result(model, m, seed, actions, advances)
