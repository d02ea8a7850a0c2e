"""The lanes: each side's obstacle intervals along the walking direction, the first step of the
method (Socha, Kutilek et al. 2016, section 2.2).

Each side's legs move their feet along that side's *lane* (``v`` in ``[inner, outer]`` on the
left, ``[-outer, -inner]`` on the right), so a side sees the terrain as the projection onto the
walking direction ``u`` of every obstacle's part inside its lane. :func:`measure` makes that
projection; :func:`terrainkit.classify.survey` keeps it, once per terrain and robot.

Every on-edge case is decided with one tolerance, :data:`TOLERANCE` (``docs/method.md``,
"Tolerance"): two positions closer than it are the same position.
"""

from __future__ import annotations

import itertools
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
import shapely

from terrainkit._util import gc_paused
from terrainkit.errors import TerrainFileError
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = ["SIDES", "TOLERANCE", "IntervalSet", "Intervals", "Side", "lane_bounds", "measure"]

Side = Literal["left", "right"]
SIDES: tuple[Side, Side] = ("left", "right")
#: The one tolerance (mm) of every geometric decision of the method and the walking model: a
#: position within it of a decision point (a lane edge, the path section's ends, an obstacle's
#: edge for a foot) is on that point, and a length or gap (two positions, each within it) within
#: twice it of a threshold (a class limit, touching) is on that threshold. GIS round trips carry
#: noise of ~1e-8 mm; the bundled terrains' edges lie on 0.5 mm.
TOLERANCE = 1e-3
#: Segments per quarter circle when obstacles are grown by the foot clearance: the grown outline
#: lies within 3e-4 x clearance of the exact round one.
_CLEARANCE_QUAD_SEGS = 64
_POLYGON = 3
#: From this many obstacles on, the two lanes are measured in two threads.
_THREADED_FROM = 5_000


@dataclass(frozen=True, eq=False)
class IntervalSet:
    """One side's obstacle intervals along ``u``: sorted, closed ``[start, end]``, and more than
    ``2 * TOLERANCE`` apart (closer ones are one interval).

    ``owners[offsets[k]:offsets[k + 1]]`` are the positions (into ``terrain.ids``) of the
    obstacles that make up interval ``k``.
    """

    side: Side
    starts: np.ndarray
    ends: np.ndarray
    owners: np.ndarray
    offsets: np.ndarray
    terrain_ids: tuple[str | int, ...] = field(repr=False)

    def __len__(self) -> int:
        return len(self.starts)

    @property
    def lengths(self) -> np.ndarray:
        return self.ends - self.starts

    @cached_property
    def members(self) -> tuple[tuple[int, ...], ...]:
        """Positions (into ``terrain.ids``) of the obstacles that make up each interval."""
        owners = self.owners.tolist()
        bounds = self.offsets.tolist()
        return tuple(tuple(dict.fromkeys(owners[a:b])) for a, b in itertools.pairwise(bounds))

    @cached_property
    def ids(self) -> tuple[tuple[str | int, ...], ...]:
        """The ids of the obstacles that make up each interval, in order along ``u``."""
        names = self.terrain_ids
        return tuple(tuple(names[o] for o in group) for group in self.members)

    def at(self, u: float) -> int | None:
        """Index of the interval ``u`` lies in or within :data:`TOLERANCE` of, or ``None``
        where ``u`` is free."""
        k = int(np.searchsorted(self.starts - TOLERANCE, u, side="right")) - 1
        if k >= 0 and u <= self.ends[k] + TOLERANCE:
            return k
        return None


@dataclass(frozen=True, eq=False)
class Intervals:
    """Both sides' obstacle intervals of a terrain for one robot, in the walking frame."""

    robot: Robot
    left: IntervalSet
    right: IntervalSet

    def side(self, name: Side) -> IntervalSet:
        return self.left if name == "left" else self.right

    def foot_conflicts(self, side: Side, u: float) -> tuple[str | int, ...]:
        """Ids of the obstacles a foot at ``u`` on ``side`` would stand on, or stand within
        :data:`TOLERANCE` of (empty when free)."""
        intervals = self.side(side)
        k = intervals.at(u)
        return () if k is None else intervals.ids[k]


def lane_bounds(robot: Robot, side: Side) -> tuple[float, float]:
    """The lane of ``side``: ``(v_lo, v_hi)`` across the walking direction."""
    return (robot.inner, robot.outer) if side == "left" else (-robot.outer, -robot.inner)


def measure(terrain: Terrain, robot: Robot) -> Intervals:
    """Each side's obstacle intervals: the projections onto ``u`` of every obstacle's part
    inside that side's lane, grown by the foot clearance, overlapping or touching ones (at
    most ``2 * TOLERANCE`` apart) merged.

    Only parts that reach more than :data:`TOLERANCE` into the lane count: an obstacle that
    touches a lane's edge, or crosses it by GIS noise, is not in that lane. A part that counts is
    measured exactly: the u-extent of the obstacle's part inside the lane.
    """
    with gc_paused(), np.errstate(all="ignore"):
        if terrain.path is not None:
            local = _along_path(terrain, robot)
        else:
            local = terrain.to_local(terrain.geometries)
            if robot.foot_clearance > 0 and len(local):
                local = shapely.buffer(local, robot.foot_clearance, quad_segs=_CLEARANCE_QUAD_SEGS)
        bounds = shapely.bounds(local)
        if len(local) < _THREADED_FROM:
            sets = {
                side: _side_intervals(local, bounds, terrain.ids, robot, side) for side in SIDES
            }
        else:  # shapely releases the GIL: measure both lanes at once
            with ThreadPoolExecutor(max_workers=2) as pool:
                futures = {
                    side: pool.submit(_side_intervals, local, bounds, terrain.ids, robot, side)
                    for side in SIDES
                }
            sets = {side: future.result() for side, future in futures.items()}
    return Intervals(robot, sets["left"], sets["right"])


def _along_path(terrain: Terrain, robot: Robot) -> np.ndarray:
    """The obstacles in the path's frame, grown by the foot clearance in the world (a foot's
    clearance is world millimetres; the frame stretches across a bend).

    Raises
    ------
    TerrainFileError
        The path bends tighter than the workspaces' outer edge, or comes back over itself.
    """
    path = terrain.path
    assert path is not None
    rear, front = robot.reach
    problem = path.check(robot.outer, rear, front)
    if problem is not None:
        raise TerrainFileError(
            terrain.source,
            f"{problem} (robot {robot.name!r})",
            feature=path.feature,
            feature_id=path.feature_id,
            code="path-bend",
        )
    world = terrain.geometries
    if robot.foot_clearance > 0 and len(world):
        world = shapely.buffer(world, robot.foot_clearance, quad_segs=_CLEARANCE_QUAD_SEGS)
    return path.to_local(world, robot.outer + 2 * TOLERANCE)  # the lanes' band, no wider


def _side_intervals(
    local: np.ndarray,
    bounds: np.ndarray,
    ids: tuple[str | int, ...],
    robot: Robot,
    side: Side,
) -> IntervalSet:
    v_lo, v_hi = lane_bounds(robot, side)
    starts, ends, owners = _lane_projections(local, bounds, v_lo, v_hi)
    if not len(starts):
        empty = np.empty(0)
        return IntervalSet(side, empty, empty, np.empty(0, dtype=int), np.zeros(1, dtype=int), ids)
    order = np.lexsort((ends, starts))
    starts, ends, owners = starts[order], ends[order], owners[order]
    reach_so_far = np.maximum.accumulate(ends)
    opens = np.ones(len(starts), dtype=bool)
    opens[1:] = starts[1:] > reach_so_far[:-1] + 2 * TOLERANCE  # a gap, two positions
    first = np.flatnonzero(opens)
    return IntervalSet(
        side,
        starts[first],
        np.maximum.reduceat(ends, first),
        owners,
        np.append(first, len(starts)),
        ids,
    )


def _lane_projections(
    local: np.ndarray, bounds: np.ndarray, v_lo: float, v_hi: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """u-extent of every areal part of every obstacle inside ``v_lo <= v <= v_hi`` that
    reaches more than :data:`TOLERANCE` into that band."""
    if not len(local):
        empty = np.empty(0)
        return empty, empty, np.empty(0, dtype=int)
    reaches = (bounds[:, 3] > v_lo) & (bounds[:, 1] < v_hi)
    inside = reaches & (bounds[:, 1] >= v_lo) & (bounds[:, 3] <= v_hi)
    cut = np.flatnonzero(reaches & ~inside)
    whole = np.flatnonzero(inside)
    pieces = local[whole]
    owners = whole
    if len(cut):
        u_lo = bounds[cut, 0].min() - 1.0
        u_hi = bounds[cut, 2].max() + 1.0
        lane = shapely.box(u_lo, v_lo, u_hi, v_hi)
        pieces = np.concatenate([pieces, shapely.intersection(local[cut], lane)])
        owners = np.concatenate([owners, cut])
    parts, owners = _polygon_parts(pieces, owners)
    extent = shapely.bounds(parts)
    # A connected part's interior spans (v_min, v_max): it reaches into the band deeper than the
    # tolerance exactly when both of these hold.
    deep = (extent[:, 3] > v_lo + TOLERANCE) & (extent[:, 1] < v_hi - TOLERANCE)
    return extent[deep, 0], extent[deep, 2], owners[deep]


def _polygon_parts(geometries: np.ndarray, owners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flatten multi-part geometries and collections to their Polygons with area."""
    while len(geometries):
        parts, index = shapely.get_parts(geometries, return_index=True)
        flat = len(parts) == len(geometries) and (shapely.get_type_id(parts) <= _POLYGON).all()
        geometries, owners = parts, owners[index]
        if flat:
            break
    keep = (shapely.get_type_id(geometries) == _POLYGON) & (shapely.area(geometries) > 0)
    return geometries[keep], owners[keep]
