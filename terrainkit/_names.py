"""Names the command line declares its options with, before it imports any of the work.

A command's module is imported to complete one of its options (TAB), so what its ``click``
declarations need lives here, with nothing heavy imported: the library modules that use these
names import them from here (one definition each).
"""

from __future__ import annotations

__all__ = ["COUNT_KEYS", "DRIVER_OF_FORMAT", "SHAPES", "WALK_CHECKS"]

#: The four requested counts of ``generate``, in the paper's order (Table 2).
COUNT_KEYS: tuple[str, ...] = ("small_left", "large_left", "small_right", "large_right")

#: Shape families of ``--shapes``: axis-aligned rectangles, random convex polygons, or anything
#: (convex, star-shaped non-convex, with a hole, or a MultiPolygon whose parts overlap along u).
SHAPES: tuple[str, ...] = ("rect", "convex", "any")

#: The ``--format`` short names of OGR drivers.
DRIVER_OF_FORMAT: dict[str, str] = {
    "gpkg": "GPKG",
    "fgb": "FlatGeobuf",
    "shp": "ESRI Shapefile",
    "parquet": "Parquet",
}

#: The entry-point group of the walk checks (``validate --walk``); the planner registers its
#: own (the core imports nothing of it).
WALK_CHECKS = "terrainkit.walk_checks"
