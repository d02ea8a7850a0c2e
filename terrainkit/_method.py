"""The paper's rules, as functions of measured intervals (Socha, Kutilek et al. 2016,
section 2.2): the class of an obstacle's length, the records of the path section and the
opposite-workspace violations. :class:`terrainkit.classify.Survey` applies them to a terrain;
every limit is decided within :data:`~terrainkit.lanes.TOLERANCE` (docs/method.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from terrainkit.lanes import SIDES, TOLERANCE, Intervals, IntervalSet
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

if TYPE_CHECKING:  # pandas is imported when a records frame is first built
    import pandas as pd

__all__ = [
    "CLASSES",
    "PathTable",
    "Violation",
    "class_index",
    "feature_verdict",
    "obstacle_class",
    "path_records",
    "path_table",
    "records_frame",
    "violations",
]

CLASSES: tuple[str, ...] = ("small", "large", "impassable")
_SEVERITY = {name: rank for rank, name in enumerate(CLASSES)}.__getitem__


def feature_verdict(records: list[tuple[Any, Any, Any]]) -> tuple[Any, Any, Any]:
    """``(class, side, length)`` of a feature from its ``(side, class, length)`` records: its
    most severe class, its side (``"both"`` when it is in both lanes) and its longest length."""
    sides = {side for side, _, _ in records}
    cls = max((c for _, c, _ in records), key=_SEVERITY)
    return cls, sides.pop() if len(sides) == 1 else "both", max(r[2] for r in records)


@dataclass(frozen=True)
class Violation:
    """Large-or-impassable obstacles in the workspaces of both legs of pair ``pair`` (1 = front)
    at once; ``at`` is the first trunk position where that happens."""

    pair: int
    left: tuple[str | int, ...]
    right: tuple[str | int, ...]
    at: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "pair": self.pair,
            "left": list(self.left),
            "right": list(self.right),
            "at": self.at,
        }


def obstacle_class(length: float, robot: Robot) -> str:
    """The class of an obstacle ``length`` mm long along the path: ``small`` (<= max_step),
    ``large`` (<= max_crossing) or ``impassable``, each limit within ``2 * TOLERANCE`` (a
    length is two positions, each within :data:`TOLERANCE`).

    Examples
    --------
    >>> obstacle_class(12.0, Robot()), obstacle_class(12.5, Robot()), obstacle_class(25, Robot())
    ('small', 'large', 'impassable')
    """
    return str(_classes(np.array([float(length)]), robot)[0])


def class_index(lengths: np.ndarray, robot: Robot) -> np.ndarray:
    """0 (small), 1 (large) or 2 (impassable) per length: see :func:`obstacle_class`."""
    slack = 2 * TOLERANCE  # a length is two positions
    return (lengths > robot.max_step + slack).astype(int) + (lengths > robot.max_crossing + slack)


def _classes(lengths: np.ndarray, robot: Robot) -> np.ndarray:
    return np.asarray(CLASSES, dtype=object)[class_index(lengths, robot)]


@dataclass(frozen=True, eq=False)
class PathTable:
    """The records of a path section as plain columns, in record order: what
    :func:`records_frame` makes the ``records`` DataFrame of, and what the verdict
    (:mod:`terrainkit._findings`) and the counts read without building it."""

    ids: list[tuple[str | int, ...]]
    sides: list[str]
    length: np.ndarray
    classes: np.ndarray
    u_start: np.ndarray
    u_end: np.ndarray
    enters_at: np.ndarray
    features: list[tuple[int, ...]]

    def __len__(self) -> int:
        return len(self.sides)

    def rows(self) -> list[dict[str, Any]]:
        """One dict per record (``ids`` as a list, no ``features``), with the values of the
        ``records`` DataFrame's ``to_dict("records")``, built without pandas."""
        columns = (
            [list(i) for i in self.ids],
            self.sides,
            self.length.tolist(),
            self.classes.tolist(),
            self.u_start.tolist(),
            self.u_end.tolist(),
            self.enters_at.tolist(),
        )
        keys = ("ids", "side", "length", "class", "u_start", "u_end", "enters_at")
        return [dict(zip(keys, row, strict=True)) for row in zip(*columns, strict=True)]


def path_table(terrain: Terrain, robot: Robot, intervals: Intervals, distance: float) -> PathTable:
    """The records of the path section of a walk of ``distance`` mm: one per side's interval
    that reaches into it (within :data:`TOLERANCE`), by position along the path (see
    :func:`path_records`)."""
    rear, front = robot.reach
    ids: list[Any] = []
    features: list[tuple[int, ...]] = []
    sides: list[str] = []
    lengths, starts, ends = [], [], []
    indices = terrain.indices
    for side in SIDES:
        s = intervals.side(side)
        on_path = np.flatnonzero(
            (s.ends >= rear - TOLERANCE) & (s.starts <= front + distance + TOLERANCE)
        ).tolist()
        ids.extend(s.ids[k] for k in on_path)
        features.extend(tuple(indices[o] for o in s.members[k]) for k in on_path)
        sides.extend([side] * len(on_path))
        lengths.append(s.lengths[on_path])
        starts.append(s.starts[on_path])
        ends.append(s.ends[on_path])
    length, u_start, u_end = (np.concatenate(a).astype(float) for a in (lengths, starts, ends))
    # by position along the path, left before right at one position (both sorts are stable)
    order = np.lexsort((np.array([side == "right" for side in sides], dtype=bool), u_start))
    pick = order.tolist()
    return PathTable(
        ids=[ids[k] for k in pick],
        sides=[sides[k] for k in pick],
        length=length[order],
        classes=_classes(length[order], robot),
        u_start=u_start[order],
        u_end=u_end[order],
        enters_at=_enters_at(u_start[order] - front),
        features=[features[k] for k in pick],
    )


def records_frame(table: PathTable) -> pd.DataFrame:
    """The ``records`` DataFrame of a :class:`PathTable`, with the columns of
    :class:`terrainkit.classify.Classification` ``records``."""
    import pandas as pd

    records = pd.DataFrame(
        {
            "ids": _objects(table.ids),
            "side": _objects(table.sides),
            "length": table.length,
            "class": table.classes,
            "u_start": table.u_start,
            "u_end": table.u_end,
            "enters_at": table.enters_at,
            "features": _objects(table.features),
        }
    )
    records["side"] = records["side"].astype(object)  # plain text cells, not pandas' str dtype
    records["class"] = records["class"].astype(object)
    return records


def path_records(
    terrain: Terrain, robot: Robot, intervals: Intervals, distance: float
) -> pd.DataFrame:
    """The records of the path section of a walk of ``distance`` mm: one row per side's
    interval that reaches into it (within :data:`TOLERANCE`), by position along the path,
    with the columns of :class:`terrainkit.classify.Classification` ``records``."""
    return records_frame(path_table(terrain, robot, intervals, distance))


def _enters_at(beyond: np.ndarray) -> np.ndarray:
    """The distance at which an interval starting ``beyond`` mm past the front reach comes on
    the path: 0 when it is in reach (within :data:`TOLERANCE`) at the start."""
    return np.where(beyond > TOLERANCE, beyond, 0.0)


def _objects(values: list[Any]) -> np.ndarray:
    """A 1-d object array of ``values`` (tuples stay whole cells); empty: a float array, the
    dtype pandas has always given an empty column of these records."""
    if not values:
        return np.empty(0)
    cells = np.empty(len(values), dtype=object)
    cells[:] = values
    return cells


def _apart(
    left: IntervalSet,
    right: IntervalSet,
    big_left: np.ndarray,
    big_right: np.ndarray,
    robot: Robot,
) -> bool:
    """Whether every big left interval lies farther from every big right one than a leg
    workspace spans, by a margin rounding cannot cross: then no pair's workspaces hold both at
    one trunk position (at any centre, the two ranges of positions are ``gap - max_step``
    apart), and :func:`violations` has nothing to look for."""
    starts_l, ends_l = left.starts[big_left], left.ends[big_left]
    starts_r, ends_r = right.starts[big_right], right.ends[big_right]
    scale = max(
        1.0,
        float(np.abs(np.concatenate([starts_l, ends_l, starts_r, ends_r])).max()),
        *(abs(c) for c in robot.centers),
        robot.max_step,
    )
    limit = robot.max_step + 2 * TOLERANCE + 1e-9 * scale
    # Only the pairs within limit + 1 mm of each other can be closer than the limit (a gap is
    # at least the distance between the two intervals): found by bisection, as both sides are
    # disjoint and sorted, so that memory stays linear (every pair of 5,000 big intervals a
    # side was a 200 MB matrix); their gaps are the dense formula's, value for value.
    first = np.searchsorted(ends_r, starts_l - (limit + 1.0), side="left")
    last = np.searchsorted(starts_r, ends_l + (limit + 1.0), side="right")
    counts = np.maximum(last - first, 0)
    i = np.repeat(np.arange(len(starts_l)), counts)
    j = np.repeat(first, counts) + np.arange(len(i)) - np.repeat(np.cumsum(counts) - counts, counts)
    gaps = np.maximum(starts_l[i], starts_r[j]) - np.minimum(ends_l[i], ends_r[j])
    return bool((gaps > limit).all())


def violations(robot: Robot, intervals: Intervals, distance: float) -> tuple[Violation, ...]:
    """Every (pair, left interval, right interval) of large-or-impassable obstacles that are in
    the workspaces of both legs of the pair at one trunk position u in [0, distance], each of
    these within the tolerance (the gap between the two intervals is two positions)."""
    left, right = intervals.left, intervals.right
    big_left = np.flatnonzero(class_index(left.lengths, robot) > 0)
    big_right = np.flatnonzero(class_index(right.lengths, robot) > 0)
    slack = 2 * TOLERANCE
    found: list[Violation] = []
    if not len(big_left) or not len(big_right):
        return ()
    if _apart(left, right, big_left, big_right, robot):
        return ()
    half = robot.max_step / 2
    for pair, center in enumerate(robot.centers, start=1):
        # LW [x + c - h, x + c + h] meets [a, b] for trunk positions x in [a - c - h, b - c + h].
        l_lo, l_hi = left.starts[big_left] - center - half, left.ends[big_left] - center + half
        r_lo, r_hi = right.starts[big_right] - center - half, right.ends[big_right] - center + half
        # Intervals of one side are disjoint and sorted, so both ends of their ranges are sorted.
        first = np.searchsorted(r_hi, l_lo - slack, side="left")
        last = np.searchsorted(r_lo, l_hi + slack, side="right")
        counts = np.maximum(last - first, 0)
        j = np.repeat(np.arange(len(big_left)), counts)
        k = (
            np.repeat(first, counts)
            + np.arange(len(j))
            - np.repeat(np.cumsum(counts) - counts, counts)
        )
        lo = np.maximum(l_lo[j], r_lo[k])
        hi = np.minimum(l_hi[j], r_hi[k])
        hit = (lo <= hi + slack) & (lo <= distance + TOLERANCE) & (hi >= -TOLERANCE)
        at = np.minimum(np.maximum(lo, 0.0), distance)
        left_ids, right_ids = left.ids, right.ids
        found.extend(
            Violation(pair, left_ids[big_left[jj]], right_ids[big_right[kk]], x)
            for jj, kk, x in zip(j[hit].tolist(), k[hit].tolist(), at[hit].tolist(), strict=True)
        )
    return tuple(sorted(found, key=lambda v: (v.at, v.pair)))
