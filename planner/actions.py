"""The static-stable actions of the paper's vector t, derived from the leg layout.

An action is the set of legs that swing (``t_i = 1``); the others stand. A set is allowed when

1. no two *neighbouring* legs swing together — the two legs of one pair, or consecutive legs of
   one side (R1-R2, R2-R3, L1-L2, L2-L3) — and
2. the stance feet's support polygon (their convex hull, :mod:`shapely`) contains the trunk
   centre with a positive margin in *every* posture the feet can take: each stance foot anywhere
   in its leg workspace (LW), i.e. along-track anywhere in ``robot.workspace(pair)`` and
   across-track anywhere in its lane. The worst case is at a corner of the feet's boxes (the
   support function is linear in each foot), so the corners are all that is checked.

For the default robot this gives 16 sets: the 6 single legs, 8 pairs and the 2 tripods. See
``docs/walking-model.md`` for how they relate to the paper's "15 states".
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from functools import lru_cache

import numpy as np
import shapely

from terrainkit.errors import ParameterError
from terrainkit.robot import LEG_NAMES, LEGS, Leg, Robot, leg_named

__all__ = [
    "TRIPODS",
    "Action",
    "action_set",
    "format_action",
    "format_actions",
    "neighbours",
    "parse_action",
    "parse_actions",
    "stability_margin",
]

#: An action: the names of the swinging legs, in the order of :data:`terrainkit.robot.LEGS`
#: (:data:`~terrainkit.robot.LEG_NAMES`).
Action = tuple[str, ...]

#: The two alternating tripods of the classic hexapod gait.
TRIPODS: tuple[Action, Action] = (("R1", "L2", "R3"), ("L1", "R2", "L3"))


def neighbours(a: str, b: str) -> bool:
    """Whether legs ``a`` and ``b`` are neighbours: one pair, or consecutive on one side.

    Examples
    --------
    >>> [neighbours("R1", leg) for leg in ("L1", "R2", "R3", "L2")]
    [True, True, False, False]
    """
    first, second = leg_named(a), leg_named(b)
    same_pair = first.pair == second.pair and first != second
    same_side = first.side == second.side and abs(first.pair - second.pair) == 1
    return same_pair or same_side


def _foot_box(robot: Robot, leg: Leg) -> list[tuple[float, float]]:
    """The corners of the region a foot can take: its LW along-track, its lane across-track."""
    rear, front = robot.leg_workspace(leg)
    sign = 1.0 if leg.side == "left" else -1.0
    return [(u, sign * v) for u in (rear, front) for v in (robot.inner, robot.outer)]


def stability_margin(robot: Robot, swing: Iterable[str]) -> float:
    """Worst-case distance (mm) from the trunk centre to the edge of the stance feet's support
    polygon over every posture of the feet in their LWs; negative when the centre can fall
    outside it, 0 when it can lie on its edge.

    Examples
    --------
    >>> round(stability_margin(Robot(), ("R1", "L2", "R3")), 3)
    4.713
    >>> stability_margin(Robot(), ("R1", "R2", "R3", "L1", "L2")) < 0
    True
    """
    swinging = set(swing)
    unknown = swinging - set(LEG_NAMES)
    if unknown:
        leg_named(sorted(map(str, unknown))[0])  # raises, naming the leg
    stance = [leg for leg in LEGS if leg.name not in swinging]
    if len(stance) < 3:
        return -float("inf")
    # every posture at once: one multipoint of stance-foot corners per combination of corners
    corners = np.array(list(itertools.product(*(_foot_box(robot, leg) for leg in stance))))
    postures, feet = corners.shape[:2]
    hulls = shapely.convex_hull(
        shapely.multipoints(corners.reshape(-1, 2), indices=np.repeat(np.arange(postures), feet))
    )
    if (shapely.get_type_id(hulls) != _POLYGON).any():
        return -float("inf")
    centre = shapely.Point(0.0, 0.0)
    distance = shapely.distance(shapely.get_exterior_ring(hulls), centre)
    margins = np.where(shapely.contains(hulls, centre), distance, -distance)
    return float(margins.min())


#: shapely's type id of a polygon (:func:`shapely.get_type_id`).
_POLYGON = 3


@lru_cache(maxsize=64)
def action_set(robot: Robot, min_margin: float = 0.0) -> tuple[Action, ...]:
    """Every non-empty set of swinging legs with no neighbours swinging together and a
    worst-case stability margin greater than ``min_margin`` mm.

    Ordered by size, then by the paper's leg order (R1, L1, R2, L2, R3, L3). The empty set
    (no leg swings) is not an action: it moves no foot.

    Examples
    --------
    >>> actions = action_set(Robot())
    >>> len(actions), actions[0], actions[-1]
    (16, ('R1',), ('L1', 'R2', 'L3'))
    """
    found: list[Action] = []
    for size in range(1, len(LEG_NAMES) + 1):
        for swing in itertools.combinations(LEG_NAMES, size):
            if any(neighbours(a, b) for a, b in itertools.combinations(swing, 2)):
                continue
            if stability_margin(robot, swing) > min_margin:
                found.append(swing)
    return tuple(found)


def format_action(action: Sequence[str]) -> str:
    """``("R1", "L2", "R3")`` -> ``"R1+L2+R3"``; an action that swings no leg is ``"-"``."""
    return "+".join(action) if action else "-"


def format_actions(actions: Iterable[Sequence[str]]) -> str:
    """A sequence of actions in the ``--actions`` syntax: ``"R1+L2+R3,L1+R2+L3"``."""
    return ",".join(format_action(a) for a in actions)


def parse_action(text: str, *, position: int | None = None) -> Action:
    """``"R1+L2+R3"`` -> ``("R1", "L2", "R3")`` (legs sorted in the paper's order).

    ``"-"``, as :func:`format_action` writes an action that swings no leg, is ``()``.

    Raises
    ------
    ParameterError
        An empty action, an unknown or repeated leg name.
    """
    where = f"action {position}" if position is not None else "action"
    if text.strip() == "-":  # swings no leg (written so by format_action)
        return ()
    names = [part.strip().upper() for part in text.split("+")]
    if not text.strip() or any(not n for n in names):
        raise ParameterError(
            f"{where} {text!r}: empty leg name (write legs as R1+L2+R3)", parameter="actions"
        )
    for name in names:
        if name not in LEG_NAMES:
            raise ParameterError(
                f"{where} {text!r}: unknown leg {name!r} (legs are {', '.join(LEG_NAMES)})",
                parameter="actions",
            )
    if len(set(names)) != len(names):
        raise ParameterError(f"{where} {text!r}: a leg is named twice", parameter="actions")
    return tuple(sorted(names, key=LEG_NAMES.index))


def parse_actions(text: str) -> tuple[Action, ...]:
    """``"R1+L2+R3,L1+R2+L3"`` -> two actions; actions are separated by commas.

    Examples
    --------
    >>> parse_actions("R1+L2+R3, l1+r2+l3")
    (('R1', 'L2', 'R3'), ('L1', 'R2', 'L3'))
    """
    if not text.strip():
        raise ParameterError(
            "actions: empty sequence (write actions as R1+L2+R3,L1+R2+L3)", parameter="actions"
        )
    return tuple(parse_action(part, position=i + 1) for i, part in enumerate(text.split(",")))
