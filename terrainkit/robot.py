"""Robot geometry: the leg workspaces that obstacles are measured against."""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

from terrainkit._data import data_path
from terrainkit._io import read_toml
from terrainkit.errors import ParameterError, RobotConfigError
from terrainkit.limits import LIMITS

__all__ = ["LEGS", "LEG_NAMES", "Leg", "Robot", "default_robot", "leg_named", "load_robot"]


@dataclass(frozen=True)
class Leg:
    """One of the six legs: its ``name`` (``"R1"``), body ``side`` and ``pair``.

    ``pair`` counts as the paper does, ``1`` (front) to ``3`` (rear), and as
    :class:`terrainkit.classify.Violation` does; :meth:`Robot.leg_workspace` takes the leg itself,
    so no caller converts it to an index.

    Examples
    --------
    >>> leg_named("L2")
    Leg(name='L2', side='left', pair=2)
    """

    name: str
    side: Literal["left", "right"]
    pair: int


#: The legs in the paper's order of its vectors t, r and p: right and left of pairs 1 (front)
#: to 3.
LEGS: tuple[Leg, ...] = (
    Leg("R1", "right", 1),
    Leg("L1", "left", 1),
    Leg("R2", "right", 2),
    Leg("L2", "left", 2),
    Leg("R3", "right", 3),
    Leg("L3", "left", 3),
)
#: Their names, the vocabulary of actions (``("R1", "L2", "R3")``) and of every output.
LEG_NAMES: tuple[str, ...] = tuple(leg.name for leg in LEGS)
_BY_NAME = {leg.name: leg for leg in LEGS}


def leg_named(name: str) -> Leg:
    """The :class:`Leg` called ``name`` (``"R1"`` ... ``"L3"``).

    Raises
    ------
    ParameterError
        ``name`` is not one of :data:`LEG_NAMES`.
    """
    try:
        return _BY_NAME[name]
    except (KeyError, TypeError):
        raise ParameterError(
            f"unknown leg {name!r} (legs are {', '.join(LEG_NAMES)})", parameter="leg"
        ) from None


#: The shortest length a robot may have, mm (max_step, max_crossing, workspace.inner and
#: .outer; foot_clearance may be anything from 0, growing obstacles by less changes nothing):
#: every limit of the method is decided within ``terrainkit.lanes.TOLERANCE`` (1e-3 mm), so a
#: length must be far longer than it (``max_step = 1e-300`` makes every obstacle a long one).
MIN_LENGTH = 0.1

_TOP_KEYS = {"name", "max_step", "max_crossing", "foot_clearance", "workspace"}
_WORKSPACE_KEYS = {"inner", "outer", "centers"}


@dataclass(frozen=True)
class Robot:
    """Leg-workspace geometry of a hexapod, in millimetres.

    Parameters
    ----------
    max_step
        d_kSmax: the along-track length of every leg workspace (LW), the longest free step.
    max_crossing
        l_max: the longest obstacle one action can carry a swinging leg across;
        ``max_step < max_crossing <= 2 * max_step``.
    foot_clearance
        Feet keep this distance from obstacles (obstacles are grown by it).
    inner, outer
        Distance from the trunk's centre line to the inner and outer edge of the LWs.
    centers
        Along-track position of the LW centres of pairs 1 (front), 2 and 3, ahead of the trunk
        centre.

    Examples
    --------
    >>> Robot().workspace(0)
    (34.0, 46.0)
    """

    name: str = "default"
    max_step: float = 12.0
    max_crossing: float = 24.0
    foot_clearance: float = 0.0
    inner: float = 20.0
    outer: float = 50.0
    centers: tuple[float, float, float] = field(default=(40.0, 0.0, -40.0))

    def __post_init__(self) -> None:
        _check(self)
        object.__setattr__(self, "centers", tuple(float(c) for c in self.centers))

    def workspace(self, pair: int) -> tuple[float, float]:
        """Along-track extent ``(rear, front)`` of the LWs of the pair at index ``pair``
        (0 = front pair; :meth:`leg_workspace` takes a leg instead)."""
        center = self.centers[pair]
        return center - self.max_step / 2, center + self.max_step / 2

    def leg_workspace(self, leg: Leg) -> tuple[float, float]:
        """Along-track extent ``(rear, front)`` of ``leg``'s LW, relative to the trunk centre.

        Examples
        --------
        >>> Robot().leg_workspace(leg_named("R3"))
        (-46.0, -34.0)
        """
        return self.workspace(leg.pair - 1)

    @property
    def reach(self) -> tuple[float, float]:
        """Along-track extent ``(rear, front)`` of all LWs, relative to the trunk centre."""
        return min(self.centers) - self.max_step / 2, max(self.centers) + self.max_step / 2

    def to_dict(self) -> dict[str, Any]:
        """The geometry as plain data (the shape of a robot file, flattened)."""
        data = asdict(self)
        data["centers"] = list(self.centers)
        return data


def _check(robot: Robot) -> None:
    if not isinstance(robot.name, str) or not robot.name:
        raise RobotConfigError("name: must be a non-empty string")
    for key in ("max_step", "max_crossing", "inner", "outer"):
        name = f"workspace.{key}" if key in _WORKSPACE_KEYS else key
        _require_number(name, getattr(robot, key), positive=True)
    _require_number("foot_clearance", robot.foot_clearance, positive=False)
    if not robot.max_step < robot.max_crossing <= 2 * robot.max_step:
        raise RobotConfigError(
            f"max_crossing: must be in (max_step, 2 * max_step] = "
            f"({robot.max_step:g}, {2 * robot.max_step:g}]; got {robot.max_crossing:g}"
        )
    if robot.inner >= robot.outer:
        raise RobotConfigError(
            f"workspace.inner: must be less than workspace.outer ({robot.outer:g}); "
            f"got {robot.inner:g}"
        )
    if not isinstance(robot.centers, list | tuple) or len(robot.centers) != 3:
        raise RobotConfigError(
            f"workspace.centers: must list 3 centres (legs 1, 2, 3); got {robot.centers!r}"
        )
    for center in robot.centers:
        _require_number("workspace.centers", center, positive=False)
    ordered = robot.centers
    if not all(ordered[i] - ordered[i + 1] >= robot.max_step for i in range(2)):
        raise RobotConfigError(
            "workspace.centers: must run from front to rear with neighbouring workspaces "
            f"at least max_step ({robot.max_step:g}) apart; got {list(ordered)}"
        )


def _require_number(key: str, value: object, *, positive: bool) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise RobotConfigError(f"{key}: must be a number; got {value!r}")
    if isinstance(value, int) and value.bit_length() > 64:  # past a float's range, or near it
        raise RobotConfigError(
            f"{key}: beyond the limit of {LIMITS['robot-length'].default:g} mm "
            "(limit robot-length); got an integer of over 19 digits"
        )
    if not math.isfinite(value):
        raise RobotConfigError(f"{key}: must be finite; got {value!r}")
    bound = LIMITS["robot-length"].default
    if abs(value) > bound:
        # Beyond it the grown obstacles and workspaces overflow in GEOS or lose every digit.
        raise RobotConfigError(
            f"{key}: beyond the limit of {bound:g} mm (limit robot-length); got {value!r}"
        )
    if positive and value <= 0:
        raise RobotConfigError(f"{key}: must be positive; got {value!r}")
    if not positive and key == "foot_clearance" and value < 0:
        raise RobotConfigError(f"{key}: must not be negative; got {value!r}")
    if positive and value < MIN_LENGTH:
        raise RobotConfigError(
            f"{key}: shorter than {MIN_LENGTH:g} mm, the shortest robot length (lengths are "
            f"decided within 1e-3 mm); got {value!r}"
        )


def default_robot() -> Robot:
    """A robot chosen to match the paper's Table 3 row 1, read from the bundled
    ``data/robots/default.toml`` (the paper gives no dimensions: docs/robot.md)."""
    return load_robot(None)


def load_robot(path: str | os.PathLike[str] | None = None) -> Robot:
    """Read a robot TOML file; ``None`` reads the bundled default robot.

    Raises
    ------
    RobotConfigError
        The file is missing, is not TOML, has unknown keys or breaks a geometry rule.
    """
    if path is not None and not isinstance(path, str | os.PathLike):
        raise ParameterError(
            "The 'path' parameter of load_robot must be None or a path; got "
            f"{type(path).__name__} instead.",
            parameter="path",
        )
    source = Path(path) if path is not None else data_path("robots", "default.toml")
    if "\x00" in str(source):
        raise RobotConfigError(f"{str(source)!r}: the path holds a NUL character")
    raw = read_toml(source, RobotConfigError, "robot file")
    try:
        return _robot_from_mapping(raw)
    except RobotConfigError as exc:
        raise RobotConfigError(f"{source}: {exc}") from None


def _robot_from_mapping(raw: dict[str, Any]) -> Robot:
    unknown = sorted(set(raw) - _TOP_KEYS)
    if unknown:
        raise RobotConfigError(
            f"{unknown[0]}: unknown key (allowed: {', '.join(sorted(_TOP_KEYS))})"
        )
    workspace = raw.get("workspace", {})
    if not isinstance(workspace, dict):
        raise RobotConfigError("workspace: must be a table")
    unknown = sorted(set(workspace) - _WORKSPACE_KEYS)
    if unknown:
        raise RobotConfigError(
            f"workspace.{unknown[0]}: unknown key (allowed: {', '.join(sorted(_WORKSPACE_KEYS))})"
        )
    defaults = Robot()
    centers = workspace.get("centers", defaults.centers)
    if not isinstance(centers, list | tuple):
        raise RobotConfigError(f"workspace.centers: must be a list of 3 numbers; got {centers!r}")
    return Robot(
        name=raw.get("name", defaults.name),
        max_step=raw.get("max_step", defaults.max_step),
        max_crossing=raw.get("max_crossing", defaults.max_crossing),
        foot_clearance=raw.get("foot_clearance", defaults.foot_clearance),
        inner=workspace.get("inner", defaults.inner),
        outer=workspace.get("outer", defaults.outer),
        centers=tuple(centers),
    )
