"""The terrain model: a map's start and obstacles, in its frame (local millimetres).

A :class:`Terrain` is what :mod:`terrainkit.io` (the one reader) makes of any source once the
feature walker (:mod:`terrainkit._reader`) has found nothing wrong with it by the format's rules
(:mod:`terrainkit._format`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from terrainkit._io import geojson_geometries, json_copy
from terrainkit.frame import LOCAL, Frame
from terrainkit.path import PathFrame

__all__ = ["KINDS", "Start", "Terrain"]

#: The feature kinds a terrain file may hold. ``lane`` features are written by
#: ``terrainkit classify --format geojson`` and ignored when read back; ``path`` is the one
#: LineString the walk follows (:mod:`terrainkit.path`).
KINDS: tuple[str, ...] = ("obstacle", "start", "lane", "path")


@dataclass(frozen=True)
class Start:
    """The trunk centre at the start, its heading (degrees counter-clockwise from +x) and the
    path length to describe (``None``: not given)."""

    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0
    distance: float | None = None
    index: int | None = None


@dataclass(frozen=True, eq=False)
class Terrain:
    """A terrain read from a file: obstacles (world coordinates, mm) and the start pose.

    ``frame`` is the map's own frame (units, CRS; :class:`~terrainkit.frame.Frame`): a map in
    metres or a projected CRS is measured in millimetres from its start, and its outputs
    (:meth:`to_geojson`, :meth:`to_geodataframe`) go back to the map's coordinates.

    Obstacles are kept column-wise (``ids``, ``indices``, ``geometries``, ``heights``) so that
    maps of 100k obstacles are measured with vectorized shapely calls. ``features`` are the input
    features in file order, obstacles without their ``geometry`` member (it is ``geometries``, the
    same float64 coordinates); ``document`` is the collection's other top-level members.
    :meth:`to_geojson` puts the two back together.

    ``path`` is the curved path the walk follows (:class:`~terrainkit.path.PathFrame`, in
    local mm), ``None`` for the straight walk along the start's heading.
    """

    source: str
    start: Start
    ids: tuple[str | int, ...]
    indices: tuple[int, ...]
    geometries: np.ndarray
    heights: tuple[float | None, ...]
    features: tuple[Any, ...] = field(repr=False)
    document: dict[str, Any] = field(repr=False, default_factory=dict)
    frame: Frame = field(repr=False, default=LOCAL)
    path: PathFrame | None = field(repr=False, default=None)

    @property
    def name(self) -> str:
        """The file's stem (``paper-3`` for ``data/terrains/paper-3.geojson``)."""
        return Path(self.source).stem

    def __len__(self) -> int:
        return len(self.ids)

    def to_local(self, geometries: np.ndarray) -> np.ndarray:
        """Geometries in the walking frame: u along the heading from the start, v to its left;
        along a :attr:`path`, u is the arc length s along it and v the offset n to its left
        (polygons; each one's part within the frame's band, :meth:`PathFrame.to_local`)."""
        if self.path is not None:
            return self.path.to_local(geometries)
        cos, sin = _heading_cos_sin(self.start.heading)
        origin = np.array([self.start.x, self.start.y])
        rotation = np.array([[cos, -sin], [sin, cos]])
        return shapely.transform(geometries, lambda xy: (xy - origin) @ rotation)

    def to_world(self, geometries: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_local`."""
        if self.path is not None:
            return self.path.to_world_geometries(geometries)
        cos, sin = _heading_cos_sin(self.start.heading)
        origin = np.array([self.start.x, self.start.y])
        rotation = np.array([[cos, sin], [-sin, cos]])
        return shapely.transform(geometries, lambda uv: uv @ rotation + origin)

    def to_map(self, geometries: np.ndarray) -> np.ndarray:
        """World geometries (mm) in the map's own coordinates (:attr:`frame`)."""
        return self.frame.to_map(geometries)

    def collection_members(self) -> dict[str, Any]:
        """The FeatureCollection's members but ``features``: ``type``, the input's own other
        members and the frame's (those the input does not give)."""
        document: dict[str, Any] = {"type": "FeatureCollection"}
        document |= {k: v for k, v in self.document.items() if k not in ("features", "type")}
        for key, value in self.frame.members().items():
            document.setdefault(key, value)
        return document

    def to_geojson(self) -> dict[str, Any]:
        """The terrain as a GeoJSON FeatureCollection: the input features, unchanged, in the
        map's own coordinates, with the frame's members (``terrainkit`` and a ``crs`` member
        GDAL and geopandas read; a local millimetre map gets an engineering CRS, so that no GIS
        tool takes its millimetres for degrees)."""
        document = self.collection_members()
        features = json_copy(list(self.features))  # json.loads(json.dumps(...)), at C speed
        geometries = self.to_map(self.geometries)
        shapes = geojson_geometries(geometries)  # = json.loads(shapely.to_geojson(g)) each
        for index, shape in zip(self.indices, shapes, strict=True):
            features[index]["geometry"] = shape
        document["features"] = features
        return document

    @property
    def __geo_interface__(self) -> dict[str, Any]:
        """The terrain as GeoJSON (:meth:`to_geojson`), for shapely, geopandas and others."""
        return self.to_geojson()

    def to_geodataframe(self) -> Any:
        """The terrain as a ``geopandas.GeoDataFrame`` in the map's CRS: one row per feature,
        columns ``id``, the properties and ``geometry``. Needs geopandas."""
        from terrainkit._ogr_write import to_geodataframe

        return to_geodataframe(self.to_geojson(), self.frame.wkt)


_QUARTER_TURNS = {0.0: (1.0, 0.0), 90.0: (0.0, 1.0), 180.0: (-1.0, 0.0), 270.0: (0.0, -1.0)}
_QUARTER_TURNS |= {turn - 360.0: _QUARTER_TURNS[turn] for turn in (90.0, 180.0, 270.0)}


def _heading_cos_sin(heading: float) -> tuple[float, float]:
    # fmod is exact: a heading of 1e20 degrees is exactly 280, and the trigonometry must see 280
    # (radians(1e20) has lost every digit of the turn).
    turns = math.fmod(heading, 360.0)
    # Exact values at the quarter turns keep axis-aligned maps axis-aligned.
    if turns in _QUARTER_TURNS:
        return _QUARTER_TURNS[turns]
    radians = math.radians(turns)
    return math.cos(radians), math.sin(radians)
