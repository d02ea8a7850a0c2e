"""The one parameter check: declared constraints, checked when work starts (scikit-learn style).

Every public function and evaluator checks its parameters here, with one message template::

    The 'gamma' parameter of qlearning must be a float in [0, 1); got 1.5 instead.

The same parameter gets the same constraint, hence the same wording, wherever it is taken; the
:class:`~terrainkit.errors.ParameterError` raised carries the parameter's name
(``error.parameter``) so that a command line can name its own flag instead.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from terrainkit.errors import ParameterError

__all__ = [
    "SHARED",
    "Custom",
    "Instance",
    "Integral",
    "NoneOr",
    "Options",
    "Real",
    "check",
    "message",
    "validate",
]


@dataclass(frozen=True)
class Real:
    """A finite real number in an interval; ``closed`` is ``"both"``, ``"left"``, ``"right"``
    or ``"neither"``."""

    low: float = -math.inf
    high: float = math.inf
    closed: str = "both"

    def accepts(self, value: Any) -> bool:
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            return False
        try:
            value = float(value)
        except OverflowError:  # an int past a float's range (10**400) is no float
            return False
        if not math.isfinite(value):
            return False
        left = value >= self.low if self.closed in ("both", "left") else value > self.low
        right = value <= self.high if self.closed in ("both", "right") else value < self.high
        return left and right

    def __str__(self) -> str:
        return f"a float in {_interval(self.low, self.high, self.closed)}"


@dataclass(frozen=True)
class Integral:
    """An integer in a closed interval."""

    low: float = -math.inf
    high: float = math.inf

    def accepts(self, value: Any) -> bool:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            return False
        return self.low <= value <= self.high

    def __str__(self) -> str:
        return f"an int in {_interval(self.low, self.high, 'both')}"


@dataclass(frozen=True)
class Options:
    """One of a fixed set of strings."""

    values: tuple[str, ...]

    def accepts(self, value: Any) -> bool:
        return isinstance(value, str) and value in self.values

    def __str__(self) -> str:
        return "a str among {" + ", ".join(repr(v) for v in self.values) + "}"


@dataclass(frozen=True)
class NoneOr:
    """``None`` or what ``inner`` accepts."""

    inner: Any

    def accepts(self, value: Any) -> bool:
        return value is None or self.inner.accepts(value)

    def __str__(self) -> str:
        return f"None or {self.inner}"


@dataclass(frozen=True)
class Instance:
    """An instance of a class: ``a Robot``."""

    kind: type

    def accepts(self, value: Any) -> bool:
        return isinstance(value, self.kind)

    def __str__(self) -> str:
        name = self.kind.__name__
        return f"{'an' if name[0] in 'AEIOU' else 'a'} {name}"


@dataclass(frozen=True)
class Custom:
    """A predicate with its description (``"a sequence of actions"``)."""

    predicate: Callable[[Any], bool]
    description: str

    def accepts(self, value: Any) -> bool:
        return bool(self.predicate(value))

    def __str__(self) -> str:
        return self.description


#: The constraints of parameters that several functions take: one constraint per parameter, so
#: one wording per parameter wherever it is taken.
#: A function that also takes ``None`` for one of them says so with :class:`NoneOr` around it.
SHARED: dict[str, Any] = {
    "m": Integral(1),
    "seed": NoneOr(Integral(0)),
    "distance": Real(0.0),
    "resolution": Real(0.0, math.inf, "neither"),
    "reward_unit": Options(("m", "mm")),
}


def _interval(low: float, high: float, closed: str) -> str:
    left = "[" if closed in ("both", "left") and math.isfinite(low) else "("
    right = "]" if closed in ("both", "right") and math.isfinite(high) else ")"
    return f"{left}{_show(low)}, {_show(high)}{right}"


def _show(value: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:g}"


def message(owner: str, name: str, allowed: object, value: Any) -> str:
    """The one wording: ``The 'name' parameter of owner must be allowed; got value instead.``

    Examples
    --------
    >>> message("classify", "distance", Real(0.0), -1.0)
    "The 'distance' parameter of classify must be a float in [0, inf); got -1.0 instead."
    """
    try:
        shown = repr(value)
    except ValueError:  # an int past Python's 4300-digit limit for text
        shown = f"an int of {value.bit_length():,} bits"
    shown = shown if len(shown) <= 80 else shown[:77] + "..."
    return f"The {name!r} parameter of {owner} must be {allowed}; got {shown} instead."


def check(owner: str, name: str, value: Any, constraint: Any) -> None:
    """Raise :class:`~terrainkit.errors.ParameterError` unless ``constraint`` accepts ``value``.

    ``owner`` is the public name the user called (``"classify"``, ``"WalkingModel"``, an
    evaluator's registered name), ``name`` the parameter's.
    """
    if not constraint.accepts(value):
        raise ParameterError(message(owner, name, constraint, value), parameter=name)


def validate(owner: str, params: Mapping[str, Any], constraints: Mapping[str, Any]) -> None:
    """Check every parameter against its declared constraint, in declaration order."""
    for name, constraint in constraints.items():
        check(owner, name, params[name], constraint)
