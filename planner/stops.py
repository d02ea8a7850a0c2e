"""Why a walk stops: :func:`blockage` of a state where no action is available, per leg.

A leg has **no foothold** when every landing window it could reach, with the other five feet
standing where they are, is obstacle (the obstacles are named, as the classification records
them); a leg at the front of its workspace is **held**: it waits for the trunk, which the feet
near the rear of their workspaces hold back. ``str(Blockage)`` is the sentence ``plan`` prints
and a study records as ``stop_reason``; docs/walking-model.md works the strip out in numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from terrainkit.classify import Intervals, obstacle_class
from terrainkit.lanes import TOLERANCE
from terrainkit.robot import LEG_NAMES, LEGS, Robot

__all__ = ["Blockage", "BlockedLeg", "Obstacle", "blockage", "obstacles_in"]


@dataclass(frozen=True)
class Obstacle:
    """An obstacle interval of one side as the classification measures it (its record).

    ``ids`` are the obstacles merged into it, ``length`` its extent along the path (mm),
    ``kind`` its class (``small``, ``large`` or ``impassable``), ``start`` and ``end`` its
    ends along ``u`` (mm).
    """

    ids: tuple[str | int, ...]
    side: str
    length: float
    kind: str
    start: float
    end: float

    def __str__(self) -> str:
        names = " + ".join(str(i) for i in self.ids)
        return f"{names}, {self.length:g} mm {self.kind}"

    def to_dict(self) -> dict[str, Any]:
        return {
            "ids": list(self.ids),
            "side": self.side,
            "length": self.length,
            "class": self.kind,
            "u_start": self.start,
            "u_end": self.end,
        }


@dataclass(frozen=True)
class BlockedLeg:
    """Why one leg cannot swing in a state where no action is available.

    Attributes
    ----------
    leg
        Its name.
    reason
        ``"no foothold"``: the other feet standing where they are let the trunk advance at most
        ``room`` mm, and in every landing window the leg could reach over that advance all
        ground is obstacle (``obstacles``). ``"held"``: the foot is at the front of its
        workspace, so it can swing only once the trunk advances ``needs`` mm, which the feet
        ``held_by`` (each less than ``needs`` ahead of the rear of its workspace) do not allow.
    foot
        Its foot's position ``u`` (mm).
    room
        The largest trunk advance the other feet allow (mm).
    needs
        ``"no foothold"``: the trunk advance at which the leg's window would first reach free
        ground (mm; ``None`` when no advance reaches any within ``max_crossing``);
        ``"held"``: the advance at which its window opens.
    """

    leg: str
    reason: str
    foot: float
    room: float
    obstacles: tuple[Obstacle, ...] = ()
    held_by: tuple[str, ...] = ()
    needs: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "leg": self.leg,
            "reason": self.reason,
            "foot": self.foot,
            "room": self.room,
            "needs": self.needs,
            "obstacles": [o.to_dict() for o in self.obstacles],
            "held_by": list(self.held_by),
        }


@dataclass(frozen=True)
class Blockage:
    """Why a walk stops: the trunk position and, per leg, why it cannot swing
    (:func:`blockage`). ``str()`` gives the sentence ``plan`` prints.

    Examples
    --------
    A 24 mm log in front of L1 (a "large" obstacle the model cannot cross):

    >>> from planner.model import WalkingModel
    >>> from terrainkit import load_terrain
    >>> from terrainkit.robot import Robot
    >>> log = [[36, 15], [60, 15], [60, 40], [36, 40], [36, 15]]
    >>> terrain = load_terrain(
    ...     {"type": "FeatureCollection", "features": [{"type": "Feature", "id": "log",
    ...      "properties": {}, "geometry": {"type": "Polygon", "coordinates": [log]}}]},
    ...     name="log",
    ... )
    >>> model = WalkingModel(terrain, Robot())
    >>> walk = model.rollout(lambda k, sid, options: 0, 20)
    >>> print(model.blockage(walk.end))  # doctest: +NORMALIZE_WHITESPACE
    blocked at u = 1 mm: L1 has no foothold (log, 24 mm large); R1, R2, L2, R3, L3 wait at the
    front of their workspaces, the trunk held back by L1
    """

    u: float
    legs: tuple[BlockedLeg, ...]

    @property
    def no_foothold(self) -> tuple[BlockedLeg, ...]:
        """The legs that find only obstacle within their reach."""
        return tuple(leg for leg in self.legs if leg.reason == "no foothold")

    @property
    def held(self) -> tuple[BlockedLeg, ...]:
        """The legs that wait at the front of their workspaces for the trunk."""
        return tuple(leg for leg in self.legs if leg.reason == "held")

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """Every obstacle that leaves a leg without foothold, in the order of the legs."""
        return tuple(dict.fromkeys(o for leg in self.no_foothold for o in leg.obstacles))

    def __str__(self) -> str:
        parts = []
        for n, leg in enumerate(self.no_foothold):
            where = ", ".join(str(o) for o in leg.obstacles)
            parts.append(
                f"{leg.leg} has no foothold ({where})" if n == 0 else f"{leg.leg} ({where})"
            )
        text = f"blocked at u = {self.u:g} mm: " + ", ".join(parts)
        held = self.held
        if held:
            holders = list(dict.fromkeys(h for leg in held for h in leg.held_by))
            names = ", ".join(leg.leg for leg in held)
            verb = (
                "waits at the front of its workspace"
                if len(held) == 1
                else ("wait at the front of their workspaces")
            )
            by = f", the trunk held back by {', '.join(holders)}" if holders else ""
            text += ("; " if parts else "") + f"{names} {verb}{by}"
        return text

    def to_dict(self) -> dict[str, Any]:
        """Plain data (the ``blockage`` member of ``plan --format json`` and of run records)."""
        return {"u": self.u, "reason": str(self), "legs": [leg.to_dict() for leg in self.legs]}


def blockage(model: Any, sid: int) -> Blockage | None:
    """Why no action is available in state ``sid`` (``None`` when one is).

    Each leg is judged with the other five feet standing where they are: they let the trunk
    advance at most ``room_i`` = the least distance of another foot from the rear of its
    workspace. A leg has **no foothold** when, over every advance ``0 <= l <= room_i``, its
    landing window ``[max(T + l + a_i, f_i + 1), min(T + l + b_i, f_i + max_crossing)]``
    holds no free ground while some such window is not empty; the obstacles named are the
    intervals of its side inside those windows, with their lengths and classes as the
    classification records them. A leg whose windows are all empty is at the front of its
    workspace and **held**: it waits for the trunk, which the feet nearer than its need to
    the rear of their workspaces hold back.
    """
    if model._moves(sid)[0]:
        return None
    state = model._states[sid]
    trunk, feet = state[0], state[1:]
    q, rear, front, crossing = model.resolution, model.rear, model.front, model.crossing
    rooms = [feet[j] - trunk - rear[j] for j in range(len(feet))]
    legs = []
    for i, leg in enumerate(LEGS):
        room = min(r for j, r in enumerate(rooms) if j != i)
        ground = model._leg_ground[i]
        cap = feet[i] + crossing
        lo0 = max(trunk + rear[i], feet[i] + 1)
        hi_top = min(trunk + room + front[i], cap)
        if lo0 > hi_top:  # every window empty: the foot is at the front of its workspace
            needs = feet[i] + 1 - trunk - front[i]
            holders = tuple(LEG_NAMES[j] for j, r in enumerate(rooms) if j != i and r < needs)
            legs.append(BlockedLeg(leg.name, "held", feet[i] * q, room * q, (), holders, needs * q))
            continue
        needs_tick = None
        for extra in range(room + 1, cap - trunk - rear[i] + 1):
            hi = min(trunk + extra + front[i], cap)
            if ground.prev_free(hi) >= max(trunk + extra + rear[i], feet[i] + 1):
                needs_tick = extra  # the first advance whose window reaches free ground
                break
        first = lo0
        # free ground inside the windows (never where no action is available, as long as
        # the leg alone is an action)
        if ground.prev_free(hi_top) >= first:
            legs.append(BlockedLeg(leg.name, "free", feet[i] * q, room * q))
            continue
        legs.append(
            BlockedLeg(
                leg.name,
                "no foothold",
                feet[i] * q,
                room * q,
                obstacles_in(model.intervals, model.robot, leg.side, first * q, hi_top * q),
                (),
                None if needs_tick is None else needs_tick * q,
            )
        )
    return Blockage(trunk * q, tuple(legs))


def obstacles_in(
    intervals: Intervals, robot: Robot, side: str, lo: float, hi: float
) -> tuple[Obstacle, ...]:
    """The obstacle intervals of ``side`` that meet ``[lo, hi]`` (mm) within the tolerance
    (:data:`terrainkit.lanes.TOLERANCE`, as the walking model blocks ground), as recorded: an
    obstacle that blocks a window only by the tolerance is named too."""
    s = intervals.side(side)  # type: ignore[arg-type]
    found = np.flatnonzero((s.ends >= lo - TOLERANCE) & (s.starts <= hi + TOLERANCE)).tolist()
    return tuple(
        Obstacle(
            tuple(s.ids[k]),
            side,
            float(s.lengths[k]),
            obstacle_class(float(s.lengths[k]), robot),
            float(s.starts[k]),
            float(s.ends[k]),
        )
        for k in found
    )
