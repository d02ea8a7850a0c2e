"""``terrainkit obstacles``: a heightmap's obstacle polygons written as a map (for QGIS)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import click

from terrainkit.cli._common import (
    heightmap_context,
    heightmap_options,
    robot_option,
    start_option,
)
from terrainkit.errors import ParameterError

if TYPE_CHECKING:
    from terrainkit.terrain import Terrain

__all__ = ["obstacles"]


@click.command()
@click.argument("map_path", metavar="DEM")
@robot_option
@start_option
@heightmap_options
@click.option(
    "-f",
    "--driver",
    default=None,
    metavar="DRIVER",
    help="Any OGR vector driver GDAL writes (GPKG, FlatGeobuf, 'ESRI Shapefile', ...). "
    "Default: what -o's suffix says (.geojson, .json; .gpkg, .fgb, .shp, ...), else GeoJSON.",
)
@click.option(
    "--co",
    "creation_options",
    multiple=True,
    metavar="NAME=VALUE",
    help="A GDAL creation option of the OGR output (repeatable), e.g. --co VERSION=1.4.",
)
@click.option(
    "-o", "--output", metavar="FILE", default=None, help="Write here instead of stdout (- too)."
)
def obstacles(
    map_path: str,
    robot_path: str | None,
    start: tuple[float, float, float] | None,
    step_height: float | None,
    cell_size: float | None,
    ground_window: float | None,
    driver: str | None,
    creation_options: tuple[str, ...],
    output: str | None,
) -> None:
    """Write the obstacle polygons of the heightmap DEM, with its start, as a terrain map.

    DEM is a GeoTIFF or any GDAL raster (the gis extra), an ESRI ASCII grid (.asc) or a .npy
    with --cell-size. The map is GeoJSON (stdout, or -o map.geojson) or any OGR format (-o
    map.gpkg, -f DRIVER), in DEM's own CRS and units, ready for QGIS and every command.

    Exit status: 0 written, 2 bad input.
    """
    from terrainkit._ogr_write import output_format
    from terrainkit.cli._common import (
        bundled,
        check_not_input,
        dumps_json,
        emit,
        load_map,
        map_context,
    )
    from terrainkit.io import _is_raster

    fmt, driver = output_format(None, driver, output)
    if fmt not in ("ogr", "json", "geojson", "table"):
        raise ParameterError(
            f"-o {output}: obstacles writes a map: GeoJSON (.geojson, .json) or an OGR format "
            "(.gpkg, .fgb, .shp, ...)"
        )
    options = dict(_creation_option(text) for text in creation_options)
    if options and fmt != "ogr":
        raise ParameterError("--co: creation options are for GDAL output (-o map.gpkg, -f)")
    path = bundled(map_path, "terrains")
    if not _is_raster(path, _head(path)):
        raise ParameterError(
            f"{map_path}: not a heightmap (a GeoTIFF, .asc, .npy or another GDAL raster); a "
            "vector map is a map already"
        )
    heights = heightmap_context(step_height, cell_size, ground_window)
    context = map_context(robot_path, start, None, heights)
    terrain = load_map(path, context)
    document = _with_start(terrain)
    inputs = (map_path,) + ((robot_path,) if robot_path else ())
    if fmt == "ogr":
        from terrainkit._ogr_write import write_ogr

        assert output is not None and driver is not None
        check_not_input(output, inputs)
        write_ogr(document, output, terrain.frame.wkt, driver, options)
        return
    emit(dumps_json(document) + "\n", output, inputs=inputs)


def _head(path: Any) -> bytes:
    try:
        with open(path, "rb") as stream:
            return stream.read(16)
    except (OSError, TypeError, ValueError):
        return b""  # the reader says what is wrong with it


def _with_start(terrain: Terrain) -> dict[str, Any]:
    """The terrain's map (:meth:`~terrainkit.terrain.Terrain.to_geojson`) with a start
    feature: the given one, else the default start the terrain was read with."""
    document = terrain.to_geojson()
    features = document["features"]
    if not any((f.get("properties") or {}).get("kind") == "start" for f in features):
        frame, pose = terrain.frame, terrain.start
        scale = frame.mm_per_unit
        x0, y0 = frame.origin
        features.append(
            {
                "type": "Feature",
                "id": "start",
                "properties": {"kind": "start", "heading": pose.heading},
                "geometry": {
                    "type": "Point",
                    "coordinates": [pose.x / scale + x0, pose.y / scale + y0],
                },
            }
        )
    return document


def _creation_option(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise ParameterError(f"--co {text!r}: write NAME=VALUE, e.g. --co VERSION=1.4")
    return name.strip(), value.strip()
