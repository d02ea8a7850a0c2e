"""A map's walking path: its one LineString feature of kind ``path`` (or ``--path FILE``), read
and put on the terrain (:func:`held_path`, :func:`with_path`).

The walk starts at the path's first vertex heading along its first segment: a map with a path
and no start feature starts there; a start feature (or ``--start``) must lie within
:data:`~terrainkit.lanes.TOLERANCE` of that vertex (its heading is the path's). A ``distance``
in the start must not run past the path's end. See ``docs/terrain-format.md`` (Paths).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from terrainkit._format import MAX_COORDINATE, beyond_limit, feature_id, show
from terrainkit.path import PathFrame, path_problem
from terrainkit.problems import Problem
from terrainkit.terrain import Terrain

__all__ = ["HeldPath", "held_path", "path_coordinates", "with_path"]

#: The one tolerance of the method (terrainkit.lanes.TOLERANCE; lanes imports the terrain).
_TOLERANCE = 1e-3


@dataclass
class HeldPath:
    """What a document's path features are: the first one's ``coordinates`` (map units; ``None``
    when there is none or it is bad), its feature ``index`` and ``fid``, every path feature's
    index (``indices``: the feature walker skips them), the problems found and ``start``, the
    start pose ``(x, y, heading)`` the path gives a map without a start feature."""

    coordinates: np.ndarray | None = None
    index: int | None = None
    fid: Any = None
    indices: frozenset[int] = frozenset()
    problems: list[Problem] = field(default_factory=list)
    start: tuple[float, float, float] | None = None

    def attach(self, terrain: Terrain | None, problems: list[Problem]) -> Terrain | None:
        """``terrain`` walked along this path (``None`` when the path or anything else is
        wrong); its problems go to ``problems``."""
        problems.extend(self.problems)
        if terrain is None or self.coordinates is None or self.problems:
            return None if self.problems else terrain
        placed, problem = with_path(terrain, self.coordinates, self.index, self.fid)
        if problem is not None:
            problems.append(problem)
        return placed


def path_coordinates(geometry: Any) -> np.ndarray | str:
    """A path feature's positions (a LineString, or a MultiLineString of one line), or what
    is wrong with them."""
    gtype = geometry.get("type") if isinstance(geometry, dict) else None
    coordinates = geometry.get("coordinates") if isinstance(geometry, dict) else None
    if gtype == "MultiLineString" and isinstance(coordinates, list) and len(coordinates) == 1:
        gtype, coordinates = "LineString", coordinates[0]
    if gtype != "LineString":
        return f"the path must be a LineString, not {show(gtype)}"
    if not isinstance(coordinates, list) or any(
        not isinstance(p, list) or any(isinstance(c, bool) for c in p) for p in coordinates
    ):
        return "a path must be a list of positions"
    problem = path_problem(coordinates)
    if problem is not None:
        return problem
    xy = np.asarray(coordinates, dtype=float)[:, :2]
    outside = np.flatnonzero(~(np.abs(xy) <= MAX_COORDINATE).all(axis=1))
    if len(outside):
        return f"path: {beyond_limit(xy[outside[0]])}"
    return xy


def held_path(features: Any) -> HeldPath:
    """The path features of a document's ``features``."""
    held = HeldPath()
    if not isinstance(features, list | tuple):
        return held
    indices, has_start = [], False
    for index, feature in enumerate(features):
        properties = feature.get("properties") if isinstance(feature, dict) else None
        kind = properties.get("kind") if isinstance(properties, dict) else None
        has_start = has_start or kind == "start"
        if kind != "path":
            continue
        indices.append(index)
        fid = feature_id(feature, properties, index)
        if held.index is not None:
            message = f"a second path feature (the first is feature {held.index})"
            held.problems.append(Problem("path-multiple", "error", message, index, fid))
            continue
        held.index, held.fid = index, fid
        found = path_coordinates(feature.get("geometry"))
        if isinstance(found, str):
            held.problems.append(Problem("path-invalid", "error", found, index, fid))
        else:
            held.coordinates = found
    held.indices = frozenset(indices)
    if held.coordinates is not None and not has_start:
        held.start = start_pose(held.coordinates)
    return held


def start_pose(coordinates: np.ndarray) -> tuple[float, float, float]:
    """The start pose a path gives: its first vertex, heading along its first segment."""
    frame = PathFrame.of(coordinates)
    x, y = frame.vertices[0].tolist()
    return (x, y, frame.start_heading)


def with_path(
    terrain: Terrain, coordinates: np.ndarray, index: int | None = None, fid: Any = None
) -> tuple[Terrain | None, Problem | None]:
    """``terrain`` walked along the path of ``coordinates`` (the map's units), or the problem:
    a start off the path's first vertex, a distance past its end."""
    line = terrain.frame.to_local(np.array([shapely.linestrings(coordinates)]))[0]
    frame = PathFrame.of(shapely.get_coordinates(line))
    frame = dataclasses.replace(frame, feature=index, feature_id=fid)
    start = terrain.start
    x0, y0 = frame.vertices[0].tolist()
    off = math.hypot(start.x - x0, start.y - y0)
    if off > _TOLERANCE:
        scale = terrain.frame.mm_per_unit
        message = (
            f"the start ({start.x / scale:g}, {start.y / scale:g}) is {off:g} mm from the "
            f"path's first vertex ({x0 / scale:g}, {y0 / scale:g}) (map units): a walk along "
            "a path starts at its first vertex"
        )
        return None, Problem("path-start-off", "error", message, start.index, None)
    if start.distance is not None and start.distance > frame.length + _TOLERANCE:
        message = (
            f"the start's distance {start.distance:g} mm runs past the path's end "
            f"(the path is {frame.length:g} mm long)"
        )
        return None, Problem("path-distance", "error", message, index, fid)
    pose = dataclasses.replace(start, x=x0, y=y0, heading=frame.start_heading)
    return dataclasses.replace(terrain, start=pose, path=frame), None


def read_path_file(path: Any) -> np.ndarray:
    """The path of ``--path FILE`` (map units): a GeoJSON FeatureCollection, Feature or
    geometry, or an OGR source (the gis extra), holding one LineString (of kind ``path``, or
    with no kind).

    Raises
    ------
    ParameterError
        The file cannot be read or holds no single path (the message names it).
    """
    from terrainkit import gis
    from terrainkit._io import InputTooLarge, read_bounded
    from terrainkit._json import NOT_JSON, parse_json
    from terrainkit.errors import ParameterError

    where = f"--path {path}"
    try:
        if gis.is_ogr_source(path):
            document: Any = gis.read_ogr(path).document
        else:
            document, _ = parse_json(read_bounded(path).decode("utf-8-sig"))
    except FileNotFoundError:
        raise ParameterError(f"{where}: no such file", parameter="path") from None
    except (OSError, UnicodeDecodeError, InputTooLarge, ValueError, gis.OgrReadError) as exc:
        raise ParameterError(f"{where}: cannot read: {exc}", parameter="path") from None
    if document is NOT_JSON:
        raise ParameterError(f"{where}: not JSON, nor an OGR source", parameter="path")
    if isinstance(document, dict) and document.get("type") == "FeatureCollection":
        features = document.get("features")
        features = features if isinstance(features, list) else []
        lines = [
            f
            for f in features
            if isinstance(f, dict)
            and (f.get("geometry") or {}).get("type") in ("LineString", "MultiLineString")
        ]
        paths = [f for f in lines if (f.get("properties") or {}).get("kind") == "path"]
        lines = paths or lines
        if len(lines) != 1:
            message = f"{where}: holds {len(lines)} LineString features; the path is one"
            raise ParameterError(message, parameter="path")
        geometry = lines[0].get("geometry")
    elif isinstance(document, dict) and document.get("type") == "Feature":
        geometry = document.get("geometry")
    else:
        geometry = document
    found = path_coordinates(geometry)
    if isinstance(found, str):
        raise ParameterError(f"{where}: {found}", parameter="path")
    return found
