"""Drawing a layout: a polygon for each planned obstacle inside its lane, written as GeoJSON.

Each obstacle of a :class:`~terrainkit.generate.layout.Layout` is drawn inside a random band of
its lane, spanning its planned interval less the ``foot_clearance`` the classification adds back,
so its class is decided by the length planned for it. Coordinates are rounded to the request's
``decimals``, which the layout keeps far enough from every class boundary.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.polygon import orient

from terrainkit._names import SHAPES  # the shape families of --shapes
from terrainkit.frame import LOCAL
from terrainkit.generate.layout import Layout, Limits
from terrainkit.robot import Robot

__all__ = ["SHAPES", "Shape", "draw_terrain", "dumps_terrain"]


Shape = Literal["rect", "convex", "any"]


def _band(side: str, robot: Robot, rng: np.random.Generator) -> tuple[float, float]:
    """A random band ``(v0, v1)`` of v inside the side's lane."""
    margin = 0.02 * (robot.outer - robot.inner)
    lo, hi = robot.inner + margin, robot.outer - margin
    width = (hi - lo) * rng.uniform(0.25, 0.9)
    v0 = rng.uniform(lo, hi - width)
    v0, v1 = v0, v0 + width
    if side == "right":
        v0, v1 = -v1, -v0
    return float(v0), float(v1)


def _rect(u0: float, u1: float, v0: float, v1: float) -> Polygon:
    return Polygon([(u0, v0), (u1, v0), (u1, v1), (u0, v1)])


def _convex(u0: float, u1: float, v0: float, v1: float, rng: np.random.Generator) -> Polygon:
    k = int(rng.integers(2, 7))
    points = [(u0, rng.uniform(v0, v1)), (u1, rng.uniform(v0, v1))]
    points += list(zip(rng.uniform(u0, u1, k), rng.uniform(v0, v1, k), strict=True))
    # Two points on the band's lower and upper edge keep the polygon from collapsing to a sliver.
    points += [(rng.uniform(u0, u1), v0), (rng.uniform(u0, u1), v1)]
    # the vectorised constructor: the same points, without a Point object for each
    hull = shapely.convex_hull(shapely.multipoints(np.asarray(points, dtype=float)))
    return hull if isinstance(hull, Polygon) and hull.area > 0 else _rect(u0, u1, v0, v1)


def _star(u0: float, u1: float, v0: float, v1: float, rng: np.random.Generator) -> Polygon:
    """A star-shaped (generally non-convex) polygon stretched to the box: simple by construction."""
    n = int(rng.integers(5, 11))
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    radii = rng.uniform(0.35, 1.0, n)
    x, y = radii * np.cos(angles), radii * np.sin(angles)
    if np.ptp(x) <= 0 or np.ptp(y) <= 0:
        return _rect(u0, u1, v0, v1)
    us = u0 + (x - x.min()) / np.ptp(x) * (u1 - u0)
    vs = v0 + (y - y.min()) / np.ptp(y) * (v1 - v0)
    poly = Polygon(list(zip(us, vs, strict=True)))
    return poly if poly.is_valid and poly.area > 0 else _rect(u0, u1, v0, v1)


def _shape(
    u0: float, u1: float, v0: float, v1: float, shapes: str, rng: np.random.Generator
) -> Polygon | MultiPolygon:
    if shapes == "rect":
        return _rect(u0, u1, v0, v1)
    if shapes == "convex":
        return _convex(u0, u1, v0, v1, rng)
    family = rng.choice(
        ["rect", "convex", "star", "hole", "multi"], p=[0.15, 0.25, 0.3, 0.15, 0.15]
    )
    if family == "rect":
        return _rect(u0, u1, v0, v1)
    if family == "convex":
        return _convex(u0, u1, v0, v1, rng)
    if family == "star":
        return _star(u0, u1, v0, v1, rng)
    if family == "hole":
        outer = _convex(u0, u1, v0, v1, rng)
        hole = shapely.affinity.scale(outer, 0.4, 0.4, origin=outer.centroid)
        return Polygon(outer.exterior.coords, [hole.exterior.coords])
    # Two parts, one above the other, whose along-track extents overlap: one interval for the side.
    length = u1 - u0
    split_hi = u0 + length * rng.uniform(0.55, 0.9)
    split_lo = u0 + length * rng.uniform(0.1, 0.45)
    mid, gap = (v0 + v1) / 2, (v1 - v0) * 0.1
    return MultiPolygon(
        [_convex(u0, split_hi, v0, mid - gap, rng), _convex(split_lo, u1, mid + gap, v1, rng)]
    )


def _rounded(coords: Any, decimals: int) -> Any:
    if isinstance(coords, tuple | list) and coords and isinstance(coords[0], int | float):
        return [round(float(x), decimals) + 0.0 for x in coords[:2]]
    return [_rounded(c, decimals) for c in coords]


def _geometry_json(geom: Polygon | MultiPolygon, decimals: int) -> dict[str, Any]:
    if isinstance(geom, MultiPolygon):
        geom = MultiPolygon([orient(part, 1.0) for part in geom.geoms])
    else:
        geom = orient(geom, 1.0)  # RFC 7946: exterior rings counter-clockwise
    mapping = shapely.geometry.mapping(geom)
    return {"type": mapping["type"], "coordinates": _rounded(mapping["coordinates"], decimals)}


def draw_terrain(
    layout: Layout, robot: Robot, shapes: str, rng: np.random.Generator, lim: Limits
) -> dict[str, Any]:
    """The terrain of ``layout`` as a GeoJSON dict: its start feature and one drawn obstacle each.

    Draws from ``rng`` in the layout's order, so the same stream gives the same terrain.
    """
    c = robot.foot_clearance
    features: list[dict[str, Any]] = [
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
            "properties": {"kind": "start", "heading": 0.0, "distance": layout.distance},
        }
    ]
    for number, item in enumerate(layout.obstacles, start=1):
        v0, v1 = _band(item.side, robot, rng)
        geom = _shape(item.start + c, item.end - c, v0, v1, shapes, rng)
        features.append(
            {
                "type": "Feature",
                "id": f"rock-{number}",
                "geometry": _geometry_json(geom, lim.decimals),
                "properties": {
                    "kind": "obstacle",
                    "height": round(float(rng.uniform(2.0, 30.0)), 1),
                },
            }
        )
    # local millimetres, said so that GDAL and geopandas do not read them as degrees
    return {"type": "FeatureCollection", **LOCAL.members(), "features": features}


def dumps_terrain(data: Mapping[str, Any]) -> str:
    """Serialize a terrain: one feature per line, stable key order (same terrain, same bytes)."""
    head = {key: value for key, value in data.items() if key != "features"}
    lines = [json.dumps(feature, allow_nan=False) for feature in data["features"]]
    body = ",\n".join(lines)
    prefix = json.dumps(head, allow_nan=False)[:-1]
    sep = ", " if head else ""
    return f'{prefix}{sep}"features": [\n{body}\n]}}\n'
