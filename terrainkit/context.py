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
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from terrainkit._path_reading import read_path_file, start_pose, with_path
from terrainkit.errors import ParameterError
from terrainkit.io import Reading, Source, StartPose, check_start_pose, read_terrain
from terrainkit.problems import Problem
from terrainkit.robot import Robot, default_robot
from terrainkit.terrain import Terrain

__all__ = ["MapContext"]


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
    path
        A file holding the path the walk follows (``--path``; docs/paths.md), in the map's
        units; read once, here. The walk starts at its first vertex (``start``, when given,
        must lie on it) and a map that holds a path feature too is refused.
    """

    robot: Robot = field(default_factory=default_robot)
    start: StartPose | None = None
    layer: str | None = None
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
        if self.path is not None:
            object.__setattr__(self, "_path_xy", read_path_file(self.path))

    def read(self, source: Source, *, name: str | None = None) -> Reading:
        """Everything the reader learns of ``source`` read in this context (never raises for
        its content): :func:`terrainkit.io.read_terrain` with this start and layer."""
        if self._path_xy is None:
            return read_terrain(source, name=name, start=self.start, layer=self.layer)
        start = start_pose(self._path_xy) if self.start is None else self.start
        reading = read_terrain(source, name=name, start=start, layer=self.layer)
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
