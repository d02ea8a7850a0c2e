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
import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from terrainkit._path_reading import read_path_file, start_pose, with_path
from terrainkit.errors import ParameterError
from terrainkit.io import Reading, Source, StartPose, check_start_pose, read_terrain
from terrainkit.limits import check_at_most
from terrainkit.problems import Problem
from terrainkit.robot import Robot, default_robot
from terrainkit.terrain import Terrain

__all__ = ["GROUND_WINDOW_FACTOR", "HeightmapOptions", "MapContext"]

#: A heightmap's default ground window is this many times the robot's ``max_crossing`` (l_max)
#: wide: an obstacle the method can pass covers at most a quarter of it along the walk.
GROUND_WINDOW_FACTOR = 4.0


@dataclass(frozen=True)
class HeightmapOptions:
    """How a heightmap (an elevation raster, docs/heightmaps.md) becomes obstacles.

    Attributes
    ----------
    step_height
        A cell more than this above or below the local ground is an obstacle (mm; over 0, at
        most the ``step-height`` limit): ``--step-height``.
    cell_size
        The side of a cell (mm) of a ``.npy`` heightmap, which has no geotransform
        (``--cell-size``); a GeoTIFF or ESRI ASCII grid has its own and is refused one.
    ground_window
        The width (mm) of the window the local ground is the median over (``--ground-window``);
        ``None``: :data:`GROUND_WINDOW_FACTOR` times the robot's ``max_crossing``.
    """

    step_height: float
    cell_size: float | None = None
    ground_window: float | None = None

    def __post_init__(self) -> None:
        for name in ("step_height", "cell_size", "ground_window"):
            value = getattr(self, name)
            if value is None and name != "step_height":
                continue
            number = value if isinstance(value, int | float) and value is not True else None
            if number is None or value is False or not math.isfinite(number) or number <= 0:
                raise ParameterError(
                    f"The {name!r} parameter of HeightmapOptions must be a finite number > 0 "
                    f"(mm); got {value!r} instead.",
                    parameter=name,
                )
            object.__setattr__(self, name, float(number))
        check_at_most(
            "step-height",
            self.step_height,
            f"{self.step_height:g} mm",
            parameter="step_height",
        )

    def window(self, robot: Robot) -> float:
        """The ground window (mm) for ``robot``: the given one, else the default."""
        if self.ground_window is not None:
            return self.ground_window
        return GROUND_WINDOW_FACTOR * robot.max_crossing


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
