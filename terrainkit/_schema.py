"""The JSON Schema check of ``terrainkit validate``: ``data/schema/terrain.schema.json`` on
what the reader has not already judged, at a fraction of a plain walk's cost.

Features the reader reported are left out (its messages are more precise); the coordinates of
obstacles and starts it accepted are replaced by a valid placeholder (its coordinate rules
include the schema's); a feature whose shape (:func:`_signature`) has passed before is not
walked again; the schema's "at most one start" is judged on the features that may be starts.
``tests/datasets/test_fuzz.py`` checks that this reports what a plain walk of the whole
document reports.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Sequence
from functools import lru_cache
from typing import Any

from terrainkit._data import data_path
from terrainkit.problems import Problem

__all__ = ["schema_problems", "warm_up"]


@lru_cache(maxsize=3)
def _schema_validator(part: str = "document") -> Any:
    """The terrain schema's validator: of a whole ``document``, of one ``feature``, or of the
    ``features`` list as a whole (without its items)."""
    import jsonschema  # imported on first use: validation is the only user

    schema = json.loads(data_path("schema", "terrain.schema.json").read_text("utf-8"))
    base = {key: schema[key] for key in ("$schema", "$defs")}
    if part == "feature":
        schema = base | {"$ref": "#/$defs/feature"}
    elif part == "features":  # what the schema says of the list as a whole (one start at most)
        features = schema["properties"]["features"]
        schema = base | {key: value for key, value in features.items() if key != "items"}
    return jsonschema.Draft202012Validator(schema)


def warm_up() -> None:
    """Build what every file's checks share (the schema's validators, jsonschema imported)
    once, so that worker processes forked afterwards inherit it."""
    for part in ("document", "feature", "features"):
        _schema_validator(part)


#: Signatures of features known to be valid under the schema (per process, bounded).
_VALID_FEATURES: dict[Any, None] = {}
_VALID_FEATURES_MAX = 4096


def _signature(value: Any, key: Any = None) -> Any:
    """What the schema can see of a value: its structure, types, array lengths, number signs
    and the strings of ``type`` and ``kind`` members (the only strings it constrains)."""
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, int | float):
        sign = "nan" if value != value else (value > 0) - (value < 0)
        # an int is never infinite (and one beyond a double's range has no float to ask)
        return (type(value).__name__, sign, isinstance(value, float) and math.isinf(value))
    if isinstance(value, str):
        return value if key in ("type", "kind") else ("str",)
    if isinstance(value, list):
        known = _PLACEHOLDER_SIGNATURES.get(id(value))
        if known is not None:  # the skeleton's placeholder coordinates, the same list each time
            return known
        return ("list", tuple(_signature(item) for item in value))
    if isinstance(value, dict):
        return ("dict", tuple(sorted((k, _signature(v, k)) for k, v in value.items())))
    return ("other", type(value).__name__)


def _schema_errors(
    data: Any, covered: set[int | None], vetted: bool = True
) -> Iterator[tuple[list[Any], str, str]]:
    """``(path, message, keyword)`` of every schema error outside the ``covered`` features.

    Features are checked one by one, and a feature whose :func:`_signature` has passed before
    is not walked again: datasets repeat a handful of feature shapes thousands of times.
    ``vetted``: the core has read every feature (so :func:`_skeleton` may skip coordinates).
    """
    skeleton = _skeleton(data, covered) if vetted else data
    if not isinstance(skeleton, dict) or not isinstance(skeleton.get("features"), list):
        for error in _schema_validator().iter_errors(skeleton):
            yield list(error.absolute_path), error.message, str(error.validator)
        return
    for error in _schema_validator().iter_errors({**skeleton, "features": []}):
        yield list(error.absolute_path), error.message, str(error.validator)
    # What the schema says of the list as a whole is how many of its items are starts and how
    # many paths: the validator sees the same verdict on the features that may be either
    # alone (it walked every feature of every file through its "contains" subschemas).
    counted = [f for f in data["features"] if _may_be_counted(f)]
    for error in _schema_validator("features").iter_errors(counted):
        yield ["features", *error.absolute_path], error.message, str(error.validator)
    feature_validator = _schema_validator("feature")
    for index, feature in enumerate(skeleton["features"]):
        if index in covered:
            continue
        signature = _signature(feature)
        if signature in _VALID_FEATURES:
            continue
        errors = list(feature_validator.iter_errors(feature))
        if not errors and len(_VALID_FEATURES) < _VALID_FEATURES_MAX:
            _VALID_FEATURES[signature] = None
        for error in errors:
            yield ["features", index, *error.absolute_path], error.message, str(error.validator)


def _may_be_counted(feature: Any) -> bool:
    """Whether a feature can match the schema's ``isStart`` or ``isPath`` (an object whose
    ``properties`` is an object with ``kind`` "start" or "path"); a superset, the validator
    decides."""
    properties = feature.get("properties") if isinstance(feature, dict) else None
    return isinstance(properties, dict) and properties.get("kind") in _COUNTED_KINDS


_COUNTED_KINDS = ("start", "path")


def schema_problems(data: Any, core: Sequence[Problem]) -> list[Problem]:
    """Schema errors the core has not already reported (the core's messages are more precise)."""
    covered = {p.feature for p in core if p.severity == "error" or p.code == "geometry-missing"}
    # The core reads no feature of a document it refuses at the top level.
    vetted = not any(p.code in _UNREAD_CODES for p in core)
    if vetted and _plainly_valid(data, covered):
        return []  # what nearly every file of a dataset is: no validator is even built
    top_level = any(p.feature is None and p.severity == "error" for p in core)
    problems = []
    # The schema's "at most one start" and "at most one path" are the core's start-multiple and
    # path-multiple, which name the feature.
    starts_reported = any(p.code in ("start-multiple", "path-multiple") for p in core)
    for where, text, keyword in _schema_errors(data, covered, vetted):
        feature = where[1] if len(where) > 1 and where[0] == "features" else None
        if (feature is None and top_level) or (feature is not None and feature in covered):
            continue
        if starts_reported and where == ["features"] and keyword == "maxContains":
            continue
        pointer = "/" + "/".join(str(p) for p in where)
        message = text if len(text) <= 120 else text[:117] + "..."
        problems.append(Problem.of("schema", f"at {pointer}: {message}", feature))
    return sorted(problems, key=lambda p: (p.feature is None, p.feature or 0, p.message))


_UNREAD_CODES = ("not-feature-collection", "features-invalid")

# --------------------------------------------------------------------------------------------
# The plain walk: the schema written out for the documents it passes. It answers True only for
# a document (the ``covered`` features aside) the schema has nothing to say of, and False for
# anything else, which jsonschema then walks for the messages: it decides no error itself.
# tests/datasets/test_schema_fast.py checks it against jsonschema, keyword by keyword.

#: The schema's anyGeometry types (what a lane's geometry may be).
_GEOMETRY_TYPES = frozenset(
    ("Point", "MultiPoint", "LineString", "MultiLineString", "Polygon", "MultiPolygon")
) | {"GeometryCollection"}
_KINDS = ("obstacle", "start", "lane")


def _number(value: Any) -> bool:
    return type(value) is float or type(value) is int


def _bbox(value: Any) -> bool:
    return type(value) is list and len(value) >= 4 and all(map(_number, value))


def _plainly_valid(data: Any, covered: set[int | None]) -> bool:
    """Whether the schema passes ``data`` but for the ``covered`` features, whose coordinates
    of obstacles and starts the core has read (its rules include the schema's; as
    :func:`_skeleton`, they are not walked again)."""
    if type(data) is not dict or data.get("type") != "FeatureCollection":
        return False
    features = data.get("features")
    if type(features) is not list or ("bbox" in data and not _bbox(data["bbox"])):
        return False
    starts = 0
    for index, feature in enumerate(features):
        if type(feature) is dict:
            properties = feature.get("properties")
            starts += type(properties) is dict and properties.get("kind") == "start"
        if index not in covered and not _plain_feature(feature):
            return False
    return starts <= 1 and type(data["type"]) is str


def _plain_id(value: Any) -> bool:
    return type(value) is str or _number(value)


def _plain_feature(feature: Any) -> bool:
    if type(feature) is not dict or "geometry" not in feature:
        return False
    if type(feature.get("type")) is not str or feature["type"] != "Feature":
        return False
    if "id" in feature and not _plain_id(feature["id"]):
        return False
    if "bbox" in feature and not _bbox(feature["bbox"]):
        return False
    properties = feature.get("properties")
    geometry = feature["geometry"]
    if properties is None:
        return _plain_obstacle(geometry)
    if type(properties) is not dict:
        return False
    if "id" in properties and not _plain_id(properties["id"]):
        return False
    kind = properties.get("kind", "obstacle")
    if type(kind) is not str or kind not in _KINDS:
        return False
    if kind == "lane":
        return geometry is None or (
            type(geometry) is dict
            and type(geometry.get("type")) is str
            and geometry["type"] in _GEOMETRY_TYPES
        )
    if kind == "start":
        return _plain_start(geometry, properties)
    height = properties.get("height")
    return (height is None or _number(height)) and _plain_obstacle(geometry)


def _plain_obstacle(geometry: Any) -> bool:
    """A Polygon or MultiPolygon whose coordinates the core has read."""
    return (
        type(geometry) is dict
        and type(geometry.get("type")) is str
        and geometry["type"] in ("Polygon", "MultiPolygon")
        and type(geometry.get("coordinates")) is list
        and ("bbox" not in geometry or _bbox(geometry["bbox"]))
    )


def _plain_start(geometry: Any, properties: dict[str, Any]) -> bool:
    """A Point whose coordinates the core has read, a number heading, a distance >= 0."""
    if "heading" in properties and not _number(properties["heading"]):
        return False
    distance = properties.get("distance")
    if distance is not None and not (_number(distance) and distance >= 0):
        return False
    return (
        type(geometry) is dict
        and type(geometry.get("type")) is str
        and geometry["type"] == "Point"
        and type(geometry.get("coordinates")) is list
        and ("bbox" not in geometry or _bbox(geometry["bbox"]))
    )


_STAND_IN = {"type": "Feature", "geometry": None, "properties": {"kind": "lane"}}
_PLACEHOLDER = {
    "Point": [0.0, 0.0],
    "Polygon": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]],
    "MultiPolygon": [[[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]]],
}


#: The signatures of the placeholders, by identity (:func:`_signature` of a skeleton).
_PLACEHOLDER_SIGNATURES: dict[int, Any] = {}


def _skeleton(data: Any, covered: set[int | None]) -> Any:
    """What the schema still has to look at, with the same JSON pointers as ``data``.

    Features the core reported are replaced by a valid stand-in (their schema errors would be
    dropped anyway), and the coordinates of obstacles and starts the core accepted by a valid
    placeholder: the core's coordinate rules include the schema's, and walking every position
    through the schema was three quarters of the time validation took.
    """
    if not isinstance(data, dict) or not isinstance(data.get("features"), list):
        return data
    features = []
    for index, feature in enumerate(data["features"]):
        if index in covered:
            features.append(_STAND_IN)
            continue
        geometry = feature.get("geometry") if isinstance(feature, dict) else None
        properties = feature.get("properties") if isinstance(feature, dict) else None
        lane = isinstance(properties, dict) and properties.get("kind") == "lane"
        gtype = geometry.get("type") if isinstance(geometry, dict) else None
        if lane or not isinstance(gtype, str) or gtype not in _PLACEHOLDER:
            features.append(feature)
            continue
        geometry = {**geometry, "coordinates": _PLACEHOLDER[gtype]}
        features.append({**feature, "geometry": geometry})
    return {**data, "features": features}


_PLACEHOLDER_SIGNATURES.update({id(v): _signature(v) for v in _PLACEHOLDER.values()})
