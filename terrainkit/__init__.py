"""terrainkit: how hard a terrain is for a six-legged walker, and what that means for its gait.

The core — terrain files, robot geometry, the paper's obstacle classification — is importable
on its own::

    >>> import terrainkit
    >>> from terrainkit._data import data_path
    >>> terrain = terrainkit.load_terrain(data_path("terrains", "paper-2.geojson"))
    >>> terrainkit.classify(terrain, terrainkit.load_robot(), distance=24).counts["small_left"]
    2

The bundled data (the paper's terrains, the studies, the robot, the JSON Schemas) is
:mod:`terrainkit.data`, by name: ``terrainkit.data.path("paper-3")``.

What is exported here is what a user needs: reading a map (:func:`load_terrain`, which raises,
and :func:`read_terrain`, which reports; :class:`MapContext` carries the robot, start, layer
and :class:`HeightmapOptions` a command reads a map with; :func:`read_heightmap` reads an
elevation raster or array), the robot, the method (:func:`classify`, :func:`survey`, their
results, :data:`TOLERANCE`) and the errors. The rest (lanes and intervals, the leg table, the
planner's errors) lives in its module.
"""

from __future__ import annotations

import sys
from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from types import ModuleType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # for type checkers; at run time each name is imported on first use
    from terrainkit.classify import (
        CLASSES,
        Classification,
        Survey,
        Violation,
        classify,
        obstacle_class,
        survey,
    )
    from terrainkit.context import HeightmapOptions, MapContext, read_heightmap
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

#: Where each exported name lives: ``import terrainkit`` imports none of them (numpy, shapely,
#: pandas wait until a name is used), so ``terrainkit --version`` and the CLI start fast.
_EXPORTS: dict[str, str] = {
    **dict.fromkeys(
        [
            "CLASSES",
            "Classification",
            "Survey",
            "Violation",
            "classify",
            "obstacle_class",
            "survey",
        ],
        "terrainkit.classify",
    ),
    **dict.fromkeys(["HeightmapOptions", "MapContext", "read_heightmap"], "terrainkit.context"),
    **dict.fromkeys(
        [
            "OutputError",
            "ParameterError",
            "RobotConfigError",
            "TerrainFileError",
            "TerrainkitError",
        ],
        "terrainkit.errors",
    ),
    **dict.fromkeys(["Reading", "load_terrain", "read_terrain"], "terrainkit.io"),
    "TOLERANCE": "terrainkit.lanes",
    "Problem": "terrainkit.problems",
    **dict.fromkeys(["Robot", "default_robot", "load_robot"], "terrainkit.robot"),
    **dict.fromkeys(["Start", "Terrain"], "terrainkit.terrain"),
}


#: Submodules reachable as attributes without importing them first (``terrainkit.data.path``).
_SUBMODULES = frozenset({"data"})


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return import_module(f"terrainkit.{name}")
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'terrainkit' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value  # once: the next use is a plain lookup
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS) | _SUBMODULES)


class _Package(ModuleType):
    """The package's module type: importing the submodule ``terrainkit.classify`` must not
    hide the function ``terrainkit.classify`` (the import system binds a submodule as an
    attribute of its package; eagerly imported, the function was bound after it)."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _EXPORTS and isinstance(value, ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


__all__ = [
    "CLASSES",
    "TOLERANCE",
    "Classification",
    "HeightmapOptions",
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
    "read_heightmap",
    "read_terrain",
    "survey",
]
