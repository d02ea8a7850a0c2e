"""The paper's method: obstacles on the path, measured along the walking direction, classified
against the leg workspaces, counted per body side, and checked for large obstacles in the
workspaces of two opposite legs at once (Socha, Kutilek et al. 2016, section 2.2).

It starts from the :class:`Survey` of a terrain for a robot: the obstacle intervals of each
side's lane (:mod:`terrainkit.lanes`), measured once and shared by the classification at any
distance, the start checks, the walking model and study workers. See ``docs/method.md``.
"""

from __future__ import annotations

import json
import math
import threading
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import pandas as pd
import shapely

from terrainkit import _validation
from terrainkit._util import gc_paused
from terrainkit.lanes import SIDES, TOLERANCE, Intervals, IntervalSet, lane_bounds
from terrainkit.lanes import measure as _measure
from terrainkit.problems import Problem
from terrainkit.robot import LEGS, Robot, leg_named
from terrainkit.terrain import Terrain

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
    "default_distance",
    "obstacle_class",
    "obstacle_intervals",
    "start_conflicts",
    "survey",
]

CLASSES: tuple[str, ...] = ("small", "large", "impassable")
#: Surveys one terrain keeps, for its most recently used robots.
_SURVEYS_PER_TERRAIN = 8
_DISTANCE = _validation.NoneOr(_validation.SHARED["distance"])
_SURVEYS_LOCK = threading.Lock()
#: The attribute of a terrain's ``__dict__`` that holds its surveys (see :func:`survey`).
_CACHE_ATTRIBUTE = "_terrainkit_surveys"


@dataclass(frozen=True)
class Violation:
    """Large-or-impassable obstacles in the workspaces of both legs of pair ``pair`` (1 = front)
    at once; ``at`` is the first trunk position where that happens."""

    pair: int
    left: tuple[str | int, ...]
    right: tuple[str | int, ...]
    at: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "pair": self.pair,
            "left": list(self.left),
            "right": list(self.right),
            "at": self.at,
        }


@dataclass(frozen=True, eq=False)
class Classification:
    """The description of a terrain's path section for a robot and a walked distance.

    ``records`` has one row per obstacle interval per side on the path, with the columns
    ``ids, side, length, class, u_start, u_end, enters_at`` (and ``features``, the feature
    indices behind ``ids``).
    """

    terrain: Terrain
    robot: Robot
    distance: float
    records: pd.DataFrame = field(repr=False)
    violations: tuple[Violation, ...]
    survey: Survey = field(repr=False)

    @property
    def intervals(self) -> Intervals:
        """The obstacle intervals the description was made from (``survey.intervals``)."""
        return self.survey.intervals

    @cached_property
    def counts(self) -> dict[str, int]:
        """Obstacles on the path per class and side: ``small_left``, ..., ``impassable_right``."""
        counts = {f"{c}_{s}": 0 for s in SIDES for c in ("small", "large")}
        counts |= {f"impassable_{s}": 0 for s in SIDES}
        records = self.records
        for cls, side in zip(records["class"].tolist(), records["side"].tolist(), strict=True):
            counts[f"{cls}_{side}"] += 1
        return counts

    @cached_property
    def placements(self) -> tuple[str, ...]:
        """Where each obstacle lies (in the order of ``terrain.ids``): ``on_path`` (in a record),
        ``off_path`` (within the path section's stretch along the walk, but outside both
        lanes) or ``outside_section`` (behind the start or beyond the section)."""
        on_path = {index for row in self.records["features"] for index in row}
        if not len(self.terrain.geometries):
            return ()
        rear, front = self.robot.reach
        bounds = shapely.bounds(self.terrain.to_local(self.terrain.geometries))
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
        return _findings(self)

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
        """The result as plain data: the shape of ``terrainkit classify --format json``."""
        return {
            "terrain": self.terrain.source,
            "robot": self.robot.to_dict(),
            "distance": self.distance,
            "passable": self.passable,
            "counts": self.counts,
            "obstacle_counts": self.obstacle_counts,
            "obstacles": [
                {key: (list(value) if key == "ids" else value) for key, value in record.items()}
                for record in self.records.drop(columns="features").to_dict("records")
            ],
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
        document = self.terrain.to_geojson()
        features = document.pop("features")
        document["obstacle_counts"] = self.obstacle_counts
        document["features"] = features
        placements = dict(zip(self.terrain.indices, self.placements, strict=True))
        by_feature: dict[int, list[dict[str, Any]]] = {}
        for row in self.records.to_dict("records"):
            record = {k: row[k] for k in ("side", "class", "length")} | {"ids": list(row["ids"])}
            for feature_index in row["features"]:
                by_feature.setdefault(feature_index, []).append(record)
        for feature_index in self.terrain.indices:
            properties = features[feature_index].get("properties") or {}
            features[feature_index]["properties"] = properties
            records = by_feature.get(feature_index, [])
            sides = sorted({r["side"] for r in records})
            properties["class"] = (
                max((r["class"] for r in records), key=CLASSES.index) if records else None
            )
            properties["side"] = None if not sides else sides[0] if len(sides) == 1 else "both"
            properties["length"] = max((r["length"] for r in records), default=None)
            properties["records"] = records
            properties["placement"] = placements[feature_index]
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
        from terrainkit.gis import to_geodataframe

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


# --------------------------------------------------------------------------------------------


def obstacle_class(length: float, robot: Robot) -> str:
    """``small`` (<= max_step), ``large`` (<= max_crossing) or ``impassable``, each limit
    within ``2 * TOLERANCE`` (a length is two positions, each within :data:`TOLERANCE`).

    Examples
    --------
    >>> obstacle_class(12.0, Robot()), obstacle_class(12.5, Robot()), obstacle_class(25, Robot())
    ('small', 'large', 'impassable')
    """
    return str(_classes(np.array([float(length)]), robot)[0])


def _class_index(lengths: np.ndarray, robot: Robot) -> np.ndarray:
    """0 (small), 1 (large) or 2 (impassable) per length: see :func:`obstacle_class`."""
    slack = 2 * TOLERANCE  # a length is two positions
    return (lengths > robot.max_step + slack).astype(int) + (lengths > robot.max_crossing + slack)


def _classes(lengths: np.ndarray, robot: Robot) -> np.ndarray:
    return np.asarray(CLASSES, dtype=object)[_class_index(lengths, robot)]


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
    def default_distance(self) -> float:
        """The distance to describe when none is asked for: the start feature's ``distance``,
        else the trunk travel that brings the farthest obstacle ahead wholly into the front
        workspace."""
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
        intervals = self.intervals
        with gc_paused(), np.errstate(all="ignore"):
            records = _records(self.terrain, self.robot, intervals, distance)
        with np.errstate(all="ignore"):
            violations = _violations(self.robot, intervals, distance)
        return Classification(self.terrain, self.robot, distance, records, violations, self)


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
    return float(max(0.0, ends.max() - front)) if len(ends) else 0.0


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


def _records(terrain: Terrain, robot: Robot, intervals: Intervals, distance: float) -> pd.DataFrame:
    rear, front = robot.reach
    ids: list[Any] = []
    features: list[tuple[int, ...]] = []
    sides: list[str] = []
    lengths, starts, ends = [], [], []
    indices = terrain.indices
    for side in SIDES:
        s = intervals.side(side)
        on_path = np.flatnonzero(
            (s.ends >= rear - TOLERANCE) & (s.starts <= front + distance + TOLERANCE)
        ).tolist()
        ids.extend(s.ids[k] for k in on_path)
        features.extend(tuple(indices[o] for o in s.members[k]) for k in on_path)
        sides.extend([side] * len(on_path))
        lengths.append(s.lengths[on_path])
        starts.append(s.starts[on_path])
        ends.append(s.ends[on_path])
    length, u_start, u_end = (np.concatenate(a).astype(float) for a in (lengths, starts, ends))
    # by position along the path, left before right at one position (both sorts are stable)
    order = np.lexsort((np.array([side == "right" for side in sides], dtype=bool), u_start))
    pick = order.tolist()
    records = pd.DataFrame(
        {
            "ids": _objects([ids[k] for k in pick]),
            "side": _objects([sides[k] for k in pick]),
            "length": length[order],
            "class": _classes(length[order], robot),
            "u_start": u_start[order],
            "u_end": u_end[order],
            "enters_at": _enters_at(u_start[order] - front),
            "features": _objects([features[k] for k in pick]),
        }
    )
    records["side"] = records["side"].astype(object)  # plain text cells, not pandas' str dtype
    records["class"] = records["class"].astype(object)
    return records


def _enters_at(beyond: np.ndarray) -> np.ndarray:
    """The distance at which an interval starting ``beyond`` mm past the front reach comes on
    the path: 0 when it is in reach (within :data:`TOLERANCE`) at the start."""
    return np.where(beyond > TOLERANCE, beyond, 0.0)


def _objects(values: list[Any]) -> np.ndarray:
    """A 1-d object array of ``values`` (tuples stay whole cells); empty: a float array, the
    dtype pandas has always given an empty column of these records."""
    if not values:
        return np.empty(0)
    cells = np.empty(len(values), dtype=object)
    cells[:] = values
    return cells


def _findings(result: Classification) -> tuple[Problem, ...]:
    """:attr:`Classification.findings`, in the order start, misses-the-map, impassable,
    violations."""
    terrain, robot = result.terrain, result.robot
    index_of: dict[Any, int] = {}
    for fid, index in zip(terrain.ids, terrain.indices, strict=True):
        index_of.setdefault(fid, index)
    problems = []
    for leg, ids in result.survey.start_conflicts:
        rear, _ = robot.leg_workspace(leg_named(leg))
        problems.append(
            Problem.of(
                "start-on-obstacle",
                f"the start pose puts the foot of leg {leg} (u = {rear:g}, the rear of its "
                f"workspace) on obstacle {_names(ids)}",
                index_of.get(ids[0]),
                ids[0],
            )
        )
    missed = _misses_map(result)
    if missed is not None:
        problems.append(Problem.of("path-misses-map", missed))
    records = result.records
    impassable = records["class"].to_numpy() == "impassable"
    for row in records[impassable].to_dict("records") if impassable.any() else ():
        ids = tuple(row["ids"])
        problems.append(
            Problem.of(
                "impassable-on-path",
                f"impassable obstacle {_names(ids)} on the {row['side']} side within distance "
                f"{result.distance:g}: {row['length']:g} mm along the path (u {row['u_start']:g} "
                f"to {row['u_end']:g}), longer than max_crossing ({robot.max_crossing:g})",
                row["features"][0],
                ids[0],
            )
        )
    for violation in result.violations:
        problems.append(
            Problem.of(
                "opposite-workspace",
                f"large obstacles {_names(violation.left)} (left) and "
                f"{_names(violation.right)} (right) are in the workspaces of both legs of pair "
                f"{violation.pair} at trunk position u = {violation.at:g}, within distance "
                f"{result.distance:g}",
                index_of.get(violation.left[0]),
                violation.left[0],
            )
        )
    return tuple(problems)


def _misses_map(result: Classification) -> str | None:
    """The message of ``path-misses-map``, or ``None``: the map has obstacles, and the path
    section (every leg workspace along the walk, across both lanes) does not even overlap the
    box around them — the start is far from every feature (a wrong ``--start``, units or
    CRS). A map without obstacles (flat ground) is a path like any other. Without a
    ``distance`` in its start the map names no section, so everything ahead of the start
    counts as ahead of the walk."""
    terrain = result.terrain
    if not len(terrain.geometries):
        return None
    x0, y0, x1, y1 = shapely.total_bounds(terrain.to_local(terrain.geometries)).tolist()
    rear, front = result.robot.reach
    u0 = rear
    u1 = front + result.distance if terrain.start.distance is not None else math.inf
    v = result.robot.outer
    if x1 >= u0 and x0 <= u1 and y1 >= -v and y0 <= v:
        return None
    frame = terrain.frame
    if frame.declared and frame.needs_start:
        x, y = frame.origin
        where = f"({x:.10g}, {y:.10g}) in {frame.crs or 'the map frame'} ({frame.units})"
    else:
        where = f"({terrain.start.x:.10g}, {terrain.start.y:.10g})"
    return (
        f"the path section from the start at {where} (u {u0:g} to {u1:g} mm, within "
        f"{v:g} mm of the walking line) does not overlap the {len(terrain.geometries)} "
        f"obstacles, which lie at u {x0:.6g} to {x1:.6g}, v {y0:.6g} to {y1:.6g} mm: "
        "nothing on the map was judged; check the start (--start X,Y,HEADING in the map's "
        "units), the units and the CRS"
    )


def _names(ids: Any) -> str:
    return " + ".join(json.dumps(i) for i in ids)


def _violations(robot: Robot, intervals: Intervals, distance: float) -> tuple[Violation, ...]:
    """Every (pair, left interval, right interval) of large-or-impassable obstacles that are in
    the workspaces of both legs of the pair at one trunk position u in [0, distance], each of
    these within the tolerance (the gap between the two intervals is two positions)."""
    left, right = intervals.left, intervals.right
    big_left = np.flatnonzero(_class_index(left.lengths, robot) > 0)
    big_right = np.flatnonzero(_class_index(right.lengths, robot) > 0)
    slack = 2 * TOLERANCE
    found: list[Violation] = []
    if not len(big_left) or not len(big_right):
        return ()
    half = robot.max_step / 2
    for pair, center in enumerate(robot.centers, start=1):
        # LW [x + c - h, x + c + h] meets [a, b] for trunk positions x in [a - c - h, b - c + h].
        l_lo, l_hi = left.starts[big_left] - center - half, left.ends[big_left] - center + half
        r_lo, r_hi = right.starts[big_right] - center - half, right.ends[big_right] - center + half
        # Intervals of one side are disjoint and sorted, so both ends of their ranges are sorted.
        first = np.searchsorted(r_hi, l_lo - slack, side="left")
        last = np.searchsorted(r_lo, l_hi + slack, side="right")
        counts = np.maximum(last - first, 0)
        j = np.repeat(np.arange(len(big_left)), counts)
        k = (
            np.repeat(first, counts)
            + np.arange(len(j))
            - np.repeat(np.cumsum(counts) - counts, counts)
        )
        lo = np.maximum(l_lo[j], r_lo[k])
        hi = np.minimum(l_hi[j], r_hi[k])
        hit = (lo <= hi + slack) & (lo <= distance + TOLERANCE) & (hi >= -TOLERANCE)
        at = np.minimum(np.maximum(lo, 0.0), distance)
        left_ids, right_ids = left.ids, right.ids
        found.extend(
            Violation(pair, left_ids[big_left[jj]], right_ids[big_right[kk]], x)
            for jj, kk, x in zip(j[hit].tolist(), k[hit].tolist(), at[hit].tolist(), strict=True)
        )
    return tuple(sorted(found, key=lambda v: (v.at, v.pair)))


# --------------------------------------------------------------------------------------------
# The functions the survey replaces: they forward to it for one release.


def _deprecated(old: str, new: str) -> None:
    warnings.warn(
        f"terrainkit.classify.{old} is deprecated; use {new}", DeprecationWarning, stacklevel=3
    )


def obstacle_intervals(terrain: Terrain, robot: Robot) -> Intervals:
    """Deprecated: ``survey(terrain, robot).intervals``."""
    _deprecated("obstacle_intervals", "survey(terrain, robot).intervals")
    return survey(terrain, robot).intervals


def default_distance(terrain: Terrain, intervals: Intervals) -> float:
    """Deprecated: ``survey(terrain, robot).default_distance``."""
    _deprecated("default_distance", "survey(terrain, robot).default_distance")
    return _default_distance(terrain, intervals)


def start_conflicts(
    terrain: Terrain, robot: Robot, intervals: Intervals | None = None
) -> list[tuple[str, tuple[str | int, ...]]]:
    """Deprecated: ``survey(terrain, robot).start_conflicts`` (``intervals`` is not needed)."""
    _deprecated("start_conflicts", "survey(terrain, robot).start_conflicts")
    return list(survey(terrain, robot).start_conflicts)
