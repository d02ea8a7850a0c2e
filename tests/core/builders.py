"""Builders for hand-made terrains (import as ``tests.core.builders``)."""

from __future__ import annotations

import json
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


def write_json(directory: Path, data: Any, name: str = "map.geojson") -> Path:
    """Write ``data`` (JSON-able, or a str written as it is) to ``directory / name``."""
    path = directory / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path
