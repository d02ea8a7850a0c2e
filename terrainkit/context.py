"""A map's context: what a command knows of a map apart from its file, as one value.

A map is read and judged for a robot, from a start pose in the map's own units (``--start``,
which replaces the map's start feature: what a map in a CRS or in metres needs, docs/gis.md),
and, for an OGR source with several layers, from one layer (``--layer``). A command builds one
:class:`MapContext` from its options and passes it whole to every function that reads a map:
:func:`terrainkit.validate.validate_file`, :func:`terrainkit.repair.fix_file` (so the repaired
copy is judged from the same start), :func:`terrainkit.datasets.validate_paths` and the CLI's
``load_map``. Nothing of it is passed again by hand, so no reader can miss a part.

Examples
--------
>>> from terrainkit._data import data_path
>>> paper = data_path("terrains", "paper-3.geojson")
>>> start = MapContext().load(paper).start
>>> start.x, start.y, start.heading
(0.0, 0.0, 0.0)
>>> context = MapContext(start=(10, -5, 90))
>>> start = context.load(paper).start
>>> start.x, start.y, start.heading, context.robot.name
(10.0, -5.0, 90.0, 'default')
"""

from __future__ import annotations

import copy
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from terrainkit._heightmap import GROUND_WINDOW_FACTOR, HeightmapOptions
from terrainkit._path_reading import read_path_file, start_pose, with_path
from terrainkit.errors import ParameterError
from terrainkit.io import Reading, Source, StartPose, check_start_pose, read_terrain
from terrainkit.problems import Problem
from terrainkit.robot import Robot, default_robot
from terrainkit.terrain import Terrain

__all__ = ["GROUND_WINDOW_FACTOR", "HeightmapOptions", "MapContext", "read_heightmap"]


@dataclass(frozen=True)
class MapContext:
    """How to read a map and for whom: the robot, the start pose and the layer.

    Attributes
    ----------
    robot
        The robot the map is judged for (default: the bundled default robot).
    start
        ``(x, y, heading)`` in the map's units, heading in degrees: replaces the map's start
        feature (``--start``); ``None`` reads the map's own. The map's units and CRS are the
        map's: the start is given in them and every output goes back to them.
    layer
        The layer of an OGR source with several (``--layer``); ``None`` for GeoJSON.
    heights
        How a heightmap source becomes obstacles (``--step-height``, ``--cell-size``,
        ``--ground-window``); a raster read without it is refused. Vector maps ignore it.
    path
        A file holding the path the walk follows (``--path``; docs/terrain-format.md, Paths),
        in the map's units; read once, here. The walk starts at its first vertex (``start``,
        when given, must lie on it) and a map that holds a path feature too is refused.
    """

    robot: Robot = field(default_factory=default_robot)
    start: StartPose | None = None
    layer: str | None = None
    heights: HeightmapOptions | None = None
    path: Any = None
    _path_xy: np.ndarray | None = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        if not isinstance(self.robot, Robot):
            raise ParameterError(
                "The 'robot' parameter of MapContext must be a Robot; got "
                f"{type(self.robot).__name__} instead.",
                parameter="robot",
            )
        object.__setattr__(self, "start", check_start_pose(self.start, "MapContext"))
        if self.layer is not None and not isinstance(self.layer, str):
            raise ParameterError(
                "The 'layer' parameter of MapContext must be None or a str; got "
                f"{type(self.layer).__name__} instead.",
                parameter="layer",
            )
        if self.heights is not None and not isinstance(self.heights, HeightmapOptions):
            raise ParameterError(
                "The 'heights' parameter of MapContext must be None or a HeightmapOptions; got "
                f"{type(self.heights).__name__} instead.",
                parameter="heights",
            )
        if self.path is not None:
            object.__setattr__(self, "_path_xy", read_path_file(self.path))

    def read(self, source: Source, *, name: str | None = None) -> Reading:
        """Everything the reader learns of ``source`` read in this context (never raises for
        its content): :func:`terrainkit.io.read_terrain` with this start, layer, path and
        heightmap options (their ground window defaulting to this robot's)."""
        heights = self.heights
        if heights is not None and heights.ground_window is None:
            heights = replace(heights, ground_window=heights.window(self.robot))
        if self._path_xy is None:
            return read_terrain(
                source, name=name, start=self.start, layer=self.layer, heights=heights
            )
        start = start_pose(self._path_xy) if self.start is None else self.start
        reading = read_terrain(source, name=name, start=start, layer=self.layer, heights=heights)
        terrain = reading.terrain
        if terrain is None:
            return reading
        if terrain.path is not None:
            message = (
                f"the map holds a path (feature {terrain.path.feature}) and --path {self.path} "
                "gives another; give one"
            )
            found, problem = None, Problem("path-multiple", "error", message)
        else:
            found, problem = with_path(terrain, self._path_xy)
        reading = copy.copy(reading)  # a frozen Reading (its raw JSON parsed on demand)
        object.__setattr__(reading, "terrain", found)
        if problem is not None:
            object.__setattr__(reading, "problems", (*reading.problems, problem))
        return reading

    def load(self, source: Source, *, name: str | None = None) -> Terrain:
        """The terrain of ``source`` read in this context; raises its first error
        (:class:`~terrainkit.errors.TerrainFileError`), as :func:`terrainkit.io.load_terrain`."""
        return self.read(source, name=name).checked_terrain()


def read_heightmap(
    source: str | os.PathLike[str] | np.ndarray | Sequence[Sequence[float]],
    *,
    step_height: float,
    cell_size: float | None = None,
    origin: tuple[float, float] | None = None,
    crs: str | None = None,
    ground_window: float | None = None,
    start: tuple[float, float, float] | None = None,
    robot: Robot | None = None,
    name: str | None = None,
) -> Terrain:
    """A heightmap as a :class:`~terrainkit.terrain.Terrain` (docs/heightmaps.md).

    ``source`` is a raster file (GeoTIFF or any GDAL raster with the ``gis`` extra, an ESRI
    ASCII grid ``.asc``, a ``.npy`` with ``cell_size``) or a 2-D array of heights, row 0 the
    north edge, with ``cell_size`` and optionally ``origin`` (the north-west corner of cell
    (0, 0); default: the middle of the west edge at (0, 0)) and ``crs`` (default: none, mm).
    ``step_height``, ``cell_size`` and ``ground_window`` are as for
    :class:`~terrainkit.context.HeightmapOptions` (mm), ``start`` and ``name`` as for
    :func:`~terrainkit.io.load_terrain`, ``robot`` gives the default ground window.

    Raises
    ------
    TerrainFileError
        The heightmap cannot be read, or its terrain has an error (no start for a raster in a
        projected CRS, say).
    ParameterError
        A parameter is out of its range.
    """
    from terrainkit import _raster
    from terrainkit.io import read_raster

    robot = default_robot() if robot is None else robot
    options = HeightmapOptions(step_height, cell_size, ground_window)
    context = MapContext(robot, start, heights=options)
    if isinstance(source, str | os.PathLike):
        if crs is not None or origin is not None:
            raise ParameterError(
                "The 'crs' and 'origin' parameters of read_heightmap are for an array; a file "
                "has its own",
                parameter="crs" if crs is not None else "origin",
            )
        return context.load(source, name=name)
    if cell_size is None:
        raise ParameterError(
            "The 'cell_size' parameter of read_heightmap is needed for an array (mm).",
            parameter="cell_size",
        )
    try:
        grid = _raster.array_grid(source, cell_size, origin)
    except _raster.RasterRefused as exc:
        raise ParameterError(
            f"The 'source' parameter of read_heightmap must be a 2-D array of heights: {exc}",
            parameter="source",
        ) from None
    if crs is not None:
        grid = _raster.Grid(grid.heights, grid.cell, grid.origin, crs)
    heights = HeightmapOptions(step_height, None, options.window(robot))
    start = check_start_pose(start, "read_heightmap")
    label = "<heightmap>" if name is None else name
    return read_raster(label, None, start, heights, grid=grid).checked_terrain()
