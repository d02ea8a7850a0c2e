"""An evaluator conformance checker, in the spirit of Gymnasium's ``check_env``.

:func:`check_evaluator` runs one evaluator on a terrain and checks what every evaluator must
guarantee. The test suite runs it over every registered evaluator.
"""

from __future__ import annotations

import json
import math
from typing import Any

from planner.evaluation import Evaluation, Evaluator
from planner.model import WalkingModel
from planner.optimal import optimal_values
from planner.registry import evaluator_spec, get_evaluator
from terrainkit.robot import LEGS, Robot
from terrainkit.terrain import Terrain

__all__ = ["ConformanceError", "check_evaluator", "check_walk"]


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

    Checks: the result is an :class:`Evaluation` naming the evaluator, ``m`` and the seed;
    it is a legal walk (:func:`check_walk`); the same seed gives the same result (and so do
    different seeds for a deterministic evaluator); it never beats the exact optimum; learners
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
    evaluator: Evaluator = get_evaluator(name, **params)
    first = evaluator.evaluate(terrain, robot, m, seed=seeds[0])
    _require(isinstance(first, Evaluation), name, f"returned {type(first).__name__}")
    _require(first.evaluator == name, name, f"result names evaluator {first.evaluator!r}")
    _require(first.m == m and first.seed == seeds[0], name, "result has the wrong m or seed")
    check_walk(model, first, m)
    again = get_evaluator(name, **params).evaluate(terrain, robot, m, seed=seeds[0])
    _require(again == first, name, f"seed {seeds[0]} gave two different results")
    _require(again.to_dict() == first.to_dict(), name, "same seed, different to_dict()")
    other = evaluator.evaluate(terrain, robot, m, seed=seeds[1])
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
