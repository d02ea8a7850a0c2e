"""The verdict on a path section: every finding of the classification, with its code and
severity from :data:`terrainkit.problems.CATALOGUE` (stage ``path``) — a start foot on an
obstacle, a path section that misses the map, impassable obstacles, opposite-workspace
violations. :attr:`terrainkit.classify.Classification.findings` is this, and ``passable`` and
every command's exit status derive from it alone (docs/verdicts.md).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from terrainkit._method import PathTable, Violation
from terrainkit.lanes import TOLERANCE
from terrainkit.problems import Problem, listed
from terrainkit.robot import Robot, leg_named
from terrainkit.terrain import Terrain

__all__ = ["path_findings"]


def path_findings(
    terrain: Terrain,
    robot: Robot,
    distance: float,
    records: PathTable,
    violations: Sequence[Violation],
    start_conflicts: Sequence[tuple[str, tuple[str | int, ...]]],
    bounds: np.ndarray,
) -> tuple[Problem, ...]:
    """Every finding about a path section, in the order start, misses-the-map, impassable,
    violations: :attr:`terrainkit.classify.Classification.findings` (its records, as the
    columns of a :class:`~terrainkit._method.PathTable`, and ``violations``, and its survey's
    ``start_conflicts`` and obstacle ``bounds`` in the walking frame)."""
    index_of: dict[Any, int] = {}
    for fid, index in zip(terrain.ids, terrain.indices, strict=True):
        index_of.setdefault(fid, index)
    problems = []
    for leg, ids in start_conflicts:
        rear, _ = robot.leg_workspace(leg_named(leg))
        problems.append(
            Problem.of(
                "start-on-obstacle",
                f"the start pose puts the foot of leg {leg} (u = {rear:g}, the rear of its "
                f"workspace) on obstacle {_names(ids)}",
                index_of.get(ids[0]),
                ids[0],
            )
        )
    missed = _misses_map(terrain, robot, distance, bounds)
    if missed is not None:
        problems.append(Problem.of("path-misses-map", missed))
    impassable = np.flatnonzero(records.classes == "impassable").tolist()
    lengths, starts, ends = (records.length, records.u_start, records.u_end)
    for k in impassable:
        ids = tuple(records.ids[k])
        problems.append(
            Problem.of(
                "impassable-on-path",
                f"impassable obstacle {_names(ids)} on the {records.sides[k]} side within "
                f"distance {distance:g}: {float(lengths[k]):g} mm along the path (u "
                f"{float(starts[k]):g} to {float(ends[k]):g}), longer than max_crossing "
                f"({robot.max_crossing:g})",
                records.features[k][0],
                ids[0],
            )
        )
    for violation in violations:
        problems.append(
            Problem.of(
                "opposite-workspace",
                f"large obstacles {_names(violation.left)} (left) and "
                f"{_names(violation.right)} (right) are in the workspaces of both legs of pair "
                f"{violation.pair} at trunk position u = {violation.at:g}, within distance "
                f"{distance:g}",
                index_of.get(violation.left[0]),
                violation.left[0],
            )
        )
    return tuple(problems)


def _misses_map(terrain: Terrain, robot: Robot, distance: float, bounds: np.ndarray) -> str | None:
    """The message of ``path-misses-map``, or ``None``: the map has obstacles, and the path
    section (every leg workspace along the walk, across both lanes) does not even overlap the
    box around them — the start is far from every feature (a wrong ``--start``, units or
    CRS). A map without obstacles (flat ground) is a path like any other. Without a
    ``distance`` in its start the map names no section, so everything ahead of the start
    counts as ahead of the walk. Touching is overlapping, within :data:`TOLERANCE`, as in
    every other on-edge decision of the method."""
    if not len(bounds):
        return None
    # as shapely.total_bounds: the box around every obstacle (NaN bounds of nothing ignored)
    x0, y0 = np.nanmin(bounds[:, :2], axis=0).tolist()
    x1, y1 = np.nanmax(bounds[:, 2:], axis=0).tolist()
    rear, front = robot.reach
    u0 = rear
    u1 = front + distance if terrain.start.distance is not None else math.inf
    v = robot.outer
    tol = TOLERANCE
    if x1 >= u0 - tol and x0 <= u1 + tol and y1 >= -v - tol and y0 <= v + tol:
        return None
    frame = terrain.frame
    if frame.declared and frame.needs_start:
        x, y = frame.origin
        where = f"({x:.10g}, {y:.10g}) in {frame.crs or 'the map frame'} ({frame.units})"
    else:
        where = f"({terrain.start.x:.10g}, {terrain.start.y:.10g})"
    return (
        f"the path section from the start at {where} (u {u0:g} to {u1:g} mm, within "
        f"{v:g} mm of the walking line) does not overlap the {len(terrain.geometries)} "
        f"obstacles, which lie at u {x0:.6g} to {x1:.6g}, v {y0:.6g} to {y1:.6g} mm: "
        "nothing on the map was judged; check the start (--start X,Y,HEADING in the map's "
        "units), the units and the CRS"
    )


def _names(ids: Any) -> str:
    return listed((json.dumps(i) for i in ids), sep=" + ")
