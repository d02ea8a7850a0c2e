"""The rules of the terrain format: a feature's identity (:func:`feature_id`), its kind
(:func:`feature_kind`), what makes two ids one (:func:`id_key`), how messages name a ring and
why a polygon is invalid. The feature walker (:mod:`terrainkit._reader`), the dataset checks
(:mod:`terrainkit.validate`) and the repairs (:mod:`terrainkit.repair`) apply them alike.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np

from terrainkit.limits import LIMITS

__all__ = [
    "DEGREE_MAP_EXTENT",
    "GEOMETRY_TYPES",
    "MAX_COORDINATE",
    "POLYGONAL",
    "as_float",
    "beyond_limit",
    "coordinate_array",
    "explain_invalid",
    "feature_id",
    "feature_kind",
    "features_of",
    "finite",
    "id_key",
    "is_number",
    "is_obstacle",
    "json_able",
    "nonfinite",
    "part_name",
    "point_text",
    "read_position",
    "ring_name",
    "show",
]

POLYGONAL = ("Polygon", "MultiPolygon")
GEOMETRY_TYPES = (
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
DEGREE_MAP_EXTENT = 1.0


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
    (``None`` for others: a Point must say it is the start, a LineString that it is the path,
    read by :mod:`terrainkit._path_reading`)."""
    return properties.get("kind", "obstacle" if geometry_type in POLYGONAL else None)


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


# Positions and values: what a coordinate may be, and how messages show a value


def coordinate_array(ring: Any, scan_booleans: bool = True) -> np.ndarray | str:
    """A ring's positions as an (n, 2) float array, or what is wrong with them."""
    if not isinstance(ring, list | tuple):
        return f"a ring must be a list of positions; got {show(ring)}"
    try:
        array = np.asarray(ring)
    except (ValueError, TypeError):
        array = None
    if array is None or array.dtype.kind not in "iuf" or array.ndim != 2:
        # Slow path: find the first bad position to name it.
        for item in ring:
            checked = read_position(item)
            if isinstance(checked, str):
                return checked
        return np.array([read_position(p)[:2] for p in ring], dtype=float).reshape(-1, 2)
    if scan_booleans and any(type(c) is bool for position in ring for c in position):
        return "coordinates must be numbers; got true/false"
    if array.shape[1] not in (2, 3):
        return f"a position has {array.shape[1]} numbers; expected 2 (x, y) or 3 (x, y, z)"
    return array[:, :2].astype(float, copy=False)


def read_position(value: Any) -> tuple[float, ...] | str:
    """A GeoJSON position as floats, or what is wrong with it."""
    if not isinstance(value, list | tuple) or len(value) not in (2, 3):
        return f"a position must be a list of 2 or 3 numbers; got {show(value)}"
    for number in value:
        if not is_number(number):
            return f"coordinates must be numbers; got {show(number)}"
    return tuple(as_float(n) for n in value)


def as_float(value: int | float) -> float:
    """``float(value)``, with integers too large for a float as infinity (not OverflowError)."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


#: Beyond this magnitude the lengths and areas of the method overflow (``terrainkit.limits``).
MAX_COORDINATE = LIMITS["coordinate"].default


def beyond_limit(point: Any) -> str:
    shown = ", ".join(f"{as_float(c):g}" for c in point)
    return (
        f"coordinate ({shown}) is beyond the limit of +-{MAX_COORDINATE:g} mm "
        "(terrain files are local millimetres)"
    )


def finite(value: int | float) -> bool:
    return math.isfinite(as_float(value))


def is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def nonfinite(value: Any) -> bool:
    return isinstance(value, float) and not math.isfinite(value)


def point_text(coords: np.ndarray) -> str:
    return ", ".join(f"{c:g}" for c in coords[:2])


def part_name(geometry: dict, part: int) -> str:
    return "polygon" if geometry["type"] == "Polygon" else f"polygon {part}"


def show(value: Any) -> str:
    text = json.dumps(value) if json_able(value) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def json_able(value: Any) -> bool:
    try:
        json.dumps(value, allow_nan=True)
    except (TypeError, ValueError, RecursionError):
        return False
    return True
