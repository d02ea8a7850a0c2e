"""The evaluator contract: the :class:`Evaluator` protocol and its result, :class:`Evaluation`.

An evaluator answers one question about a terrain: how far does a hexapod get in ``m`` actions,
and with which actions? Built-in evaluators derive from :class:`BaseEvaluator`, which stores
hyperparameters given as explicit keyword arguments and validates them when work starts.

Every host — ``terrainkit plan``, the study workers and the conformance checker — calls an
evaluator one way, :func:`call_evaluator`::

    evaluator.evaluate(terrain, robot, m, seed=seed, model=model, progress=progress)

passing only the keywords ``evaluate`` accepts (a minimal ``evaluate(terrain, robot, m,
seed=None)`` gets the seed alone), and checks what comes back (:func:`result_problem`): a bad
result is refused with :class:`~terrainkit.errors.EvaluatorError`, one line naming the plugin.
:func:`protocol_problem` says why an evaluator cannot be called at all.

Walks have exactly ``m`` actions, with one exception: a walk that reaches a state where the
evaluator has no action it may take (the robot is stuck, e.g. in front of an impassable
obstacle) ends there, with fewer actions. ``l_required`` only ends Q-learning's *learning*
cycles, never an evaluation's walk.
"""

from __future__ import annotations

import inspect
import math
import numbers
import threading
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

from planner.actions import Action
from planner.model import Rollout, WalkingModel
from planner.stops import Blockage
from terrainkit import _validation
from terrainkit.errors import EvaluatorError
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = [
    "DEFAULT_DETERMINISTIC",
    "HOST_KEYWORDS",
    "BaseEvaluator",
    "Evaluation",
    "Evaluator",
    "Progress",
    "accepted_keywords",
    "call_evaluator",
    "protocol_problem",
    "result_problem",
    "shared_model",
    "stop_of",
    "stop_reason",
]

#: What an evaluator that does not say is taken to be: its result may depend on the seed. The
#: registry and :class:`BaseEvaluator` both use it.
DEFAULT_DETERMINISTIC = False

#: Offered by a host as ``progress(done, total)``; an evaluator may call it (learners after
#: learning cycles) with ``0 <= done <= total``, or ignore it.
Progress = Callable[[int, int], None]

#: The keywords a host passes to ``evaluate`` (:func:`call_evaluator`), those of them that it
#: accepts, and nothing else.
HOST_KEYWORDS = ("seed", "model", "progress")


@dataclass(frozen=True)
class Evaluation:
    """What an evaluator found: the walked distance, the actions and their advances.

    Attributes
    ----------
    evaluator, m, seed
        Who evaluated, with how many actions, under which seed (``None``: unseeded).
    distance
        The walked distance (mm): the sum of ``advances``.
    actions
        The executed actions, each the tuple of swinging legs, e.g. ``("R1", "L2", "R3")``.
    advances
        The trunk advance of each action (mm).
    cycles, cycles_to_max, learning_curve
        For learners: learning cycles run; the first cycle (1-based) whose walk reached the
        run's largest distance; the walked distance of every cycle. ``None`` for others.
    params
        The hyperparameters used.
    """

    evaluator: str
    m: int
    seed: int | None
    distance: float
    actions: tuple[Action, ...]
    advances: tuple[float, ...]
    cycles: int | None = None
    cycles_to_max: int | None = None
    learning_curve: tuple[float, ...] | None = field(default=None, repr=False)
    params: dict[str, Any] = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able plain data (the shape of ``terrainkit plan --format json``)."""
        return {
            "evaluator": self.evaluator,
            "m": self.m,
            "seed": self.seed,
            "distance": self.distance,
            "actions": [list(a) for a in self.actions],
            "advances": list(self.advances),
            "cycles": self.cycles,
            "cycles_to_max": self.cycles_to_max,
            "learning_curve": None if self.learning_curve is None else list(self.learning_curve),
            "params": {k: _plain(v) for k, v in self.params.items()},
        }


def _plain(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


@runtime_checkable
class Evaluator(Protocol):
    """What the registry hands out: a named, parametrised ``evaluate``.

    Attributes
    ----------
    name
        The registered name; the :class:`Evaluation` it returns carries it.
    params
        The hyperparameters in use (JSON-able values).

    Notes
    -----
    ``evaluate(terrain, robot, m, seed=None, *, model=None, progress=None)`` walks ``m``
    actions and returns an :class:`Evaluation`. Hosts pass those of the three keywords
    (:data:`HOST_KEYWORDS`) that it accepts, through :func:`call_evaluator`, which checks the
    result (:func:`result_problem`):

    ``seed``
        ``int`` or ``None``; the same seed must give the same result.
    ``model``
        A :class:`~planner.model.WalkingModel` of this terrain and robot (or ``None``): use it
        (its ``start``, ``available``, ``step``, ``transitions``; advances in mm) or ignore it.
    ``progress``
        ``None``, or a :data:`Progress` callable a learner may report to (the CLI shows a bar on
        a terminal); it must not change the result.

    Class attributes ``deterministic`` and ``learner`` (default ``False``) describe it to the
    registry.
    """

    name: str

    @property
    def params(self) -> dict[str, Any]: ...

    def evaluate(
        self,
        terrain: Terrain,
        robot: Robot,
        m: int,
        seed: int | None = None,
        *,
        model: WalkingModel | None = None,
        progress: Progress | None = None,
    ) -> Evaluation: ...


def accepted_keywords(evaluator: Any) -> tuple[str, ...]:
    """Which of :data:`HOST_KEYWORDS` ``evaluator.evaluate`` accepts by keyword (all of them
    when it takes ``**kwargs`` or has no signature to inspect).

    Examples
    --------
    >>> class Minimal:
    ...     name = "minimal"
    ...     def evaluate(self, terrain, robot, m, seed=None): ...
    >>> accepted_keywords(Minimal())
    ('seed',)
    """
    try:
        signature = inspect.signature(evaluator.evaluate)
    except (TypeError, ValueError):  # a builtin without a signature: pass everything
        return HOST_KEYWORDS
    parameters = signature.parameters.values()
    if any(p.kind is p.VAR_KEYWORD for p in parameters):
        return HOST_KEYWORDS
    taken = {p.name for p in parameters if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    return tuple(k for k in HOST_KEYWORDS if k in taken)


def protocol_problem(evaluator: Any) -> str | None:
    """What keeps ``evaluator`` from being called the way hosts call it, or ``None``.

    Checks that it has a ``name`` and a callable ``evaluate`` that can be called as
    ``evaluate(terrain, robot, m)``; of :data:`HOST_KEYWORDS` it gets those it accepts
    (:func:`accepted_keywords`), each of which needs a default.

    Examples
    --------
    >>> class Minimal:
    ...     name = "minimal"
    ...     def evaluate(self, terrain, robot, m, seed=None): ...
    >>> protocol_problem(Minimal()) is None
    True
    >>> class TwoArguments:
    ...     name = "two"
    ...     def evaluate(self, terrain, robot): ...
    >>> protocol_problem(TwoArguments())
    'evaluate(terrain, robot, m) must work with every keyword left out (too many positional \
arguments)'
    """
    if not isinstance(getattr(evaluator, "name", None), str):
        return "it has no str attribute 'name'"
    evaluate = getattr(evaluator, "evaluate", None)
    if not callable(evaluate):
        return "it has no evaluate() method"
    try:
        signature = inspect.signature(evaluate)
    except (TypeError, ValueError):  # a builtin without a signature: trust it
        return None
    try:
        signature.bind(None, None, 0)
    except TypeError as exc:
        return f"evaluate(terrain, robot, m) must work with every keyword left out ({exc})"
    return None


def call_evaluator(
    evaluator: Evaluator,
    terrain: Terrain,
    robot: Robot,
    m: int,
    *,
    seed: int | None = None,
    model: WalkingModel | None = None,
    progress: Progress | None = None,
    check: bool = True,
) -> Evaluation:
    """Run ``evaluator`` the one way every host does and check its result.

    ``terrain, robot, m`` go positionally, and those of :data:`HOST_KEYWORDS` that ``evaluate``
    accepts (:func:`accepted_keywords`) by keyword. ``terrainkit plan``, the study workers and
    :func:`~planner.checker.check_evaluator` all call through here, so what the checker approves
    is what the hosts run. ``check=False`` skips :func:`result_problem`: for a host that keeps
    whatever comes back as data (the study records a walk the model cannot take with its
    ``walk_error``).

    Raises
    ------
    EvaluatorError
        ``evaluate`` cannot be called (:func:`protocol_problem`), or what it returned is not a
        walk of the model (:func:`result_problem`); one line naming the evaluator.
    """
    problem = protocol_problem(evaluator)
    if problem is not None:
        raise _refusal(evaluator, "cannot be used", problem)
    given = {"seed": seed, "model": model, "progress": progress}
    keywords = {k: given[k] for k in accepted_keywords(evaluator)}
    result = evaluator.evaluate(terrain, robot, m, **keywords)
    if model is None or model.terrain is not terrain or model.robot != robot:
        model = shared_model(terrain, robot)
    problem = result_problem(result, model, m) if check else None
    if problem is not None:
        raise _refusal(evaluator, "returned a bad result", problem)
    return result


def _refusal(evaluator: Any, what: str, problem: str) -> EvaluatorError:
    """``evaluator 'name' (module:Class) WHAT: PROBLEM``, with ``reason`` = ``problem``."""
    kind = type(evaluator)
    who = f"{getattr(evaluator, 'name', '?')!r} ({kind.__module__}:{kind.__qualname__})"
    error = EvaluatorError(f"evaluator {who} {what}: {problem}")
    error.reason = problem  # type: ignore[attr-defined]
    return error


#: How far (mm) a reported advance or distance may be from the model's replay of the walk.
TOLERANCE_MM = 1e-9


def result_problem(result: Any, model: WalkingModel, m: int) -> str | None:
    """What is wrong with ``result`` as an evaluation of ``m`` actions on ``model``, or ``None``.

    It must be an :class:`Evaluation` for ``m``; its actions tuples of leg names from the
    model's action set (:attr:`~planner.model.WalkingModel.actions`), each available where it
    was taken; its advances those of the model's replay of the actions (within
    :data:`TOLERANCE_MM`); its distance finite and their sum; fewer than ``m`` actions only
    when the walk ends where no action is available (stuck).
    """
    try:
        return _result_problem(result, model, m)
    except Exception as exc:  # junk fields (say actions=None) that the checks cannot read
        return f"the result cannot be checked ({type(exc).__name__}: {' '.join(str(exc).split())})"


def _result_problem(result: Any, model: WalkingModel, m: int) -> str | None:
    if not isinstance(result, Evaluation):
        return f"{type(result).__name__}, not a planner.Evaluation"
    for member in ("actions", "advances"):
        if not isinstance(getattr(result, member), tuple | list):
            return f"{member} is {getattr(result, member)!r}, not a tuple"
    if result.m != m:
        return f"the result is for m = {result.m}, asked for m = {m}"
    actions, advances = tuple(result.actions), tuple(result.advances)
    if len(actions) > m:
        return f"{len(actions)} actions for m = {m}"
    if len(actions) != len(advances):
        return f"{len(actions)} actions but {len(advances)} advances"
    for k, action in enumerate(actions, 1):
        if not isinstance(action, tuple) or not all(isinstance(leg, str) for leg in action):
            return (
                f"action {k} is {action!r}, not a tuple of leg names such as ('R1', 'L2', "
                "'R3'); an index i into the model's action set is model.actions[i]"
            )
        if action not in model.action_index:
            return f"action {k} {action} is not static-stable (not in model.actions)"
    for k, advance in enumerate(advances, 1):
        if not _finite(advance):
            return f"advance {k} is {advance!r}, not a finite number of mm"
    if not _finite(result.distance):
        return f"distance is {result.distance!r}, not a finite number of mm"
    sid = model.start
    for k, (action, advance) in enumerate(zip(actions, advances, strict=True), 1):
        step = model.step(sid, action)
        if step is None:
            return f"action {k} {action} is unavailable where it was taken"
        sid, model_advance = step
        if abs(model_advance - advance) > TOLERANCE_MM:
            return f"action {k} advanced {advance}, the model says {model_advance}"
    total = math.fsum(advances)
    if abs(total - result.distance) > TOLERANCE_MM:
        return f"advances sum to {total}, distance is {result.distance}"
    if len(actions) < m and model.available(sid):
        return f"walk ended after {len(actions)} of {m} actions with actions still available"
    return None


def _finite(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


class BaseEvaluator:
    """Stores keyword hyperparameters; validates them (and ``m``, ``seed``) at evaluate time.

    Subclasses declare ``name``, ``deterministic``, ``learner``, ``constraints`` (parameter
    name -> constraint from :mod:`terrainkit._validation`) and implement :meth:`_evaluate`.
    ``deterministic`` defaults to :data:`DEFAULT_DETERMINISTIC`.
    """

    name: ClassVar[str] = "base"
    deterministic: ClassVar[bool] = DEFAULT_DETERMINISTIC
    learner: ClassVar[bool] = False
    constraints: ClassVar[Mapping[str, Any]] = {}

    def __init__(self) -> None:
        """No hyperparameters; evaluators with some take them as keyword-only arguments."""

    @classmethod
    def parameter_defaults(cls) -> dict[str, Any]:
        """Hyperparameter names and defaults, from the constructor's keyword arguments."""
        signature = inspect.signature(cls.__init__)
        return {
            p.name: p.default
            for p in signature.parameters.values()
            if p.kind is inspect.Parameter.KEYWORD_ONLY
        }

    @property
    def params(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self.parameter_defaults()}

    def __repr__(self) -> str:
        defaults = self.parameter_defaults()
        changed = ", ".join(
            f"{k}={v!r}" for k, v in self.params.items() if not _same(v, defaults[k])
        )
        return f"{type(self).__name__}({changed})"

    def validate(self) -> None:
        """Raise :class:`~terrainkit.errors.ParameterError` naming the first bad parameter."""
        _validation.validate(self.name, self.params, self.constraints)

    def evaluate(
        self,
        terrain: Terrain,
        robot: Robot,
        m: int,
        seed: int | None = None,
        *,
        model: WalkingModel | None = None,
        progress: Progress | None = None,
    ) -> Evaluation:
        """Walk ``m`` actions on ``terrain`` with ``robot``.

        Parameters
        ----------
        terrain, robot
            The map and the leg geometry.
        m
            The number of actions (the paper's predefined m).
        seed
            Seed of the evaluator's random generator (``numpy.random.default_rng``).
        model
            A :class:`~planner.model.WalkingModel` of this terrain and robot to reuse (one of
            another terrain or robot is not used).
        progress
            Learners call it as ``progress(cycles_done, cycles_total)``.
        """
        self.validate()
        _validation.check(self.name, "m", m, _validation.SHARED["m"])
        _validation.check(self.name, "seed", seed, _validation.SHARED["seed"])
        if model is None or model.terrain is not terrain or model.robot != robot:
            model = shared_model(terrain, robot)
        return self._evaluate(model, int(m), seed, progress)

    def _evaluate(
        self, model: WalkingModel, m: int, seed: int | None, progress: Progress | None
    ) -> Evaluation:
        raise NotImplementedError

    def _result(
        self,
        model: WalkingModel,
        m: int,
        seed: int | None,
        actions: list[int],
        advances: list[int],
        **learning: Any,
    ) -> Evaluation:
        q = model.resolution
        mm = tuple(a * q for a in advances)
        return Evaluation(
            evaluator=self.name,
            m=m,
            seed=seed,
            distance=float(sum(mm)),
            actions=tuple(model.actions[a] for a in actions),
            advances=mm,
            params=self.params,
            **learning,
        )


def stop_of(
    evaluation: Evaluation, model: WalkingModel, rollout: Rollout | None = None
) -> tuple[int, Blockage | None] | None:
    """Where and why a walk of fewer than ``m`` actions stopped, or ``None`` for a whole walk.

    ``(stopped_at, blockage)``: the 0-based index of the first action the walk could not take
    (the number of actions done) and :meth:`WalkingModel.blockage` of the state it ended in
    (``rollout``, the walk replayed on ``model``, made if not given); ``None`` as the blockage
    when an action was available there (an evaluator that stopped by itself).
    """
    done = len(evaluation.actions)
    if done >= evaluation.m:
        return None
    return done, model.blockage((rollout or model.replay(evaluation.actions)).end)


#: The reason of a walk that an evaluator ended while an action was still available.
STOPPED_ITSELF = "the evaluator stopped with actions available"


def stop_reason(blockage: Blockage | None) -> str:
    """The sentence of why a short walk stopped (:func:`stop_of`'s blockage)."""
    return STOPPED_ITSELF if blockage is None else str(blockage)


_shared = threading.local()
#: Terrains whose models each thread keeps (least recently used first out).
SHARED_MODELS = 8


def shared_model(terrain: Terrain, robot: Robot) -> WalkingModel:
    """The :class:`~planner.model.WalkingModel` of ``terrain`` and ``robot`` that evaluations in
    this thread share, for the :data:`SHARED_MODELS` terrain objects used most recently.

    A model only memoises (interned states, transitions), so sharing it changes no result; it
    saves recomputing the transitions when one terrain is evaluated many times, as studies do.
    Models are not shared between threads: interning is not thread-safe.
    """
    cache: OrderedDict[int, tuple[Terrain, dict[Robot, WalkingModel]]] | None = getattr(
        _shared, "models", None
    )
    if cache is None:
        cache = _shared.models = OrderedDict()
    key = id(terrain)
    entry = cache.get(key)
    if entry is None or entry[0] is not terrain:
        entry = cache[key] = (terrain, {})  # holding the terrain keeps its id from being reused
        while len(cache) > SHARED_MODELS:
            cache.popitem(last=False)
    cache.move_to_end(key)
    models = entry[1]
    model = models.get(robot)
    if model is None:
        model = models[robot] = WalkingModel(terrain, robot)
    return model


def _same(a: Any, b: Any) -> bool:
    try:
        return bool(a == b)
    except Exception:  # arrays and other values without a plain ==
        return a is b
