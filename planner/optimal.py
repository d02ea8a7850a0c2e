"""The exact optimum: the largest distance any sequence of m actions walks, and one that does.

Dynamic programming over the model's states: the states reachable in ``k`` actions are found
layer by layer from the start (the model interns them, so two sequences that lead to the same
feet and trunk positions are one state), then ``V_k(s) = max_t (l(s, t) + V_{k+1}(s'))`` is
computed backwards, with ``V_m = 0`` and ``V = 0`` in a state with no available action. States
that provably cannot beat a known legal walk are not expanded (branch and bound).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, ClassVar

import numpy as np

from planner.baselines import tripod_gait
from planner.evaluation import BaseEvaluator, Evaluation, Progress
from planner.model import Transitions, WalkingModel
from terrainkit.errors import ParameterError
from terrainkit.limits import LIMITS, limit

__all__ = ["OptimalEvaluator", "optimal_values"]


#: Below every gain (:func:`_trunk_bound`): no trunk position, no walk.
NO_WALK = -(10**12)
#: States kept per layer by the beam walk that bounds the optimum from below.
BEAM_WIDTH = 24


def _lower_bound(model: WalkingModel, m: int) -> int:
    """Distance (ticks, from the start) of the best of two quick legal walks: the tripod
    gait's, and a beam search's that keeps the :data:`BEAM_WIDTH` states farthest ahead after
    each action. Any state reached in at most ``m`` actions is the end of a legal walk (a walk
    may go on or end stuck there, never walking back), so its trunk bounds the optimum from
    below."""
    origin = model.state(model.start)[0]
    best = sum(model.rollout(tripod_gait(model), m).ticks)
    layer = [model.start]
    for _ in range(m):
        ahead: dict[int, int] = {}
        for sid in layer:
            for nxt in model._moves(sid)[1]:
                ahead[nxt] = model.state(nxt)[0]
        if not ahead:
            break
        # Farthest first; ties in order of discovery (deterministic).
        layer = sorted(ahead, key=ahead.__getitem__, reverse=True)[:BEAM_WIDTH]
        best = max(best, ahead[layer[0]] - origin)
    return best


def _reach_table(gain: np.ndarray, stroke: int) -> np.ndarray:
    """``table[T, f]``: the most a state with trunk ``T`` whose next action advances at most
    ``f`` ticks can gain, the later actions gaining at most ``gain`` (``max over 0 <= l <= f
    of l + gain[T + l]``)."""
    padded = np.concatenate([gain, np.full(stroke + 1, NO_WALK, dtype=np.int64)])
    width = len(gain)
    columns = np.stack([step + padded[step : step + width] for step in range(stroke + 1)], 1)
    return np.maximum.accumulate(columns, axis=1)


def _first_advance_bound(model: WalkingModel) -> Callable[[tuple[int, ...]], int]:
    """``bound(state)``: no action from ``state`` advances the trunk farther (ticks): the
    largest room any action's stance legs leave (a stance foot stays inside its LW). Only the
    actions whose stance legs include no other action's matter: more stance legs, less room."""
    rear = model.rear
    legs = range(len(rear))
    stances = [frozenset(legs) - frozenset(swing) for swing in model._masks]
    getters = [
        plan[1]
        for plan, stance in zip(model._expander.plans, stances, strict=True)
        if not any(other < stance for other in stances)
    ]

    def bound(state: tuple[int, ...]) -> int:
        trunk = state[0]
        rooms = [state[i + 1] - trunk - rear[i] for i in legs]
        return max(min(get(rooms)) for get in getters)

    return bound


def _trunk_bound(model: WalkingModel, m: int) -> list[np.ndarray]:
    """``gain[r][T]``: no walk of ``r`` actions from a state with trunk ``T`` (ticks, ``T <=
    (m - 1) * S``) advances the trunk farther; ``NO_WALK`` where no state has its trunk at ``T``.

    A relaxation of the dynamics in the trunk alone. In every state a leg's foot stands on free
    ground of its side inside its workspace, at most ``F_i(T) = prev_free(T + b_i)``; so ``T``
    is only a trunk position where every leg has free ground in ``[T + a_i, T + b_i]``, and an
    action advances by at most ``A(T) = max over actions of min over stance legs of (F_i(T) -
    T - a_i)`` (a stance foot stays in its workspace). ``gain[r][T] = max over 0 <= l <= A(T)
    with T + l a trunk position of (l + gain[r - 1][T + l])``, ``gain[0] = 0``: every real walk
    is one of these sequences, so the bound holds for every state (it is exact arithmetic on
    integers, computed with numpy over all ``T`` at once).
    """
    stroke = max(model.span)
    width = max(m, 1) * stroke + 1
    ticks = np.arange(width + stroke + 1, dtype=np.int64)
    legs = range(len(model.rear))
    rooms = []
    possible = np.ones(len(ticks), dtype=bool)
    for i in legs:
        ground = model._leg_ground[i]
        ends = ticks + model.front[i]
        last = np.array([ground.prev_free(int(t)) for t in ends], dtype=np.int64)
        possible &= last >= ticks + model.rear[i]
        rooms.append(last - ticks - model.rear[i])
    stances = [frozenset(legs) - frozenset(swing) for swing in model._masks]
    least = [s for s in stances if not any(other < s for other in stances)]
    room = np.max([np.min([rooms[i] for i in s], axis=0) for s in least], axis=0)
    room = np.minimum(room, stroke)[:width]
    gains = [np.where(possible[:width], 0, NO_WALK)]
    for _ in range(1, max(m, 0)):
        before = np.concatenate([gains[-1], np.full(stroke + 1, NO_WALK, dtype=np.int64)])
        best = before[:width].copy()  # l = 0
        for step in range(1, stroke + 1):
            reach = np.where(room >= step, step + before[step : step + width], NO_WALK)
            np.maximum(best, reach, out=best)
        best[~possible[:width]] = NO_WALK
        best[best < 0] = NO_WALK
        gains.append(best)
    return gains


def optimal_values(
    model: WalkingModel, m: int, *, max_states: int | None = None
) -> tuple[int, list[int], list[int]]:
    """Exact optimum of ``m`` actions from the start: ``(distance in ticks, action indices,
    advances in ticks)``; ties go to the earlier action of ``model.actions``.

    A state's trunk position is the distance walked to reach it. With ``r`` actions left, a
    state's walk can gain at most its first action's room (:func:`_first_advance_bound`) plus
    what :func:`_trunk_bound` allows after it, so a state whose trunk plus that is behind a
    known legal walk (:func:`_lower_bound`, raised by every layer's farthest state) cannot lie
    on an optimal walk and is not expanded. Every state of an optimal walk is kept, and its
    value is exact, so the optimum and the tie-breaking (the first action, in action order,
    whose advance plus the value after it is the state's value) are those of the full dynamic
    programme; ``tests/planner/test_model_equivalence.py`` and
    ``tests/planner/test_optimal_pruning.py`` pin both. The last layer's moves are computed
    without interning the states they lead to: only their advances count.

    Raises
    ------
    ParameterError
        The search would keep more than ``max_states`` states (default: the
        ``optimal-states`` limit of :mod:`terrainkit.limits`); checked layer by layer, before
        the memory is spent.
    """
    cap = int(limit("optimal-states")) if max_states is None else max_states
    origin = model.state(model.start)[0]
    bound = _lower_bound(model, m)
    first_advance = _first_advance_bound(model)
    gains = _trunk_bound(model, m)
    state = model.state
    stroke = max(model.span)
    layers: list[list[int]] = [[model.start]]
    looked: set[int] = {model.start}  # states this search looks at (the memory it spends)
    for k in range(m - 1):
        whole = gains[m - k - 1]  # the gain bound with the actions left in layer k + 1
        table = _reach_table(gains[m - k - 2], stroke)  # the same, given its first action
        target = bound - origin
        seen: dict[int, None] = {}
        rejected: set[int] = set()
        farthest = bound
        for sid in layers[-1]:
            for nxt in model._moves(sid)[1]:
                if nxt in seen or nxt in rejected:
                    continue
                after = state(nxt)
                trunk = after[0] - origin
                if trunk > farthest:
                    farthest = trunk
                tick = after[0]  # the bounds' tables are by trunk tick (the start's is 0)
                if trunk >= target or (
                    trunk + whole[tick] >= target
                    and trunk + table[tick, min(first_advance(after), stroke)] >= target
                ):
                    seen[nxt] = None
                else:
                    rejected.add(nxt)
        bound = farthest  # the farthest state of a layer ends a legal walk
        layers.append(list(seen))
        looked.update(seen)
        looked.update(rejected)
        if len(looked) > cap:
            raise ParameterError(
                f"-m {m}: the exact optimum needs more than the optimal-states limit of "
                f"{cap:,} states on this terrain (layer {k + 2} of {m}; about 1.5 kB each)"
                f"{LIMITS['optimal-states'].how_to_raise()}, or plan fewer actions",
                parameter="m",
            )
    missing = -(10**18)  # pruned states: no optimal walk passes them
    values: list[dict[int, int]] = [{} for _ in range(max(m, 0) + 1)]
    if m > 0:
        # The last action: only its advance counts.
        here = values[m - 1]
        for sid in layers[m - 1]:
            here[sid] = max(model._advances(sid), default=0)
    for k in range(m - 2, -1, -1):
        after = values[k + 1]
        here = values[k]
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

    def best(k: int, sid: int, transitions: Transitions) -> int:
        # The first action whose advance plus the best value after it is this state's value
        # (in ticks, exact: the same moves as ``transitions``, whose advances are in mm).
        _, nexts, advances = model._moves(sid)
        target, after = values[k][sid], values[k + 1]
        last = k == m - 1
        return next(
            j
            for j, (nxt, adv) in enumerate(zip(nexts, advances, strict=True))
            if adv + (0 if last else after.get(nxt, missing)) == target
        )

    walk = model.rollout(best, m)
    return values[0][model.start] if m > 0 else 0, list(walk.actions), list(walk.ticks)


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
