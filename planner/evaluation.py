"""The evaluator contract: the :class:`Evaluator` protocol and its result, :class:`Evaluation`.

An evaluator answers one question about a terrain: how far does a hexapod get in ``m`` actions,
and with which actions? Built-in evaluators derive from :class:`BaseEvaluator`, which stores
hyperparameters given as explicit keyword arguments and validates them when work starts.

Every host — ``terrainkit plan``, the study workers and the conformance checker — calls an
evaluator one way, :func:`call_evaluator`::

    evaluator.evaluate(terrain, robot, m, seed=seed, model=model, progress=progress)

so the protocol below is the whole truth: an evaluator that accepts these keywords (each with a
default) runs everywhere, and :func:`protocol_problem` says what is missing from one that does
not.

Walks have exactly ``m`` actions, with one exception: a walk that reaches a state where the
evaluator has no action it may take (the robot is stuck, e.g. in front of an impassable
obstacle) ends there, with fewer actions. ``l_required`` only ends Q-learning's *learning*
cycles, never an evaluation's walk.
"""

from __future__ import annotations

import inspect
import threading
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

from planner.actions import Action
from planner.model import Blockage, WalkingModel
from terrainkit import _validation
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = [
    "DEFAULT_DETERMINISTIC",
    "HOST_KEYWORDS",
    "BaseEvaluator",
    "Evaluation",
    "Evaluator",
    "Progress",
    "call_evaluator",
    "protocol_problem",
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

#: The keywords every host passes to ``evaluate`` (:func:`call_evaluator`), and nothing else.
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
    actions and returns an :class:`Evaluation`. Hosts always pass all three keywords
    (:data:`HOST_KEYWORDS`, through :func:`call_evaluator`), so each must be accepted:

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


def protocol_problem(evaluator: Any) -> str | None:
    """What keeps ``evaluator`` from being called the way hosts call it, or ``None``.

    Checks that it has a ``name`` and a callable ``evaluate`` that accepts ``terrain, robot, m``
    positionally and each of :data:`HOST_KEYWORDS` by keyword with a default.

    Examples
    --------
    >>> class Old:
    ...     name = "old"
    ...     params = {}
    ...     def evaluate(self, terrain, robot, m, seed=None): ...
    >>> protocol_problem(Old())
    "evaluate() takes no keyword 'model' (hosts call evaluate(terrain, robot, m, seed=..., \
model=..., progress=...); add model=None, progress=None)"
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
    parameters = signature.parameters.values()
    if any(p.kind is p.VAR_KEYWORD for p in parameters):
        taken = set(HOST_KEYWORDS)
    else:
        taken = {p.name for p in parameters if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    missing = [k for k in HOST_KEYWORDS if k not in taken]
    if missing:
        needed = ", ".join(f"{k}=None" for k in missing)
        return (
            f"evaluate() takes no keyword {missing[0]!r} (hosts call evaluate(terrain, robot, m, "
            f"seed=..., model=..., progress=...); add {needed})"
        )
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
) -> Evaluation:
    """Run ``evaluator`` the one way every host does: ``terrain, robot, m`` positionally and
    every keyword of :data:`HOST_KEYWORDS`, given or not.

    ``terrainkit plan``, the study workers and :func:`~planner.checker.check_evaluator` all call
    through here, so what the checker approves is what the hosts run.
    """
    return evaluator.evaluate(terrain, robot, m, seed=seed, model=model, progress=progress)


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


def stop_of(evaluation: Evaluation, model: WalkingModel) -> tuple[int, Blockage | None] | None:
    """Where and why a walk of fewer than ``m`` actions stopped, or ``None`` for a whole walk.

    ``(stopped_at, blockage)``: the 0-based index of the first action the walk could not take
    (the number of actions done) and :meth:`WalkingModel.blockage` of the state it ended in
    (replayed on ``model``); ``None`` as the blockage when an action was available there (an
    evaluator that stopped by itself, which the conformance checker refuses).
    """
    done = len(evaluation.actions)
    if done >= evaluation.m:
        return None
    return done, model.blockage(model.replay(evaluation.actions).end)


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
