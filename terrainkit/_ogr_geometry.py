"""Every geometry OGR hands over, as the GeoJSON the reader checks or a problem naming its
feature (:func:`geometries_of`; the table in ``docs/gis.md``).

GDAL (through pyogrio) has already linearised curves (CircularString, CompoundCurve,
CurvePolygon, MultiSurface) and dropped Z and M (``force_2d``). What is left:

- NULL: no geometry; the reader skips the feature with the warning ``geometry-missing``.
- empty (``POLYGON EMPTY``, ``POINT EMPTY``, ...): refused (``geometry-empty``), as the reader
  refuses a GeoJSON polygon without rings.
- Triangle: the Polygon it is (same rings; GEOS has no Triangle).
- TIN, PolyhedralSurface: refused (``geometry-type-unknown``): 3-D faces, not a footprint.
- GeometryCollection: its polygons as one MultiPolygon, its one Point as the Point; mixed or
  empty collections are refused.
- MultiPoint of one point: that Point (a start written to a multi-point layer).
- WKB that GEOS cannot read: refused (``geometry-invalid``), naming the WKB type.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np
import orjson
import shapely

from terrainkit.problems import Problem

__all__ = ["Geometries", "geometries_of"]

#: ISO WKB type codes (modulo 1000: Z, M, ZM add 1000, 2000, 3000) of the types GEOS lacks.
_WKB_NAMES = {
    8: "CircularString",
    9: "CompoundCurve",
    10: "CurvePolygon",
    11: "MultiCurve",
    12: "MultiSurface",
    13: "Curve",
    14: "Surface",
    15: "PolyhedralSurface",
    16: "TIN",
    17: "Triangle",
}
_POINT, _POLYGON, _MULTIPOINT, _MULTIPOLYGON, _COLLECTION = 0, 3, 4, 6, 7


@dataclass(frozen=True)
class Geometries:
    """A layer's geometries as GeoJSON (``None``: none, or refused in ``problems``), their
    vertices in all, and the problems naming each refused feature. ``shapes`` is empty when
    ``vertices`` is over the budget asked for (nothing was converted)."""

    shapes: list[dict[str, Any] | None]
    vertices: int
    problems: tuple[Problem, ...]


def geometries_of(
    wkb: Any, first: int, ids: list[Any], most_vertices: int | None = None
) -> Geometries:
    """The GeoJSON of each WKB geometry (``None`` for NULL), features numbered from
    ``first`` with ``ids``; conversion stops when the vertices exceed ``most_vertices``."""
    blobs = np.asarray(wkb, dtype=object)
    if blobs.ndim != 1:
        blobs = np.array([*wkb, None], dtype=object)[:-1]
    parsed = shapely.from_wkb(blobs, on_invalid="ignore") if len(blobs) else np.empty(0, object)
    problems: list[Problem] = []

    def refuse(row: int, code: str, message: str) -> None:
        fid = ids[row] if row < len(ids) else None
        problems.append(Problem.of(code, message, first + row, fid))

    for row in np.flatnonzero(shapely.is_missing(parsed)):
        blob = blobs[row]
        if blob is None:
            continue  # NULL: the reader warns and skips
        parsed[row] = _unreadable(bytes(blob), row, refuse)
    kinds = shapely.get_type_id(parsed)
    for row in np.flatnonzero((kinds == _COLLECTION) | (kinds == _MULTIPOINT)):
        parsed[row] = _simplified(parsed[row], row, refuse)
    for row in np.flatnonzero(shapely.is_empty(parsed)):
        refuse(row, "geometry-empty", f"an empty {parsed[row].geom_type} (no coordinates)")
        parsed[row] = None
    vertices = int(shapely.get_num_coordinates(parsed).sum()) if len(parsed) else 0
    if most_vertices is not None and vertices > most_vertices:
        return Geometries([], vertices, tuple(problems))
    return Geometries(_geojson(parsed, refuse), vertices, tuple(problems))


def _wkb_type(blob: bytes) -> int | None:
    """The base ISO type code of a WKB blob (EWKB flags and Z/M/ZM offsets removed)."""
    if len(blob) < 5 or blob[0] not in (0, 1):
        return None
    (code,) = struct.unpack("<I" if blob[0] == 1 else ">I", blob[1:5])
    return (code & 0x0FFFFFFF) % 1000


def _unreadable(blob: bytes, row: int, refuse: Any) -> Any:
    """A geometry GEOS did not read: a Triangle as its Polygon, else refused (``None``)."""
    code = _wkb_type(blob)
    name = _WKB_NAMES.get(code, f"WKB type {code}") if code is not None else "WKB"
    if code == 17:
        # a Triangle is laid out as a Polygon (rings of points): only its type code differs
        order = "<I" if blob[0] == 1 else ">I"
        flags = struct.unpack(order, blob[1:5])[0] - 17
        polygon = shapely.from_wkb(blob[:1] + struct.pack(order, flags + 3) + blob[5:], "ignore")
        if polygon is not None:
            return polygon
    if code in (15, 16):
        refuse(
            row,
            "geometry-type-unknown",
            f"a {name} is a surface of 3-D faces, not a footprint; an obstacle is a Polygon or "
            "MultiPolygon (give its outline, e.g. the union of its faces seen from above)",
        )
    elif code in _WKB_NAMES:
        refuse(
            row,
            "geometry-type-unknown",
            f"unsupported geometry type {name}; linearise it "
            "(ogr2ogr -nlt CONVERT_TO_LINEAR out.gpkg in.gpkg)",
        )
    else:
        refuse(row, "geometry-invalid", f"the geometry ({name}) cannot be read as WKB")
    return None


def _simplified(geometry: Any, row: int, refuse: Any) -> Any:
    """A GeometryCollection or MultiPoint as the one Polygon/MultiPolygon or Point it holds."""
    parts = _flat_parts(geometry)
    kinds = {int(k) for k in shapely.get_type_id(parts)} if len(parts) else set()
    if shapely.get_type_id(geometry) == _MULTIPOINT:
        return parts[0] if len(parts) == 1 else geometry
    if not len(parts):
        refuse(row, "geometry-empty", "an empty GeometryCollection")
        return None
    if kinds <= {_POLYGON}:
        return shapely.multipolygons(parts)
    if kinds == {_POINT} and len(parts) == 1:
        return parts[0]
    names = ", ".join(sorted({part.geom_type for part in parts}))
    refuse(
        row,
        "geometry-type-unknown",
        f"a GeometryCollection of {names}: an obstacle is polygonal, the start one Point",
    )
    return None


def _flat_parts(geometry: Any) -> np.ndarray:
    """The non-empty single parts of a (nested) collection."""
    parts = shapely.get_parts(np.array([geometry], dtype=object))
    while len(parts) and np.any(shapely.get_type_id(parts) >= _MULTIPOINT):
        parts = shapely.get_parts(parts)
    return parts[~shapely.is_empty(parts)] if len(parts) else parts


def _geojson(parsed: np.ndarray, refuse: Any) -> list[dict[str, Any] | None]:
    present = ~shapely.is_missing(parsed)
    shapes: list[dict[str, Any] | None] = [None] * len(parsed)
    rows = np.flatnonzero(present)
    try:
        texts = shapely.to_geojson(parsed[rows])
    except (shapely.errors.GEOSException, ValueError):
        texts = [_one_geojson(parsed[row], row, refuse) for row in rows]
    for row, text in zip(rows, texts, strict=True):
        shapes[row] = _loads(text) if text is not None else None
    return shapes


def _loads(text: str) -> Any:
    try:
        return orjson.loads(text)  # C speed: a layer's 100k geometries
    except orjson.JSONDecodeError:  # NaN, which GEOS writes and orjson refuses
        return json.loads(text)


def _one_geojson(geometry: Any, row: int, refuse: Any) -> str | None:
    try:
        return shapely.to_geojson(geometry)
    except (shapely.errors.GEOSException, ValueError) as exc:
        refuse(row, "geometry-invalid", f"the geometry cannot be written as GeoJSON ({exc})")
        return None
