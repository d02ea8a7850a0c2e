"""Writing terrain documents through OGR (pyogrio, the ``gis`` extra).

- :func:`write_ogr`: a classified (or plain) terrain document in any vector format GDAL writes
  (GeoPackage, FlatGeobuf, Shapefile, GeoParquet where GDAL has it, ...), one layer per kind
  (``obstacles``, ``start``, ``lanes``) in the map's CRS; a format of one layer a file gets one
  file (set) per layer; GeoParquet through geopandas and pyarrow where GDAL has no Parquet
  driver. GeoPackages are version 1.2 unless asked (``VERSION=1.4``): GDAL 3.6,
  Debian stable's, warns on every open of a 1.4 file.
- :func:`flat_properties`: the document with no list-valued property (``records`` as JSON
  text), what OGR fields and ``fio load`` take.
- :func:`output_format`: the output format an ``-o`` file's suffix says.
- :func:`to_geodataframe`: a terrain document as a ``geopandas.GeoDataFrame``.

The reading side is :mod:`terrainkit.gis`. See ``docs/gis.md`` (Output).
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
from terrainkit._names import DRIVER_OF_FORMAT  # the --format short names of OGR drivers
from terrainkit.errors import OutputError, ParameterError
from terrainkit.gis import _EXTRA, LAYERS, GisUnavailable, _one_line, _pyogrio

__all__ = [
    "DRIVER_OF_SUFFIX",
    "TEXT_FORMAT_OF_SUFFIX",
    "flat_properties",
    "layer_files",
    "output_format",
    "to_geodataframe",
    "write_gpkg",
    "write_ogr",
]

#: The text formats an ``-o`` suffix says (the writer is terrainkit's own).
TEXT_FORMAT_OF_SUFFIX: dict[str, str] = {
    ".json": "json",
    ".geojson": "geojson",
    ".csv": "csv",
    ".txt": "table",
}
#: The OGR driver an ``-o`` suffix says (``--driver`` names any other one GDAL writes).
DRIVER_OF_SUFFIX: dict[str, str] = {
    ".gpkg": "GPKG",
    ".fgb": "FlatGeobuf",
    ".shp": "ESRI Shapefile",
    ".parquet": "Parquet",
    ".geoparquet": "Parquet",
    ".sqlite": "SQLite",
    ".gml": "GML",
    ".kml": "KML",
    ".geojsonl": "GeoJSONSeq",
    ".geojsons": "GeoJSONSeq",
    ".tab": "MapInfo File",
}
#: Drivers that hold the three layers in one file; any other gets one file (set) per layer.
_MULTI_LAYER = frozenset({"GPKG", "SQLite", "KML", "LIBKML"})
#: Drivers whose file is text GDAL could stream; every other one is binary.
_TEXT_DRIVERS = frozenset({"GeoJSON", "GeoJSONSeq", "CSV", "GML", "KML", "GPX", "MapML"})
#: Default creation options, each unless the user gives that option.
_DEFAULT_OPTIONS: dict[str, dict[str, str]] = {"GPKG": {"VERSION": "1.2"}}


def output_format(
    fmt: str | None, driver: str | None, output: str | None
) -> tuple[str, str | None]:
    """The output format and OGR driver of ``--format``, ``--driver`` and ``-o``.

    ``fmt`` is one of terrainkit's text formats (``table``, ``json``, ``csv``, ``geojson``),
    an OGR short name (``gpkg``, ``fgb``, ``shp``, ``parquet``) or ``None``: then the suffix of
    ``output`` says it (``x.gpkg`` a GeoPackage), else ``table``. An explicit format that the
    suffix contradicts (``--format geojson -o x.gpkg``) is refused, and so is a binary format
    to standard output. Returns ``(format, driver)``, ``format`` ``"ogr"`` for a driver.

    >>> output_format(None, None, "x.gpkg")
    ('ogr', 'GPKG')
    >>> output_format(None, None, "counts.csv"), output_format("json", None, None)
    (('csv', None), ('json', None))
    """
    to_stdout = output is None or output == "-"
    suffix = "" if to_stdout else Path(str(output)).suffix.lower()
    said_text = TEXT_FORMAT_OF_SUFFIX.get(suffix)
    said_driver = DRIVER_OF_SUFFIX.get(suffix)
    if fmt in DRIVER_OF_FORMAT:
        if driver is not None and driver != DRIVER_OF_FORMAT[fmt]:
            raise ParameterError(
                f"--format {fmt} is the {DRIVER_OF_FORMAT[fmt]} driver, not --driver {driver}"
            )
        driver, fmt = DRIVER_OF_FORMAT[fmt], None
    if driver is not None:
        if fmt is not None:
            raise ParameterError(f"--format {fmt} and --driver {driver} say two formats; give one")
        if to_stdout:
            kind = "a text file" if driver in _TEXT_DRIVERS else "a binary file"
            raise ParameterError(
                f"{driver} output is {kind} GDAL writes, not standard output: give it with "
                "-o FILE (GeoJSON to standard output: --format geojson)"
            )
        expected = said_driver or ("GeoJSON" if said_text in ("json", "geojson") else None)
        if (said_driver or said_text) and expected != driver:
            raise ParameterError(
                f"{driver} output does not match -o {output} (a {suffix} file is "
                f"{said_driver or said_text}); change the suffix, or leave out --format/--driver "
                "(the suffix then says the format)"
            )
        return "ogr", driver
    if fmt is None:
        if said_driver is not None:
            return "ogr", said_driver
        return said_text or "table", None
    allowed = {said_text} | ({"geojson"} if said_text == "json" else set())
    if said_driver is not None or (said_text is not None and fmt not in allowed):
        said = said_driver or said_text
        raise ParameterError(
            f"--format {fmt} does not match -o {output} (a {suffix} file is {said}); "
            "change the suffix or leave out --format (the suffix then says the format)"
        )
    return fmt, None


def flat_properties(document: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``document`` whose features hold no list or object property: each such value
    (``records``, the feature's path records) becomes its JSON text, as OGR fields and
    ``fio load`` need; :func:`terrainkit.gis.read_ogr` and the reader decode it back."""
    flat = dict(document)
    features = []
    for feature in document.get("features", []):
        properties = feature.get("properties") or {}
        if any(isinstance(v, list | dict) for v in properties.values()):
            feature = dict(feature)
            feature["properties"] = {
                k: json.dumps(v, allow_nan=False) if isinstance(v, list | dict) else v
                for k, v in properties.items()
            }
        features.append(feature)
    flat["features"] = features
    return flat


#: The layer of each feature kind (any other: ``obstacles``), and the layers not polygonal.
_LAYER_OF = {"lane": "lanes", "start": "start", "path": "path"}
_GEOMETRY_OF = {"start": "Point", "path": "LineString"}


def layer_files(path: str | os.PathLike[str], driver: str) -> dict[str, Path]:
    """The file each layer goes to: all in ``path`` for a multi-layer driver, else the
    ``obstacles`` in ``path`` and the others beside it (``x.shp``, ``x-start.shp``,
    ``x-lanes.shp``)."""
    target = Path(path)
    if driver in _MULTI_LAYER:
        return dict.fromkeys(LAYERS, target)
    return {
        name: target
        if name == "obstacles"
        else target.with_name(f"{target.stem}-{name}{target.suffix}")
        for name in LAYERS
    }


def write_gpkg(document: Mapping[str, Any], path: str | os.PathLike[str], crs: str) -> None:
    """Write a terrain (or classified terrain) document as a GeoPackage (version 1.2),
    atomically: :func:`write_ogr` with the ``GPKG`` driver."""
    write_ogr(document, path, crs, "GPKG")


def write_ogr(
    document: Mapping[str, Any],
    path: str | os.PathLike[str],
    crs: str,
    driver: str,
    options: Mapping[str, str] | None = None,
    extra_layers: Mapping[str, list[dict[str, Any]]] | None = None,
) -> list[Path]:
    """Write a terrain (or classified terrain) document with the OGR ``driver``: one layer per
    kind (``obstacles``, ``start``, ``lanes``) in ``crs``, list-valued properties as JSON text;
    the ``obstacles`` layer even when empty (the file reads back as a terrain).

    ``options`` are GDAL creation options (``VERSION=1.4``), given to the dataset and the layer
    (GDAL keeps those each knows); a GeoPackage is ``VERSION=1.2`` unless they say otherwise.
    ``extra_layers`` are attribute tables (no geometry) of a multi-layer file, by name: the
    GeoPackage's ``layer_styles``. Each file is replaced atomically (a Shapefile's set file by
    file). Returns the files written.

    Raises
    ------
    GisUnavailable
        pyogrio is not installed.
    OutputError
        GDAL has no such writing driver, or cannot write the file.
    """
    pyogrio = _pyogrio(f"writing {driver}")
    writers = pyogrio.list_drivers(write=True)
    if driver == "Parquet" and driver not in writers and _has_pyarrow():
        return _write_geoparquet(document, path, crs)
    if driver not in writers:
        near = sorted(writers, key=lambda name: name.lower() != driver.lower())[:1]
        hint = f"; did you mean {near[0]}?" if near and near[0].lower() == driver.lower() else ""
        vector = sorted(n for n in writers if n in DRIVER_OF_SUFFIX.values() or n in _MULTI_LAYER)
        raise OutputError(
            f"{path}: the GDAL here cannot write {driver!r}{hint} (it writes, among others: "
            f"{', '.join(vector)}; pyogrio.list_drivers(write=True) lists them all)"
        )
    groups: dict[str, list[dict[str, Any]]] = {name: [] for name in LAYERS}
    for feature in flat_properties(document).get("features", []):
        properties = feature.get("properties") or {}
        kind = properties.get("kind", "obstacle")
        groups[_LAYER_OF.get(kind, "obstacles")].append(feature)
    chosen = {k.upper(): str(v) for k, v in (options or {}).items()}
    given = _DEFAULT_OPTIONS.get(driver, {}) | chosen
    targets = layer_files(path, driver)
    with tempfile.TemporaryDirectory(prefix="terrainkit-ogr-") as folder:
        # GDAL writes files of its own; their bytes then go out through the one atomic writer
        temporary = {name: Path(folder) / target.name for name, target in targets.items()}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                _write_layers(pyogrio, temporary, groups, crs, driver, given)
                for name, rows in (extra_layers or {}).items():
                    if driver in _MULTI_LAYER:
                        _write_table(pyogrio, temporary["obstacles"], name, rows, driver)
        except Exception as exc:  # GDAL's errors are its own classes
            raise OutputError(f"{path}: GDAL cannot write {driver}: {_one_line(exc)}") from None
        written = []
        for file in sorted(Path(folder).iterdir()):
            if not file.is_file():
                raise OutputError(f"{path}: {driver} writes a folder; give a driver of files")
            written.append(write_atomic(Path(path).with_name(file.name), file.read_bytes()))
    return written


def _has_pyarrow() -> bool:
    try:
        import geopandas  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


def _write_geoparquet(
    document: Mapping[str, Any], path: str | os.PathLike[str], crs: str
) -> list[Path]:
    """GeoParquet through geopandas and pyarrow, where GDAL has no Parquet driver: one file per
    layer (``x.parquet``, ``x-start.parquet``, ``x-lanes.parquet``), each atomically."""
    flat = flat_properties(document)
    groups: dict[str, list[dict[str, Any]]] = {name: [] for name in LAYERS}
    for feature in flat.get("features", []):
        kind = (feature.get("properties") or {}).get("kind", "obstacle")
        groups[_LAYER_OF.get(kind, "obstacles")].append(feature)
    written = []
    with tempfile.TemporaryDirectory(prefix="terrainkit-parquet-") as folder:
        for name, target in layer_files(path, "Parquet").items():
            if not groups[name] and name != "obstacles":
                continue
            temporary = Path(folder) / target.name
            try:
                to_geodataframe({"features": groups[name]}, crs).to_parquet(temporary)
            except Exception as exc:  # pyarrow's and geopandas' errors are their own
                raise OutputError(f"{path}: cannot write GeoParquet: {_one_line(exc)}") from None
            written.append(write_atomic(target, temporary.read_bytes()))
    return written


def _write_layers(
    pyogrio: Any,
    temporary: dict[str, Path],
    groups: dict[str, list[dict[str, Any]]],
    crs: str,
    driver: str,
    options: dict[str, str],
) -> None:
    started: set[Path] = set()
    for name in LAYERS:
        if not groups[name] and name != "obstacles":
            continue
        # the obstacles layer is written even when empty: the file reads back as a terrain
        geometry, fields, columns = _layer(groups[name])
        file = temporary[name]
        pyogrio.raw.write(
            str(file),
            geometry,
            columns,
            fields,
            layer=name,
            driver=driver,
            geometry_type=_GEOMETRY_OF.get(name, "MultiPolygon"),
            promote_to_multi=name not in _GEOMETRY_OF,
            crs=crs,
            append=file in started,
            **({} if file in started else options),
        )
        started.add(file)


def _write_table(
    pyogrio: Any, file: Path, name: str, rows: list[dict[str, Any]], driver: str
) -> None:
    fields = list(rows[0]) if rows else []
    columns = [
        np.array([row[f] for row in rows], dtype=np.int32)
        if all(isinstance(row[f], int) for row in rows)
        else _field([row[f] for row in rows])
        for f in fields
    ]
    pyogrio.raw.write(
        str(file), None, columns, fields, layer=name, driver=driver, geometry_type=None, append=True
    )


def _layer(features: list[dict[str, Any]]) -> tuple[np.ndarray, list[str], list[np.ndarray]]:
    shapes = [
        shapely.geometry.shape(f["geometry"]) if f.get("geometry") else None for f in features
    ]
    geometry = shapely.to_wkb(np.array(shapes, dtype=object))  # None: a NULL geometry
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
