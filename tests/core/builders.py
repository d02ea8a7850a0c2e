"""Builders for hand-made terrains (import as ``tests.core.builders``)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import shapely

from terrainkit import Terrain, load_terrain


def feature(geometry: shapely.Geometry | dict, fid: Any = None, **properties: Any) -> dict:
    geo = geometry if isinstance(geometry, dict) else json.loads(shapely.to_geojson(geometry))
    out: dict[str, Any] = {"type": "Feature", "properties": properties, "geometry": geo}
    if fid is not None:
        out["id"] = fid
    return out


def start(x: float = 0.0, y: float = 0.0, heading: float = 0.0, **extra: Any) -> dict:
    props = {"kind": "start", "heading": heading, **extra}
    return {
        "type": "Feature",
        "properties": props,
        "geometry": {"type": "Point", "coordinates": [x, y]},
    }


def collection(*features: dict) -> dict:
    return {"type": "FeatureCollection", "features": list(features)}


def terrain_of(*geometries: shapely.Geometry, start_feature: dict | None = None) -> Terrain:
    """A terrain whose obstacles ``o0, o1, ...`` are ``geometries``; start at the origin."""
    features = [feature(g, f"o{i}") for i, g in enumerate(geometries)]
    if start_feature is not None:
        features.append(start_feature)
    return load_terrain(collection(*features), name="test.geojson")


#: An obstacle given as ``(side, u_start, u_end)`` along a path from the origin along +x.
Interval = tuple[str, float, float]


def lane_terrain(
    obstacles: Sequence[Interval] = (), distance: float | None = 140.0, name: str = "test"
) -> Terrain:
    """A terrain with its start at the origin heading +x and obstacles ``rock-0, rock-1, ...``
    drawn as rectangles well inside their lane (v in [25, 45] on the left, [-45, -25] on the
    right, for lanes [20, 50]), so that each one's interval on its side is exactly
    ``[u_start, u_end]``."""
    rocks = []
    for k, (side, a, b) in enumerate(obstacles):
        lo, hi = (25.0, 45.0) if side == "left" else (-45.0, -25.0)
        rocks.append(feature(shapely.box(a, lo, b, hi), f"rock-{k}", kind="obstacle"))
    extra = {} if distance is None else {"distance": distance}
    return load_terrain(collection(start(**extra), *rocks), name=f"{name}.geojson")


def write_json(directory: Path, data: Any, name: str = "map.geojson") -> Path:
    """Write ``data`` (JSON-able, or a str written as it is) to ``directory / name``."""
    path = directory / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path
