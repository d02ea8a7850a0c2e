"""The classified copy of a terrain a study folder keeps (``terrains/<name>.geojson``), which
the report draws: the terrain classified at its default distance, in the local frame the study
measured in."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from planner.study._records import COUNT_COLUMNS
from terrainkit._io import plain_json
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = ["classified_geojson"]


def classified_geojson(
    terrain: Terrain, robot: Robot, *, heightmap: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The terrain classified at its default distance, as the folder keeps it.

    ``Classification.to_geojson`` (each obstacle's class, side and records per side; both
    lanes), plus the start as a feature and a ``terrainkit`` member with the distance and
    counts, and for a heightmap how its obstacles were found (``heightmap``: the raster's name,
    step height, cell size, ground window). The report draws terrains from this.

    The copy is in the local millimetre frame the study measured in, whatever the map's own
    frame: a map in metres or a projected CRS is written as its local mm terrain, so that the
    copy's start and obstacles share one frame and the report reads it as every other copy.
    """
    from terrainkit.classify import survey
    from terrainkit.frame import LOCAL

    if not terrain.frame.is_identity:
        terrain = dataclasses.replace(terrain, frame=LOCAL)
    measured = survey(terrain, robot)
    distance = float(measured.default_distance)
    description = measured.classify(distance)
    document = description.to_geojson()
    features = [
        f for f in document["features"] if (f.get("properties") or {}).get("kind") != "start"
    ]
    start = terrain.start
    features.append(
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [start.x, start.y]},
            "properties": {"kind": "start", "heading": start.heading, "distance": distance},
        }
    )
    document["features"] = features
    document["terrainkit"] = {
        "name": terrain.name,
        "distance": distance,
        "counts": {key: int(description.counts[key]) for key in COUNT_COLUMNS},
        "violations": len(description.violations),
        "robot": robot.to_dict(),
    }
    if heightmap is not None:
        document["terrainkit"]["heightmap"] = dict(heightmap)
    return plain_json(document)
