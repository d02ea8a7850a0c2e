"""Checks beyond reading: what ``terrainkit validate`` adds to the reader's problems.

The reader (:mod:`terrainkit.io`) finds everything wrong with the bytes, the JSON and the terrain
format; this module adds the checks of a dataset tool and those that need a robot:

- the JSON Schema of ``data/schema/terrain.schema.json``, where the reader found nothing
  (:mod:`terrainkit._schema`);
- identities (duplicate and missing ids), a ``crs`` member, overlapping obstacles
  (:mod:`terrainkit._overlaps`: through an STRtree, listed up to a cap and counted beyond) and
  unit heuristics beyond the reader's degree check;
- the path checks (:func:`path_problems`, from the classification: a start foot on an
  obstacle, impassable obstacles, opposite-workspace violations). ``classify``, ``plan`` and
  ``study`` judge a path with this same function, so a file gets one verdict everywhere.

Every code and its severity is in :data:`terrainkit.problems.CATALOGUE` and
``docs/validation.md``. Folders and many files are :mod:`terrainkit.datasets`; ``--fix`` is
:mod:`terrainkit.repair`.

Examples
--------
>>> from terrainkit._data import data_path
>>> validate_file(data_path("terrains", "paper-2.geojson")).valid(strict=True)
True
>>> square = {"type": "Polygon", "coordinates": [[[0, 30], [5, 30], [5, 35], [0, 30]]]}
>>> rock = {"type": "Feature", "id": "rock", "properties": {}, "geometry": square}
>>> report = validate_file({"type": "FeatureCollection", "features": [rock, rock]})
>>> [(p.code, p.severity, p.feature, p.id) for p in report.problems]
[('id-duplicate', 'error', 1, 'rock'), ('obstacle-overlap', 'warning', 1, 'rock')]
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from terrainkit._format import feature_id, features_of, id_key, is_obstacle
from terrainkit._names import WALK_CHECKS  # the walk checks' entry-point group
from terrainkit._overlaps import overlap_problems
from terrainkit._schema import (  # noqa: F401  (the fuzz tests reach the helpers here)
    _schema_errors,
    _schema_validator,
    schema_problems,
    warm_up,
)
from terrainkit.classify import Classification, survey
from terrainkit.context import MapContext
from terrainkit.errors import TerrainFileError
from terrainkit.frame import is_local_marker
from terrainkit.io import Reading, Source, internal_error
from terrainkit.problems import CATALOGUE, Problem
from terrainkit.robot import Robot, default_robot
from terrainkit.terrain import Terrain

__all__ = [
    "FileReport",
    "FixResult",
    "path_problems",
    "validate_document",
    "validate_file",
    "validate_reading",
]

#: Obstacles farther than this from the start [mm] (1 km) suggest a projected CRS.
_FAR_MM = 1.0e6
#: Obstacles whose median size is below this fraction of max_step suggest metres, not millimetres.
_TINY_FRACTION = 0.01


@dataclass(frozen=True)
class FixResult:
    """What ``--fix`` did to one file: where the copy went, what changed, what is left.

    ``written`` is False when the file could not be read as JSON at all, or the copy could not
    be written (``reason`` says why); ``remaining`` are the problems of the repaired copy.
    """

    source: str
    target: str
    written: bool
    changes: tuple[str, ...] = ()
    remaining: tuple[Problem, ...] = ()
    reason: str | None = None


@dataclass(frozen=True)
class FileReport:
    """The validation result of one file: its path and every problem found, in file order."""

    path: str
    problems: tuple[Problem, ...] = field(default=())
    fix: FixResult | None = None

    @property
    def errors(self) -> int:
        """Number of problems of severity ``error``."""
        return sum(p.severity == "error" for p in self.problems)

    @property
    def warnings(self) -> int:
        """Number of problems of severity ``warning``."""
        return sum(p.severity == "warning" for p in self.problems)

    def valid(self, strict: bool = False) -> bool:
        """No errors (and, if ``strict``, no warnings either)."""
        return not self.errors and not (strict and self.warnings)

    def to_dict(self, strict: bool = False) -> dict[str, Any]:
        """The per-file entry of ``terrainkit validate --format json``."""
        return {
            "path": self.path,
            "valid": self.valid(strict),
            "problems": [p.to_dict() for p in self.problems],
        }


def validate_file(
    source: Source,
    context: MapContext | None = None,
    distance: float | None = None,
    *,
    name: str | None = None,
    walk: bool = False,
) -> FileReport:
    """Validate one terrain source; never raises for anything it contains.

    Parameters
    ----------
    source
        A path, ``"-"``, bytes or a parsed mapping, as for :func:`terrainkit.io.read_terrain`.
    context
        The robot the path checks are for, the start pose replacing the map's start feature
        (``--start``) and the layer (:class:`~terrainkit.context.MapContext`; default: the
        bundled default robot and the map's own start).
    distance
        The walked distance D of the path checks; ``None``: the start feature's distance, else the
        classification's default (:attr:`terrainkit.classify.Survey.default_distance`).
    name
        The name of the source in the report (default: as the reader names it).
    walk
        Also run the walk checks (:func:`walk_problems`, ``--walk``).
    """
    context = MapContext() if context is None else context
    try:
        reading = context.read(source, name=name)
    except RecursionError:
        problem = Problem.of("json-invalid", "nested too deeply to be read")
        return FileReport(str(source) if name is None else name, (problem,))
    problems = validate_reading(reading, context.robot, distance, walk=walk)
    return FileReport(reading.source, tuple(problems))


def validate_document(
    data: Any, source: str, context: MapContext | None = None, distance: float | None = None
) -> list[Problem]:
    """Every problem of a parsed terrain document (see :func:`validate_file`)."""
    return list(validate_file(data, context, distance, name=source).problems)


def validate_reading(
    reading: Reading,
    robot: Robot | None = None,
    distance: float | None = None,
    *,
    walk: bool = False,
) -> list[Problem]:
    """The reader's problems of ``reading`` and those of every check beyond reading.

    The schema, identity and crs checks run on any parsed JSON; the overlap, unit and path
    checks when the reader could build the terrain. A check that fails unexpectedly becomes an
    ``internal-error`` problem naming it; the other checks still run.
    """
    robot = default_robot() if robot is None else robot
    problems = list(reading.problems)
    if not reading.parsed:
        return problems
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        # Overflowing arithmetic on absurd coordinates is reported as problems, not as warnings.
        warnings.simplefilter("ignore", RuntimeWarning)
        data, core = _document(reading), reading.problems
        stages: list[tuple[str, Callable[[], list[Problem]]]] = [
            ("the schema check", lambda: schema_problems(data, core)),
            ("the id check", lambda: _id_problems(data)),
            ("the crs check", lambda: _crs_problems(data)),
        ]
        terrain = reading.terrain
        if terrain is not None:
            built = terrain
            stages += [
                ("the overlap check", lambda: overlap_problems(built)),
                ("the unit check", lambda: _unit_problems(built, robot)),
                (
                    "terrainkit.classify",
                    lambda: path_problems(survey(built, robot).classify(distance)),
                ),
            ]
        for name, stage in stages:
            problems += _run(name, stage)
        if walk and terrain is not None and not any(p.severity == "error" for p in problems):
            problems += _run("the walk check", lambda: walk_problems(built, robot, distance))
    return problems


def walk_checks() -> dict[str, Callable[..., list[Problem]]]:
    """The registered walk checks by name (entry points of :data:`WALK_CHECKS`), loaded."""
    from importlib.metadata import entry_points

    found = sorted(entry_points(group=WALK_CHECKS), key=lambda ep: str(ep.name))
    return {ep.name: ep.load() for ep in found}


def walk_problems(terrain: Terrain, robot: Robot, distance: float | None = None) -> list[Problem]:
    """The findings of every registered walk check (``check(terrain, robot, distance)``):
    whether the walker gets through the map's path. ``[]`` when no check is registered
    (:func:`walk_checks`; ``terrainkit validate --walk`` refuses to run then)."""
    found: list[Problem] = []
    for check in walk_checks().values():
        found += check(terrain, robot, distance)
    return found


def _run(name: str, stage: Callable[[], list[Problem]]) -> list[Problem]:
    try:
        return stage()
    except RecursionError:
        return [Problem.of("json-invalid", "nested too deeply to be checked")]
    except TerrainFileError as exc:  # the map's path cannot carry this robot (path-bend)
        code = exc.code if exc.code in CATALOGUE else "internal-error"
        return [Problem(code, "error", exc.reason, exc.feature, exc.feature_id)]
    except Exception as exc:  # reported as internal-error, never raised: the run goes on
        return [internal_error(exc, name)]


def _document(reading: Reading) -> Any:
    """The parsed JSON of ``reading``: the reader's, when it kept it (small files). Else bytes
    the reader found nothing wrong with (no problem at all: UTF-8 without a byte-order mark,
    strict JSON without repeated keys) are standard JSON, which :func:`json.loads` parses to
    the same values in C, at half the cost of the reader's own parser, whose work is reporting
    problems (a large map's reading parses its JSON only when asked)."""
    if "data" in vars(reading):  # parsed already; the reader does not modify it
        return reading.data
    if not reading.problems and reading.raw is not None:
        try:
            return json.loads(reading.raw)
        except (ValueError, RecursionError):  # what the reader's parser says of it, then
            pass
    return reading.data


def _id_problems(data: Any) -> list[Problem]:
    problems = []
    first: dict[Any, int] = {}
    for index, feature, properties in features_of(data):
        fid = feature_id(feature, properties)
        if fid is None:
            if is_obstacle(feature, properties):
                problems.append(
                    Problem.of(
                        "id-missing",
                        "obstacle has no id (neither the Feature's id nor properties.id); it is "
                        f"known by its index {index}, which changes when features are reordered",
                        index,
                        index,
                    )
                )
            fid = index  # the index is then its identity, and may clash with an explicit id
        key = id_key(fid)
        if key is None:
            continue  # id-invalid, reported by the reader
        if key in first:
            problems.append(
                Problem.of(
                    "id-duplicate",
                    f"id {json.dumps(fid)} is also the id of feature {first[key]}; records and "
                    "violations name obstacles by id",
                    index,
                    fid,
                )
            )
        else:
            first[key] = index
    return problems


def _crs_problems(data: Any) -> list[Problem]:
    if not isinstance(data, dict) or "crs" not in data:
        return []
    if is_local_marker(data["crs"]):  # terrainkit's own local-frame CRS (docs/gis.md)
        return []
    crs = json.dumps(data["crs"])
    crs = crs if len(crs) <= 60 else crs[:57] + "..."
    return [
        Problem.of(
            "crs-member",
            f'has a "crs" member ({crs}): RFC 7946 removed it; terrainkit and GDAL read it '
            "(docs/gis.md), other GeoJSON readers take the coordinates for WGS84 degrees",
        )
    ]


def _unit_problems(terrain: Terrain, robot: Robot) -> list[Problem]:
    geometries = terrain.geometries
    if not len(geometries):
        return []
    problems = []
    bounds = shapely.bounds(geometries)
    sizes = np.maximum(bounds[:, 2] - bounds[:, 0], bounds[:, 3] - bounds[:, 1])
    median = _median(sizes)
    if median < robot.max_step * _TINY_FRACTION:
        problems.append(
            Problem.of(
                "units-tiny",
                f"obstacles are a median {median:.3g} units across, under 1/100 of max_step "
                f"({robot.max_step:g} mm): the coordinates look like metres or another unit, "
                "not millimetres",
            )
        )
    start = shapely.points(terrain.start.x, terrain.start.y)
    far = shapely.distance(start, geometries)
    worst = int(np.argmax(far))
    if far[worst] > _FAR_MM:
        problems.append(
            Problem.of(
                "units-far",
                f"the obstacle lies {far[worst]:.3g} mm from the start, more than 1 km: the "
                "coordinates look like a projected CRS (e.g. UTM metres), not a local "
                "millimetre frame",
                terrain.indices[worst],
                terrain.ids[worst],
            )
        )
    return problems


def _median(values: np.ndarray) -> float:
    """``float(np.median(values))`` of a few sizes (>= 0, never -0.0), without NumPy's
    machinery for many (and its import of ``numpy.ma``): the middle value, or the mean of the
    middle two."""
    ordered = sorted(values.tolist())
    if not ordered or any(v != v for v in ordered):  # NaN: NumPy's answer
        return float(np.median(values))
    middle = len(ordered) // 2
    if len(ordered) % 2:
        return float(ordered[middle])
    return (ordered[middle - 1] + ordered[middle]) / 2


def path_problems(result: Classification) -> list[Problem]:
    """The path findings of a classification (:attr:`Classification.findings
    <terrainkit.classify.Classification.findings>`, the one verdict): a start foot on an
    obstacle, a path section that misses the map, impassable obstacles and opposite-workspace
    violations (all errors).

    ``classify``, ``validate``, ``plan`` and ``study`` judge a terrain's path with this function.

    Examples
    --------
    >>> from terrainkit import load_robot, load_terrain
    >>> from terrainkit._data import data_path
    >>> terrain = load_terrain(data_path("terrains", "paper-3.geojson"))
    >>> path_problems(survey(terrain, load_robot()).classify())
    []
    """
    return list(result.findings)
