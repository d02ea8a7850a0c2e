"""An evaluator conformance checker, in the spirit of Gymnasium's ``check_env``.

:func:`check_evaluator` runs one evaluator on a terrain and checks what every evaluator must
guarantee. It calls the evaluator exactly as the hosts do
(:func:`planner.evaluation.call_evaluator`, with progress reporting off as in a study or a pipe,
and on as on a terminal), so what it
approves runs under ``terrainkit plan`` and ``terrainkit study``. The test suite runs it over
every registered evaluator.

:func:`walk_problems` is the planner's check of a map for ``terrainkit validate --walk``
(registered under the entry-point group ``terrainkit.walk_checks``): where the exact optimum
gets stuck before the end of the map's path, and why.
"""

from __future__ import annotations

import json
import math
from typing import Any

from planner.evaluation import (
    Evaluation,
    Evaluator,
    call_evaluator,
    protocol_problem,
    shared_model,
)
from planner.model import WalkingModel
from planner.optimal import optimal_values
from planner.registry import _create, evaluator_spec
from planner.stops import Blockage
from terrainkit.errors import EvaluatorError
from terrainkit.problems import Problem
from terrainkit.robot import LEGS, Robot
from terrainkit.terrain import Terrain

__all__ = [
    "ConformanceError",
    "blocked_walk",
    "check_evaluator",
    "check_walk",
    "flat_actions",
    "walk_problems",
]


class ConformanceError(AssertionError):
    """An evaluator broke the evaluator contract; the message says how."""


def _require(condition: bool, name: str, message: str) -> None:
    if not condition:
        raise ConformanceError(f"{name}: {message}")


def check_walk(model: WalkingModel, result: Evaluation, m: int) -> None:
    """Check that an evaluation is a legal walk of the model.

    ``m`` actions (fewer only when the walk ends where no action is available), each a
    static-stable action available where it was taken, advances that the model reproduces and
    that sum to the distance, stance feet that stay put inside their workspaces, swinging feet
    that move forward at most ``max_crossing`` and land on free ground.
    """
    name = result.evaluator
    robot = model.robot
    _require(len(result.actions) == len(result.advances), name, "actions and advances differ")
    _require(len(result.actions) <= m, name, f"{len(result.actions)} actions for m = {m}")
    _require(
        math.isclose(sum(result.advances), result.distance, rel_tol=0, abs_tol=1e-9),
        name,
        f"advances sum to {sum(result.advances)}, distance is {result.distance}",
    )
    sid = model.start
    for k, (action, advance) in enumerate(zip(result.actions, result.advances, strict=True)):
        _require(
            action in model.action_index,
            name,
            f"action {k + 1} {action} is not static-stable",
        )
        before = model.feet(sid)
        trunk = model.trunk(sid)
        step = model.step(sid, action)
        _require(step is not None, name, f"action {k + 1} {action} is unavailable")
        assert step is not None
        nxt, model_advance = step
        _require(
            model_advance == advance,
            name,
            f"action {k + 1} advanced {advance}, the model says {model_advance}",
        )
        after = model.feet(nxt)
        for i, leg_value in enumerate(LEGS):
            leg = leg_value.name
            rear, front = robot.leg_workspace(leg_value)
            new_trunk = trunk + advance
            _require(
                rear + new_trunk - 1e-9 <= after[i] <= front + new_trunk + 1e-9,
                name,
                f"action {k + 1}: foot {leg} left its workspace",
            )
            if leg in action:
                travel = after[i] - before[i]
                _require(
                    0 < travel <= robot.max_crossing + 1e-9,
                    name,
                    f"action {k + 1}: foot {leg} travelled {travel} mm",
                )
                ids = model.intervals.foot_conflicts(leg_value.side, after[i])
                _require(not ids, name, f"action {k + 1}: foot {leg} landed on obstacle {ids}")
            else:
                _require(after[i] == before[i], name, f"action {k + 1}: stance foot {leg} moved")
        sid = nxt
    _require(
        math.isclose(model.trunk(sid), result.distance, rel_tol=0, abs_tol=1e-9),
        name,
        f"replayed walk ends at {model.trunk(sid)}, distance is {result.distance}",
    )
    if len(result.actions) < m:
        _require(
            not model.available(sid),
            name,
            f"walk ended after {len(result.actions)} of {m} actions with actions still available",
        )


def check_evaluator(
    name: str,
    terrain: Terrain,
    robot: Robot,
    m: int,
    *,
    params: dict[str, Any] | None = None,
    seeds: tuple[int, int] = (0, 1),
) -> Evaluation:
    """Run evaluator ``name`` and check the evaluator contract; return its first result.

    Checks: ``evaluate`` can be called as the hosts call it
    (:func:`~planner.evaluation.protocol_problem`); called so
    (:func:`~planner.evaluation.call_evaluator`, which also checks the result) it is an
    :class:`Evaluation` naming the evaluator, ``m`` and the seed; it is a legal walk
    (:func:`check_walk`); the same seed gives the same result, with progress reporting off or
    on and with a fresh or a used model (and so do different seeds for a deterministic
    evaluator); progress, when reported, is
    ``(done, total)`` integers with ``done`` rising to at most ``total``; it never beats the
    exact optimum; learners
    report their cycles, a learning curve with one entry per cycle and a ``cycles_to_max``
    that points at the curve's maximum, others report ``None``; ``to_dict()`` is JSON.

    An evaluator with an ``actions`` parameter whose default is ``None`` (a replay) gets the
    optimal walk's actions, and must then walk the optimal distance.

    Raises
    ------
    ConformanceError
        The first broken rule.
    """
    spec = evaluator_spec(name)
    model = WalkingModel(terrain, robot)
    best, best_actions, _ = optimal_values(model, m)
    optimum = best * model.resolution
    params = dict(params or {})
    if "actions" in spec.parameters and spec.parameters["actions"] is None:
        params.setdefault("actions", [model.actions[a] for a in best_actions])
        m = len(params["actions"])
    evaluator: Evaluator = _create(name, params)
    problem = protocol_problem(evaluator)
    _require(problem is None, name, f"does not follow the evaluator protocol: {problem}")
    # As a study worker and `terrainkit plan` off a terminal call it: progress off.
    first = _call(name, evaluator, terrain, robot, m, seeds[0], shared_model(terrain, robot))
    _require(isinstance(first, Evaluation), name, f"returned {type(first).__name__}")
    _require(first.evaluator == name, name, f"result names evaluator {first.evaluator!r}")
    _require(first.m == m and first.seed == seeds[0], name, "result has the wrong m or seed")
    check_walk(model, first, m)
    # As `terrainkit plan` on a terminal calls it: progress on; and a model nothing walked yet.
    reports: list[tuple[Any, Any]] = []
    again = _call(
        name,
        _create(name, params),
        terrain,
        robot,
        m,
        seeds[0],
        WalkingModel(terrain, robot),
        lambda done, total: reports.append((done, total)),
    )
    _require(again == first, name, f"seed {seeds[0]} gave two different results")
    _require(again.to_dict() == first.to_dict(), name, "same seed, different to_dict()")
    _check_progress(name, reports)
    other = _call(name, evaluator, terrain, robot, m, seeds[1], None)
    check_walk(model, other, m)
    if spec.deterministic:
        _require(
            (other.actions, other.advances) == (first.actions, first.advances),
            name,
            "declared deterministic, but another seed gave another walk",
        )
    for result in (first, other):
        _require(
            result.distance <= optimum + 1e-9,
            name,
            f"walked {result.distance} mm, more than the optimum {optimum} mm",
        )
    if "actions" in params and spec.parameters.get("actions", 0) is None:
        _require(first.distance == optimum, name, "replaying the optimal walk lost distance")
    if spec.learner:
        cycles, curve = first.cycles, first.learning_curve
        _require(isinstance(cycles, int) and cycles >= 1, name, f"cycles = {cycles!r}")
        _require(
            curve is not None and len(curve) == cycles,
            name,
            "learning_curve needs one walked distance per cycle",
        )
        assert curve is not None and cycles is not None
        ctm = first.cycles_to_max
        _require(
            isinstance(ctm, int) and 1 <= ctm <= cycles,
            name,
            f"cycles_to_max = {ctm!r}",
        )
        assert ctm is not None
        top = max(curve)
        _require(
            curve[ctm - 1] == top and top not in curve[: ctm - 1],
            name,
            "cycles_to_max is not the first cycle that reached the curve's maximum",
        )
        _require(
            all(0 <= d <= optimum + 1e-9 for d in curve),
            name,
            "a learning cycle walked more than the optimum",
        )
    else:
        _require(
            first.cycles is None and first.cycles_to_max is None and first.learning_curve is None,
            name,
            "a non-learner reports learning cycles",
        )
    json.dumps(first.to_dict())
    return first


def _call(
    name: str,
    evaluator: Evaluator,
    terrain: Terrain,
    robot: Robot,
    m: int,
    seed: int,
    model: WalkingModel | None,
    progress: Any = None,
) -> Evaluation:
    try:
        return call_evaluator(
            evaluator, terrain, robot, m, seed=seed, model=model, progress=progress
        )
    except EvaluatorError as exc:  # the hosts' own check of the result (result_problem)
        raise ConformanceError(f"{name}: {getattr(exc, 'reason', exc)}") from exc
    except TypeError as exc:  # most likely a keyword the protocol has and evaluate() lacks
        raise ConformanceError(
            f"{name}: called as the hosts call it (seed={seed}, model=..., "
            f"progress={'...' if progress else None}), evaluate() raised TypeError: {exc}"
        ) from exc


def _check_progress(name: str, reports: list[tuple[Any, Any]]) -> None:
    last = 0
    for done, total in reports:
        _require(
            all(isinstance(v, int) and not isinstance(v, bool) for v in (done, total)),
            name,
            f"progress({done!r}, {total!r}): done and total must be ints",
        )
        _require(
            last <= done <= total,
            name,
            f"progress({done}, {total}) after {last}: done must rise to at most total",
        )
        last = done


# --------------------------------------------------------------------------------------------
# terrainkit validate --walk

#: States of a dead end (the trunk fixed, feet only moving forward) explored before giving up.
_DEAD_END_STATES = 200_000


def flat_actions(robot: Robot, distance: float) -> int:
    """The number of actions the exact optimum needs on flat ground to walk ``distance`` mm
    with ``robot``: the ``m`` of ``terrainkit validate --walk``, so that the optimum over a
    map's path could cover it were nothing in the way.

    The flat optimum is computed (:func:`planner.optimal.optimal_values` on a map without
    obstacles), for m = 1, 2, ... until it reaches ``distance``.

    Examples
    --------
    >>> flat_actions(Robot(), 140.0)  # 0 mm, then 12 mm per action
    13
    """
    from terrainkit.io import load_terrain

    flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
    model = WalkingModel(flat, robot)
    m = 1
    while optimal_values(model, m)[0] * model.resolution < distance:
        m += 1
    return m


def _dead_end(model: WalkingModel, sid: int) -> int | None:
    """A state without actions that ``sid`` leads to, if no walk from ``sid`` ever advances
    the trunk (a dead end); ``None`` when one does (or the search gives up)."""
    seen = {sid}
    queue = [sid]
    stuck = None
    for state in queue:
        acts, nexts, ticks = model._moves(state)
        if any(ticks):
            return None
        if not acts and stuck is None:
            stuck = state
        for nxt in nexts:
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
        if len(seen) > _DEAD_END_STATES:
            return None
    return stuck


def blocked_walk(model: WalkingModel, distance: float) -> tuple[int, float, Blockage] | None:
    """Where the exact optimum over a path of ``distance`` mm is blocked: ``(m, u, blockage)``
    for the least ``m`` whose optimal walk ends, short of ``distance``, in a dead end (no
    walk from its last state ever advances the trunk), or ``None``.

    The optimum is computed for m = 1, 2, ... up to :func:`flat_actions` (the actions the
    path takes on flat ground); each is cheap while the walk advances, and the search stops at
    the first dead end, before the optimum would shuffle its feet there for the remaining
    actions (which costs it more than all the rest).
    """
    q = model.resolution
    for m in range(1, flat_actions(model.robot, distance) + 1):
        ticks, actions, _ = optimal_values(model, m)
        if ticks * q >= distance:
            return None
        end = model.replay(actions).end
        stuck = _dead_end(model, end)
        blockage = None if stuck is None else model.blockage(stuck)
        if blockage is not None:  # a state without actions always has one
            return m, ticks * q, blockage
    return None


def walk_problems(terrain: Terrain, robot: Robot, distance: float | None = None) -> list[Problem]:
    """The ``walk-blocked`` finding of ``terrainkit validate --walk``: where the exact optimum
    gets stuck before the end of the map's path (``distance``, default the classification's),
    with the legs and obstacles that block it (:meth:`WalkingModel.blockage`); empty when it
    is not blocked. A map whose path has errors (a start foot on an obstacle, ...) is not
    walked (the path checks report it)."""
    from terrainkit.classify import survey

    measured = survey(terrain, robot)
    if any(p.severity == "error" for p in measured.classify(distance).findings):
        return []
    path = float(measured.default_distance if distance is None else distance)
    found = blocked_walk(shared_model(terrain, robot), path)
    if found is None:
        return []
    m, u, blockage = found
    first = blockage.obstacles[0].ids[0] if blockage.obstacles else None
    message = (
        f"the exact optimum of {m} actions stops at u = {u:g} mm of the {path:g} mm path "
        f"(no walk from there advances the trunk): {blockage}"
    )
    index = None
    if first is not None and first in terrain.ids:
        index = terrain.indices[terrain.ids.index(first)]
    return [Problem.of("walk-blocked", message, index, first)]
