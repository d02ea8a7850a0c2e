"""The paper's learner: Q-learning with Boltzmann exploration (Table 1, eqs. 1-3).

A *learning cycle* is one walk from the start: up to ``m`` actions, ending early when the walked
distance reaches ``l_required`` (Table 1, step 8) or no action is available. Every step selects
an action by eq. (2) at the current temperature, executes it in the model, and updates

    Q(s, t) <- Q(s, t) + alpha (c + gamma max_t' Q(s', t') - Q(s, t)),
    alpha = alpha0 n0 / (n0 + n_alpha(s, t))                                       (eq. 1)

where ``s`` is the paper's observation ``(p, r)`` (see :mod:`planner.model`), ``c`` the trunk
advance and ``n_alpha`` the number of earlier updates of ``Q(s, t)``. The maximum runs over the
actions available in the next state (0 when there is none). The model's state carries no clock,
so the last step of a cycle bootstraps like any other: the walk is cut short, not ended.

After learning, the greedy actions ``t* = argmax_t Q(s, t)`` are executed for ``m`` actions
(ties: the earlier action), without the ``l_required`` cut; that walk is the evaluation.

Two choices the paper leaves open are explicit parameters (see ``docs/walking-model.md`` for
what each gives):

``reward_unit``
    ``"m"`` (default): ``c`` in metres; ``"mm"``: in millimetres. With ``E0 = 0.9`` the unit
    decides how much the temperature matters: rewards in mm make eq. (2) greedy from the start.
``temperature_schedule``
    What eq. (3)'s ``n`` counts. ``"state"`` (default): the visits of the current state,
    ``E = E_min + beta^n (E0 - E_min)``, so exploration lasts where the walker has rarely been;
    ``"cycle"``: learning cycles, one temperature for a whole cycle.

The learning cycles have two implementations with the same numbers bit for bit: the reference
below, in plain Python, and a compiled kernel (:mod:`planner._qkernel`, numba, a
dependency), about 10x faster, which a process loads once it has enough learning to do.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Mapping
from itertools import accumulate
from operator import itemgetter
from typing import Any, ClassVar

import numpy as np

from planner import _qkernel
from planner.evaluation import BaseEvaluator, Evaluation, Progress
from planner.model import Transitions, WalkingModel
from planner.schedules import learning_rate, temperature, weights
from terrainkit import _validation
from terrainkit.errors import ParameterError
from terrainkit.limits import check_at_most

__all__ = ["QLearningEvaluator"]


class QLearningEvaluator(BaseEvaluator):
    """Q-learning with Boltzmann exploration, the paper's Table 1.

    Parameters
    ----------
    cycles
        Learning cycles (walks through the terrain), 2500 in the paper.
    alpha0, n0
        Eq. (1)'s learning-rate parameters (paper: 1 and 1).
    gamma
        Discount factor in [0, 1) (paper: 0.9).
    e0, e_min, beta
        Eq. (3)'s initial (= maximal) temperature, floor and decay (paper: 0.9, 0, 0.9).
    repetitions
        Table 1's ``n_repetitions``: selections and updates from each state before walking on
        with the last one (paper: 1).
    reward_unit
        ``"m"`` or ``"mm"``: the unit of the reward ``c = l``.
    temperature_schedule
        ``"state"`` or ``"cycle"``: what eq. (3)'s ``n`` counts.
    l_required
        Distance (mm) that ends a learning cycle; ``None``: the terrain's distance (its start's
        ``distance``, else up to its farthest obstacle; no cut when that is 0).
    """

    name = "qlearning"
    deterministic = False
    learner = True
    constraints: ClassVar[Mapping[str, Any]] = {
        "cycles": _validation.Integral(1),
        "alpha0": _validation.Real(0.0, 1.0, "right"),
        "n0": _validation.Real(0.0, math.inf, "neither"),
        "gamma": _validation.Real(0.0, 1.0, "left"),
        "e0": _validation.Real(0.0, math.inf, "left"),
        "e_min": _validation.Real(0.0, math.inf, "left"),
        "beta": _validation.Real(0.0, 1.0, "both"),
        "repetitions": _validation.Integral(1),
        "reward_unit": _validation.SHARED["reward_unit"],
        "temperature_schedule": _validation.Options(("state", "cycle")),
        "l_required": _validation.NoneOr(_validation.Real(0.0, math.inf, "neither")),
    }

    def __init__(
        self,
        *,
        cycles: int = 2500,
        alpha0: float = 1.0,
        n0: float = 1.0,
        gamma: float = 0.9,
        e0: float = 0.9,
        e_min: float = 0.0,
        beta: float = 0.9,
        repetitions: int = 1,
        reward_unit: str = "m",
        temperature_schedule: str = "state",
        l_required: float | None = None,
    ) -> None:
        self.cycles = cycles
        self.alpha0 = alpha0
        self.n0 = n0
        self.gamma = gamma
        self.e0 = e0
        self.e_min = e_min
        self.beta = beta
        self.repetitions = repetitions
        self.reward_unit = reward_unit
        self.temperature_schedule = temperature_schedule
        self.l_required = l_required

    def validate(self) -> None:
        """The constraints, ``e_min <= e0``, and the work limits of :mod:`terrainkit.limits`
        (``cycles``, ``repetitions``) that hold whatever ``m`` is."""
        super().validate()
        check_at_most(
            "cycles", self.cycles, f"{self.name}: cycles = {self.cycles}", parameter="cycles"
        )
        check_at_most(
            "repetitions",
            self.repetitions,
            f"{self.name}: repetitions = {self.repetitions}",
            parameter="repetitions",
        )
        if self.e_min > self.e0:
            allowed = f"a float in [0, e0] = [0, {self.e0:g}]"
            raise ParameterError(
                _validation.message(self.name, "e_min", allowed, self.e_min), parameter="e_min"
            )

    def required_distance(self, model: WalkingModel) -> float:
        """``l_required`` (mm) for this model: the parameter, else the terrain's distance; a
        terrain without one (distance 0: no start distance and no obstacle) cuts nothing."""
        if self.l_required is not None:
            return float(self.l_required)
        distance = model.distance()
        return distance if distance > 0 else math.inf

    def updates(self, m: int) -> int:
        """The most Q-updates a walk of ``m`` actions learns with: ``cycles × m ×
        repetitions`` (cycles end early at ``l_required`` or where the walker is stuck)."""
        return int(self.cycles) * int(m) * int(self.repetitions)

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        work = self.updates(m)
        check_at_most(
            "learning-updates",
            work,
            f"{self.name}: cycles × m × repetitions = {self.cycles} × {m} × "
            f"{self.repetitions} = {work:,} Q-updates",
        )
        q_table, curve, _ = self._learn(model, m, self.required_distance(model), seed, progress)
        actions, advances = _greedy(model, q_table, m)
        best = max(curve)
        return self._result(
            model,
            m,
            seed,
            actions,
            advances,
            cycles=self.cycles,
            cycles_to_max=curve.index(best) + 1,
            learning_curve=tuple(curve),
        )

    def _learn(
        self,
        model: WalkingModel,
        m: int,
        l_required: float,
        seed: int | None,
        progress: Progress | None,
        trace: list[tuple[int, int, int, float, float, float, float, float]] | None = None,
        *,
        compiled: bool | None = None,
    ) -> tuple[dict[int, list[float]], list[float], int]:
        """Run the learning cycles; return the Q-table (observation -> row; observations never
        updated may be missing, and read as all zeros), the curve and the number of Q-updates.

        ``compiled``: ``None`` (default) runs the compiled kernel when numba runs here and it
        is worth loading (:func:`planner._qkernel.worth_loading`), else the
        reference; ``True``/``False`` force one. Both give the same numbers bit for bit.
        ``trace`` (for tests) receives one ``(state, action, next state, c, max Q', alpha,
        Q before, Q after)`` per update; it runs the reference.
        """
        if compiled is None:
            steps = self.cycles * m * self.repetitions
            compiled = (
                trace is None
                and _qkernel.worth_loading(steps)
                and _qkernel.compiled_kernel() is not None
            )
        if compiled:
            if trace is not None:
                raise ValueError("trace is recorded by the reference implementation only")
            return _qkernel.learn(self, model, m, l_required, seed, progress)
        return self._learn_reference(model, m, l_required, seed, progress, trace)

    def _learn_reference(
        self,
        model: WalkingModel,
        m: int,
        l_required: float,
        seed: int | None,
        progress: Progress | None,
        trace: list[tuple[int, int, int, float, float, float, float, float]] | None = None,
    ) -> tuple[dict[int, list[float]], list[float], int]:
        """:meth:`_learn` in plain Python: the reference the compiled kernel is tested against."""
        n_actions = len(model.actions)
        unit = model.resolution / (1000.0 if self.reward_unit == "m" else 1.0)
        gamma = float(self.gamma)
        alpha0 = float(self.alpha0)
        n0 = float(self.n0)
        e0, e_min, beta = float(self.e0), float(self.e_min), float(self.beta)
        by_state = self.temperature_schedule == "state"
        repetitions = int(self.repetitions)
        required = l_required / model.resolution - 1e-9

        rng = np.random.default_rng(seed)
        randoms: list[float] = []
        r_next = 0

        q_table: dict[int, list[float]] = {}
        counts: dict[int, list[int]] = {}
        visits: dict[int, list[int]] = {}
        # Per model state: (actions, next states, rewards, advances, Q row, count row, visits,
        # a C-level getter of the row's values of the available actions). A state with one
        # action gets itemgetter(a, a): max() of its pair is that action's value.
        table: list[tuple | None] = []
        transitions = model._moves  # advances in grid ticks
        observation = model.observation

        def entry(sid: int) -> tuple:
            while len(table) <= sid:
                table.append(None)
            acts, nexts, advances = transitions(sid)
            oid = observation(sid)
            row = q_table.get(oid)
            if row is None:
                row = q_table[oid] = [0.0] * n_actions
                counts[oid] = [0] * n_actions
                visits[oid] = [0]
            if len(acts) > 1:
                getter = itemgetter(*acts)
            elif acts:
                getter = itemgetter(acts[0], acts[0])
            else:
                getter = None
            built = (
                acts,
                nexts,
                tuple(a * unit for a in advances),
                advances,
                row,
                counts[oid],
                visits[oid],
                getter,
            )
            table[sid] = built
            return built

        curve: list[float] = []
        updates = 0
        start = model.start
        e_cycle = e0
        every = max(1, self.cycles // 100)
        for cycle in range(self.cycles):
            sid = start
            walked = 0
            steps = 0
            while steps < m and walked < required:
                ent = table[sid] if sid < len(table) else None
                if ent is None:
                    ent = entry(sid)
                acts, nexts, rewards, advances, row, count, seen, getter = ent
                k = len(acts)
                if not k:
                    break
                for _ in range(repetitions):
                    if by_state:
                        e = temperature(e0, e_min, beta, seen[0])
                        seen[0] += 1
                    else:
                        e = e_cycle
                    if k == 1:
                        j = 0
                    else:
                        if r_next == len(randoms):
                            randoms = rng.random(_qkernel.BLOCK).tolist()
                            r_next = 0
                        u = randoms[r_next]
                        r_next += 1
                        cumulative = list(accumulate(weights(getter(row), e)))
                        # The first action whose cumulative weight exceeds u * total.
                        j = bisect_right(cumulative, u * cumulative[-1])
                        if j == k:
                            j = k - 1
                    a = acts[j]
                    nxt = nexts[j]
                    ent2 = table[nxt] if nxt < len(table) else None
                    if ent2 is None:
                        ent2 = entry(nxt)
                    getter2 = ent2[7]
                    best = max(getter2(ent2[4])) if getter2 is not None else 0.0
                    n = count[a]
                    count[a] = n + 1
                    before = row[a]
                    alpha = learning_rate(alpha0, n0, n)
                    row[a] = before + alpha * (rewards[j] + gamma * best - before)
                    if trace is not None:
                        trace.append((sid, a, nxt, rewards[j], best, alpha, before, row[a]))
                walked += advances[j]
                sid = nxt
                steps += 1
            curve.append(walked * model.resolution)
            updates += steps
            e_cycle = e_min + beta * (e_cycle - e_min)
            if progress is not None and ((cycle + 1) % every == 0 or cycle + 1 == self.cycles):
                progress(cycle + 1, self.cycles)
        return q_table, curve, updates * repetitions


def _greedy(
    model: WalkingModel, q_table: dict[int, list[float]], m: int
) -> tuple[list[int], list[int]]:
    """Execute ``t* = argmax Q`` for ``m`` actions from the start (ties: the earlier action; an
    observation without a row reads as all zeros), by the model's one walk loop."""

    def greedy(k: int, sid: int, transitions: Transitions) -> int:
        row = q_table.get(model.observation(sid))
        if row is None:
            return 0
        values = [row[a] for a in transitions[0]]
        return values.index(max(values))

    walk = model.rollout(greedy, m)
    return list(walk.actions), list(walk.ticks)
