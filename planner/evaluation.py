"""The evaluator contract: the :class:`Evaluator` protocol and its result, :class:`Evaluation`.

An evaluator answers one question about a terrain: how far does a hexapod get in ``m`` actions,
and with which actions? Built-in evaluators derive from :class:`BaseEvaluator`, which stores
hyperparameters given as explicit keyword arguments and validates them when work starts.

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
from planner.model import WalkingModel
from terrainkit import _validation
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = [
    "DEFAULT_DETERMINISTIC",
    "BaseEvaluator",
    "Evaluation",
    "Evaluator",
    "Progress",
    "shared_model",
]

#: What an evaluator that does not say is taken to be: its result may depend on the seed. The
#: registry and :class:`BaseEvaluator` both use it.
DEFAULT_DETERMINISTIC = False

#: Called by learners as ``progress(cycles_done, cycles_total)``.
Progress = Callable[[int, int], None]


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
    """What the registry hands out: a named, parametrised ``evaluate``."""

    name: str

    @property
    def params(self) -> dict[str, Any]: ...

    def evaluate(
        self, terrain: Terrain, robot: Robot, m: int, seed: int | None = None
    ) -> Evaluation: ...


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
            A :class:`~planner.model.WalkingModel` of this terrain and robot to reuse.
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
