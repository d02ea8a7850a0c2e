"""``terrainkit classify``: the paper's obstacle description of one terrain file.

The command is declared with click and light modules only; the work (numpy, shapely)
is imported when it runs, so completing an option (TAB) answers at once.
"""

from __future__ import annotations

import csv
import io
from itertools import chain
from pathlib import Path
from typing import TYPE_CHECKING

import click

from terrainkit._names import DRIVER_OF_FORMAT
from terrainkit.cli._common import (
    check_not_input,
    dumps_json,
    emit,
    heightmap_context,
    heightmap_options,
    layer_option,
    load_map,
    map_context,
    output_members,
    path_option,
    read_start_layer,
    robot_option,
    start_layer_option,
    start_option,
)
from terrainkit.errors import ParameterError
from terrainkit.problems import listed

if TYPE_CHECKING:
    from terrainkit.classify import Classification

__all__ = ["classify"]


_FORMATS = ["table", "json", "csv", "geojson", *DRIVER_OF_FORMAT]


@click.command()
@click.argument("map_path", metavar="MAP")
@robot_option
@start_option
@layer_option
@path_option
@heightmap_options
@start_layer_option
@click.option(
    "--distance",
    type=float,
    default=None,
    metavar="D",
    help="Walked distance D [mm] whose path section is described. Default: the start "
    "feature's distance, else up to the farthest obstacle ahead.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(_FORMATS),
    default=None,
    help="Default: what -o's suffix says (.json, .geojson, .csv, .txt; .gpkg, .fgb, .shp, "
    ".parquet and other OGR formats), else table. gpkg, fgb, shp, parquet: written through "
    "GDAL in the map's CRS (needs -o FILE and the gis extra).",
)
@click.option(
    "-f",
    "--driver",
    default=None,
    metavar="DRIVER",
    help="Any OGR vector driver GDAL writes (FlatGeobuf, 'ESRI Shapefile', GPKG, Parquet, "
    "GML, ...), as fio's -f; one file per layer where the format holds one.",
)
@click.option(
    "--co",
    "creation_options",
    multiple=True,
    metavar="NAME=VALUE",
    help="A GDAL creation option of the OGR output (repeatable), e.g. --co VERSION=1.4; a "
    "GeoPackage is VERSION=1.2 unless given.",
)
@click.option(
    "--style/--no-style",
    default=True,
    show_default=True,
    help="A QGIS style with GIS output: the GeoPackage's layer_styles table, else a .qml "
    "beside each layer's file.",
)
@click.option(
    "-o", "--output", metavar="FILE", default=None, help="Write here instead of stdout (- too)."
)
def classify(
    map_path: str,
    robot_path: str | None,
    start: tuple[float, float, float] | None,
    layer: str | None,
    start_layer: str | None,
    path_file: str | None,
    step_height: float | None,
    cell_size: float | None,
    ground_window: float | None,
    distance: float | None,
    fmt: str | None,
    driver: str | None,
    creation_options: tuple[str, ...],
    style: bool,
    output: str | None,
) -> None:
    """Classify the obstacles on the walking path of MAP: a GeoJSON terrain file, a bundled
    terrain's name (paper-3), `-` for standard input, or with the gis extra any OGR vector
    source (GeoPackage, Shapefile, ...). MAP may also be a heightmap, with --step-height: a
    GeoTIFF or any GDAL raster, an ESRI ASCII grid (.asc), a .npy with --cell-size.

    Exit status: 0 passable, 1 a path finding (impassable obstacles, opposite-workspace
    violations, a start foot on an obstacle; docs/verdicts.md), 2 bad input.
    """
    from terrainkit._classified_geojson import geojson_chunks
    from terrainkit._io import write_atomic
    from terrainkit._ogr_write import output_format
    from terrainkit._qgis_style import qml
    from terrainkit.classify import classify as classify_terrain

    fmt, driver = output_format(fmt, driver, output)
    options = dict(_creation_option(text) for text in creation_options)
    if options and fmt != "ogr":
        raise ParameterError(f"--co: creation options are for GDAL output, not --format {fmt}")
    start = read_start_layer(map_path, start_layer, start)
    heights = heightmap_context(step_height, cell_size, ground_window)
    context = map_context(robot_path, start, layer, heights, path_file)
    terrain = load_map(map_path, context)
    result = classify_terrain(terrain, context.robot, distance)
    inputs = (map_path,) + ((robot_path,) if robot_path else ())
    if fmt == "ogr":
        assert output is not None and driver is not None
        check_not_input(output, inputs)
        _write_gis(result, output, driver, options, style)
        raise SystemExit(_status(result))
    if fmt == "json":
        text = dumps_json(result.to_dict() | output_members(terrain), indent=2) + "\n"
    elif fmt == "geojson":  # flat_properties(result.to_geojson()), in pieces, no dict per number
        text = chain(geojson_chunks(result), [b"\n"])
    elif fmt == "csv":
        text = _csv(result)
    else:
        text = _table(result)
    emit(text, output, inputs=inputs)
    if fmt == "geojson" and style and output not in (None, "-"):
        check_not_input(Path(output).with_suffix(".qml"), inputs)
        write_atomic(Path(output).with_suffix(".qml"), qml("obstacles"))
    raise SystemExit(_status(result))


def _creation_option(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise ParameterError(f"--co {text!r}: write NAME=VALUE, e.g. --co VERSION=1.4")
    return name.strip(), value.strip()


def _write_gis(
    result: Classification, output: str, driver: str, options: dict[str, str], style: bool
) -> None:
    """The classified terrain through GDAL, with its QGIS style (layer_styles or .qml)."""
    from terrainkit._io import write_atomic
    from terrainkit._ogr_write import layer_files, write_ogr
    from terrainkit._qgis_style import layer_styles, qml

    document = result.to_geojson()
    present = {"obstacles"} | {
        "lanes" if kind == "lane" else kind
        for kind in ((f.get("properties") or {}).get("kind") for f in document["features"])
        if kind in ("lane", "start")
    }
    layers = [name for name in ("obstacles", "start", "lanes") if name in present]
    in_file = style and driver == "GPKG"
    extra = {"layer_styles": layer_styles(layers)} if in_file else None
    write_ogr(document, output, result.terrain.frame.wkt, driver, options, extra)
    if style and not in_file:
        files = layer_files(output, driver)
        for name in layers:
            write_atomic(files[name].with_suffix(".qml"), qml(name))


def _status(result: Classification) -> int:
    """The exit status from the one verdict (:attr:`Classification.findings`): 1 when a
    finding is an error, else 0. A path that misses the map is also said on stderr: the
    outputs describe an empty path, which is no answer."""
    from terrainkit.io import describe

    for problem in result.findings:
        if problem.code == "path-misses-map":
            click.echo(f"terrainkit: error: {describe(problem, result.terrain.source)}", err=True)
    return 0 if result.passable else 1


def _csv(result: Classification) -> str:
    """The records, then one row per obstacle off the path (``placement`` says which), with
    its stretch along the walk: every obstacle of the map is in the file.

    Built from the plain columns of the records (no pandas), cell for cell what
    ``records.to_csv(index=False, lineterminator="\\n")`` wrote of the same table (floats as
    NumPy's shortest text, or as numbers when every text cell is quoted; missing as empty)."""
    import numpy as np

    from terrainkit._csv_cells import neutralise

    table = result._table  # the columns of records, without building the DataFrame
    ids = [";".join(str(i) for i in row) for row in table.ids]
    sides: list[str | None] = list(table.sides)
    classes: list[str | None] = table.classes.tolist()
    floats = [table.length, table.u_start, table.u_end, table.enters_at]
    placements = ["on_path"] * len(ids)
    terrain = result.terrain
    off = [k for k, p in enumerate(result.placements) if p != "on_path"]
    if off:
        bounds = result.survey.bounds[off]  # = shapely.bounds(to_local(...)) of each
        where = [result.placements[k] for k in off]
        starts = bounds[:, 0].tolist()
        # by placement, then u_start (missing last), stably: pandas' sort_values of the frame
        order = sorted(range(len(off)), key=lambda j: (where[j], starts[j] != starts[j], starts[j]))
        ids += [str(terrain.ids[off[j]]) for j in order]
        sides += [None] * len(off)
        classes += [None] * len(off)
        nan = np.full(len(off), np.nan)
        pick = np.asarray(order, dtype=np.intp)
        rest = [nan, bounds[pick, 0], bounds[pick, 2], nan]
        floats = [np.concatenate([a, b]) for a, b in zip(floats, rest, strict=True)]
        placements += [where[j] for j in order]
    # a spreadsheet must not run an id such as =HYPERLINK(...) (docs/security.md)
    ids = [neutralise(i) for i in ids]
    words = {w: neutralise(w) for w in (*sides, *classes, *placements) if w is not None}
    sides, classes, placements = (
        [None if w is None else words[w] for w in column] for column in (sides, classes, placements)
    )
    # the csv writer quotes only the line terminator's characters: a carriage return inside
    # an id would break the row, so such a file quotes every text cell
    carriage = any("\r" in i for i in ids)
    quoting = csv.QUOTE_NONNUMERIC if carriage else csv.QUOTE_MINIMAL
    length, u_start, u_end, enters_at = (_float_cells(a, quoted=carriage) for a in floats)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n", quoting=quoting)
    writer.writerow(
        ["ids", "side", "length", "class", "u_start", "u_end", "enters_at", "placement"]
    )
    columns = (ids, sides, length, classes, u_start, u_end, enters_at, placements)
    writer.writerows(zip(*[[("" if v is None else v) for v in c] for c in columns], strict=True))
    return buffer.getvalue()


def _float_cells(values: object, *, quoted: bool) -> list[object]:
    """A float column's cells as pandas' CSV writer makes them: NumPy's text of each float
    (Python floats, written as numbers, when every text cell is quoted); empty where missing."""
    import numpy as np

    array = np.asarray(values, dtype=float)
    cells = array.astype(str).tolist() if not quoted else array.tolist()
    return ["" if m else c for c, m in zip(cells, np.isnan(array).tolist(), strict=True)]


def _table(result: Classification) -> str:
    counts = result.counts
    lines = [
        f"{result.terrain.source}: robot {result.robot.name!r}, "
        f"path section for a walked distance of {result.distance:g} mm",
        "",
        f"{'':8}{'small':>7}{'large':>7}{'impassable':>12}",
    ]
    for side in ("left", "right"):
        lines.append(
            f"{side:8}{counts[f'small_{side}']:>7}{counts[f'large_{side}']:>7}"
            f"{counts[f'impassable_{side}']:>12}"
        )
    where = result.obstacle_counts
    lines.append("")
    lines.append(
        f"obstacles: {where['total']} in the map, {where['on_path']} on the path, "
        f"{where['off_path']} off the path, {where['outside_section']} outside the section"
    )
    lines.append("           (off the path: outside both lanes, within the section)")
    frame = result.terrain.frame
    if frame.declared and frame.needs_start:
        x, y = frame.origin
        lines.append(
            f"map frame: {frame.crs or 'local'}, {frame.units}; measured in mm from the start at "
            f"({x:.10g}, {y:.10g})"
        )
    path = result.terrain.path
    if path is not None:
        lines.append(
            f"walking path: {path.length:.2f} mm long; u_start and u_end are the arc length s "
            "along it (docs/paths.md)"
        )
    lines.append("")
    rows = result._table.rows()  # the records' rows, without building the DataFrame
    if rows:
        lines.append(
            f"{'side':6}{'class':>11}{'length':>9}{'u_start':>9}{'u_end':>9}{'enters_at':>11}  ids"
        )
        for row in rows:
            lines.append(
                f"{row['side']:6}{row['class']:>11}{row['length']:>9.2f}{row['u_start']:>9.2f}"
                f"{row['u_end']:>9.2f}{row['enters_at']:>11.2f}  "
                + ", ".join(str(i) for i in row["ids"])
            )
    else:
        lines.append("no obstacles on the path")
    lines.append("")
    for v in result.violations:
        lines.append(
            f"violation: pair {v.pair} has large obstacles in both workspaces at trunk "
            f"u = {v.at:g} mm (left {listed(map(str, v.left))}; "
            f"right {listed(map(str, v.right))})"
        )
    conflicts = result.survey.start_conflicts
    for leg, ids in conflicts:
        lines.append(f"error: at the start, foot {leg} stands on {listed(map(str, ids))}")
    lines.append(_verdict(result, bool(conflicts)))
    return "\n".join(lines) + "\n"


def _verdict(result: Classification, start_blocked: bool) -> str:
    """The table's last line: what the classification says of the path, and only that.

    The classification checks the paper's conditions; whether the walker gets across is the
    walking model's statement (``terrainkit plan``, ``terrainkit validate --walk``): a "large"
    obstacle the model cannot cross, or a small one beside a large one, can still stop it
    (docs/method.md, "What the classes do not tell").
    """
    counts = result.counts
    if result.passable is None:
        return (
            "nothing judged: the path section misses every obstacle of the map (wrong start, "
            "units or CRS?)"
        )
    findings = []
    if start_blocked:
        findings.append("the start pose is not free (see above)")
    if counts["impassable_left"] or counts["impassable_right"]:
        findings.append("impassable obstacles: no single action carries a leg across them")
    if result.violations:
        findings.append(
            "the counts do not describe the path: large obstacles sit in the workspaces of two "
            "opposite legs at once (see the violations above); whether the walker can pass is "
            "for `terrainkit plan` to say"
        )
    if not findings:
        return (
            "the paper's conditions hold: no impassable obstacle, no opposite-workspace "
            "violation\n(whether the walker gets through is for `terrainkit plan` or "
            "`terrainkit validate --walk` to say)"
        )
    return "\n".join(findings)
