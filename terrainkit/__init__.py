"""terrainkit: how hard a terrain is for a six-legged walker, and what that means for its gait.

The core — terrain files, robot geometry, the paper's obstacle classification — is importable
on its own::

    >>> import terrainkit
    >>> from terrainkit._data import data_path
    >>> terrain = terrainkit.load_terrain(data_path("terrains", "paper-2.geojson"))
    >>> terrainkit.classify(terrain, terrainkit.load_robot(), distance=24).counts["small_left"]
    2

What is exported here is what a user needs: reading a map (:func:`load_terrain`, which raises,
and :func:`read_terrain`, which reports; :class:`MapContext` carries the robot, start and layer
a command reads a map with), the robot, the method (:func:`classify`, :func:`survey`, their
results, :data:`TOLERANCE`) and the errors. The rest (lanes and intervals, the leg table, the
planner's errors) lives in its module.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from terrainkit.classify import (
    CLASSES,
    Classification,
    Survey,
    Violation,
    classify,
    obstacle_class,
    survey,
)
from terrainkit.context import MapContext
from terrainkit.errors import (
    OutputError,
    ParameterError,
    RobotConfigError,
    TerrainFileError,
    TerrainkitError,
)
from terrainkit.io import Reading, load_terrain, read_terrain
from terrainkit.lanes import TOLERANCE
from terrainkit.problems import Problem
from terrainkit.robot import Robot, default_robot, load_robot
from terrainkit.terrain import Start, Terrain

try:
    __version__ = version("terrainkit")
except PackageNotFoundError:  # a source checkout that is not installed
    __version__ = "0.0.0+unknown"

__all__ = [
    "CLASSES",
    "TOLERANCE",
    "Classification",
    "MapContext",
    "OutputError",
    "ParameterError",
    "Problem",
    "Reading",
    "Robot",
    "RobotConfigError",
    "Start",
    "Survey",
    "Terrain",
    "TerrainFileError",
    "TerrainkitError",
    "Violation",
    "classify",
    "default_robot",
    "load_robot",
    "load_terrain",
    "obstacle_class",
    "read_terrain",
    "survey",
]
