"""The feature walker: a parsed terrain document to a :class:`~terrainkit.terrain.Terrain` and
every problem found on the way (:func:`read_document`).

It checks each rule of the format (:mod:`terrainkit._format`) once per feature, with a message
naming the place, and collects every problem (:class:`~terrainkit.problems.Problem`, codes in
:data:`terrainkit.problems.CATALOGUE`) instead of stopping at the first. Bytes and JSON are
:mod:`terrainkit.io`'s, the one reader, which ends here.

The module is longer than most: the walker is one idea; its fast path for plain polygons (and
for the rings :mod:`terrainkit._plain` decodes from bytes) and its vectorized ring checks are what
make 100k-obstacle maps quick.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from terrainkit._format import (
    DEGREE_MAP_EXTENT,
    GEOMETRY_TYPES,
    MAX_COORDINATE,
    POLYGONAL,
    as_float,
    beyond_limit,
    coordinate_array,
    explain_invalid,
    feature_id,
    feature_kind,
    finite,
    is_number,
    nonfinite,
    part_name,
    point_text,
    read_position,
    ring_name,
    show,
)
from terrainkit._path_reading import held_path
from terrainkit.frame import LOCAL, MEMBER, Frame, frame_of
from terrainkit.problems import Problem
from terrainkit.terrain import KINDS, Start, Terrain

__all__ = ["read_document"]


def read_document(
    data: Any,
    source: str = "<terrain>",
    *,
    start: tuple[float, float, float] | None = None,
    crs: str | None = None,
    _booleans: bool = True,
    _rings: dict[int, list[np.ndarray]] | None = None,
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
                f"not a GeoJSON FeatureCollection (top-level type is {show(found)})",
            )
        ]
    features = data.get("features")
    if not isinstance(features, list | tuple):
        return None, [
            Problem(
                "features-invalid",
                "error",
                f'"features" must be a list of Feature objects; got {show(features)}',
            )
        ]
    held = held_path(features)  # the path feature (terrainkit._path_reading): its own rules
    start = held.start if start is None else start
    if start is not None:
        data = _with_start(data, start)
        features = data["features"]
    reader = _Reader(source, scan_booleans=_booleans)
    reader.decoded = _rings
    reader.frame, frame_problems = frame_of(data, crs)
    for code, message in frame_problems:
        reader.problems.append(Problem(code, "error", message))
    for index, feature in enumerate(features):
        if index not in held.indices and not reader.read_plain_polygon(index, feature):
            reader.read_feature(index, feature)
    with np.errstate(all="ignore"):  # extreme coordinates are reported, not warned about
        terrain = held.attach(reader.finish(data, features), reader.problems)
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
        # The fast path's polygons: coordinates number -> rings, taken by read_plain_polygon.
        self.decoded: dict[int, list[np.ndarray]] | None = None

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
        if height is not None and not (type(height) in (int, float) and finite(height)):
            return False
        fid = feature_id(feature, properties, index)
        if type(fid) not in (str, int):
            return False
        geometry = feature.get("geometry")
        if type(geometry) is not dict or geometry.get("type") != "Polygon":
            return False
        rings = geometry.get("coordinates")
        decoded = self.decoded.pop(rings, None) if self.decoded and type(rings) is int else None
        arrays = decoded if decoded is not None else self.plain_rings(rings)
        if arrays is None:
            return False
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

    def plain_rings(self, rings: Any) -> list[np.ndarray] | None:
        """A Polygon's rings of 2-D numeric positions as arrays; ``None`` for anything else."""
        if type(rings) not in (list, tuple) or not rings:
            return None
        arrays = []
        for ring in rings:
            if type(ring) not in (list, tuple):
                return None
            try:
                array = np.asarray(ring, dtype=None)
            except (ValueError, TypeError):
                return None
            if array.ndim != 2 or array.shape[1] != 2 or array.dtype.kind not in "fi":
                return None
            if self.scan_booleans and any(type(c) is bool for p in ring for c in p):
                return None
            arrays.append(array)
        return arrays

    def read_feature(self, index: int, feature: Any) -> None:
        if not isinstance(feature, dict) or feature.get("type") != "Feature":
            found = feature.get("type") if isinstance(feature, dict) else type(feature).__name__
            self.error("feature-invalid", f"not a GeoJSON Feature (type is {show(found)})", index)
            return
        properties = feature.get("properties")
        if properties is None:
            properties = {}
        elif not isinstance(properties, dict):
            self.error("properties-invalid", '"properties" must be an object or null', index)
            return
        fid = feature_id(feature, properties, index)
        if isinstance(fid, bool) or not isinstance(fid, str | int | float) or nonfinite(fid):
            self.error("id-invalid", f"id must be a string or a number; got {show(fid)}", index)
            return
        geometry = feature.get("geometry")
        if geometry is None:
            self.warning("geometry-missing", "feature has no geometry; it is ignored", index, fid)
            return
        if not isinstance(geometry, dict):
            self.error("geometry-invalid", '"geometry" must be an object or null', index, fid)
            return
        gtype = geometry.get("type")
        if gtype == "MultiPoint" and feature_kind(properties, gtype) == "start":
            geometry = self.one_point(index, fid, geometry)
            if geometry is None:
                return
            gtype = "Point"
        if gtype not in ("Point", *POLYGONAL):
            what = "unsupported" if gtype in GEOMETRY_TYPES else "unknown"
            self.error(
                "geometry-type-unknown",
                f"{what} geometry type {show(gtype)} "
                "(obstacles are Polygon or MultiPolygon, the start a Point, the path a LineString)",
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
            if gtype not in POLYGONAL:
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
                "kind-unknown", f"unknown kind {show(kind)} (allowed: {allowed})", index, fid
            )

    def one_point(self, index: int, fid: Any, geometry: dict) -> dict | None:
        """A start written as a MultiPoint (as GIS tools write point layers) as the Point it
        holds; an error unless it holds exactly one point."""
        points = geometry.get("coordinates")
        if type(points) is list and len(points) == 1:
            return {"type": "Point", "coordinates": points[0]}
        held = f"{len(points)} points" if type(points) is list else "no list of points"
        self.error("kind-geometry", f"a MultiPoint start must hold one point ({held})", index, fid)
        return None

    def read_start(self, index: int, fid: Any, geometry: dict, properties: dict) -> None:
        position = read_position(geometry.get("coordinates"))
        if isinstance(position, str):
            self.error("coordinates-invalid", f"start point: {position}", index, fid)
            return
        if not all(finite(c) for c in position):
            self.error(
                "coordinates-nonfinite", "start point coordinates are not finite", index, fid
            )
            return
        if not all(abs(as_float(c)) <= MAX_COORDINATE for c in position):
            message = f"start point: {beyond_limit(position)}"
            self.error("coordinates-range", message, index, fid)
            return
        heading = properties.get("heading", 0.0)
        if not is_number(heading) or not finite(heading):
            self.error(
                "heading-invalid",
                f"heading must be a finite number; got {show(heading)}",
                index,
                fid,
            )
            return
        distance = properties.get("distance")
        if distance is not None and (
            not is_number(distance) or not finite(distance) or distance < 0
        ):
            self.error(
                "distance-invalid",
                f"distance must be a finite number >= 0 (mm); got {show(distance)}",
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
        if height is not None and (not is_number(height) or not finite(height)):
            self.error("height-invalid", f"height must be a number; got {show(height)}", index, fid)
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
                    f"{part_name(geometry, part)} {what}",
                    index,
                    fid,
                )
                return
            for ring_number, ring in enumerate(polygon):
                array = coordinate_array(ring, self.scan_booleans)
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
            bounded_points = (np.abs(coords) <= MAX_COORDINATE).all(axis=1)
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
                message = f"{name}: coordinate is not finite ({point_text(point)})"
                self.error("coordinates-nonfinite", message, index, fid)
            elif not bounded[ring]:
                point = points[~(np.abs(points) <= MAX_COORDINATE).all(axis=1)][0]
                self.error("coordinates-range", f"{name}: {beyond_limit(point)}", index, fid)
            else:
                self.error(
                    "ring-unclosed",
                    f"{name} is not closed (first point ({point_text(points[0])}), "
                    f"last point ({point_text(points[-1])}))",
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
            if len(geometries) and np.abs(shapely.total_bounds(geometries)).max() > MAX_COORDINATE:
                self.error(
                    "coordinates-range",
                    f"the map spans beyond +-{MAX_COORDINATE:g} mm from its start in "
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
        if in_degree_range and extent < DEGREE_MAP_EXTENT:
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
