"""GIS formats through OGR (pyogrio, the ``gis`` extra), and objects with ``__geo_interface__``.

- :func:`read_ogr`: any OGR vector source (GeoPackage, Shapefile, FlatGeobuf, GeoJSON, ...) as a
  GeoJSON-like document and its CRS, for the one reader (:mod:`terrainkit.io`).
- Writing (``write_gpkg``, ``to_geodataframe``) is :mod:`terrainkit._ogr_write`.
- :func:`from_geo_interface`: a GeoDataFrame, GeoSeries, shapely geometry or any object with
  ``__geo_interface__`` as a terrain document, ids from an ``id`` column or the index.

Without pyogrio, reading or writing an OGR format is one error naming the extra. See
``docs/gis.md``.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from terrainkit._ogr_geometry import Geometries, geometries_of
from terrainkit._ogr_source import SourceRefused, check_source, is_sqlite_view
from terrainkit.errors import TerrainkitError
from terrainkit.limits import LIMITS
from terrainkit.problems import Problem

__all__ = [
    "OGR_SUFFIXES",
    "GisUnavailable",
    "ObjectRefused",
    "OgrReadError",
    "OgrReading",
    "check_feature_count",
    "from_geo_interface",
    "is_ogr_source",
    "plain",
    "read_ogr",
]

#: File suffixes read through OGR rather than as GeoJSON text.
OGR_SUFFIXES = (".gpkg", ".shp", ".fgb", ".gml", ".kml", ".sqlite", ".gdb", ".tab", ".mif", ".zip")
#: How the bytes of an OGR format start (GeoPackage/SQLite, FlatGeobuf).
_MAGIC = (b"SQLite format 3\x00", b"fgb\x03")
#: Layer names terrainkit writes (and reads together when no layer is named).
LAYERS = ("obstacles", "start", "lanes", "path")
_EXTRA = "pip install terrainkit[gis]"


class GisUnavailable(TerrainkitError):
    """An OGR format was asked for without the ``gis`` extra (pyogrio)."""


class OgrReadError(Exception):
    """OGR could not read a source, or it is refused; the message says why, in one line, and
    ``code`` is its problem code (``file-unreadable``, ``file-missing``, ``file-too-large``)."""

    def __init__(self, message: str, code: str = "file-unreadable") -> None:
        self.code = code
        super().__init__(message)


def _pyogrio(what: str) -> Any:
    try:
        import pyogrio
    except ImportError:
        raise GisUnavailable(f"{what} needs the gis extra (pyogrio): {_EXTRA}") from None
    return pyogrio


def is_ogr_source(path: str | os.PathLike[str], head: bytes = b"") -> bool:
    """Whether ``path`` is for OGR: by its suffix (or a folder), or by its first bytes."""
    if isinstance(path, str) and path == "-":
        return any(head.startswith(m) for m in _MAGIC)
    if os.fsdecode(path).startswith("/vsi"):  # GDAL's virtual file systems
        return True
    suffix = Path(path).suffix.lower()
    return suffix in OGR_SUFFIXES or any(head.startswith(m) for m in _MAGIC)


@dataclass(frozen=True)
class OgrReading:
    """What :func:`read_ogr` read: the layers as a GeoJSON-like FeatureCollection, their CRS
    (``EPSG:n`` or WKT, ``None``: none) and the problems of geometries GeoJSON cannot hold
    (their features keep a ``None`` geometry; see the table in ``docs/gis.md``)."""

    document: dict[str, Any]
    crs: str | None
    problems: tuple[Problem, ...]
    #: whether any property holds a list or an object (else no nesting is left to check)
    nested: bool = True


def read_ogr(path: str | os.PathLike[str], layer: str | None = None) -> OgrReading:
    """An OGR source's layer as a GeoJSON-like FeatureCollection, its CRS and its problems.

    Without ``layer``: the only layer; of a GeoPackage terrainkit wrote, its ``obstacles``,
    ``start`` and ``path`` layers together. The source is checked before GDAL opens it
    (:func:`terrainkit._ogr_source.check_source`: local, its bytes within ``input-bytes``);
    its features and vertices are held to the ``features`` and ``vertices`` limits while it is
    read (an SQL view's rows are never counted in full).

    Raises
    ------
    GisUnavailable
        pyogrio is not installed.
    OgrReadError
        The source is refused (``code``: ``file-missing``, ``file-too-large``, ...) or OGR
        cannot open it or has no such layer.
    """
    _pyogrio(f"reading {Path(path).suffix or 'this format'} files")
    try:
        check_source(path)
    except SourceRefused as exc:
        raise OgrReadError(str(exc), exc.code) from None
    # GDAL's notes (say a GeoPackage named .geojson) would be stray lines beside the result
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _read_ogr(path, layer)


def _read_ogr(path: str | os.PathLike[str], layer: str | None) -> OgrReading:
    import pyogrio
    from pyogrio.errors import DataLayerError, DataSourceError

    try:
        names = [str(row[0]) for row in pyogrio.list_layers(path)]
    except (DataSourceError, DataLayerError, OSError) as exc:
        raise OgrReadError(f"GDAL cannot read it: {_one_line(exc)}") from None
    if layer is not None:
        if layer not in names:
            raise OgrReadError(f"no layer {layer!r} (layers: {', '.join(names)}); see --layer")
        chosen = [layer]
    elif len(names) == 1:
        chosen = names
    elif "obstacles" in names:
        chosen = [n for n in ("obstacles", "start", "path") if n in names]
    else:
        raise OgrReadError(
            f"has {len(names)} layers ({', '.join(names)}); choose one with --layer "
            "(layer= in Python)"
        )
    budget = _Budget()
    features: list[dict[str, Any]] = []
    problems: list[Problem] = []
    crs = None
    for name in chosen:
        try:
            meta, geometry, field_data = _read_layer(pyogrio, path, name, budget)
        except (DataSourceError, DataLayerError) as exc:
            raise OgrReadError(f"layer {name!r}: GDAL cannot read it: {_one_line(exc)}") from None
        crs = crs or meta.get("crs")
        found, geometries = _features(
            meta["fields"], field_data, geometry, len(features), budget.left["vertices"]
        )
        count = geometries.vertices
        budget.take("vertices", count, f"layer {name!r} has {count:,} vertices")
        features += found
        problems += geometries.problems
    document = {"type": "FeatureCollection", "features": features}
    nested = any(
        isinstance(value, list | dict)
        for feature in features
        for value in feature["properties"].values()
    )
    return OgrReading(document, crs, tuple(problems), nested)


class _Budget:
    """The features, vertices and geometry bytes still allowed by the limits, over every layer
    read; past one, the source is refused (``file-too-large``) naming the limit."""

    def __init__(self) -> None:
        self.left = {name: int(LIMITS[name].value()) for name in ("features", "vertices")}
        self.left["input-bytes"] = int(LIMITS["input-bytes"].value())

    def take(self, name: str, count: int, what: str) -> None:
        if count > self.left[name]:
            entry = LIMITS[name]
            raise OgrReadError(
                f"{what}: over the limit of {int(entry.value()):,} {entry.unit} ({entry.name})"
                f"{entry.how_to_raise()}",
                "file-too-large",
            )
        self.left[name] -= count


def _read_layer(pyogrio: Any, path: Any, name: str, budget: _Budget) -> tuple[Any, Any, Any]:
    """One layer's meta, WKB and fields, never more than the features left in ``budget``."""
    left = budget.left["features"]
    if not is_sqlite_view(path, name):
        # the driver's own count (a GeoPackage table's, a Shapefile's header) refuses before
        # anything is read; an SQL view is not counted (that runs its query in full), and an
        # unknown count (-1) is bounded by max_features below
        count = pyogrio.read_info(path, layer=name)["features"]
        if count > left:
            budget.take("features", count, f"layer {name!r} has {count:,} features")
    meta, _, geometry, field_data = pyogrio.raw.read(
        path, layer=name, force_2d=True, max_features=left + 1
    )
    rows = len(geometry) if geometry is not None else (len(field_data[0]) if field_data else 0)
    more = "more than " if rows > left else ""
    budget.take("features", rows, f"layer {name!r} has {more}{min(rows, left):,} features")
    if geometry is not None:
        total = sum(len(b) for b in geometry if b is not None)
        budget.take("input-bytes", total, f"layer {name!r}: its geometries hold {total:,} bytes")
    return meta, geometry, field_data


def _features(
    fields: Any, columns: list[Any], wkb: Any, first: int, most_vertices: int
) -> tuple[list[dict[str, Any]], Geometries]:
    """The rows of one layer as Features (``first``: the index of its first feature), and what
    their geometries became (nothing past ``most_vertices``)."""
    n = len(columns[0]) if len(columns) else (0 if wkb is None else len(wkb))
    values = {str(name): _column(column) for name, column in zip(fields, columns, strict=True)}
    rows = []
    key = _id_key(values)  # a Shapefile's ID, a GeoPackage's Id: the id column in any case
    for row in range(n):
        properties = {name: column[row] for name, column in values.items()}
        feature: dict[str, Any] = {"type": "Feature"}
        if properties.get(key) is not None:
            feature["id"] = properties.pop(key)
        else:
            properties.pop(key, None)
        for name in ("records", "ids"):  # written as JSON text: OGR fields hold no lists
            if isinstance(properties.get(name), str):
                # RecursionError: a text of 100,000 '[' stays the text it is
                with contextlib.suppress(ValueError, RecursionError):
                    properties[name] = json.loads(properties[name])
        feature["properties"] = properties
        rows.append(feature)
    ids = [feature.get("id") for feature in rows]
    found = geometries_of(wkb if wkb is not None else [None] * n, first, ids, most_vertices)
    for feature, shape in zip(rows, found.shapes, strict=False):
        feature["geometry"] = shape
    return rows, found


def _id_key(names: Mapping[str, Any]) -> str:
    """The id column of ``names``: ``id``, else the one spelt in another case (``ID``)."""
    if "id" in names:
        return "id"
    return next((str(k) for k in names if str(k).lower() == "id"), "id")


def _column(column: Any) -> list[Any]:
    mask = np.ma.getmaskarray(column) if isinstance(column, np.ma.MaskedArray) else None
    values = column.tolist()
    out = []
    for k, value in enumerate(values):
        if (mask is not None and mask[k]) or (isinstance(value, float) and math.isnan(value)):
            value = None
        out.append(value)
    return out


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


# --------------------------------------------------------------------------------------------
# __geo_interface__


class ObjectRefused(Exception):
    """A Python object (a mapping, or what ``__geo_interface__`` gives) refused before it is
    read: too large, too deep, cyclic, or raising; ``code`` is its problem code."""

    def __init__(self, message: str, code: str = "file-unreadable") -> None:
        self.code = code
        super().__init__(message)


def from_geo_interface(obj: Any) -> OgrReading:
    """A terrain document from an object with ``__geo_interface__``, its CRS and the problems
    of its geometries.

    A GeoDataFrame's or GeoSeries' ids come from its ``id`` column, else its index; a single
    geometry or Feature becomes a one-feature collection. The object is copied as plain data
    within bounds (:func:`plain`). The geometries of a GeoDataFrame, GeoSeries or shapely
    geometry get the results an OGR layer's get (``docs/gis.md``'s table: an empty geometry
    refused, a collection of polygons one MultiPolygon, ...), so a GeoPackage and the
    GeoDataFrame read from it have one verdict.

    Raises
    ------
    ObjectRefused
        The object raised, or is too large, too deep or cyclic.
    """
    try:
        crs = _crs_of(getattr(obj, "crs", None))
        interface = obj.__geo_interface__
    except Exception as exc:  # a stranger's object: whatever it raises is one line
        raise ObjectRefused(f"its __geo_interface__ raised {type(exc).__name__}: {exc}") from None
    check_feature_count(interface)
    data = plain(interface)
    if not isinstance(data, dict):
        return OgrReading(data, crs, ())
    kind = data.get("type")
    if kind == "Feature":
        data = {"type": "FeatureCollection", "features": [data]}
    elif kind != "FeatureCollection":
        data = {
            "type": "FeatureCollection",
            "features": [{"type": "Feature", "properties": {}, "geometry": data}],
        }
    index = getattr(obj, "index", None)
    features = data.get("features")
    if index is not None and isinstance(features, list) and len(index) == len(features):
        for feature, label in zip(features, index.tolist(), strict=True):
            if not isinstance(feature, dict):
                continue
            properties = feature.get("properties") or {}
            key = _id_key(properties)
            if properties.get(key) is not None:
                feature["id"] = properties.pop(key)
            else:
                feature["id"] = label
            # NaN is a pandas null: a missing height, not a bad one
            for key, value in list(properties.items()):
                if isinstance(value, float) and math.isnan(value):
                    properties[key] = None
    return OgrReading(data, crs, _as_ogr_geometries(obj, features))


def _as_ogr_geometries(obj: Any, features: Any) -> tuple[Problem, ...]:
    """The features' geometries as an OGR layer's would be read, for a GeoDataFrame,
    GeoSeries or shapely geometry (others keep the GeoJSON they gave)."""
    if isinstance(obj, shapely.Geometry):
        wkb: Any = [shapely.to_wkb(obj)]
    else:
        series = getattr(obj, "geometry", None)
        to_wkb = getattr(series, "to_wkb", None)
        if not callable(to_wkb):
            return ()
        wkb = to_wkb()
    if not isinstance(features, list) or len(features) != len(wkb):
        return ()
    ids = [feature.get("id") if isinstance(feature, dict) else None for feature in features]
    most = int(LIMITS["vertices"].value())
    found = geometries_of(list(wkb), 0, ids, most)
    if found.vertices > most:
        raise ObjectRefused(
            f"{found.vertices:,} vertices: over the limit of {most:,} vertices (vertices)"
            f"{LIMITS['vertices'].how_to_raise()}",
            "file-too-large",
        )
    for feature, shape in zip(features, found.shapes, strict=True):
        if isinstance(feature, dict):
            feature["geometry"] = shape
    return found.problems


def check_feature_count(data: Any) -> None:
    """Refuse a mapping whose ``features`` are more than the ``features`` limit, before any of
    them is looked at.

    Raises
    ------
    ObjectRefused
        ``file-too-large``, naming the limit.
    """
    features = data.get("features") if isinstance(data, Mapping) else None
    if isinstance(features, list | tuple) and len(features) > LIMITS["features"].value():
        entry = LIMITS["features"]
        raise ObjectRefused(
            f"{len(features):,} features: over the limit of {int(entry.value()):,} features "
            f"({entry.name}){entry.how_to_raise()}",
            "file-too-large",
        )


def _crs_of(crs: Any) -> str | None:
    if crs is None:
        return None
    to_epsg = getattr(crs, "to_epsg", None)
    code = to_epsg() if callable(to_epsg) else None
    if code is not None:
        return f"EPSG:{code}"
    to_wkt = getattr(crs, "to_wkt", None)
    return to_wkt() if callable(to_wkt) else str(crs)


#: Levels a terrain document adds to the nesting limit before its coordinates end: the
#: collection, features, a feature, its geometry, and a MultiPolygon's four coordinate levels.
_DOCUMENT_LEVELS = 8
_EXIT = object()


def plain(value: Any) -> Any:
    """A GeoJSON-like value as plain JSON data: mappings as dicts, tuples and arrays as lists,
    numpy numbers as Python numbers (iteratively: nesting may be deep).

    Bounded as a file is: at most ``input-bytes / 2`` values (what a file within the limit can
    hold), nested at most the ``nesting`` limit plus a document's own levels, and no container
    inside itself.

    Raises
    ------
    ObjectRefused
        ``file-too-large``, ``json-too-deep`` (deep or cyclic), or ``file-unreadable`` (the
        object raised while it was read).
    """
    try:
        return _plain(value)
    except ObjectRefused:
        raise
    except Exception as exc:  # a stranger's Mapping or sequence: whatever it raises
        raise ObjectRefused(f"reading it raised {type(exc).__name__}: {exc}") from None


def _plain(value: Any) -> Any:
    most_values = int(LIMITS["input-bytes"].value()) // 2
    most_depth = int(LIMITS["nesting"].value()) + _DOCUMENT_LEVELS
    root: list[Any] = [None]
    stack: list[tuple[Any, ...]] = [(value, root, 0, 1)]
    inside: set[int] = set()  # the containers being copied: one met again is a cycle
    count = 0
    while stack:
        entry = stack.pop()
        if entry[0] is _EXIT:
            inside.discard(entry[1])
            continue
        item, parent, key, depth = entry
        count += 1
        if count > most_values:
            raise ObjectRefused(
                f"more than {most_values:,} values (what a file within the input-bytes limit "
                "can hold)",
                "file-too-large",
            )
        if type(item) in (list, tuple) and all(type(v) in (float, int) for v in item):
            out: Any = list(item)  # a position: numbers only, nothing deeper to bound
            count += len(item)
        elif isinstance(item, np.ndarray) and item.dtype.kind in "biuf":
            out = item.tolist()
            count += item.size
        elif isinstance(item, Mapping | list | tuple | np.ndarray):
            if depth > most_depth:
                raise ObjectRefused(
                    f"nested more than {most_depth} levels deep (limit nesting, and a "
                    "document's own levels); a terrain needs far fewer",
                    "json-too-deep",
                )
            if id(item) in inside:
                raise ObjectRefused(
                    f"a {type(item).__name__} inside itself (a cycle); a terrain is a tree",
                    "json-too-deep",
                )
            inside.add(id(item))
            stack.append((_EXIT, id(item)))
            if isinstance(item, Mapping):
                out = dict.fromkeys(item)
                for k, v in item.items():
                    stack.append((v, out, k, depth + 1))
            else:
                out = [None] * len(item)
                for k, v in enumerate(item):
                    stack.append((v, out, k, depth + 1))
        elif isinstance(item, np.generic):
            out = item.item()
        else:
            out = item
        parent[key] = out
    return root[0]
