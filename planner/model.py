"""The walking model: feet in their leg workspaces, actions that swing legs, trunk advances.

Everything is measured along the walking direction ``u`` (mm, walking frame of the terrain, the
trunk centre at ``u = 0`` at the start) on a grid of ``resolution`` mm, so that states are exact
integer tuples that can be interned, cached and compared. See ``docs/walking-model.md``.

A *state* is the trunk position ``T`` and the six foot positions ``f_i`` (ground positions of the
feet, in grid ticks). Leg ``i``'s workspace (LW) spans ``[T + a_i, T + b_i]`` (``a_i``, ``b_i``:
its rear and front ends relative to the trunk, from :meth:`terrainkit.robot.Robot.workspace`).

Executing an action (a set of swinging legs) from a state:

* stance feet stay where they are on the ground;
* the trunk advances by the largest ``l >= 0`` such that every stance foot stays inside its LW
  (``f_i >= T + l + a_i``) and every swinging foot can land on free ground (not inside any
  obstacle interval of its side, within the tolerance ``TOLERANCE`` of its ends) inside its
  new LW ``[T + l + a_i, T + l + b_i]``, ahead of where it took off, with a ground travel of
  at most ``max_crossing``;
* each swinging foot lands as far forward as it can;
* no such ``l`` means the action is *unavailable* in that state. The reward is ``c = l``.

The observation used by learners is the paper's ``(p, r)``: ``r_i`` = how far the foot is behind
the front of its LW (0 = front, ``S`` = rear, in ticks; the paper's ``n_i = r_i / S``) and
``p_i`` = the longest step the leg could make now, trunk still, to free ground in its LW.

The expansion of a state (every action's advance and landings, and the observations) is
computed by :mod:`planner._model_kernel`, in pure Python or, once a model is large and numba
runs, compiled; both give the same integers (``tests/planner/test_model_equivalence.py``).

The module is longer than most: the model, its state interning and the one rollout loop that
every evaluator walks with are one idea, and splitting them would expose the state encoding.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from planner import _model_kernel, stops
from planner._model_kernel import CompiledExpander, Expander, Ground
from planner.actions import Action, action_set, format_action, format_actions
from planner.stops import Blockage
from terrainkit import _validation
from terrainkit.classify import Intervals, Survey, survey
from terrainkit.errors import ParameterError, TerrainFileError
from terrainkit.problems import listed
from terrainkit.robot import LEG_NAMES, LEGS, Robot
from terrainkit.terrain import Terrain

__all__ = [
    "DEFAULT_RESOLUTION",
    "Choice",
    "Rollout",
    "Step",
    "Transitions",
    "WalkingModel",
]

#: Grid of foot and trunk positions (mm). The paper's tables are whole millimetres.
DEFAULT_RESOLUTION = 1.0

_EPS = 1e-9

#: ``(actions, next states, advances in mm)`` of the available actions of one state
#: (:meth:`WalkingModel.transitions`).
Transitions = tuple[tuple[int, ...], tuple[int, ...], tuple[float, ...]]
#: The same in grid ticks (exact integers), the form the model caches and the evaluators
#: compute with (:meth:`WalkingModel._moves`).
_Moves = tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]
#: A rollout's decision: ``choose(k, sid, transitions)`` -> the position ``j`` in
#: ``transitions`` (:data:`Transitions`, advances in mm) of the action to take as the walk's
#: action ``k`` (0-based) from state ``sid``, or ``None`` to end the walk there.
Choice = Callable[[int, int, Transitions], "int | None"]


@dataclass(frozen=True)
class Rollout:
    """A walk from the model's start.

    Attributes
    ----------
    actions
        The executed actions (indices into :attr:`WalkingModel.actions`).
    advances
        Their trunk advances (mm).
    states
        The visited states: ``states[k]`` before action ``k``; one more than actions, the last
        is where the walk ended.
    ticks
        The advances in grid ticks (exact integers; ``advances[k] == ticks[k] * resolution``).
    """

    actions: tuple[int, ...]
    advances: tuple[float, ...]
    states: tuple[int, ...]
    ticks: tuple[int, ...]

    def __len__(self) -> int:
        return len(self.actions)

    @property
    def end(self) -> int:
        """The state the walk ended in."""
        return self.states[-1]


@dataclass(frozen=True)
class Step:
    """One executed action: what swung, how far the trunk advanced, where the feet were."""

    action: Action
    advance: float
    trunk_before: float
    trunk_after: float
    feet_before: tuple[float, ...]
    feet_after: tuple[float, ...]

    @property
    def swings(self) -> tuple[tuple[str, float, float], ...]:
        """``(leg, take-off u, landing u)`` of each swinging leg."""
        return tuple(
            (leg, self.feet_before[i], self.feet_after[i])
            for i, leg in enumerate(LEG_NAMES)
            if leg in self.action
        )


class WalkingModel:
    """The paper's six-legged walking model over one terrain for one robot.

    Parameters
    ----------
    terrain, robot
        The map (its start pose and obstacles) and the leg geometry; or a
        :class:`~terrainkit.classify.Survey` of both, and no robot. The obstacles are those of
        the survey (:func:`terrainkit.classify.survey`, measured once per terrain and robot).
    resolution
        Grid of positions (mm); robot dimensions that are not multiples of it are rounded
        inwards (workspaces never grow).
    actions
        The action set; ``None`` (default): :func:`planner.actions.action_set` of the robot.
        Other sets must be subsets of it (e.g. to study the paper's 15 states).

    Examples
    --------
    >>> from terrainkit import load_terrain
    >>> flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
    >>> model = WalkingModel(flat, Robot())
    >>> [s.advance for s in model.walk([("R1", "L2", "R3"), ("L1", "R2", "L3")])]
    [0.0, 12.0]
    """

    def __init__(
        self,
        terrain: Terrain | Survey,
        robot: Robot | None = None,
        *,
        resolution: float = DEFAULT_RESOLUTION,
        actions: Sequence[Sequence[str]] | None = None,
    ) -> None:
        self.survey = _survey_of(terrain, robot)
        self.terrain = self.survey.terrain
        self.robot = robot = self.survey.robot
        _validation.check(
            "WalkingModel", "resolution", resolution, _validation.SHARED["resolution"]
        )
        self.resolution = q = float(resolution)
        allowed = action_set(robot)
        self.actions: tuple[Action, ...] = allowed
        if actions is not None:
            self.actions = _chosen_actions(actions, allowed, robot)
        self.action_index: dict[Action, int] = {a: i for i, a in enumerate(self.actions)}
        workspaces = [robot.leg_workspace(leg) for leg in LEGS]
        self.rear = tuple(math.ceil(rear / q - _EPS) for rear, _ in workspaces)
        self.front = tuple(math.floor(front / q + _EPS) for _, front in workspaces)
        self.span = tuple(b - a for a, b in zip(self.rear, self.front, strict=True))
        if min(self.span) <= 0:
            raise ParameterError(
                _validation.message(
                    "WalkingModel",
                    "resolution",
                    f"a float in (0, inf) that leaves room in a {robot.max_step:g} mm workspace",
                    resolution,
                ),
                parameter="resolution",
            )
        self.crossing = math.floor(robot.max_crossing / q + _EPS)
        origin = min(self.rear) - self.crossing - 2
        intervals = self.intervals
        self._ground = {
            side: Ground(intervals.side(side).starts, intervals.side(side).ends, q, origin)
            for side in ("left", "right")
        }
        self._leg_ground = tuple(self._ground[leg.side] for leg in LEGS)
        self._masks = tuple(
            tuple(i for i, leg in enumerate(LEG_NAMES) if leg in action) for action in self.actions
        )
        self._expander = Expander(
            self.rear, self.front, self.crossing, self._leg_ground, self._masks
        )
        # The compiled expansion, once this model has expanded enough states in pure Python
        # and loading it pays (_model_kernel.worth_loading); None: not yet, or unavailable.
        self._compiled: CompiledExpander | None = None
        self._python_expansions = 0
        self._check_start()
        self._states: list[tuple[int, ...]] = []
        self._state_ids: dict[tuple[int, ...], int] = {}
        self._transitions: list[_Moves | None] = []
        self._observations: list[int] = []
        self._observation_ids: dict[tuple[int, ...], int] = {}
        self.start: int = self._intern((0, *self.rear))

    @property
    def intervals(self) -> Intervals:
        """The obstacle intervals the model walks over (``survey.intervals``)."""
        return self.survey.intervals

    # ---------------------------------------------------------------- construction helpers

    def _check_start(self) -> None:
        conflicts = list(self.survey.start_conflicts)
        for i, leg in enumerate(LEGS):
            tick = self.rear[i]
            if self._leg_ground[i].prev_free(tick) != tick and not any(
                c[0] == leg.name for c in conflicts
            ):
                ids = self.intervals.foot_conflicts(leg.side, tick * self.resolution)
                conflicts.append((leg.name, ids))
        if conflicts:
            leg_name, ids = conflicts[0]
            names = listed(repr(i) if isinstance(i, str) else str(i) for i in ids)
            raise TerrainFileError(
                self.terrain.source,
                f"start: foot {leg_name} at the rear of its leg workspace stands on obstacle "
                f"{names} (move the start or the obstacle)",
                code="start-on-obstacle",
            )

    def _intern(self, state: tuple[int, ...]) -> int:
        sid = self._state_ids.get(state)
        if sid is None:
            sid = self._add(state, self._observe(state))
        return sid

    def _add(self, state: tuple[int, ...], observed: tuple[int, ...]) -> int:
        """Intern a new ``state`` whose observation is ``observed`` (:meth:`_observe`)."""
        sid = len(self._states)
        self._state_ids[state] = sid
        self._states.append(state)
        self._transitions.append(None)
        oid = self._observation_ids.get(observed)
        if oid is None:
            oid = len(self._observation_ids)
            self._observation_ids[observed] = oid
        self._observations.append(oid)
        return sid

    def _observe(self, state: tuple[int, ...]) -> tuple[int, ...]:
        return self._expander.observe(state)

    # ---------------------------------------------------------------- the dynamics

    def transitions(self, sid: int) -> Transitions:
        """``(actions, next states, advances)`` of every available action of state ``sid``, in
        action order: indices into :attr:`actions`, state ids, trunk advances in mm.

        Examples
        --------
        >>> from terrainkit import load_terrain
        >>> flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
        >>> model = WalkingModel(flat, Robot(), resolution=0.5)
        >>> tripod = model.action_index[("R1", "L2", "R3")]
        >>> after = model.step(model.start, tripod)[0]
        >>> acts, nexts, advances = model.transitions(after)
        >>> advances[acts.index(model.action_index[("L1", "R2", "L3")])]
        12.0
        """
        acts, nexts, ticks = self._moves(sid)
        q = self.resolution
        return acts, nexts, tuple(t * q for t in ticks)

    def _moves(self, sid: int) -> _Moves:
        """:meth:`transitions` with the advances in grid ticks (exact integers), computed once
        per state: what the evaluators sum and compare."""
        cached = self._transitions[sid]
        if cached is not None:
            return cached
        compiled = self._compiled_expander()
        if compiled is None:
            acts, states, advances = self._expander.expand(self._states[sid])
            intern = self._intern
            nexts = [intern(state) for state in states]
        else:
            rows = compiled.expand(self._states[sid])
            ids, add, split = self._state_ids, self._add, compiled.split
            acts, nexts, advances = [], [], []
            for row in rows:
                acts.append(row[0])
                advances.append(row[1])
                state = tuple(row[2:split])
                nxt = ids.get(state)
                nexts.append(add(state, tuple(row[split:])) if nxt is None else nxt)
        cached = (tuple(acts), tuple(nexts), tuple(advances))
        self._transitions[sid] = cached
        return cached

    def _advances(self, sid: int) -> tuple[int, ...] | list[int]:
        """The advances (ticks) of :meth:`_moves` without interning the states they lead to
        (for a search's last layer, where only the advances count)."""
        cached = self._transitions[sid]
        if cached is not None:
            return cached[2]
        compiled = self._compiled_expander()
        if compiled is None:
            return self._expander.expand(self._states[sid])[2]
        return [row[1] for row in compiled.expand(self._states[sid])]

    def _compiled_expander(self) -> CompiledExpander | None:
        """The compiled expansion of this model's states, or ``None``: pure Python, while the
        model is small (or for good, where the kernel cannot run). Same states either way."""
        if self._compiled is None and self._python_expansions >= 0:
            self._python_expansions += 1
            if _model_kernel.worth_loading(self._python_expansions):
                self._compiled = CompiledExpander.build(self._expander)
                self._python_expansions = -1  # decided
        return self._compiled

    def step(self, sid: int, action: int | Sequence[str]) -> tuple[int, float] | None:
        """Execute ``action`` (index into :attr:`actions`, or leg names) from state ``sid``:
        ``(next state, advance in mm)``, or ``None`` when it is unavailable there."""
        a = self._index(action, "WalkingModel.step")
        acts, nexts, advances = self._moves(sid)
        try:
            k = acts.index(a)
        except ValueError:
            return None
        return nexts[k], advances[k] * self.resolution

    def available(self, sid: int) -> tuple[Action, ...]:
        """The actions available in state ``sid``."""
        return tuple(self.actions[a] for a in self._moves(sid)[0])

    def rollout(self, choose: Choice, m: int, start: int | None = None) -> Rollout:
        """Walk up to ``m`` actions from the start (or ``start``), letting ``choose`` pick each.

        This is the one walk loop: the baselines, the optimum's reconstruction and learners'
        greedy walks are each a ``choose``. At each step ``k`` (0-based) from state ``sid`` the
        loop calls ``choose(k, sid, (actions, next states, advances))`` with the state's
        available actions (:meth:`transitions`, advances in mm) and takes the one at the
        position it returns.
        The walk ends after ``m`` actions, in a state with no available action (stuck), or
        where ``choose`` returns ``None``.

        Examples
        --------
        A learner's greedy walk over its Q table (ties: the earlier action), with no state
        lookups beyond one dict access per step::

            def greedy(k, sid, transitions):
                row = q_table.get(model.observation(sid))
                if row is None:
                    return 0
                values = [row[a] for a in transitions[0]]
                return values.index(max(values))

            walk = model.rollout(greedy, m)

        The tripods in turn on flat ground: the first only lifts three feet to the front of
        their workspaces, every later one carries the trunk a whole workspace (12 mm):

        >>> from terrainkit import load_terrain
        >>> flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
        >>> model = WalkingModel(flat, Robot())
        >>> tripods = [model.action_index[t] for t in (("R1", "L2", "R3"), ("L1", "R2", "L3"))]
        >>> walk = model.rollout(lambda k, sid, options: options[0].index(tripods[k % 2]), 3)
        >>> walk.advances, len(walk.states)
        ((0.0, 12.0, 12.0), 4)
        """
        sid = self.start if start is None else start
        actions: list[int] = []
        ticks: list[int] = []
        states = [sid]
        moves, transitions = self._moves, self.transitions
        for k in range(m):
            options = moves(sid)
            if not options[0]:
                break
            j = choose(k, sid, transitions(sid))
            if j is None:
                break
            actions.append(options[0][j])
            ticks.append(options[2][j])
            sid = options[1][j]
            states.append(sid)
        q = self.resolution
        return Rollout(tuple(actions), tuple(t * q for t in ticks), tuple(states), tuple(ticks))

    def replay(self, actions: Iterable[int | Sequence[str]], start: int | None = None) -> Rollout:
        """:meth:`rollout` of a given sequence of actions (indices into :attr:`actions`, or leg
        names) from the start (or ``start``); raise :class:`~terrainkit.errors.ParameterError`
        at the first unavailable one."""
        wanted = [self._index(action, "WalkingModel.replay") for action in actions]

        def given(k: int, sid: int, transitions: Transitions) -> int:
            try:
                return transitions[0].index(wanted[k])
            except ValueError:
                raise self._unavailable(k, wanted[k], sid) from None

        result = self.rollout(given, len(wanted), start)
        if len(result) < len(wanted):  # stuck: no action at all was available
            raise self._unavailable(len(result), wanted[len(result)], result.end)
        return result

    def walk(self, actions: Iterable[int | Sequence[str]], start: int | None = None) -> list[Step]:
        """:meth:`replay` ``actions`` and describe each executed one as a :class:`Step` (mm)."""
        result = self.replay(actions, start)
        states = result.states
        return [
            Step(
                self.actions[a],
                advance,
                self.trunk(before),
                self.trunk(after),
                self.feet(before),
                self.feet(after),
            )
            for a, advance, before, after in zip(
                result.actions, result.advances, states, states[1:], strict=False
            )
        ]

    def _unavailable(self, k: int, a: int, sid: int) -> ParameterError:
        return ParameterError(
            f"action {k + 1} ({format_action(self.actions[a])}) is not available "
            f"with the trunk at u = {self.trunk(sid):g} mm on {self.terrain.name}",
            parameter="actions",
        )

    def _index(self, action: int | Sequence[str], owner: str) -> int:
        if isinstance(action, int | np.integer) and not isinstance(action, bool):
            if 0 <= action < len(self.actions):
                return int(action)
        elif not isinstance(action, str) and isinstance(action, Sequence):
            order = {leg: i for i, leg in enumerate(LEG_NAMES)}
            key = tuple(sorted(action, key=lambda leg: order.get(leg, len(order))))
            found = self.action_index.get(key)
            if found is not None:
                return found
        allowed = (
            f"an int in [0, {len(self.actions) - 1}] or one of the actions "
            f"{format_actions(self.actions)} of robot {self.robot.name!r}"
        )
        raise ParameterError(
            _validation.message(owner, "action", allowed, action), parameter="action"
        )

    def blockage(self, sid: int) -> Blockage | None:
        """Why no action is available in state ``sid`` (``None`` when one is): each leg's
        reason (:func:`planner.stops.blockage`)."""
        return stops.blockage(self, sid)

    # ---------------------------------------------------------------- reading states

    def state(self, sid: int) -> tuple[int, ...]:
        """The raw state ``(T, f_R1, f_L1, ..., f_L3)`` in grid ticks."""
        return self._states[sid]

    def trunk(self, sid: int) -> float:
        """Trunk position (mm) in state ``sid``: the distance walked from the start."""
        return self._states[sid][0] * self.resolution

    def feet(self, sid: int) -> tuple[float, ...]:
        """Ground positions ``u`` (mm) of the feet R1, L1, R2, L2, R3, L3."""
        return tuple(f * self.resolution for f in self._states[sid][1:])

    def observation(self, sid: int) -> int:
        """Interned id of the paper's state ``(p, r)`` of ``sid`` (the Q-table key)."""
        return self._observations[sid]

    def observation_vector(self, sid: int) -> tuple[int, ...]:
        """``(p_R1 ... p_L3, r_R1 ... r_L3)`` in grid ticks."""
        return self._observe(self._states[sid])

    @property
    def n_states(self) -> int:
        """States discovered so far."""
        return len(self._states)

    def distance(self) -> float:
        """The terrain's path length ``l_required``: its start's distance, else up to the
        farthest obstacle (:attr:`terrainkit.classify.Survey.default_distance`)."""
        return float(self.survey.default_distance)


def _survey_of(terrain: Terrain | Survey, robot: Robot | None) -> Survey:
    if isinstance(terrain, Survey):
        if robot is not None and robot != terrain.robot:
            raise ParameterError(
                _validation.message("WalkingModel", "robot", "None or the survey's robot", robot),
                parameter="robot",
            )
        return terrain
    _validation.check("WalkingModel", "terrain", terrain, _TERRAIN)
    _validation.check("WalkingModel", "robot", robot, _validation.Instance(Robot))
    return survey(terrain, robot)


_TERRAIN = _validation.Custom(
    lambda value: isinstance(value, Terrain | Survey), "a Terrain or a Survey"
)


def _chosen_actions(
    actions: Sequence[Sequence[str]], allowed: tuple[Action, ...], robot: Robot
) -> tuple[Action, ...]:
    order = {leg: i for i, leg in enumerate(LEG_NAMES)}
    chosen: list[Action] = []
    for action in actions if isinstance(actions, Sequence) else [actions]:
        if isinstance(action, Sequence) and not isinstance(action, str):
            key = tuple(sorted(action, key=lambda leg: order.get(leg, len(order))))
            if key in allowed:
                chosen.append(key)
                continue
        raise ParameterError(
            _validation.message(
                "WalkingModel",
                "actions",
                f"None or a sequence of the actions {format_actions(allowed)} of robot "
                f"{robot.name!r}",
                actions,
            ),
            parameter="actions",
        )
    return tuple(dict.fromkeys(chosen))
