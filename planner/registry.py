"""The registry of evaluators: the built-ins plus every installed ``terrainkit.evaluators``
entry point, imported only when used.

A third-party package adds an evaluator without touching terrainkit by declaring, in its own
``pyproject.toml``::

    [project.entry-points."terrainkit.evaluators"]
    my-planner = "my_package.planner:MyEvaluator"

The target is called with the evaluator's keyword hyperparameters and must return an object
with ``name``, ``params`` and ``evaluate(terrain, robot, m, seed=None, *, model=None,
progress=None)`` (the protocol :class:`planner.evaluation.Evaluator`; hosts pass those of the
keywords that ``evaluate`` accepts, so ``evaluate(terrain, robot, m, seed=None)`` is enough, and
check what it returns; :func:`get_evaluator` refuses an evaluator that cannot be called so).
Class attributes ``deterministic`` and ``learner`` describe it (default ``False`` for both;
for ``deterministic`` that is :data:`planner.evaluation.DEFAULT_DETERMINISTIC`, the default of
:class:`~planner.evaluation.BaseEvaluator` too); its keyword arguments with defaults are its
parameters (or a classmethod ``parameter_defaults()``), and the first paragraph of its
docstring, without markup, is its description.

``register_env_with_gymnasium`` (:mod:`planner._gym_hook`, called by ``import planner``)
registers the Gymnasium environment id of :mod:`planner.env` once Gymnasium is imported,
without importing it.
"""

from __future__ import annotations

import difflib
import importlib
import inspect
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Any

from planner._gym_hook import register_env_with_gymnasium  # noqa: F401  (its home before)
from planner.evaluation import DEFAULT_DETERMINISTIC, Evaluator, protocol_problem
from planner.guest import said as _said
from terrainkit import _validation
from terrainkit.errors import EvaluatorError, EvaluatorNotFound, ParameterError, TerrainkitError

__all__ = [
    "ENTRY_POINT_GROUP",
    "EvaluatorSpec",
    "RegistrationWarning",
    "evaluator_names",
    "evaluator_spec",
    "get_evaluator",
    "register",
]

#: The entry-point group other packages register evaluators under.
ENTRY_POINT_GROUP = "terrainkit.evaluators"

_BUILTINS: dict[str, str] = {
    "qlearning": "planner.qlearning:QLearningEvaluator",
    "optimal": "planner.optimal:OptimalEvaluator",
    "tripod": "planner.baselines:TripodEvaluator",
    "random": "planner.baselines:RandomEvaluator",
    "replay": "planner.baselines:ReplayEvaluator",
}


class RegistrationWarning(UserWarning):
    """An evaluator name registered twice; the later registration replaces the earlier."""


@dataclass(frozen=True)
class EvaluatorSpec:
    """What the registry knows about an evaluator.

    Attributes
    ----------
    name
        The registered name (``terrainkit plan --evaluator NAME``).
    entry_point
        ``"module:attribute"`` of its factory (or the factory's qualified name).
    deterministic
        Whether its result ignores the seed.
    learner
        Whether it learns (and reports cycles and a learning curve).
    parameters
        Hyperparameter names and their defaults.
    description
        The first paragraph of its docstring (:func:`inspect.getdoc`), on one line, as plain
        text (no reStructuredText markup).
    origin
        ``"builtin"``, ``"entry point"`` or ``"register()"``.
    """

    name: str
    entry_point: str
    deterministic: bool
    learner: bool
    parameters: dict[str, Any] = field(hash=False)
    description: str
    origin: str


@dataclass
class _Registration:
    target: str | Callable[..., Evaluator]
    origin: str
    loaded: Callable[..., Evaluator] | None = None
    spec: EvaluatorSpec | None = None


_registry: dict[str, _Registration] = {}
_discovered = False


def register(
    name: str, entry_point: str | Callable[..., Evaluator], *, origin: str = "register()"
) -> None:
    """Register an evaluator factory under ``name``: a ``"module:attribute"`` string (imported
    when first used) or the factory itself. Registering a name twice warns and replaces."""
    _validation.check("register", "name", name, _NAME)
    _validation.check("register", "entry_point", entry_point, _ENTRY_POINT)
    _discover()
    _add(name, entry_point, origin)


_NAME = _validation.Custom(lambda value: isinstance(value, str) and bool(value), "a non-empty str")
_ENTRY_POINT = _validation.Custom(
    lambda value: callable(value) or (isinstance(value, str) and value.count(":") == 1),
    "a factory or a str 'module:attribute'",
)


def _add(name: str, target: str | Callable[..., Evaluator], origin: str) -> None:
    if not isinstance(name, str) or not name:
        raise ParameterError(f"evaluator name: must be a non-empty string; got {name!r}")
    if isinstance(target, str) and target.count(":") != 1:
        raise ParameterError(
            f"evaluator {name!r}: entry point must look like 'module:attribute'; got {target!r}"
        )
    if name in _registry:
        warnings.warn(
            f"evaluator {name!r} is registered twice ({_registry[name].origin}, then {origin}); "
            "the later registration replaces the earlier",
            RegistrationWarning,
            stacklevel=3,
        )
    _registry[name] = _Registration(target, origin)


def _discover() -> None:
    global _discovered
    if _discovered:
        return
    _discovered = True
    for name, target in _BUILTINS.items():
        _registry.setdefault(name, _Registration(target, "builtin"))
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        _add(ep.name, ep.value, "entry point")


def evaluator_names() -> list[str]:
    """Every registered evaluator name, sorted."""
    _discover()
    return sorted(_registry)


def _lookup(name: str) -> _Registration:
    _discover()
    try:
        return _registry[name]
    except KeyError:
        pass
    hint = difflib.get_close_matches(str(name), list(_registry), n=1, cutoff=0.5)
    suggestion = f" Did you mean {hint[0]!r}?" if hint else ""
    raise EvaluatorNotFound(
        f"no evaluator named {name!r}.{suggestion} Known: {', '.join(sorted(_registry))}"
    )


def _load(name: str, registration: _Registration) -> Callable[..., Evaluator]:
    if registration.loaded is None:
        target = registration.target
        if isinstance(target, str):
            module_name, attribute = target.split(":")
            try:
                module = importlib.import_module(module_name)
                target = getattr(module, attribute)
            except (ImportError, AttributeError) as exc:
                raise EvaluatorNotFound(
                    f"evaluator {name!r}: cannot load {registration.target!r} ({exc})"
                ) from exc
            except BaseException as exc:  # a plugin's module that fails while it is imported
                if isinstance(exc, KeyboardInterrupt):
                    raise
                raise EvaluatorError(
                    f"evaluator {name!r} ({registration.target}) failed at import: {_said(exc)}"
                ) from None
        registration.loaded = target
    return registration.loaded


def _parameters(factory: Callable[..., Any]) -> dict[str, Any]:
    defaults = getattr(factory, "parameter_defaults", None)
    if callable(defaults):
        return dict(defaults())
    signature = inspect.signature(factory)
    return {
        p.name: p.default
        for p in signature.parameters.values()
        if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is not p.empty
    }


def evaluator_spec(name: str) -> EvaluatorSpec:
    """The :class:`EvaluatorSpec` of a registered evaluator (imports it).

    Raises
    ------
    EvaluatorNotFound
        No such name (with a "did you mean" hint), or its entry point cannot be imported.

    Examples
    --------
    >>> spec = evaluator_spec("qlearning")
    >>> spec.learner, spec.parameters["cycles"], spec.parameters["gamma"]
    (True, 2500, 0.9)
    """
    registration = _lookup(name)
    if registration.spec is None:
        factory = _load(name, registration)
        try:
            registration.spec = _describe(name, registration, factory)
        except TerrainkitError:
            raise
        except Exception as exc:  # a plugin whose attributes or defaults fail when read
            raise EvaluatorError(
                f"evaluator {name!r} ({registration.target}) cannot be described: {_said(exc)}"
            ) from None
    return registration.spec


def _describe(name: str, registration: _Registration, factory: Callable[..., Any]) -> EvaluatorSpec:
    """The :class:`EvaluatorSpec` of a loaded factory (reads the plugin's attributes)."""
    target = registration.target
    doc = inspect.getdoc(factory) or ""
    return EvaluatorSpec(
        name=name,
        entry_point=target
        if isinstance(target, str)
        else f"{factory.__module__}:{getattr(factory, '__qualname__', factory)}",
        deterministic=bool(getattr(factory, "deterministic", DEFAULT_DETERMINISTIC)),
        learner=bool(getattr(factory, "learner", False)),
        parameters=_parameters(factory),
        description=plain_text(doc.split("\n\n")[0]) if doc else "",
        origin=registration.origin,
    )


#: reStructuredText and Markdown markup that a docstring's first line may carry.
_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`~?([^`<]*?)(?:\s*<[^>]*>)?`")
_LITERAL = re.compile(r"``(.+?)``|`([^`]+)`")
_EMPHASIS = re.compile(r"\*\*(.+?)\*\*|\*(\S(?:.*?\S)?)\*")


def plain_text(text: str) -> str:
    """``text`` (a docstring's summary) without markup, on one line: roles such as
    ``:func:`x``` become ``x``, literals and emphasis lose their marks.

    Examples
    --------
    >>> plain_text("Executes a given sequence; ``m`` must be its *length* (:func:`~a.b`).")
    'Executes a given sequence; m must be its length (b).'
    """
    text = _ROLE.sub(lambda match: match.group(1).rsplit(".", 1)[-1], text)
    text = _LITERAL.sub(lambda match: match.group(1) or match.group(2), text)
    text = _EMPHASIS.sub(lambda match: match.group(1) or match.group(2), text)
    return " ".join(text.split())


def get_evaluator(name: str, **params: Any) -> Evaluator:
    """A configured evaluator by name; its hyperparameters are validated at once (and again
    when it evaluates).

    Raises
    ------
    EvaluatorNotFound
        No such name (the message suggests the closest one), or an evaluator that does not
        follow the evaluator protocol (:func:`planner.evaluation.protocol_problem`).
    ParameterError
        An unknown parameter, or a value outside what the parameter allows.

    Examples
    --------
    >>> get_evaluator("qlearning", cycles=100).params["cycles"]
    100
    >>> get_evaluator("qlearnin")
    Traceback (most recent call last):
    ...
    terrainkit.errors.EvaluatorNotFound: no evaluator named 'qlearnin'. Did you mean ...
    """
    evaluator = _create(name, params)
    problem = protocol_problem(evaluator)
    if problem is not None:
        raise EvaluatorNotFound(
            f"evaluator {name!r} ({evaluator_spec(name).entry_point}) cannot be used: {problem}"
        )
    return evaluator


def _create(name: str, params: dict[str, Any]) -> Evaluator:
    """:func:`get_evaluator` without the protocol check (the conformance checker reports it)."""
    spec = evaluator_spec(name)
    factory = _load(name, _lookup(name))
    unknown = [k for k in params if k not in spec.parameters]
    if unknown:
        hint = difflib.get_close_matches(unknown[0], list(spec.parameters), n=1, cutoff=0.5)
        suggestion = f" Did you mean {hint[0]!r}?" if hint else ""
        allowed = ", ".join(spec.parameters) or "none"
        raise ParameterError(
            f"{name} has no parameter {unknown[0]!r}.{suggestion} Its parameters: {allowed}"
        )
    try:
        evaluator = factory(**params)
        validate = getattr(evaluator, "validate", None)
        if callable(validate):
            validate()
    except TerrainkitError:  # a parameter refused by its own check: the user's input
        raise
    except BaseException as exc:  # the plugin's constructor or validate() failed
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise EvaluatorError(
            f"evaluator {name!r} ({spec.entry_point}) failed in __init__: {_said(exc)}"
        ) from None
    return evaluator
