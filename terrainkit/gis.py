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
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from terrainkit.errors import TerrainkitError

__all__ = [
    "OGR_SUFFIXES",
    "GisUnavailable",
    "OgrReadError",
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
LAYERS = ("obstacles", "start", "lanes")
_EXTRA = "pip install terrainkit[gis]"


class GisUnavailable(TerrainkitError):
    """An OGR format was asked for without the ``gis`` extra (pyogrio)."""


class OgrReadError(Exception):
    """OGR could not read a source; the message says why, in one line."""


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
    suffix = Path(path).suffix.lower()
    return suffix in OGR_SUFFIXES or any(head.startswith(m) for m in _MAGIC)


def read_ogr(
    path: str | os.PathLike[str], layer: str | None = None
) -> tuple[dict[str, Any], str | None]:
    """An OGR layer as a GeoJSON-like FeatureCollection, and its CRS (``EPSG:n`` or WKT).

    Without ``layer``: the only layer; of a GeoPackage terrainkit wrote, its ``obstacles`` and
    ``start`` layers together.

    Raises
    ------
    GisUnavailable
        pyogrio is not installed.
    OgrReadError
        OGR cannot open the source or has no such layer.
    """
    _pyogrio(f"reading {Path(path).suffix or 'this format'} files")
    # GDAL's notes (say a GeoPackage named .geojson) would be stray lines beside the result
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _read_ogr(path, layer)


def _read_ogr(path: str | os.PathLike[str], layer: str | None) -> tuple[dict[str, Any], str | None]:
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
        chosen = [n for n in ("obstacles", "start") if n in names]
    else:
        raise OgrReadError(
            f"has {len(names)} layers ({', '.join(names)}); choose one with --layer "
            "(layer= in Python)"
        )
    features: list[dict[str, Any]] = []
    crs = None
    for name in chosen:
        try:
            meta, _, geometry, field_data = pyogrio.raw.read(path, layer=name)
        except (DataSourceError, DataLayerError) as exc:
            raise OgrReadError(f"layer {name!r}: GDAL cannot read it: {_one_line(exc)}") from None
        crs = crs or meta.get("crs")
        features += _features(meta["fields"], field_data, geometry)
    return {"type": "FeatureCollection", "features": features}, crs


def _features(fields: Any, columns: list[Any], wkb: Any) -> list[dict[str, Any]]:
    geometries = shapely.from_wkb(wkb) if wkb is not None else None
    n = len(columns[0]) if len(columns) else (0 if geometries is None else len(geometries))
    values = {str(name): _column(column) for name, column in zip(fields, columns, strict=True)}
    shapes = (
        [json.loads(s) for s in shapely.to_geojson(geometries)]
        if geometries is not None and len(geometries)
        else [None] * n
    )
    features = []
    for row in range(n):
        properties = {name: column[row] for name, column in values.items()}
        feature: dict[str, Any] = {"type": "Feature"}
        if properties.get("id") is not None:
            feature["id"] = properties.pop("id")
        else:
            properties.pop("id", None)
        for name in ("records", "ids"):  # written as JSON text: OGR fields hold no lists
            if isinstance(properties.get(name), str):
                with contextlib.suppress(ValueError):
                    properties[name] = json.loads(properties[name])
        feature["properties"] = properties
        feature["geometry"] = shapes[row]
        features.append(feature)
    return features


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


def from_geo_interface(obj: Any) -> tuple[dict[str, Any], str | None]:
    """A terrain document from an object with ``__geo_interface__``, and its CRS.

    A GeoDataFrame's or GeoSeries' ids come from its ``id`` column, else its index; a single
    geometry or Feature becomes a one-feature collection.
    """
    crs = _crs_of(getattr(obj, "crs", None))
    data = plain(obj.__geo_interface__)
    if not isinstance(data, dict):
        return data, crs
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
            if properties.get("id") is not None:
                feature["id"] = properties.pop("id")
            else:
                feature["id"] = label
            # NaN is a pandas null: a missing height, not a bad one
            for key, value in list(properties.items()):
                if isinstance(value, float) and math.isnan(value):
                    properties[key] = None
    return data, crs


def _crs_of(crs: Any) -> str | None:
    if crs is None:
        return None
    to_epsg = getattr(crs, "to_epsg", None)
    code = to_epsg() if callable(to_epsg) else None
    if code is not None:
        return f"EPSG:{code}"
    to_wkt = getattr(crs, "to_wkt", None)
    return to_wkt() if callable(to_wkt) else str(crs)


def plain(value: Any) -> Any:
    """A GeoJSON-like value as plain JSON data: mappings as dicts, tuples and arrays as lists,
    numpy numbers as Python numbers (iteratively: nesting may be deep)."""
    root: list[Any] = [None]
    stack: list[tuple[Any, Any, Any]] = [(value, root, 0)]
    while stack:
        item, parent, key = stack.pop()
        if isinstance(item, Mapping):
            out: Any = dict.fromkeys(item)
            for k, v in item.items():
                stack.append((v, out, k))
        elif isinstance(item, list | tuple | np.ndarray):
            out = [None] * len(item)
            for k, v in enumerate(item):
                stack.append((v, out, k))
        elif isinstance(item, np.generic):
            out = item.item()
        else:
            out = item
        parent[key] = out
    return root[0]
