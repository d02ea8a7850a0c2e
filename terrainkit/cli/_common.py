"""Helpers shared by every command, the core's and those of other packages: options, output and
the one-line error.

``planner`` and ``reports`` import this module for their commands (they build on the core); the
core never imports them.

Importing it imports click and nothing heavy (no numpy, shapely, orjson): a command module
declares its options with it, and completing an option (TAB) imports that module; what the
helpers work with is imported when they run (tests/core/test_startup_imports.py).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from terrainkit.errors import OutputError, ParameterError, TerrainFileError, TerrainkitError

if TYPE_CHECKING:
    from terrainkit.context import HeightmapOptions, MapContext
    from terrainkit.terrain import Terrain

__all__ = [
    "StartPose",
    "bundled",
    "check_not_input",
    "dumps_json",
    "echo",
    "emit",
    "error_line",
    "heightmap_options",
    "layer_option",
    "load_map",
    "map_context",
    "one_line",
    "option_flag",
    "output_members",
    "path_option",
    "read_start_layer",
    "robot_option",
    "start_layer_option",
    "start_option",
]

robot_option = click.option(
    "--robot",
    "robot_path",
    metavar="FILE",
    default=None,
    help="Robot geometry (TOML), or a bundled robot's name. Default: the bundled "
    "data/robots/default.toml.",
)


def echo(text: str, *, err: bool = False, nl: bool = True) -> None:
    """``click.echo`` that never fails on text UTF-8 cannot hold.

    A lone surrogate (from an undecodable file name, say) is written as its escape ``\\udcff``
    (:func:`terrainkit._io.encode_text`), as in files written with ``-o``, instead of raising
    ``UnicodeEncodeError`` halfway through the output.
    """
    from terrainkit._io import encode_text

    click.echo(encode_text(text + ("\n" if nl else "")), err=err, nl=False)


def dumps_json(data: Any, *, indent: int | None = None) -> str:
    """RFC 8259 JSON of ``data``: a NaN or infinite number is written as ``null``, never as the
    ``NaN``/``Infinity`` tokens other readers (and terrainkit's own) refuse. Made by a C encoder,
    the same text as ``json.dumps`` (:func:`terrainkit._io.json_bytes`)."""
    from terrainkit._io import json_bytes

    return json_bytes(data, indent=indent).decode("ascii")


def check_not_input(
    output: str | os.PathLike[str], inputs: tuple[str | os.PathLike[str] | None, ...]
) -> None:
    """Refuse ``output`` when it is one of ``inputs`` (the same file, by any name).

    Raises
    ------
    OutputError
        ``output`` names an existing file that is one of the inputs.
    """
    target = Path(output)
    try:
        if not target.exists():
            return
        for given in inputs:
            if given is not None and Path(given).exists() and target.samefile(given):
                raise OutputError(f"-o {output}: is an input file; refusing to overwrite it")
    except OSError:
        return  # an unreadable path is the writer's error to report


def emit(
    text: str | bytes | Iterable[bytes],
    output: str | None,
    *,
    inputs: tuple[str | os.PathLike[str] | None, ...] = (),
) -> None:
    """Print ``text``, or write it atomically to ``output`` (never over one of ``inputs``);
    bytes, or pieces of bytes, are written as they are (a large output, never joined, decoded
    and encoded again)."""
    if output is None or output == "-":
        if isinstance(text, str):
            echo(text, nl=not text.endswith("\n"))
            return
        for piece in (text,) if isinstance(text, bytes) else text:
            click.echo(piece, nl=False)
        return
    from terrainkit._io import write_atomic

    check_not_input(output, inputs)
    write_atomic(output, text)


def map_context(
    robot_path: str | None,
    start: tuple[float, float, float] | None = None,
    layer: str | None = None,
    heights: HeightmapOptions | None = None,
    path: str | None = None,
) -> MapContext:
    """The one :class:`~terrainkit.context.MapContext` of a command's ``--robot``, ``--start``,
    ``--layer``, ``--path`` and heightmap options (:func:`heightmap_context`), built once and
    passed whole to whatever reads a map."""
    from terrainkit.context import MapContext
    from terrainkit.robot import load_robot

    return MapContext(load_robot(bundled(robot_path, "robots")), start, layer, heights, path)


def load_map(path: str, context: MapContext | None = None) -> Terrain:
    """The terrain file a command was given, read by the one reader (:mod:`terrainkit.io`) in
    the command's ``context`` (:func:`map_context`: its ``--start`` and ``--layer``, docs/gis.md).

    Its warnings (say a UTF-8 byte-order mark) go to stderr, one line each, before the result;
    its first error is raised as :class:`~terrainkit.errors.TerrainFileError`.
    """
    from terrainkit.context import MapContext
    from terrainkit.io import describe

    context = MapContext() if context is None else context
    source = bundled(path, "terrains")
    reading = context.read(source)
    try:
        terrain = reading.checked_terrain()
    except TerrainFileError as exc:
        if exc.code != "file-missing" or any(c in str(path) for c in "/\\") or path == "-":
            raise
        raise TerrainFileError(  # a bare name: say that it is no bundled terrain either
            exc.source,
            f"{exc.reason}, nor a bundled terrain's name (paper-1, paper-2, paper-3, ...: "
            "terrainkit.data.listing())",
            code=exc.code,
        ) from None
    for problem in reading.problems:  # no error: these are warnings
        echo(f"terrainkit: warning: {describe(problem, terrain.source)}", err=True)
    if context.heights is not None and not _is_heightmap(source):
        echo(
            f"terrainkit: warning: {terrain.source}: a vector map, not a heightmap: "
            "--step-height, --cell-size and --ground-window were not used",
            err=True,
        )
    return terrain


def _is_heightmap(source: Any) -> bool:
    """Whether the file ``source`` is read as a heightmap (by suffix or first bytes)."""
    from terrainkit._raster import is_raster_source

    try:
        with open(source, "rb") as stream:
            head = stream.read(8)
    except (OSError, TypeError, ValueError):
        head = b""
    return is_raster_source(source, head)


def bundled(given: Any, kind: str) -> Any:
    """A command's FILE argument: the file when it exists, else the bundled ``kind``
    (``"terrains"``, ``"studies"``, ``"robots"``) of that name (``paper-3``), else as given
    (:func:`terrainkit.data.resolve`); ``None`` stays ``None``."""
    from terrainkit.data import resolve

    return None if given is None else resolve(given, kind)


def one_line(message: str) -> str:
    """``message`` with every run of white space (newlines included) turned into one space."""
    return " ".join(message.split())


def option_flag(command: click.Command | None, parameter: str) -> str | None:
    """The flag of ``command``'s option whose Python name is ``parameter`` (``"--distance"``).

    The longest spelling is the most readable (``--distance`` rather than ``-d``); an option with
    a single short spelling gives it (``-m``). ``None`` when the command has no such option.
    """
    if command is None:
        return None
    for param in command.params:
        if isinstance(param, click.Option) and param.name == parameter and param.opts:
            return max(param.opts, key=len)
    return None


def error_line(error: TerrainkitError, command: click.Command | None = None) -> str:
    """The one line the CLI prints for ``error`` raised while ``command`` ran.

    A :class:`~terrainkit.errors.ParameterError` names the library's parameter in its
    ``parameter`` attribute; when ``command`` has an option of that name the user typed a flag,
    so the line names the flag: ``The 'distance' parameter of classify must be None or a float
    ...`` becomes ``--distance must be a float ...`` (a flag is left out, not given None).

    Examples
    --------
    >>> message = "The 'm' parameter of plan must be an int in [1, inf); got 0."
    >>> error = ParameterError(message, parameter="m")
    >>> command = click.Command("plan", params=[click.Option(["-m", "m"], type=int)])
    >>> error_line(error, command)
    'terrainkit: error: -m must be an int in [1, inf); got 0.'
    """
    message = str(error)
    if isinstance(error, ParameterError) and error.parameter:
        parameter = error.parameter
        flag = option_flag(command, parameter)
        if flag is not None:
            library_name = re.compile(rf"\bThe {re.escape(repr(parameter))} parameter of \S+")
            message, found = library_name.subn(flag, message, count=1)
            if found:
                # a flag cannot be given None (leaving it out is how to ask for the default)
                message = message.replace(f"{flag} must be None or ", f"{flag} must be ", 1)
            elif flag not in message:
                message = f"{flag}: {message}"
    return f"terrainkit: error: {one_line(message)}"


# --start and --layer: where a map is and how to read it (docs/gis.md)


class StartPose(click.ParamType):
    """``X,Y[,HEADING]``: the start in the map's own units, heading in degrees (default 0)."""

    name = "X,Y,HEADING"

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple[float, float, float]:
        if isinstance(value, tuple):
            return value
        parts = [p.strip() for p in str(value).split(",")]
        try:
            numbers = [float(p) for p in parts]
        except ValueError:
            numbers = []
        if len(numbers) not in (2, 3) or not all(math.isfinite(n) for n in numbers):
            self.fail(
                f"{value!r}: write X,Y,HEADING, three finite numbers in the map's units and "
                "degrees, e.g. 500012.5,5500020,90",
                param,
                ctx,
            )
        x, y, *heading = numbers
        return (x, y, heading[0] if heading else 0.0)


start_option = click.option(
    "--start",
    type=StartPose(),
    default=None,
    metavar="X,Y,HEADING",
    help="The start pose in the map's own units (heading in degrees counter-clockwise from +x, "
    "default 0); replaces the map's start feature. Needed for a map in a CRS or in metres "
    "that has none.",
)


def summary_format_option(help: str) -> Any:
    """``--format table|json`` of a command whose output is a summary (study, generate, report):
    ``table`` the human lines, ``json`` a JSON summary on stdout; ``help`` says what each holds."""
    return click.option(
        "--format",
        "fmt",
        type=click.Choice(["table", "json"]),
        default="table",
        show_default=True,
        help=help,
    )


def jobs_option(what: str) -> Any:
    """``-j/--jobs N`` of a command that works on many ``what`` (files, terrains) at once."""
    return click.option(
        "-j",
        "--jobs",
        type=click.IntRange(min=0),
        default=0,
        show_default=True,
        help=f"Worker processes; 0 = one per CPU for 64 {what} or more.",
    )


path_option = click.option(
    "--path",
    "path_file",
    default=None,
    metavar="FILE",
    help="A file (GeoJSON, or an OGR source with the gis extra) holding one LineString, in the "
    "map's units: the walk follows it from its first vertex (docs/terrain-format.md, Paths). "
    'A map may hold its path itself, as a LineString feature of kind "path".',
)


def heightmap_options(function: Any) -> Any:
    """``--step-height H``, ``--cell-size MM`` and ``--ground-window MM``: how a heightmap MAP
    becomes obstacles (docs/heightmaps.md). The command takes ``step_height``, ``cell_size``
    and ``ground_window`` and passes :func:`heightmap_context` of them to :func:`map_context`."""
    for option in reversed(
        [
            click.option(
                "--step-height",
                type=float,
                default=None,
                metavar="H",
                help="A heightmap MAP (GeoTIFF, .asc, .npy, any GDAL raster): cells more than H "
                "mm above or below the local ground are obstacles. Needed for a heightmap.",
            ),
            click.option(
                "--cell-size",
                type=float,
                default=None,
                metavar="MM",
                help="The cell side of a .npy heightmap (mm; row 0 the north edge); a GeoTIFF "
                "or .asc has its own.",
            ),
            click.option(
                "--ground-window",
                type=float,
                default=None,
                metavar="MM",
                help="Width of the window the local ground of a heightmap is the median over "
                "(mm). Default: 4 × the robot's max_crossing.",
            ),
        ]
    ):
        function = option(function)
    return function


def heightmap_context(
    step_height: float | None, cell_size: float | None, ground_window: float | None
) -> HeightmapOptions | None:
    """The :class:`~terrainkit.context.HeightmapOptions` of the three heightmap options, or
    ``None`` when none is given.

    Raises
    ------
    ParameterError
        ``--cell-size`` or ``--ground-window`` without ``--step-height``, or a value out of
        its range (naming the flag).
    """
    if step_height is None:
        if cell_size is not None or ground_window is not None:
            given = "--cell-size" if cell_size is not None else "--ground-window"
            raise ParameterError(f"{given} is for a heightmap, which needs --step-height H (mm)")
        return None
    from terrainkit.context import HeightmapOptions

    return HeightmapOptions(step_height, cell_size, ground_window)


layer_option = click.option(
    "--layer",
    default=None,
    metavar="NAME",
    help="The layer of a GeoPackage (or another OGR source) with several (the gis extra).",
)

start_layer_option = click.option(
    "--start-layer",
    default=None,
    metavar="NAME",
    help="The layer of MAP (a GeoPackage, say, with 'rocks' and 'start' layers) whose one "
    "point (a Point, or a MultiPoint of one point) is the start; its heading field, if any, in "
    "degrees (the gis extra).",
)


def read_start_layer(
    map_path: str, start_layer: str | None, start: tuple[float, float, float] | None
) -> tuple[float, float, float] | None:
    """The start pose of ``--start-layer`` (``start`` when not given): the one point of that
    layer of ``map_path``, in the map's units, and its ``heading`` field (any case; default 0).

    Raises
    ------
    ParameterError
        ``--start`` is given too, or the layer holds no single point.
    """
    if start_layer is None:
        return start
    if start is not None:
        raise ParameterError("--start and --start-layer both give the start; give one")
    from terrainkit.gis import OgrReadError, read_ogr

    try:
        document = read_ogr(map_path, start_layer).document
    except OgrReadError as exc:
        raise ParameterError(f"--start-layer {start_layer}: {map_path}: {exc}") from None
    where = f"--start-layer {start_layer}: {map_path}"
    features = document["features"]
    if len(features) != 1:
        raise ParameterError(f"{where}: has {len(features)} features; the start is one point")
    geometry = features[0].get("geometry") or {}
    coordinates = geometry.get("coordinates")
    if geometry.get("type") == "MultiPoint" and isinstance(coordinates, list):
        if len(coordinates) != 1:
            raise ParameterError(f"{where}: a MultiPoint of {len(coordinates)} points; need one")
        coordinates = coordinates[0]
    elif geometry.get("type") != "Point":
        raise ParameterError(f"{where}: a {geometry.get('type')} is no start; need a Point")
    properties = {str(k).lower(): v for k, v in (features[0].get("properties") or {}).items()}
    heading = properties.get("heading")
    try:
        x, y = float(coordinates[0]), float(coordinates[1])
        angle = 0.0 if heading is None else float(heading)
    except (TypeError, ValueError, IndexError):
        raise ParameterError(f"{where}: its point or heading is not a number") from None
    if not all(math.isfinite(v) for v in (x, y, angle)):
        raise ParameterError(f"{where}: its point or heading is not finite")
    return (x, y, angle)


def output_members(terrain: Terrain) -> dict[str, Any]:
    """What a JSON output says of its frame, beside its results (classify, plan):
    ``terrainkit_version``, ``units`` (of every length in the document: ``"mm"``, along the
    walk), ``crs`` (the map's, ``None`` for a local frame), ``map_units`` and ``start`` (the
    start pose in the map's own coordinates and units; heading in degrees)."""
    from terrainkit import __version__

    frame = terrain.frame
    pose = terrain.start
    x0, y0 = frame.origin
    scale = frame.mm_per_unit
    return {
        "terrainkit_version": __version__,
        "units": "mm",
        "crs": frame.crs,
        "map_units": frame.units,
        "start": {"x": pose.x / scale + x0, "y": pose.y / scale + y0, "heading": pose.heading},
    }
