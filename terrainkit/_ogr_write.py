"""Writing terrain documents through OGR (pyogrio, the ``gis`` extra).

- :func:`write_gpkg`: a classified (or plain) terrain document as a GeoPackage, one layer per
  kind (``obstacles``, ``start``, ``lanes``), in the map's CRS.
- :func:`to_geodataframe`: a terrain document as a ``geopandas.GeoDataFrame``.

The reading side is :mod:`terrainkit.gis`. See ``docs/gis.md``.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from terrainkit._io import write_atomic
from terrainkit.errors import OutputError
from terrainkit.gis import _EXTRA, LAYERS, GisUnavailable, _one_line, _pyogrio

__all__ = ["to_geodataframe", "write_gpkg"]


def write_gpkg(document: Mapping[str, Any], path: str | os.PathLike[str], crs: str) -> None:
    """Write a terrain (or classified terrain) document as a GeoPackage, atomically: one layer
    per kind (``obstacles``, ``start``, ``lanes``) in ``crs``; list-valued properties
    (``records``) as JSON text."""
    pyogrio = _pyogrio("--format gpkg")
    groups: dict[str, list[dict[str, Any]]] = {name: [] for name in LAYERS}
    for feature in document.get("features", []):
        properties = feature.get("properties") or {}
        kind = properties.get("kind", "obstacle")
        groups["lanes" if kind == "lane" else "start" if kind == "start" else "obstacles"].append(
            feature
        )
    with tempfile.TemporaryDirectory(prefix="terrainkit-gpkg-") as folder:
        # GDAL writes a file of its own; the bytes then go out through the one atomic writer
        temporary = os.path.join(folder, "out.gpkg")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                _write_layers(pyogrio, temporary, groups, crs)
        except Exception as exc:  # GDAL's errors are its own classes
            raise OutputError(
                f"{path}: GDAL cannot write the GeoPackage: {_one_line(exc)}"
            ) from None
        raw = Path(temporary).read_bytes()
    write_atomic(path, raw)


def _write_layers(
    pyogrio: Any, temporary: str, groups: dict[str, list[dict[str, Any]]], crs: str
) -> None:
    for number, name in enumerate(name for name in LAYERS if groups[name] or name == "obstacles"):
        # the obstacles layer is written even when empty: the file reads back as a terrain
        geometry, fields, columns = _layer(groups[name])
        pyogrio.raw.write(
            temporary,
            geometry,
            columns,
            fields,
            layer=name,
            driver="GPKG",
            geometry_type="Point" if name == "start" else "MultiPolygon",
            promote_to_multi=name != "start",
            crs=crs,
            append=number > 0,
        )


def _layer(features: list[dict[str, Any]]) -> tuple[np.ndarray, list[str], list[np.ndarray]]:
    geometry = shapely.to_wkb(
        np.array([shapely.geometry.shape(f["geometry"]) for f in features], dtype=object)
    )
    names: list[str] = ["id"]
    for feature in features:
        for key in feature.get("properties") or {}:
            if key not in names:
                names.append(key)
    columns = []
    for name in names:
        values = [
            feature.get("id") if name == "id" else (feature.get("properties") or {}).get(name)
            for feature in features
        ]
        columns.append(_field(values))
    return geometry, names, columns


def _field(values: list[Any]) -> np.ndarray:
    """One OGR field: numbers as float64 (null as NaN), anything else as text (JSON for lists)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return np.array([math.nan if v is None else float(v) for v in values])
    text = [None if v is None else v if isinstance(v, str) else json.dumps(v) for v in values]
    return np.array(text, dtype=object)


def to_geodataframe(document: Mapping[str, Any], crs: str) -> Any:
    """A terrain document as a ``geopandas.GeoDataFrame`` in ``crs``: one row per feature,
    columns ``id``, the properties and ``geometry``."""
    try:
        import geopandas
    except ImportError:
        raise GisUnavailable(
            f"to_geodataframe() needs geopandas, in the gis extra: {_EXTRA}"
        ) from None
    features = list(document.get("features", []))
    rows = [{"id": f.get("id"), **(f.get("properties") or {})} for f in features]
    shapes = [
        shapely.geometry.shape(f["geometry"]) if f.get("geometry") else None for f in features
    ]
    return geopandas.GeoDataFrame(rows, geometry=shapes, crs=crs)
