"""terrainkit: how hard a terrain is for a six-legged walker, and what that means for its gait.

The core — terrain files, robot geometry, the paper's obstacle classification — is importable
on its own::

    >>> import terrainkit
    >>> from terrainkit._data import data_path
    >>> terrain = terrainkit.load_terrain(data_path("terrains", "paper-2.geojson"))
    >>> terrainkit.classify(terrain, terrainkit.load_robot(), distance=24).counts["small_left"]
    2
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from terrainkit.classify import (
    Classification,
    Intervals,
    IntervalSet,
    Survey,
    Violation,
    classify,
    default_distance,
    obstacle_class,
    obstacle_intervals,
    start_conflicts,
    survey,
)
from terrainkit.errors import (
    EvaluatorNotFound,
    ParameterError,
    RobotConfigError,
    StudyConfigError,
    TerrainFileError,
    TerrainkitError,
)
from terrainkit.io import load_terrain, read_terrain
from terrainkit.problems import Problem
from terrainkit.robot import LEG_NAMES, LEGS, Leg, Robot, default_robot, leg_named, load_robot
from terrainkit.terrain import Start, Terrain

try:
    __version__ = version("terrainkit")
except PackageNotFoundError:  # a source checkout that is not installed
    __version__ = "0.0.0+unknown"

__all__ = [
    "LEGS",
    "LEG_NAMES",
    "Classification",
    "EvaluatorNotFound",
    "IntervalSet",
    "Intervals",
    "Leg",
    "ParameterError",
    "Problem",
    "Robot",
    "RobotConfigError",
    "Start",
    "StudyConfigError",
    "Survey",
    "Terrain",
    "TerrainFileError",
    "TerrainkitError",
    "Violation",
    "classify",
    "default_distance",
    "default_robot",
    "leg_named",
    "load_robot",
    "load_terrain",
    "obstacle_class",
    "obstacle_intervals",
    "read_terrain",
    "start_conflicts",
    "survey",
]
