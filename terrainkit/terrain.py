"""The terrain model and the rules of the terrain format.

A terrain file is a GeoJSON FeatureCollection of obstacle polygons in planar millimetres. This
module holds the :class:`Terrain` model and the format's rules: a feature's identity
(:func:`feature_id`), its kind (:func:`feature_kind`), ring names and why a polygon is invalid,
and the walk over a parsed document (:func:`read_document`) that collects every problem
(:class:`~terrainkit.problems.Problem`, codes in :data:`terrainkit.problems.CATALOGUE`)
instead of stopping at the first. Sources (files, bytes, stdin) are read by
:mod:`terrainkit.io`, the one reader, which ends here.

The module is longer than most: the walker is one idea (each rule of the format, checked once
per feature with a message naming the place), kept beside the model it builds; its fast path
for plain polygons and its vectorized ring checks are what make 100k-obstacle maps quick.
"""

from __future__ import annotations

import json
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from terrainkit.frame import LOCAL, MEMBER, Frame, frame_of
from terrainkit.limits import LIMITS
from terrainkit.problems import Problem, Severity

__all__ = [
    "KINDS",
    "Problem",
    "Severity",
    "Start",
    "Terrain",
    "explain_invalid",
    "feature_id",
    "feature_kind",
    "features_of",
    "id_key",
    "is_obstacle",
    "read_document",
    "ring_name",
]

#: The feature kinds a terrain file may hold. ``lane`` features are written by
#: ``terrainkit classify --format geojson`` and ignored when read back.
KINDS: tuple[str, ...] = ("obstacle", "start", "lane")

_POLYGONAL = ("Polygon", "MultiPolygon")
_GEOMETRY_TYPES = (
    "Point",
    "MultiPoint",
    "LineString",
    "MultiLineString",
    "Polygon",
    "MultiPolygon",
    "GeometryCollection",
)
#: A whole map inside this many units that also fits in [-180, 180] x [-90, 90] is taken for
#: longitude/latitude degrees: no hexapod terrain in millimetres is under 1 mm across.
_DEGREE_MAP_EXTENT = 1.0


@dataclass(frozen=True)
class Start:
    """The trunk centre at the start, its heading (degrees counter-clockwise from +x) and the
    path length to describe (``None``: not given)."""

    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0
    distance: float | None = None
    index: int | None = None


@dataclass(frozen=True, eq=False)
class Terrain:
    """A terrain read from a file: obstacles (world coordinates, mm) and the start pose.

    ``frame`` is the map's own frame (units, CRS; :class:`~terrainkit.frame.Frame`): a map in
    metres or a projected CRS is measured in millimetres from its start, and its outputs
    (:meth:`to_geojson`, :meth:`to_geodataframe`) go back to the map's coordinates.

    Obstacles are kept column-wise (``ids``, ``indices``, ``geometries``, ``heights``) so that
    maps of 100k obstacles are measured with vectorized shapely calls. ``features`` are the input
    features in file order, obstacles without their ``geometry`` member (it is ``geometries``, the
    same float64 coordinates); ``document`` is the collection's other top-level members.
    :meth:`to_geojson` puts the two back together.
    """

    source: str
    start: Start
    ids: tuple[str | int, ...]
    indices: tuple[int, ...]
    geometries: np.ndarray
    heights: tuple[float | None, ...]
    features: tuple[Any, ...] = field(repr=False)
    document: dict[str, Any] = field(repr=False, default_factory=dict)
    frame: Frame = field(repr=False, default=LOCAL)

    @property
    def name(self) -> str:
        """The file's stem (``paper-3`` for ``data/terrains/paper-3.geojson``)."""
        return Path(self.source).stem

    def __len__(self) -> int:
        return len(self.ids)

    def to_local(self, geometries: np.ndarray) -> np.ndarray:
        """Geometries in the walking frame: u along the heading from the start, v to its left."""
        cos, sin = _heading_cos_sin(self.start.heading)
        origin = np.array([self.start.x, self.start.y])
        rotation = np.array([[cos, -sin], [sin, cos]])
        return shapely.transform(geometries, lambda xy: (xy - origin) @ rotation)

    def to_world(self, geometries: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_local`."""
        cos, sin = _heading_cos_sin(self.start.heading)
        origin = np.array([self.start.x, self.start.y])
        rotation = np.array([[cos, sin], [-sin, cos]])
        return shapely.transform(geometries, lambda uv: uv @ rotation + origin)

    def to_map(self, geometries: np.ndarray) -> np.ndarray:
        """World geometries (mm) in the map's own coordinates (:attr:`frame`)."""
        return self.frame.to_map(geometries)

    def to_geojson(self) -> dict[str, Any]:
        """The terrain as a GeoJSON FeatureCollection: the input features, unchanged, in the
        map's own coordinates, with the frame's members (``terrainkit`` and a ``crs`` member
        GDAL and geopandas read; a local millimetre map gets an engineering CRS, so that no GIS
        tool takes its millimetres for degrees)."""
        document: dict[str, Any] = {"type": "FeatureCollection"}
        document |= {k: v for k, v in self.document.items() if k not in ("features", "type")}
        for key, value in self.frame.members().items():
            document.setdefault(key, value)
        features = [json.loads(json.dumps(f)) for f in self.features]
        geometries = self.to_map(self.geometries)
        shapes = shapely.to_geojson(geometries) if len(geometries) else []
        for index, shape in zip(self.indices, shapes, strict=True):
            features[index]["geometry"] = json.loads(shape)
        document["features"] = features
        return document

    @property
    def __geo_interface__(self) -> dict[str, Any]:
        """The terrain as GeoJSON (:meth:`to_geojson`), for shapely, geopandas and others."""
        return self.to_geojson()

    def to_geodataframe(self) -> Any:
        """The terrain as a ``geopandas.GeoDataFrame`` in the map's CRS: one row per feature,
        columns ``id``, the properties and ``geometry``. Needs geopandas."""
        from terrainkit.gis import to_geodataframe

        return to_geodataframe(self.to_geojson(), self.frame.wkt)


_QUARTER_TURNS = {0.0: (1.0, 0.0), 90.0: (0.0, 1.0), 180.0: (-1.0, 0.0), 270.0: (0.0, -1.0)}
_QUARTER_TURNS |= {turn - 360.0: _QUARTER_TURNS[turn] for turn in (90.0, 180.0, 270.0)}


def _heading_cos_sin(heading: float) -> tuple[float, float]:
    # fmod is exact: a heading of 1e20 degrees is exactly 280, and the trigonometry must see 280
    # (radians(1e20) has lost every digit of the turn).
    turns = math.fmod(heading, 360.0)
    # Exact values at the quarter turns keep axis-aligned maps axis-aligned.
    if turns in _QUARTER_TURNS:
        return _QUARTER_TURNS[turns]
    radians = math.radians(turns)
    return math.cos(radians), math.sin(radians)


# --------------------------------------------------------------------------------------------
# The format's rules: identity, kind, ring names, why a polygon is invalid


def feature_id(feature: dict[str, Any], properties: dict[str, Any], default: Any = None) -> Any:
    """A feature's identity: its ``id`` member, else ``properties.id``, else ``default`` (the
    reader passes the feature's index).

    Examples
    --------
    >>> feature_id({"id": "rock-1", "properties": {"id": 7}}, {"id": 7}), feature_id({}, {}, 4)
    ('rock-1', 4)
    """
    return feature["id"] if "id" in feature else properties.get("id", default)


def feature_kind(properties: dict[str, Any], geometry_type: Any) -> Any:
    """A feature's kind: ``properties.kind``, by default ``obstacle`` for polygonal features
    (``None`` for others: a Point must say it is the start)."""
    return properties.get("kind", "obstacle" if geometry_type in _POLYGONAL else None)


def is_obstacle(feature: dict[str, Any], properties: dict[str, Any]) -> bool:
    """Whether a Feature object is an obstacle by the format's kind rule."""
    geometry = feature.get("geometry")
    gtype = geometry.get("type") if isinstance(geometry, dict) else None
    return feature_kind(properties, gtype) == "obstacle"


def features_of(data: Any) -> list[tuple[int, dict[str, Any], dict[str, Any]]]:
    """``(index, feature, properties)`` of every Feature object of a parsed document (what is
    not a Feature is the reader's problem), ``properties`` ``{}`` when not an object."""
    features = data.get("features") if isinstance(data, dict) else None
    if not isinstance(features, list):
        return []
    rows = []
    for index, feature in enumerate(features):
        if isinstance(feature, dict) and feature.get("type") == "Feature":
            properties = feature.get("properties")
            rows.append((index, feature, properties if isinstance(properties, dict) else {}))
    return rows


def id_key(value: Any) -> tuple[str] | tuple[float] | None:
    """What makes two ids the same id: equal strings, or equal numbers (``1`` is ``1.0``);
    ``None`` for a value that is no id (``true``, ``NaN``, an object)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, str):
        return (value,)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, int | float):
        return (float(value),)
    return None


def ring_name(multi: bool, part: int, ring: int) -> str:
    """How messages name a ring: ``exterior ring``, ``polygon 1 interior ring 2``, ..."""
    which = "exterior ring" if ring == 0 else f"interior ring {ring}"
    return f"polygon {part} {which}" if multi else which


def explain_invalid(reason: str) -> str:
    """Shapely's validity reason for people: ``'Self-intersection[5 5]'`` ->
    ``'Self-intersection at (5, 5)'``."""
    match = re.fullmatch(r"(.*?)\[([-0-9.e+]+) ([-0-9.e+]+)\]", reason)
    if not match:
        return reason
    what, x, y = match.groups()
    return f"{what} at ({float(x):g}, {float(y):g})"


# --------------------------------------------------------------------------------------------
# Reading a parsed document (bytes and JSON are terrainkit.io's)


def read_document(
    data: Any,
    source: str = "<terrain>",
    *,
    start: tuple[float, float, float] | None = None,
    crs: str | None = None,
    _booleans: bool = True,
) -> tuple[Terrain | None, list[Problem]]:
    """Check parsed GeoJSON against the terrain format, collecting every problem.

    Returns the terrain (``None`` when any problem is an error) and the problems, in feature
    order. Files, bytes and JSON text are read by :func:`terrainkit.io.read_terrain`, which
    ends here.

    ``start`` ``(x, y, heading)``, in the map's units, is the start pose as if the map had that
    start feature (it replaces the map's own); ``crs`` is the CRS of the source itself (an OGR
    layer), which wins over the document's members (:func:`terrainkit.frame.frame_of`).
    """
    if not isinstance(data, dict) or data.get("type") != "FeatureCollection":
        found = data.get("type") if isinstance(data, dict) else type(data).__name__
        return None, [
            Problem(
                "not-feature-collection",
                "error",
                f"not a GeoJSON FeatureCollection (top-level type is {_show(found)})",
            )
        ]
    features = data.get("features")
    if not isinstance(features, list | tuple):
        return None, [
            Problem(
                "features-invalid",
                "error",
                f'"features" must be a list of Feature objects; got {_show(features)}',
            )
        ]
    if start is not None:
        data = _with_start(data, start)
        features = data["features"]
    reader = _Reader(source, scan_booleans=_booleans)
    reader.frame, frame_problems = frame_of(data, crs)
    for code, message in frame_problems:
        reader.problems.append(Problem(code, "error", message))
    for index, feature in enumerate(features):
        if not reader.read_plain_polygon(index, feature):
            reader.read_feature(index, feature)
    with np.errstate(all="ignore"):  # extreme coordinates are reported, not warned about
        terrain = reader.finish(data, features)
    problems = sorted(reader.problems, key=lambda p: (p.feature is None, p.feature or 0))
    return terrain, problems


class _Reader:
    """Walks the features once; polygon rings are gathered and built by vectorized shapely."""

    def __init__(self, source: str, scan_booleans: bool = True) -> None:
        self.source = source
        # numpy reads a JSON true among numbers as 1: look for booleans in coordinates, unless
        # the caller knows the text has none (then the scan would only cost time).
        self.scan_booleans = scan_booleans
        self.problems: list[Problem] = []
        self.starts: list[Start] = []
        self.ids: list[str | int] = []
        self.indices: list[int] = []
        self.heights: list[float | None] = []
        self.multi: list[bool] = []
        # One entry per ring: its coordinates, its polygon part, its obstacle.
        self.rings: list[np.ndarray] = []
        self.ring_part: list[int] = []
        self.ring_number: list[int] = []
        self.ring_sizes = np.empty(0, dtype=np.int64)
        self.coords = np.empty((0, 2))
        self.part_obstacle: list[int] = []
        self.frame: Frame = LOCAL

    def error(self, code: str, message: str, index: int | None = None, fid: Any = None) -> None:
        self.problems.append(Problem(code, "error", message, index, fid))

    def warning(self, code: str, message: str, index: int | None = None, fid: Any = None) -> None:
        self.problems.append(Problem(code, "warning", message, index, fid))

    def read_plain_polygon(self, index: int, feature: Any) -> bool:
        """The common case, read fast: a Polygon obstacle with 2-D numeric positions and nothing
        unusual. Returns False (having recorded nothing) for anything else, which
        :meth:`read_feature` then reads with every check and message."""
        if type(feature) is not dict or feature.get("type") != "Feature":
            return False
        properties = feature.get("properties")
        if properties is None:
            properties = {}
        elif type(properties) is not dict:
            return False
        if properties.get("kind", "obstacle") != "obstacle":  # Polygon: see feature_kind
            return False
        height = properties.get("height")
        if height is not None and not (type(height) in (int, float) and _finite(height)):
            return False
        fid = feature_id(feature, properties, index)
        if type(fid) not in (str, int):
            return False
        geometry = feature.get("geometry")
        if type(geometry) is not dict or geometry.get("type") != "Polygon":
            return False
        rings = geometry.get("coordinates")
        if type(rings) not in (list, tuple) or not rings:
            return False
        arrays = []
        for ring in rings:
            if type(ring) not in (list, tuple):
                return False
            try:
                array = np.asarray(ring, dtype=None)
            except (ValueError, TypeError):
                return False
            if array.ndim != 2 or array.shape[1] != 2 or array.dtype.kind not in "fi":
                return False
            if self.scan_booleans and any(type(c) is bool for p in ring for c in p):
                return False
            arrays.append(array)
        part = len(self.part_obstacle)
        self.rings.extend(arrays)
        self.ring_part.extend([part] * len(arrays))
        self.ring_number.extend(range(len(arrays)))
        self.part_obstacle.append(len(self.ids))
        self.ids.append(fid)
        self.indices.append(index)
        self.heights.append(None if height is None else float(height))
        self.multi.append(False)
        return True

    def read_feature(self, index: int, feature: Any) -> None:
        if not isinstance(feature, dict) or feature.get("type") != "Feature":
            found = feature.get("type") if isinstance(feature, dict) else type(feature).__name__
            self.error("feature-invalid", f"not a GeoJSON Feature (type is {_show(found)})", index)
            return
        properties = feature.get("properties")
        if properties is None:
            properties = {}
        elif not isinstance(properties, dict):
            self.error("properties-invalid", '"properties" must be an object or null', index)
            return
        fid = feature_id(feature, properties, index)
        if isinstance(fid, bool) or not isinstance(fid, str | int | float) or _nonfinite(fid):
            self.error("id-invalid", f"id must be a string or a number; got {_show(fid)}", index)
            return
        geometry = feature.get("geometry")
        if geometry is None:
            self.warning("geometry-missing", "feature has no geometry; it is ignored", index, fid)
            return
        if not isinstance(geometry, dict):
            self.error("geometry-invalid", '"geometry" must be an object or null', index, fid)
            return
        gtype = geometry.get("type")
        if gtype not in ("Point", *_POLYGONAL):
            what = "unsupported" if gtype in _GEOMETRY_TYPES else "unknown"
            self.error(
                "geometry-type-unknown",
                f"{what} geometry type {_show(gtype)} "
                "(obstacles are Polygon or MultiPolygon, the start a Point)",
                index,
                fid,
            )
            return
        kind = feature_kind(properties, gtype)
        if kind == "start" or (kind is None and gtype == "Point"):
            if gtype != "Point":
                self.error("kind-geometry", f"the start must be a Point, not a {gtype}", index, fid)
                return
            if kind is None:
                self.error(
                    "kind-unknown",
                    'a Point feature must have properties.kind "start"',
                    index,
                    fid,
                )
                return
            self.read_start(index, fid, geometry, properties)
        elif kind == "obstacle":
            if gtype not in _POLYGONAL:
                self.error(
                    "kind-geometry",
                    f"an obstacle must be a Polygon or MultiPolygon, not a {gtype}",
                    index,
                    fid,
                )
                return
            self.read_obstacle(index, fid, geometry, properties)
        elif kind == "lane":
            return  # written by `classify --format geojson`; not part of the terrain
        else:
            allowed = ", ".join(KINDS)
            self.error(
                "kind-unknown", f"unknown kind {_show(kind)} (allowed: {allowed})", index, fid
            )

    def read_start(self, index: int, fid: Any, geometry: dict, properties: dict) -> None:
        position = _position(geometry.get("coordinates"))
        if isinstance(position, str):
            self.error("coordinates-invalid", f"start point: {position}", index, fid)
            return
        if not all(_finite(c) for c in position):
            self.error(
                "coordinates-nonfinite", "start point coordinates are not finite", index, fid
            )
            return
        if not all(abs(_as_float(c)) <= _MAX_COORDINATE for c in position):
            message = f"start point: {_beyond_limit(position)}"
            self.error("coordinates-range", message, index, fid)
            return
        heading = properties.get("heading", 0.0)
        if not _is_number(heading) or not _finite(heading):
            self.error(
                "heading-invalid",
                f"heading must be a finite number; got {_show(heading)}",
                index,
                fid,
            )
            return
        distance = properties.get("distance")
        if distance is not None and (
            not _is_number(distance) or not _finite(distance) or distance < 0
        ):
            self.error(
                "distance-invalid",
                f"distance must be a finite number >= 0 (mm); got {_show(distance)}",
                index,
                fid,
            )
            return
        if self.starts:
            first = self.starts[0].index
            self.error(
                "start-multiple",
                f"a second start feature (the first is feature {first})",
                index,
                fid,
            )
            return
        self.starts.append(
            Start(
                float(position[0]),
                float(position[1]),
                float(heading),
                None if distance is None else float(distance),
                index,
            )
        )

    def read_obstacle(self, index: int, fid: Any, geometry: dict, properties: dict) -> None:
        height = properties.get("height")
        if height is not None and (not _is_number(height) or not _finite(height)):
            self.error(
                "height-invalid", f"height must be a number; got {_show(height)}", index, fid
            )
            return
        coordinates = geometry.get("coordinates")
        polygons = [coordinates] if geometry["type"] == "Polygon" else coordinates
        if (
            not isinstance(polygons, list | tuple)
            or not polygons
            or (geometry["type"] == "Polygon" and not isinstance(coordinates, list | tuple))
        ):
            self.error(
                "geometry-empty" if polygons == [] else "coordinates-invalid",
                f"{geometry['type']} has no coordinates"
                if polygons == []
                else f"{geometry['type']} coordinates must be nested lists of positions",
                index,
                fid,
            )
            return
        rings: list[tuple[int, int, np.ndarray]] = []
        for part, polygon in enumerate(polygons):
            if not isinstance(polygon, list | tuple) or not polygon:
                what = "has no rings" if polygon == [] else "must be a list of rings"
                self.error(
                    "geometry-empty" if polygon == [] else "coordinates-invalid",
                    f"{_part_name(geometry, part)} {what}",
                    index,
                    fid,
                )
                return
            for ring_number, ring in enumerate(polygon):
                array = _coordinate_array(ring, self.scan_booleans)
                if isinstance(array, str):
                    name = ring_name(geometry["type"] == "MultiPolygon", part, ring_number)
                    self.error("coordinates-invalid", f"{name}: {array}", index, fid)
                    return
                rings.append((part, ring_number, array))
        # Ring sizes, finiteness and closure are checked for all rings at once in finish().
        obstacle = len(self.ids)
        base_part = len(self.part_obstacle)
        for part, ring_number, array in rings:
            self.rings.append(array)
            self.ring_part.append(base_part + part)
            self.ring_number.append(ring_number)
        self.part_obstacle.extend([obstacle] * len(polygons))
        self.ids.append(fid)
        self.indices.append(index)
        self.heights.append(None if height is None else float(height))
        self.multi.append(geometry["type"] == "MultiPolygon")

    def check_rings(self) -> None:
        """Check every ring's size, finiteness and closure; drop the obstacles that fail."""
        if not self.rings:
            return
        sizes = np.fromiter((len(r) for r in self.rings), dtype=np.int64, count=len(self.rings))
        ring_part = np.asarray(self.ring_part)
        part_obstacle = np.asarray(self.part_obstacle)
        ring_obstacle = part_obstacle[ring_part]
        coords = np.concatenate(self.rings)
        ends = np.cumsum(sizes)
        begins = ends - sizes
        filled = sizes > 0
        finite = np.ones(len(sizes), dtype=bool)
        closed = np.ones(len(sizes), dtype=bool)
        bounded = np.ones(len(sizes), dtype=bool)
        if filled.any():
            finite_points = np.isfinite(coords).all(axis=1)
            finite[filled] = np.logical_and.reduceat(finite_points, begins[filled])
            bounded_points = (np.abs(coords) <= _MAX_COORDINATE).all(axis=1)
            bounded[filled] = np.logical_and.reduceat(bounded_points, begins[filled])
            closed[filled] = (coords[begins[filled]] == coords[ends[filled] - 1]).all(axis=1)
        bad_rings = np.flatnonzero((sizes < 4) | ~finite | ~bounded | ~closed)
        if not len(bad_rings):
            self.ring_sizes = sizes
            self.coords = coords
            return
        failed: set[int] = set()
        for ring in bad_rings.tolist():
            obstacle = int(ring_obstacle[ring])
            if obstacle in failed:
                continue
            failed.add(obstacle)
            part = int(ring_part[ring]) - int(np.searchsorted(part_obstacle, obstacle))
            name = ring_name(self.multi[obstacle], part, self.ring_number[ring])
            points = coords[begins[ring] : ends[ring]]
            index, fid = self.indices[obstacle], self.ids[obstacle]
            if sizes[ring] < 4:
                message = f"{name} has {sizes[ring]} positions; a closed ring needs at least 4"
                self.error("ring-too-short", message, index, fid)
            elif not finite[ring]:
                point = points[~np.isfinite(points).all(axis=1)][0]
                message = f"{name}: coordinate is not finite ({_point(point)})"
                self.error("coordinates-nonfinite", message, index, fid)
            elif not bounded[ring]:
                point = points[~(np.abs(points) <= _MAX_COORDINATE).all(axis=1)][0]
                self.error("coordinates-range", f"{name}: {_beyond_limit(point)}", index, fid)
            else:
                self.error(
                    "ring-unclosed",
                    f"{name} is not closed (first point ({_point(points[0])}), "
                    f"last point ({_point(points[-1])}))",
                    index,
                    fid,
                )
        keep = np.ones(len(self.ids), dtype=bool)
        keep[list(failed)] = False
        keep_ring = keep[ring_obstacle]
        keep_part = keep[part_obstacle]
        new_obstacle = np.cumsum(keep) - 1
        new_part = np.cumsum(keep_part) - 1
        self.rings = [r for r, k in zip(self.rings, keep_ring.tolist(), strict=True) if k]
        self.ring_number = [
            n for n, k in zip(self.ring_number, keep_ring.tolist(), strict=True) if k
        ]
        self.ring_part = new_part[ring_part[keep_ring]].tolist()
        self.part_obstacle = new_obstacle[part_obstacle[keep_part]].tolist()
        for name in ("ids", "indices", "heights", "multi"):
            values = getattr(self, name)
            setattr(self, name, [v for v, k in zip(values, keep.tolist(), strict=True) if k])
        self.ring_sizes = sizes[keep_ring]
        self.coords = np.concatenate(self.rings) if self.rings else np.empty((0, 2))

    def finish(self, document: dict, features: list) -> Terrain | None:
        self.check_rings()
        geometries = self.build_geometries()
        for position in np.flatnonzero(~shapely.is_valid(geometries)):
            reason = shapely.is_valid_reason(geometries[position])
            self.error(
                "geometry-invalid",
                f"polygon is not valid: {explain_invalid(reason)}",
                self.indices[position],
                self.ids[position],
            )
        self.check_units(geometries)
        self.check_start(geometries)
        if any(p.severity == "error" for p in self.problems):
            return None
        start = self.starts[0] if self.starts else Start()
        frame = self.frame
        if frame.needs_start:
            # measured in mm from the start: the map's own origin may be a UTM zone's
            frame = frame.placed_at(start.x, start.y)
            geometries = frame.to_local(geometries)
            scale = frame.mm_per_unit
            distance = None if start.distance is None else start.distance * scale
            start = Start(0.0, 0.0, start.heading, distance, start.index)
            if len(geometries) and np.abs(shapely.total_bounds(geometries)).max() > _MAX_COORDINATE:
                self.error(
                    "coordinates-range",
                    f"the map spans beyond +-{_MAX_COORDINATE:g} mm from its start in "
                    f"{frame.units}; terrains are local maps",
                )
                return None
        return Terrain(
            source=self.source,
            start=start,
            ids=tuple(self.ids),
            indices=tuple(self.indices),
            geometries=geometries,
            heights=tuple(self.heights),
            features=_without_obstacle_geometries(features, self.indices),
            document={key: value for key, value in document.items() if key != "features"},
            frame=frame,
        )

    def build_geometries(self) -> np.ndarray:
        if not self.ids:
            return np.empty(0, dtype=object)
        ring_of_coord = np.repeat(np.arange(len(self.ring_sizes)), self.ring_sizes)
        rings = shapely.linearrings(self.coords, indices=ring_of_coord)
        parts = shapely.polygons(rings, indices=np.asarray(self.ring_part))
        part_obstacle = np.asarray(self.part_obstacle)
        multi = np.asarray(self.multi)
        geometries = np.empty(len(self.ids), dtype=object)
        single_parts = ~multi[part_obstacle]
        geometries[part_obstacle[single_parts]] = parts[single_parts]
        if multi.any():
            multi_parts = ~single_parts
            owners = part_obstacle[multi_parts]
            built = shapely.multipolygons(
                parts[multi_parts], indices=np.searchsorted(np.flatnonzero(multi), owners)
            )
            geometries[np.flatnonzero(multi)] = built
        return geometries

    def check_start(self, geometries: np.ndarray) -> None:
        """A map in a CRS or in metres must say where the walk starts: its origin is nowhere
        (a UTM zone's false origin), so the default start at (0, 0) would describe no path.
        So must a map without start whose every obstacle is over 1 km from the origin: that is
        a projected map that did not say so."""
        if self.starts or any(p.severity == "error" for p in self.problems):
            return
        how = (
            "give the start in the map's units with --start X,Y,HEADING (start= in Python), "
            'or add a Point feature with properties.kind "start"'
        )
        frame = self.frame
        if frame.needs_start:
            said = f"is in {frame.crs}" if frame.crs else f"is in {frame.units}"
            self.error("start-missing", f"the map {said} but has no start: {how}")
            return
        if not len(geometries):
            return
        nearest = float(shapely.distance(shapely.points(0.0, 0.0), geometries).min())
        if nearest > _FAR_FROM_ORIGIN:
            self.error(
                "start-missing",
                f"the map has no start and its nearest obstacle is {nearest:.4g} units from the "
                f"origin, over 1 km of millimetres: projected coordinates (UTM metres?); declare "
                f'the units ("{MEMBER}": {{"units": "m"}} or a "crs" member) and {how}',
            )

    def check_units(self, geometries: np.ndarray) -> None:
        if not len(geometries) or any(p.severity == "error" for p in self.problems):
            return
        if self.frame.declared:  # a map that says its units or CRS is not guessed at
            return
        xmin, ymin, xmax, ymax = shapely.total_bounds(geometries)
        for start in self.starts:
            xmin, xmax = min(xmin, start.x), max(xmax, start.x)
            ymin, ymax = min(ymin, start.y), max(ymax, start.y)
        extent = max(xmax - xmin, ymax - ymin)
        in_degree_range = xmin >= -180 and xmax <= 180 and ymin >= -90 and ymax <= 90
        if in_degree_range and extent < _DEGREE_MAP_EXTENT:
            self.error(
                "units-degrees",
                f"coordinates look like longitude/latitude degrees (the whole map spans "
                f"{extent:.3g} units inside [-180, 180] x [-90, 90]); reproject the map to a "
                "projected CRS in metres (ogr2ogr -t_srs EPSG:32633 ..., gdf.to_crs(...)) and "
                "declare it, or write planar millimetres in a local frame",
            )


#: A map without start whose nearest obstacle is farther from the origin than this is taken for
#: projected coordinates (1 km of millimetres; UTM eastings are 100 km and more).
_FAR_FROM_ORIGIN = 1_000_000.0


def _with_start(data: dict[str, Any], start: tuple[float, float, float]) -> dict[str, Any]:
    """``data`` with the start pose ``(x, y, heading)``: its start feature's position and
    heading replaced (its distance kept), else a start feature added at the end. ``data`` itself
    is not modified."""
    x, y, heading = start
    features = list(data["features"])
    point = {"type": "Point", "coordinates": [x, y]}
    for index, feature in enumerate(features):
        properties = feature.get("properties") if isinstance(feature, dict) else None
        if isinstance(properties, dict) and properties.get("kind") == "start":
            features[index] = feature | {
                "properties": properties | {"heading": heading},
                "geometry": point,
            }
            break
    else:
        features.append(
            {
                "type": "Feature",
                "id": "start",
                "properties": {"kind": "start", "heading": heading},
                "geometry": point,
            }
        )
    return data | {"features": features}


def _without_obstacle_geometries(features: list, obstacles: list[int]) -> tuple[Any, ...]:
    """The features, each obstacle's geometry left out: it lives on in ``Terrain.geometries``
    (the same float64 coordinates), and dropping the parsed coordinate lists keeps millions of
    small objects of a large map from being retained (and rescanned by the cyclic GC)."""
    kept = list(features)
    for index in obstacles:
        kept[index] = {k: v for k, v in features[index].items() if k != "geometry"}
    return tuple(kept)


def _coordinate_array(ring: Any, scan_booleans: bool = True) -> np.ndarray | str:
    """A ring's positions as an (n, 2) float array, or what is wrong with them."""
    if not isinstance(ring, list | tuple):
        return f"a ring must be a list of positions; got {_show(ring)}"
    try:
        array = np.asarray(ring)
    except (ValueError, TypeError):
        array = None
    if array is None or array.dtype.kind not in "iuf" or array.ndim != 2:
        # Slow path: find the first bad position to name it.
        for position in ring:
            checked = _position(position)
            if isinstance(checked, str):
                return checked
        return np.array([_position(p)[:2] for p in ring], dtype=float).reshape(-1, 2)
    if scan_booleans and any(type(c) is bool for position in ring for c in position):
        return "coordinates must be numbers; got true/false"
    if array.shape[1] not in (2, 3):
        return f"a position has {array.shape[1]} numbers; expected 2 (x, y) or 3 (x, y, z)"
    return array[:, :2].astype(float, copy=False)


def _position(value: Any) -> tuple[float, ...] | str:
    if not isinstance(value, list | tuple) or len(value) not in (2, 3):
        return f"a position must be a list of 2 or 3 numbers; got {_show(value)}"
    for number in value:
        if not _is_number(number):
            return f"coordinates must be numbers; got {_show(number)}"
    return tuple(_as_float(n) for n in value)


def _as_float(value: int | float) -> float:
    """``float(value)``, with integers too large for a float as infinity (not OverflowError)."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


#: Beyond this magnitude the lengths and areas of the method overflow (``terrainkit.limits``).
_MAX_COORDINATE = LIMITS["coordinate"].default


def _beyond_limit(point: Any) -> str:
    shown = ", ".join(f"{_as_float(c):g}" for c in point)
    return (
        f"coordinate ({shown}) is beyond the limit of +-{_MAX_COORDINATE:g} mm "
        "(terrain files are local millimetres)"
    )


def _finite(value: int | float) -> bool:
    return math.isfinite(_as_float(value))


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _nonfinite(value: Any) -> bool:
    return isinstance(value, float) and not math.isfinite(value)


def _point(coords: np.ndarray) -> str:
    return ", ".join(f"{c:g}" for c in coords[:2])


def _part_name(geometry: dict, part: int) -> str:
    return "polygon" if geometry["type"] == "Polygon" else f"polygon {part}"


def _show(value: Any) -> str:
    text = json.dumps(value) if _json_able(value) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _json_able(value: Any) -> bool:
    try:
        json.dumps(value, allow_nan=True)
    except (TypeError, ValueError, RecursionError):
        return False
    return True


#: Old names of the reader, kept for a release: ``name -> (replacement, how to call it)``.
_DEPRECATED = {
    "load_terrain": "terrainkit.io.load_terrain(source)",
    "parse_terrain": "terrainkit.io.load_terrain(data, name=source)",
    "read_terrain_file": "terrainkit.io.read_terrain(path)",
}


def __getattr__(name: str) -> Any:
    if name not in _DEPRECATED:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    warnings.warn(
        f"terrainkit.terrain.{name} is deprecated; use {_DEPRECATED[name]}",
        DeprecationWarning,
        stacklevel=2,
    )
    from terrainkit import io

    if name == "load_terrain":
        return io.load_terrain
    if name == "read_terrain_file":
        return io.read_terrain

    def parse_terrain(data: Any, source: str = "<terrain>") -> Terrain:
        """Deprecated: ``terrainkit.io.load_terrain(data, name=source)``."""
        return io.load_terrain(data, name=source)

    return parse_terrain
