"""The along-track plan of a generated terrain: where each obstacle goes, before it is drawn.

A generated terrain starts at the origin with heading 0 (so the walking frame is the map frame:
u = x, v = y). Obstacles are laid out per side as intervals of the along-track coordinate u, in
the *grown* space the classification measures (obstacle plus ``foot_clearance`` on each side):

- every obstacle lies wholly inside the path section ``[reach_rear, reach_front + D]``;
- the start pose is free: no obstacle comes within ``min_gap / 2`` of a foot at the rear of its leg
  workspace (u = centre - max_step / 2);
- small obstacles are at least ``min_gap = max_step / 4`` apart, so a foot can stand between them;
- a large obstacle has at least ``max_step`` of free ground before and after it in its lane, and
  no large obstacle on the other side closer than ``max_step`` along u, which is exactly the
  condition for no leg pair ever having large obstacles in both of its workspaces (no
  opposite-workspace violation);
- no two legs can deadlock (see :func:`_deadlocks`); and every obstacle stays crossable within
  ``max_crossing`` on a walking model's 1 mm grid (lengths up to ``max_crossing - 2 mm``, when
  the robot leaves that room).

The lengths, gaps and placement domain of a request are derived once (:class:`Limits`) and shared
with the drawing (:mod:`terrainkit.generate.shapes`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from terrainkit._names import COUNT_KEYS  # the four requested counts (Table 2)
from terrainkit.errors import ParameterError
from terrainkit.robot import Robot

__all__ = [
    "COUNT_KEYS",
    "Layout",
    "Limits",
    "Placed",
    "limits",
    "plan_layout",
    "refuse_impossible",
]


#: Grid (mm) of the walking models the terrains must be walkable by (the planner's default).
_GRID = 1.0


@dataclass(frozen=True)
class Placed:
    """One obstacle of a layout: its side, class and grown along-track interval ``[start, end]``."""

    side: str
    kind: str  # "small" | "large"
    start: float
    end: float

    @property
    def length(self) -> float:
        """Grown along-track length (what the classification measures)."""
        return self.end - self.start


@dataclass(frozen=True)
class Layout:
    """The along-track plan of a generated terrain, before shapes are drawn."""

    distance: float
    obstacles: tuple[Placed, ...]


@dataclass(frozen=True)
class Limits:
    """Derived geometry of a request: lengths, gaps and the placement domain."""

    robot: Robot
    distance: float
    section: tuple[float, float]
    feet: tuple[float, ...]
    min_gap: float
    foot_margin: float
    large_gap: float
    small_length: tuple[float, float]
    large_length: tuple[float, float]
    decimals: int
    walk_margin: float


def limits(robot: Robot, distance: float) -> Limits:
    """The lengths, gaps and placement domain of a request for ``robot`` at ``distance``.

    Raises
    ------
    ParameterError
        When the robot leaves no length for a small or a large obstacle (``parameter="robot"``).
    """
    s, lmax, c = robot.max_step, robot.max_crossing, robot.foot_clearance
    rear, front = robot.reach
    # Keep every drawn length this far from a class boundary, so rounding never changes a class.
    tol = min(0.02 * s, (lmax - s) / 10)
    min_gap = s / 4
    base = 2 * c + 0.05 * s  # a drawn polygon keeps a positive size once the clearance is taken off
    # A walking model on a grid loses up to a grid step at each end of an obstacle (the foot
    # takes off a step before it and lands a step after it): keep every obstacle crossable in
    # max_crossing with that slack, for grids up to _GRID mm.
    slack = 2 * _GRID + tol
    if lmax - slack <= s + 2 * tol:  # no room for that slack: walkability is not guaranteed
        slack = (lmax - s) / 3
    small = (max(0.25 * s, base), min(s - tol, lmax - slack))
    large = (max(s + tol, base), lmax - slack)
    if small[0] >= small[1]:
        raise ParameterError(
            f"cannot draw small obstacles for robot {robot.name!r}: with foot_clearance "
            f"{c:g} every obstacle grows by {2 * c:g} mm along the path, which leaves no length "
            f"<= max_step ({s:g})",
            parameter="robot",
        )
    if large[0] >= large[1]:
        raise ParameterError(
            f"cannot draw large obstacles for robot {robot.name!r}: with foot_clearance {c:g} "
            f"no obstacle can measure in (max_step, max_crossing] = ({s:g}, {lmax:g}]",
            parameter="robot",
        )
    decimals = max(3, math.ceil(-math.log10(s)) + 5)
    feet = tuple(sorted(center - s / 2 for center in robot.centers))
    return Limits(
        robot=robot,
        distance=distance,
        section=(rear, front + distance),
        feet=feet,
        min_gap=min_gap,
        foot_margin=min_gap / 2,
        large_gap=s * 1.01 + 10.0**-decimals * 4,
        small_length=small,
        large_length=large,
        decimals=decimals,
        walk_margin=min(2.5 * _GRID, s / 4),
    )


def _room_needed(n_small: int, n_large: int, lim: Limits) -> float:
    """A lower bound of the along-track room that the obstacles of one side need."""
    n = n_small + n_large
    if n == 0:
        return 0.0
    # Gaps next to a large obstacle need max_step of free ground, the others a foot's gap; the
    # fewest large-adjacent gaps come from putting the large obstacles side by side at one end.
    large_gaps = (n_large if n_small else n_large - 1) if n_large else 0
    small_gaps = n - 1 - large_gaps
    return (
        n_small * lim.small_length[0]
        + n_large * lim.large_length[0]
        + small_gaps * lim.min_gap
        + large_gaps * lim.large_gap
        + lim.foot_margin
    )


def refuse_impossible(counts: Mapping[str, int], lim: Limits) -> None:
    """Refuse, with the room needed and the room there is, counts that can never fit.

    Raises
    ------
    ParameterError
        When one side's obstacles, or the large ones of both sides, need more room than the
        section has.
    """
    s = lim.robot.max_step
    available = lim.section[1] - lim.section[0]
    for side in ("left", "right"):
        n_small, n_large = counts[f"small_{side}"], counts[f"large_{side}"]
        needed = _room_needed(n_small, n_large, lim)
        if needed > available:
            raise ParameterError(
                f"cannot fit {n_small} small and {n_large} large obstacles on the {side} side "
                f"within distance {lim.distance:g}: the path section u in "
                f"[{lim.section[0]:g}, {lim.section[1]:g}] is {available:g} mm long, but they "
                f"need at least {needed:g} mm (each obstacle needs its length - small >= "
                f"{lim.small_length[0]:g}, large > max_step {s:g} - plus a free gap for a foot: "
                f">= {lim.min_gap:g} between small obstacles, >= max_step {s:g} before and after "
                f"a large one); use a longer --distance or fewer obstacles"
            )
    n_large = counts["large_left"] + counts["large_right"]
    if counts["large_left"] and counts["large_right"]:
        needed = n_large * lim.large_length[0] + (n_large - 1) * lim.large_gap + lim.foot_margin
        if needed > available:
            raise ParameterError(
                f"cannot fit {counts['large_left']} large obstacles on the left and "
                f"{counts['large_right']} on the right within distance {lim.distance:g}: no "
                f"two large obstacles on opposite sides may share a leg pair's workspace window, "
                f"so they need more than max_step ({s:g}) between them along the path - at least "
                f"{needed:g} mm of the {available:g} mm section; use a longer --distance or "
                f"fewer large obstacles"
            )


def _free_segments(
    lo: float, hi: float, forbidden: list[tuple[float, float]]
) -> list[tuple[float, float]]:
    """``[lo, hi]`` minus the open intervals ``forbidden``, as closed segments."""
    segments = [(lo, hi)] if hi >= lo else []
    for f_lo, f_hi in forbidden:
        cut: list[tuple[float, float]] = []
        for a, b in segments:
            if f_hi <= a or f_lo >= b:
                cut.append((a, b))
                continue
            if f_lo > a:
                cut.append((a, f_lo))
            if f_hi < b:
                cut.append((f_hi, b))
        segments = cut
    return [(a, b) for a, b in segments if b >= a]


def _place_one(
    side: str,
    kind: str,
    length: float,
    placed: list[Placed],
    lim: Limits,
    rng: np.random.Generator,
    pack: bool,
) -> Placed | None:
    lo, hi = lim.section[0] + lim.foot_margin, lim.section[1] - length
    forbidden = [(f - lim.foot_margin - length, f + lim.foot_margin) for f in lim.feet]
    for other in placed:
        if other.side == side:
            gap = lim.large_gap if "large" in (kind, other.kind) else lim.min_gap
        elif kind == "large" and other.kind == "large":
            gap = lim.large_gap
        else:
            continue
        forbidden.append((other.start - gap - length, other.end + gap))
    forbidden += _deadlocks(side, length, placed, lim)
    # Open forbidden intervals leave their end points allowed; nudge them inwards a hair so that
    # rounding the written coordinates can never bring two intervals into contact.
    eps = 10.0**-lim.decimals * 4
    forbidden = [(a - eps, b + eps) for a, b in forbidden]
    segments = _free_segments(lo, hi, forbidden)
    if not segments:
        return None
    if pack:  # first fit, with a little jitter inside the first free segment
        a, b = segments[0]
        start = a + (b - a) * rng.uniform(0, 0.1)
    else:
        widths = np.array([b - a for a, b in segments])
        if widths.sum() <= 0:
            a, _ = segments[int(rng.integers(len(segments)))]
            start = a
        else:
            k = int(rng.choice(len(segments), p=widths / widths.sum()))
            a, b = segments[k]
            start = rng.uniform(a, b)
    return Placed(side, kind, float(start), float(start + length))


def _deadlocks(
    side: str, length: float, placed: list[Placed], lim: Limits
) -> list[tuple[float, float]]:
    """Starts of a new obstacle that would let two legs wait for each other for ever.

    A foot stopped behind an obstacle ``[p, q]`` holds the trunk at ``T <= p - a`` (``a``, ``b``:
    the rear and front of its workspace relative to the trunk) and can only swing over it while
    the trunk reaches ``T >= q - b``. Two legs that do not swing together deadlock when each
    needs the trunk beyond where the other holds it: ``lo_j < hi_i`` and ``lo_i < hi_j`` for
    their windows ``(lo, hi) = (p - a, q - b)``. ``walk_margin`` allows for the walking model's
    grid. Pairs of legs of one side, or of one pair, never swing together; others may, but this
    does not count on it.
    """
    s, delta = lim.robot.max_step, lim.walk_margin
    rears = [c - s / 2 for c in lim.robot.centers]
    forbidden = []
    for other in placed:
        for i, rear_i in enumerate(rears):
            if other.start <= rear_i:
                continue  # that foot starts ahead of the obstacle: it never has to cross it
            lo_i, hi_i = other.start - rear_i, other.end - (rear_i + s)
            for j, rear_j in enumerate(rears):
                if other.side == side and i == j:
                    continue  # one leg crosses its obstacles one after the other
                lo = max(lo_i - length + rear_j + s - delta, rear_j)
                hi = hi_i + rear_j + delta
                if hi > lo:
                    forbidden.append((lo, hi))
    return forbidden


def plan_layout(
    counts: Mapping[str, int],
    robot: Robot,
    distance: float,
    rng: np.random.Generator,
    *,
    pack: float = 0.0,
) -> Layout | None:
    """Draw one along-track layout of the requested obstacles, or ``None`` if this draw got stuck.

    Parameters
    ----------
    counts
        ``small_left``, ``large_left``, ``small_right``, ``large_right``.
    robot, distance
        The robot and the walked distance D the counts are for.
    rng
        The random stream; the same stream gives the same layout.
    pack
        Probability of placing an obstacle first-fit instead of uniformly (dense requests).
    """
    lim = limits(robot, distance)
    todo = [(side, kind) for key in COUNT_KEYS for side, kind in [_side_kind(key)] * counts[key]]
    order = rng.permutation(len(todo))
    # Large obstacles are the most constrained: place them first.
    items = sorted((todo[i] for i in order), key=lambda item: item[1] != "large")
    placed: list[Placed] = []
    for side, kind in items:
        lo, hi = lim.small_length if kind == "small" else lim.large_length
        # Dense requests: the more packing is asked for, the closer the lengths stay to the minimum.
        length = float(rng.uniform(lo, hi - (hi - lo) * 0.9 * pack))
        item = _place_one(side, kind, length, placed, lim, rng, pack=bool(rng.random() < pack))
        if item is None:
            return None
        placed.append(item)
    return Layout(distance, tuple(sorted(placed, key=lambda p: (p.start, p.side))))


def _side_kind(key: str) -> tuple[str, str]:
    kind, side = key.split("_")
    return side, kind
