"""THE terrain reader: any source to a :class:`~terrainkit.terrain.Terrain` or its problems.

Every command reads terrain files here and nowhere else, so that one file gets one verdict:
``classify``, ``validate``, ``plan``, ``study``, ``generate``'s verification and ``report``.
A source is a path (``str`` or ``os.PathLike``), ``"-"`` for standard input, ``bytes``, or an
already-parsed GeoJSON-like mapping. The bytes and JSON layer is decided once, for every caller
(:mod:`terrainkit._json` does the decoding):

- At most the ``input-bytes`` limit is read from a path or standard input (``file-too-large``
  beyond it: ``/dev/zero`` is refused, not read for ever); values nested deeper than the
  ``nesting`` limit are ``json-too-deep`` (:mod:`terrainkit.limits`).
- UTF-8 only; a UTF-8 byte-order mark is read, with the warning ``encoding-bom``. Other
  encodings are an error (``file-encoding``), but the text is decoded as what it looks like
  (UTF-16, Latin-1) so that the rest is still checked and reported.
- ``NaN``/``Infinity`` tokens are not JSON (``json-nonstandard``, an error naming the feature);
  numbers beyond a double's range, ``1e999`` or integers of any length (past Python's
  4300-digit limit too), are read as infinite, which the format's checks then report where
  they matter (``coordinates-nonfinite``, ``heading-invalid``, ...).
- Repeated keys keep the last value (``json-duplicate-key``, a warning); strings holding a lone
  surrogate such as ``"\\ud800"`` are not Unicode text (``json-lone-surrogate``, an error);
  nesting too deep for the parser is ``json-invalid``.

Then the terrain format's rules (:func:`terrainkit._reader.read_document`) apply. Codes,
severities and summaries are those of :data:`terrainkit.problems.CATALOGUE`.

This module dispatches a source to the layer that reads it (OGR sources are
:mod:`terrainkit.gis`'s) and collects what each layer found. It has two entry points, one per
need: :func:`read_terrain` tells everything and never raises for a source's content (for tools
that report on files), :func:`load_terrain` gives the terrain or raises its first error (for
programs that need a terrain). A command reads through :class:`terrainkit.context.MapContext`,
which carries the start and layer with the robot.

Examples
--------
>>> from terrainkit._data import data_path
>>> reading = read_terrain(data_path("terrains", "paper-2.geojson"))
>>> len(reading.terrain), reading.problems
(17, ())
>>> reading = read_terrain(b'{"type": "Feature"}', name="inline")
>>> reading.terrain, [p.code for p in reading.problems]
(None, ['not-feature-collection'])
>>> load_terrain(b'{"type": "Feature"}', name="inline")
Traceback (most recent call last):
...
terrainkit.errors.TerrainFileError: inline: ...
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from terrainkit import gis
from terrainkit._io import InputTooLarge, read_bounded
from terrainkit._json import (
    NOT_JSON,
    decode_text,
    nesting_problems,
    parse_json,
    within_nesting,
)
from terrainkit._own_frame import own_frame
from terrainkit._plain import read_plain_bytes
from terrainkit._reader import read_document
from terrainkit._util import gc_paused
from terrainkit.errors import ParameterError
from terrainkit.problems import Problem, first_error
from terrainkit.terrain import Terrain

if TYPE_CHECKING:
    from terrainkit._heightmap import HeightmapOptions

__all__ = [
    "Reading",
    "check_start_pose",
    "describe",
    "internal_error",
    "load_terrain",
    "read_terrain",
]

#: What a source may be (or any object with ``__geo_interface__``).
Source = str | os.PathLike[str] | bytes | bytearray | memoryview | Mapping[str, Any] | Any
#: A start pose given apart from the map: ``(x, y, heading)`` in the map's units.
StartPose = tuple[float, float, float]


@dataclass(frozen=True)
class Reading:
    """Everything the reader learnt of a source.

    ``parsed`` says whether the source was JSON at all; ``data`` is then the parsed JSON.
    ``raw`` are the bytes read (``None`` for a mapping or a file that could not be read),
    ``terrain`` the terrain (``None`` when any problem is an error) and ``problems`` every
    problem, those of the bytes and the JSON first, then feature by feature.
    """

    source: str
    raw: bytes | None
    parsed: bool
    data: Any
    terrain: Terrain | None
    problems: tuple[Problem, ...]

    def checked_terrain(self) -> Terrain:
        """The terrain; raises the first error instead when there is one.

        Raises
        ------
        TerrainFileError
            The first error of the source, naming it, the feature and what is wrong.
        """
        error = first_error(self.problems)
        if error is not None:
            raise error.to_error(self.source)
        assert self.terrain is not None  # no error: the reader built the terrain
        return self.terrain


def read_terrain(
    source: Source,
    *,
    name: str | None = None,
    start: StartPose | None = None,
    layer: str | None = None,
    heights: HeightmapOptions | None = None,
) -> Reading:
    """Read a terrain from any source and tell everything learnt on the way; never raises for
    its content. For tools that report on files (``validate``, ``--fix``): the terrain, or
    ``None`` when a problem is an error, every problem, and the bytes and JSON that were read.

    Parameters
    ----------
    source
        A path (GeoJSON, or with the ``gis`` extra any OGR vector format), ``"-"`` (standard
        input), ``bytes``, a GeoJSON-like mapping (lists or tuples) or any object with
        ``__geo_interface__`` (a GeoDataFrame, GeoSeries, shapely geometry).
    name
        The name messages and :attr:`Terrain.source <terrainkit.terrain.Terrain.source>` use;
        default: the path, ``<stdin>``, ``<bytes>`` or ``<terrain>``.
    start
        ``(x, y, heading)`` in the map's units: the start pose, replacing the map's start
        feature (``--start``). A map in a CRS or in metres needs one of the two.
    layer
        The layer of an OGR source with several (``--layer``; docs/gis.md).
    heights
        How a heightmap (a path to a GeoTIFF, ESRI ASCII grid ``.asc``, ``.npy``, any GDAL
        raster; docs/heightmaps.md) becomes obstacles: a
        :class:`~terrainkit.context.HeightmapOptions`. A raster without it is refused.

    A command passes ``start``, ``layer`` and ``heights`` with the robot as one value,
    :class:`terrainkit.context.MapContext`, whose ``read`` calls this.
    """
    return _read_source(source, name=name, start=start, layer=layer, heights=heights)


def load_terrain(
    source: Source,
    *,
    name: str | None = None,
    start: StartPose | None = None,
    layer: str | None = None,
    heights: HeightmapOptions | None = None,
) -> Terrain:
    """Read a terrain from any source; raise its first error. For programs that need a
    terrain: ``source``, ``name``, ``start``, ``layer`` and ``heights`` are as for
    :func:`read_terrain`.

    Raises
    ------
    TerrainFileError
        The first error of the source, naming it, the feature and what is wrong.

    Examples
    --------
    >>> from terrainkit._data import data_path
    >>> terrain = load_terrain(data_path("terrains", "paper-3.geojson"))
    >>> terrain.start.distance
    140.0
    """
    reading = read_terrain(source, name=name, start=start, layer=layer, heights=heights)
    return reading.checked_terrain()


def describe(problem: Problem, source: str) -> str:
    """One line naming the source, the feature and the problem:
    ``map.geojson: feature 4 ("rock-2"): ring is not closed ...``."""
    return " ".join(str(problem.to_error(source)).split())


def _read_source(
    source: Source,
    *,
    name: str | None = None,
    start: StartPose | None = None,
    layer: str | None = None,
    heights: HeightmapOptions | None = None,
) -> Reading:
    """Read ``source`` and keep what was read on the way (see :class:`Reading`)."""
    start = check_start_pose(start, "read_terrain")
    _check_heights(heights)
    for key, value in (("name", name), ("layer", layer)):
        if value is not None and not isinstance(value, str):
            raise ParameterError(
                f"The {key!r} parameter of read_terrain must be None or a str; got "
                f"{type(value).__name__} instead.",
                parameter=key,
            )
    where = {"start": start, "crs": None}
    if isinstance(source, Mapping):
        label = "<terrain>" if name is None else name
        try:
            gis.check_feature_count(source)
            # a dict is read as it is (the reader bounds its nesting, cycles included)
            data = source if isinstance(source, dict) else gis.plain(source)
        except gis.ObjectRefused as exc:
            return _unreadable(label, None, Problem.of(exc.code, str(exc)))
        return _read_data(label, None, data, [], booleans=True, **where)
    if _has_geo_interface(source):
        label = f"<{type(source).__name__}>" if name is None else name
        try:
            found = gis.from_geo_interface(source)
            crs = own_frame(found.document, found.crs, label)  # a misread mm file: warned
        except gis.ObjectRefused as exc:
            return _unreadable(label, None, Problem.of(exc.code, str(exc)))
        return _with_geometry_problems(label, replace(found, crs=crs), start)
    if isinstance(source, bytes | bytearray | memoryview):
        return _read_bytes("<bytes>" if name is None else name, bytes(source), **where)
    if isinstance(source, str | os.PathLike):
        label = str(source) if name is None else name
        if isinstance(source, str) and source == "-":
            label = "<stdin>" if name is None else name
        elif _is_raster(source):
            return read_raster(label, source, start, heights)
        elif layer is not None or gis.is_ogr_source(source) or os.path.isdir(source):
            return _read_ogr(label, source, layer, start)
        try:
            raw = read_bounded(source)
        except InputTooLarge as exc:
            return _unreadable(label, None, Problem.of("file-too-large", str(exc)))
        except FileNotFoundError:
            return _unreadable(label, None, Problem.of("file-missing", "no such file"))
        except IsADirectoryError:
            message = "is a directory, not a terrain file"
            return _unreadable(label, None, Problem.of("file-unreadable", message))
        except OSError as exc:
            message = f"cannot read: {exc.strerror or exc}"
            return _unreadable(label, None, Problem.of("file-unreadable", message))
        except ValueError:  # a NUL in the path: no file can have that name
            message = "the path holds a NUL character"
            return _unreadable(label, None, Problem.of("file-unreadable", message))
        if source != "-" and _is_raster(source, raw[:16]):
            return read_raster(label, source, start, heights)
        if gis.is_ogr_source(source, raw[:16]):
            if label == "<stdin>" or source == "-":
                message = "an OGR format (GeoPackage, FlatGeobuf) on standard input; give a file"
                return _unreadable(label, raw, Problem.of("file-unreadable", message))
            return _read_ogr(label, source, layer, start)
        return _read_bytes(label, raw, **where)
    raise ParameterError(
        "The 'source' parameter of read_terrain must be a path, '-', bytes, a mapping or an "
        f"object with __geo_interface__; got {type(source).__name__} instead.",
        parameter="source",
    )


def _check_heights(heights: Any) -> None:
    from terrainkit._heightmap import HeightmapOptions

    if heights is not None and not isinstance(heights, HeightmapOptions):
        raise ParameterError(
            "The 'heights' parameter of read_terrain must be None or a HeightmapOptions; got "
            f"{type(heights).__name__} instead.",
            parameter="heights",
        )


def _is_raster(source: str | os.PathLike[str], head: bytes = b"") -> bool:
    from terrainkit._raster import is_raster_source

    return is_raster_source(source, head)


def read_raster(
    label: str,
    source: Any,
    start: StartPose | None,
    heights: HeightmapOptions | None,
    grid: Any = None,
) -> Reading:
    """A heightmap (a path, or an already read :class:`terrainkit._raster.Grid`) read as a
    terrain with ``heights`` (:mod:`terrainkit._raster`)."""
    from terrainkit import _raster
    from terrainkit._heightmap import GROUND_WINDOW_FACTOR
    from terrainkit.robot import default_robot

    if heights is None:
        return _unreadable(label, None, Problem.of("file-unreadable", _raster.NEEDS_STEP))
    window = heights.ground_window
    if window is None:
        window = GROUND_WINDOW_FACTOR * default_robot().max_crossing
    try:
        if grid is None:
            grid = _raster.read_grid(source, heights.cell_size)
        document, problems = _raster.heightmap_document(grid, heights, window)
    except _raster.RasterRefused as exc:
        return _unreadable(label, None, Problem.of(exc.code, str(exc)))
    except MemoryError:
        message = "not enough memory for this heightmap (see the raster-cells limit)"
        return _unreadable(label, None, Problem.of("file-too-large", message))
    if problems:
        return _unreadable(label, None, *(Problem.of(code, text) for code, text in problems))
    return _read_data(
        label, None, document, [], booleans=False, start=start, crs=grid.crs, nested=False
    )


def _has_geo_interface(source: Any) -> bool:
    if isinstance(source, str | bytes | bytearray | memoryview | os.PathLike):
        return False
    # looked up on the class (and the instance's own attributes), not evaluated: a
    # GeoDataFrame's __geo_interface__ builds every feature, and from_geo_interface asks once
    if hasattr(type(source), "__geo_interface__"):
        return True
    try:
        return "__geo_interface__" in vars(source)
    except TypeError:  # no __dict__
        return False


def check_start_pose(start: Any, owner: str) -> StartPose | None:
    """``start`` as ``(x, y, heading)`` floats, or ``None``.

    Raises
    ------
    ParameterError
        ``start`` is not ``None`` nor three finite real numbers (``(0, 0)``, a string,
        ``10**400``, NaN).
    """
    if start is None:
        return None
    pose: tuple[float, ...] = ()
    if isinstance(start, list | tuple | np.ndarray) and len(start) == 3:
        try:
            pose = tuple(_finite(value) for value in start)
        except (TypeError, ValueError, OverflowError):
            pose = ()
    if len(pose) != 3:
        try:
            shown = repr(start)
        except ValueError:  # an integer past Python's 4300-digit limit for text
            shown = f"an {type(start).__name__} too long to show"
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise ParameterError(
            f"The 'start' parameter of {owner} must be None or (x, y, heading), three finite "
            f"numbers; got {shown} instead.",
            parameter="start",
        )
    return pose  # type: ignore[return-value]


def _finite(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise TypeError("not a number")
    number = float(value)  # OverflowError past a float's range
    if not math.isfinite(number):
        raise ValueError("not finite")
    return number


def _read_ogr(
    label: str, path: str | os.PathLike[str], layer: str | None, start: StartPose | None
) -> Reading:
    """An OGR source (GeoPackage, Shapefile, ...) through :func:`terrainkit.gis.read_ogr`."""
    try:
        source = gis.read_ogr(path, layer)
    except gis.GisUnavailable as exc:
        return _unreadable(label, None, Problem.of("file-unreadable", str(exc)))
    except gis.OgrReadError as exc:
        return _unreadable(label, None, Problem.of(exc.code, str(exc)))
    return _with_geometry_problems(label, source, start)


def _with_geometry_problems(label: str, source: gis.OgrReading, start: StartPose | None) -> Reading:
    """The reading of an OGR layer's (or GeoDataFrame's) document, with the problems of the
    geometries GeoJSON could not hold (:func:`terrainkit.gis.read_ogr`)."""
    reading = _read_data(
        label,
        None,
        source.document,
        [],
        booleans=True,
        start=start,
        crs=source.crs,
        nested=source.nested,
    )
    if not source.problems:
        return reading
    # a geometry refused here reached the reader as none: its "no geometry" warning goes
    refused = {problem.feature for problem in source.problems}
    found = [
        p for p in reading.problems if not (p.code == "geometry-missing" and p.feature in refused)
    ]
    problems = tuple(sorted([*source.problems, *found], key=_feature_order))
    terrain = reading.terrain if first_error(problems) is None else None
    return Reading(label, None, True, reading.data, terrain, problems)


def _feature_order(problem: Problem) -> tuple[bool, int]:
    return (problem.feature is not None, problem.feature or 0)


def _unreadable(source: str, raw: bytes | None, *problems: Problem) -> Reading:
    return Reading(source, raw, False, None, None, tuple(problems))


def _read_bytes(
    source: str, raw: bytes, *, start: StartPose | None = None, crs: str | None = None
) -> Reading:
    if not raw.strip():
        return _unreadable(source, raw, Problem.of("file-empty", "file is empty"))
    with gc_paused():  # the fast path: no problem at all, and the parsed JSON made on demand
        terrain = read_plain_bytes(raw, source, start=start, crs=crs)
    if terrain is not None:
        return _PlainReading(source, raw, terrain)
    problems, text = decode_text(raw)
    with gc_paused():  # one pause for parsing and reading: see gc_paused
        data, json_problems = parse_json(text)
        problems += json_problems
        if data is NOT_JSON:
            return _unreadable(source, raw, *problems)
        booleans = "true" in text or "false" in text
        return _read_data(source, raw, data, problems, booleans=booleans, start=start, crs=crs)


class _PlainReading(Reading):
    """A :class:`Reading` of bytes the fast path read (:mod:`terrainkit._plain`) without a
    problem: its ``data``, the parsed JSON, is made from the bytes when first asked for (by
    ``validate``'s checks, ``--fix``), so that a large map's coordinates are no Python objects
    for a command that needs only the terrain."""

    def __init__(self, source: str, raw: bytes, terrain: Terrain) -> None:
        fields = {"source": source, "raw": raw, "parsed": True, "terrain": terrain}
        for name, value in (fields | {"problems": ()}).items():
            object.__setattr__(self, name, value)

    @property
    def data(self) -> Any:  # type: ignore[override]
        if "_data" not in self.__dict__:
            with gc_paused():
                data, _ = parse_json(decode_text(self.raw)[1])
            object.__setattr__(self, "_data", data)
        return self.__dict__["_data"]


def _read_data(
    source: str,
    raw: bytes | None,
    data: Any,
    problems: list[Problem],
    *,
    booleans: bool,
    start: StartPose | None = None,
    crs: str | None = None,
    nested: bool = True,
) -> Reading:
    try:
        terrain, found = read_document(data, source, start=start, crs=crs, _booleans=booleans)
    except RecursionError:
        found = [Problem.of("json-invalid", "nested too deeply to be read")]
        terrain = None
    except Exception as exc:  # a bug must not hide the file's other problems
        found = [internal_error(exc, "terrainkit._reader.read_document")]
        terrain = None
    if terrain is not None and nested and not within_nesting(raw, problems):
        found += nesting_problems(data)
    problems = problems + found
    if terrain is not None and first_error(problems) is not None:
        terrain = None
    return Reading(source, raw, True, data, terrain, tuple(problems))


def internal_error(exc: BaseException, where: str) -> Problem:
    """The ``internal-error`` problem for an exception terrainkit raised in ``where``."""
    return Problem.of(
        "internal-error",
        f"terrainkit failed in {where} ({type(exc).__name__}: {exc}); "
        "please report it with the file",
    )
