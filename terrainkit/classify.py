"""The paper's method applied to a terrain: the :class:`Survey` of a terrain for a robot and its
:class:`Classification` of the path section at a walked distance (Socha, Kutilek et al. 2016,
section 2.2).

The survey holds the obstacle intervals of each side's lane (:mod:`terrainkit.lanes`), measured
once and shared by the classification at any distance, the start checks, the walking model and
study workers. The rules it applies (classes, records, violations) are
:mod:`terrainkit._method`; the verdict on a path (:attr:`Classification.findings`) is
:mod:`terrainkit._findings`. Everything users import from here stays here: ``classify``,
``survey``, ``Classification``, ``Survey``, ``Violation``, ``obstacle_class``, ``CLASSES``,
``TOLERANCE``. See ``docs/method.md``.
"""

from __future__ import annotations

import json
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from terrainkit import _validation
from terrainkit._findings import path_findings
from terrainkit._method import (
    CLASSES,
    PathTable,
    Violation,
    feature_verdict,
    obstacle_class,
    path_table,
    records_frame,
    violations,
)
from terrainkit._util import gc_paused
from terrainkit.errors import TerrainFileError
from terrainkit.lanes import SIDES, TOLERANCE, Intervals, IntervalSet, lane_bounds
from terrainkit.lanes import measure as _measure
from terrainkit.problems import Problem
from terrainkit.robot import LEGS, Robot
from terrainkit.terrain import Terrain

if TYPE_CHECKING:  # pandas is imported when ``records`` is first asked for
    import pandas as pd

__all__ = [
    "CLASSES",
    "SIDES",
    "TOLERANCE",
    "Classification",
    "IntervalSet",
    "Intervals",
    "Survey",
    "Violation",
    "classify",
    "obstacle_class",
    "survey",
]

#: Surveys one terrain keeps, for its most recently used robots.
_SURVEYS_PER_TERRAIN = 8
_DISTANCE = _validation.NoneOr(_validation.SHARED["distance"])
_SURVEYS_LOCK = threading.Lock()
#: The attribute of a terrain's ``__dict__`` that holds its surveys (see :func:`survey`).
_CACHE_ATTRIBUTE = "_terrainkit_surveys"


@dataclass(frozen=True, eq=False)
class Classification:
    """The description of a terrain's path section for a robot and a walked distance.

    ``records`` has one row per obstacle interval per side on the path, with the columns
    ``ids, side, length, class, u_start, u_end, enters_at`` (and ``features``, the feature
    indices behind ``ids``), built on first use from the same columns the verdict and the
    counts read (``validate`` never builds it).
    """

    terrain: Terrain
    robot: Robot
    distance: float
    _table: PathTable = field(repr=False)
    violations: tuple[Violation, ...]
    survey: Survey = field(repr=False)

    @cached_property
    def records(self) -> pd.DataFrame:
        """One row per obstacle interval per side on the path (see the class)."""
        return records_frame(self._table)

    @property
    def intervals(self) -> Intervals:
        """The obstacle intervals the description was made from (``survey.intervals``)."""
        return self.survey.intervals

    @cached_property
    def counts(self) -> dict[str, int]:
        """Obstacles on the path per class and side: ``small_left``, ..., ``impassable_right``."""
        counts = {f"{c}_{s}": 0 for s in SIDES for c in ("small", "large")}
        counts |= {f"impassable_{s}": 0 for s in SIDES}
        table = self._table
        for cls, side in zip(table.classes.tolist(), table.sides, strict=True):
            counts[f"{cls}_{side}"] += 1
        return counts

    @cached_property
    def placements(self) -> tuple[str, ...]:
        """Where each obstacle lies (in the order of ``terrain.ids``): ``on_path`` (in a record),
        ``off_path`` (within the path section's stretch along the walk, but outside both
        lanes) or ``outside_section`` (behind the start or beyond the section)."""
        on_path = {index for row in self._table.features for index in row}
        if not len(self.terrain.geometries):
            return ()
        rear, front = self.robot.reach
        bounds = self.survey.bounds
        within = (bounds[:, 2] >= rear - TOLERANCE) & (
            bounds[:, 0] <= front + self.distance + TOLERANCE
        )
        return tuple(
            "on_path" if index in on_path else "off_path" if inside else "outside_section"
            for index, inside in zip(self.terrain.indices, within.tolist(), strict=True)
        )

    @cached_property
    def obstacle_counts(self) -> dict[str, int]:
        """How many obstacles the map has (``total``) and where they lie: ``on_path``,
        ``off_path`` (outside both lanes, within the section) and ``outside_section``
        (:attr:`placements`). A map whose obstacles all lie outside the section is not
        described at all: a wrong start or wrong units."""
        placements = self.placements
        counts = {"total": len(placements)}
        counts |= {p: placements.count(p) for p in ("on_path", "off_path", "outside_section")}
        return counts

    @cached_property
    def findings(self) -> tuple[Problem, ...]:
        """Every finding about the path, the one verdict from which :attr:`passable` and every
        command's exit status derive: a start foot on an obstacle, impassable obstacles,
        opposite-workspace violations, and a path section that misses the map (codes and
        severities from :data:`terrainkit.problems.CATALOGUE`, stage ``path``)."""
        return path_findings(
            self.terrain,
            self.robot,
            self.distance,
            self._table,
            self.violations,
            self.survey.start_conflicts,
            self.survey.bounds,
        )

    @property
    def passable(self) -> bool | None:
        """``True`` when the paper's conditions hold on the path (no finding of severity
        error: the start pose is free, no impassable obstacle, no opposite-workspace
        violation); ``False`` when one does not; ``None`` when the path section does not even
        overlap the obstacles' extent (a wrong start, units or CRS: nothing was judged).

        Whether the walker gets through is the walking model's to say (``terrainkit plan``,
        ``terrainkit validate --walk``)."""
        codes = {p.code for p in self.findings if p.severity == "error"}
        if "path-misses-map" in codes:
            return None
        return not codes

    def to_dict(self) -> dict[str, Any]:
        """The result as plain data: the shape of ``terrainkit classify --format json``.

        ``records`` are :attr:`records`' rows; ``obstacles`` is the same list under its old
        name, deprecated (removed in 0.3).
        """
        with gc_paused():  # a row per record: the collector would only rescan them
            return self._plain_data()

    def _plain_data(self) -> dict[str, Any]:
        rows = self._table.rows()  # the rows of records, without building the DataFrame
        return {
            "terrain": self.terrain.source,
            "robot": self.robot.to_dict(),
            "distance": self.distance,
            "passable": self.passable,
            "counts": self.counts,
            "obstacle_counts": self.obstacle_counts,
            "records": rows,
            "obstacles": rows,  # deprecated alias of "records" (docs/cli.md), removed in 0.3
            "violations": [v.to_dict() for v in self.violations],
        }

    def to_geojson(self) -> dict[str, Any]:
        """The input features with ``class``, ``side`` and ``length`` added, plus both lanes'
        path sections as ``kind: "lane"`` features — ready for QGIS or any GeoJSON viewer.

        A feature on the path in both lanes gets side ``"both"`` and its more severe class; one
        off the path gets ``null``\\ s. Every record it contributes to is listed in
        ``properties.records``; ``properties.placement`` says where it lies
        (:attr:`placements`) and the collection's ``obstacle_counts`` member counts them.
        Coordinates are the map's own (its units and CRS, ``terrain.frame``).
        """
        with gc_paused():  # millions of small objects: the collector would only rescan them
            return self._geojson()

    def _geojson(self) -> dict[str, Any]:
        document = self.terrain.to_geojson()
        features = document.pop("features")
        document["obstacle_counts"] = self.obstacle_counts
        document["features"] = features
        by_feature: dict[int, list[dict[str, Any]]] = {}
        table = self._table  # the columns of records, without building the DataFrame
        columns = (table.sides, table.classes.tolist(), table.length.tolist(), table.ids)
        for side, cls, length, ids, indices in zip(*columns, table.features, strict=True):
            record = {"side": side, "class": cls, "length": length, "ids": list(ids)}
            for feature_index in indices:
                by_feature.setdefault(feature_index, []).append(record)
        for feature_index, placement in zip(self.terrain.indices, self.placements, strict=True):
            feature = features[feature_index]
            properties = feature["properties"] = feature.get("properties") or {}
            records = by_feature.get(feature_index)
            if records is None:  # off the path: most obstacles of a large map
                properties.update(_OFF_PATH)
                properties["records"] = []
            else:
                verdict = feature_verdict([(r["side"], r["class"], r["length"]) for r in records])
                properties["class"], properties["side"], properties["length"] = verdict
                properties["records"] = records
            properties["placement"] = placement
        features.extend(self._lane_features())
        return document

    @property
    def __geo_interface__(self) -> dict[str, Any]:
        """The classified terrain as GeoJSON (:meth:`to_geojson`)."""
        return self.to_geojson()

    def to_geodataframe(self) -> Any:
        """The classified terrain (:meth:`to_geojson`) as a ``geopandas.GeoDataFrame`` in the
        map's CRS: one row per feature (lanes included), with ``class``, ``side``, ``length``,
        ``placement``. Needs geopandas (the ``gis`` extra)."""
        from terrainkit._ogr_write import to_geodataframe

        return to_geodataframe(self.to_geojson(), self.terrain.frame.wkt)

    def _lane_features(self) -> list[dict[str, Any]]:
        rear, front = self.robot.reach
        lanes = []
        for side in SIDES:
            v_lo, v_hi = lane_bounds(self.robot, side)
            local = shapely.box(rear, v_lo, front + self.distance, v_hi)
            world = self.terrain.to_map(self.terrain.to_world(np.array([local])))[0]
            lanes.append(
                {
                    "type": "Feature",
                    "properties": {"kind": "lane", "side": side, "distance": self.distance},
                    "geometry": json.loads(shapely.to_geojson(world)),
                }
            )
        return lanes


#: The properties :meth:`Classification.to_geojson` gives an obstacle on no record.
_OFF_PATH = {"class": None, "side": None, "length": None}

# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Survey:
    """The measurement of one terrain for one robot, made once and shared by every user of it:
    the classification at any distance, the start checks, the default distance, the walking
    model and study workers.

    Obtain it with :func:`survey`, which memoises it per terrain object and robot; building one
    directly measures again. Every attribute is computed on first use and kept.

    Attributes
    ----------
    terrain, robot
        What was measured, and for whom.
    intervals
        Each side's obstacle intervals along the walking direction (:class:`Intervals`).
    default_distance
        The distance described when none is asked for.
    start_conflicts
        The feet of the start pose that stand on an obstacle.

    Examples
    --------
    >>> from terrainkit import load_terrain, load_robot
    >>> from terrainkit._data import data_path
    >>> terrain = load_terrain(data_path("terrains", "paper-3.geojson"))
    >>> measured = survey(terrain, load_robot())
    >>> measured is survey(terrain, load_robot()), measured.default_distance
    (True, 140.0)
    >>> measured.classify(66).counts["small_left"]
    3
    """

    terrain: Terrain
    robot: Robot

    def __repr__(self) -> str:
        return f"Survey(terrain={self.terrain.source!r}, robot={self.robot.name!r})"

    @cached_property
    def intervals(self) -> Intervals:
        """Each side's obstacle intervals: the projections onto ``u`` of every obstacle's part
        inside that side's lane, grown by the foot clearance, overlapping or touching ones (at
        most ``2 * TOLERANCE`` apart) merged. Only parts that reach more than
        :data:`TOLERANCE` into a lane count: an obstacle that touches a lane's edge, or crosses
        it by GIS noise, is not in it (:func:`terrainkit.lanes.measure`)."""
        return _measure(self.terrain, self.robot)

    @cached_property
    def bounds(self) -> np.ndarray:
        """Every obstacle's bounding box ``(u0, v0, u1, v1)`` in the walking frame (mm), in the
        order of ``terrain.ids``: where the obstacles lie, for the placements and the
        misses-the-map check of every classification. Along a path, of each obstacle's part
        within 4 times the outer edge of it (NaN for one farther: outside the section)."""
        terrain = self.terrain
        if terrain.path is not None:  # along a path: its band out to 4 lanes' widths
            band = terrain.path.to_local(terrain.geometries, 4 * self.robot.outer)
            return shapely.bounds(band).reshape(-1, 4)
        return shapely.bounds(terrain.to_local(terrain.geometries)).reshape(-1, 4)

    @cached_property
    def default_distance(self) -> float:
        """The distance to describe when none is asked for: the start feature's ``distance``,
        else the trunk travel that brings the farthest obstacle ahead wholly into the front
        workspace (along a path, at most its length)."""
        return _default_distance(self.terrain, self.intervals)

    @cached_property
    def start_conflicts(self) -> tuple[tuple[str, tuple[str | int, ...]], ...]:
        """Feet of the start pose (each at the rear of its LW, anywhere across its lane) that
        stand on an obstacle, as ``(leg name, obstacle ids)`` in the order of
        :data:`~terrainkit.robot.LEGS`; empty when the start pose is free."""
        intervals = self.intervals
        conflicts = []
        for leg in LEGS:
            rear, _ = self.robot.leg_workspace(leg)
            ids = intervals.foot_conflicts(leg.side, rear)
            if ids:
                conflicts.append((leg.name, ids))
        return tuple(conflicts)

    def classify(self, distance: float | None = None) -> Classification:
        """Describe the path section a walk of ``distance`` mm sweeps: :func:`classify`."""
        _validation.check("classify", "distance", distance, _DISTANCE)
        distance = self.default_distance if distance is None else float(distance)
        path = self.terrain.path
        if path is not None and distance > path.length + TOLERANCE:
            raise TerrainFileError(
                self.terrain.source,
                f"distance {distance:g} mm runs past the path's end (the path is "
                f"{path.length:g} mm long)",
                feature=path.feature,
                feature_id=path.feature_id,
                code="path-distance",
            )
        intervals = self.intervals
        with gc_paused(), np.errstate(all="ignore"):
            table = path_table(self.terrain, self.robot, intervals, distance)
        with np.errstate(all="ignore"):
            found = violations(self.robot, intervals, distance)
        return Classification(self.terrain, self.robot, distance, table, found, self)


class _Surveys(OrderedDict):  # type: ignore[type-arg]
    """A terrain's surveys by robot. Pickles empty: a terrain sent to a worker process is
    measured there, not shipped with its measurements."""

    owner: Terrain | None = None

    def __reduce__(self):  # type: ignore[no-untyped-def]
        return _Surveys, ()


def survey(terrain: Terrain, robot: Robot) -> Survey:
    """The :class:`Survey` of ``terrain`` for ``robot``: the same object for the same terrain
    object and an equal robot.

    The surveys live on the terrain itself (one small cache for its last few robots), so they
    are freed with it: a long study that reads terrain after terrain keeps none it no longer
    holds.

    Examples
    --------
    >>> from terrainkit import Robot
    >>> from terrainkit import load_terrain
    >>> flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
    >>> survey(flat, Robot()) is survey(flat, Robot())
    True
    >>> survey(flat, Robot()) is survey(flat, Robot(max_crossing=20))
    False
    """
    _validation.check("survey", "terrain", terrain, _validation.Instance(Terrain))
    _validation.check("survey", "robot", robot, _validation.Instance(Robot))
    with _SURVEYS_LOCK:  # cheap: the measuring happens later, on first use of the survey
        surveys = terrain.__dict__.get(_CACHE_ATTRIBUTE)
        if surveys is None or surveys.owner is not terrain:  # none yet, or copied from another
            surveys = _Surveys()
            surveys.owner = terrain
            # A derived cache, kept as functools.cached_property keeps one (Terrain is frozen).
            terrain.__dict__[_CACHE_ATTRIBUTE] = surveys
        found = surveys.get(robot)
        if found is None:
            found = surveys[robot] = Survey(terrain, robot)
            while len(surveys) > _SURVEYS_PER_TERRAIN:
                surveys.popitem(last=False)
        surveys.move_to_end(robot)
    return found


def _default_distance(terrain: Terrain, intervals: Intervals) -> float:
    if terrain.start.distance is not None:
        return terrain.start.distance
    front = intervals.robot.reach[1]
    ends = np.concatenate([intervals.left.ends, intervals.right.ends])
    found = float(max(0.0, ends.max() - front)) if len(ends) else 0.0
    # along a path, no farther than its end
    return found if terrain.path is None else min(found, terrain.path.length)


def classify(terrain: Terrain, robot: Robot, distance: float | None = None) -> Classification:
    """Describe the path section a walk of ``distance`` mm sweeps (Table 2 of the paper).

    The terrain is measured once per robot (:func:`survey`); classifying it again, at any
    distance, reuses that measurement.

    Parameters
    ----------
    terrain, robot
        What to describe, and for whom.
    distance
        The walked distance D: the trunk centre moves from u = 0 to u = D, and the section is what
        the workspaces sweep, ``u`` in ``[min(centers) - max_step/2, max(centers) + max_step/2 +
        D]``. ``None``: :attr:`Survey.default_distance`.

    Examples
    --------
    >>> from terrainkit import load_terrain, load_robot
    >>> from terrainkit._data import data_path
    >>> terrain = load_terrain(data_path("terrains", "paper-3.geojson"))
    >>> result = classify(terrain, load_robot(), distance=66)
    >>> [result.counts[k] for k in ("small_left", "large_left", "small_right", "large_right")]
    [3, 1, 1, 1]
    """
    return survey(terrain, robot).classify(distance)
