"""Curved paths for the path tests, and a straight map's obstacles laid along one.

A straight map's obstacles, in its walking frame (u, v), are laid along a path by reading (u, v)
as (s, n) and mapping to the world with the path's frame: the same obstacles at the same
places along the walk, bent with the path. The curved map must then describe as the straight
one does.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import shapely

from terrainkit.path import PathFrame
from terrainkit.terrain import Terrain

#: Chord step of the arcs (degrees): arcs are drawn as polylines, as a planner writes them.
STEP = 1.0


def arc(radius: float, degrees: float, side: int = 1, start=(0.0, 0.0), heading=0.0):
    """A circular arc from ``start`` heading ``heading`` (degrees), turning left (side 1) or
    right (side -1), as vertices every :data:`STEP` degrees."""
    turns = np.radians(np.arange(0.0, degrees + STEP / 2, STEP))
    local = np.column_stack([radius * np.sin(turns), side * radius * (1 - np.cos(turns))])
    h = np.radians(heading)
    rotation = np.array([[np.cos(h), np.sin(h)], [-np.sin(h), np.cos(h)]])
    return local @ rotation + np.asarray(start)


def s_curve(radius: float, degrees: float) -> np.ndarray:
    """A left arc, then a right arc of the same radius and turn, joined smoothly."""
    first = arc(radius, degrees)
    second = arc(radius, degrees, -1, start=first[-1], heading=degrees)
    return np.vstack([first, second[1:]])


PATHS: dict[str, np.ndarray] = {
    "left-arc": arc(300.0, 120.0),
    "right-arc": arc(300.0, 120.0, -1),
    "s-curve": s_curve(300.0, 60.0),
}


def laid_along(straight: Terrain, path: np.ndarray) -> dict[str, Any]:
    """A GeoJSON map: ``straight``'s obstacles laid along ``path`` (its walking frame read as
    the path's), with the path feature and the start distance of the straight map."""
    frame = PathFrame.of(path)
    world = frame.to_world_geometries(straight.to_local(straight.geometries))
    features: list[dict[str, Any]] = [
        {
            "type": "Feature",
            "id": fid,
            "properties": {},
            "geometry": json.loads(shapely.to_geojson(geometry)),
        }
        for fid, geometry in zip(straight.ids, world, strict=True)
    ]
    features.append(
        {
            "type": "Feature",
            "id": "path",
            "properties": {"kind": "path"},
            "geometry": {"type": "LineString", "coordinates": path.tolist()},
        }
    )
    if straight.start.distance is not None:  # a start on the path's first vertex, its distance
        features.append(
            {
                "type": "Feature",
                "properties": {"kind": "start", "distance": straight.start.distance},
                "geometry": {"type": "Point", "coordinates": path[0].tolist()},
            }
        )
    return {"type": "FeatureCollection", "features": features}
