"""Dataset validation: every problem of every terrain file, with stable codes.

This is ``terrainkit validate``.

The structural checks are the core's: :func:`terrainkit.terrain.read_terrain` reports every
problem of a parsed document (codes such as ``ring-unclosed`` or ``geometry-invalid``), and the path
checks come from :mod:`terrainkit.classify` (impassable obstacles, opposite-workspace violations and
:func:`~terrainkit.classify.start_conflicts`). This module adds what only a dataset tool needs:
the bytes and JSON layer (encodings, byte-order marks, duplicate keys, NaN tokens), the JSON
Schema of ``data/schema/terrain.schema.json``, identities (duplicate and missing ids), overlapping
obstacles and unit heuristics beyond the core's degree check. Every check is listed in
:data:`CHECKS` and in ``docs/validation.md``.

Examples
--------
>>> from terrainkit._data import data_path
>>> report = validate_file(data_path("terrains", "paper-2.geojson"))
>>> report.valid(), [(p.code, p.severity, p.feature, p.id) for p in report.problems]
(True, [('obstacle-overlap', 'warning', 16, 'off-lane-2')])
"""

from __future__ import annotations

import codecs
import json
import math
import os
import re
import sys
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import lru_cache, partial
from pathlib import Path
from typing import Any, Literal

import numpy as np
import shapely

from terrainkit._data import data_path
from terrainkit.classify import classify, obstacle_intervals, start_conflicts
from terrainkit.errors import ParameterError
from terrainkit.robot import Robot, default_robot
from terrainkit.terrain import Problem, Terrain, read_terrain

__all__ = [
    "CHECKS",
    "Check",
    "FileReport",
    "FixResult",
    "find_terrain_files",
    "fix_file",
    "fix_targets",
    "repair_document",
    "validate_document",
    "validate_file",
    "validate_paths",
]

Severity = Literal["error", "warning"]

#: File name patterns searched in folders; ``*.schema.json`` files (JSON Schemas) are skipped.
PATTERNS: tuple[str, ...] = ("*.geojson", "*.json")

#: Obstacles farther than this from the start [mm] (1 km) suggest a projected CRS.
_FAR_MM = 1.0e6
#: Obstacles whose median size is below this fraction of max_step suggest metres, not millimetres.
_TINY_FRACTION = 0.01
#: Overlaps smaller than this fraction of the smaller obstacle's area are numerical noise.
_OVERLAP_FRACTION = 1e-9


@dataclass(frozen=True)
class Check:
    """One check of ``terrainkit validate``: its stable code, severity and who performs it."""

    code: str
    severity: Severity
    summary: str
    by: Literal["core", "validate"]


def _checks(*rows: tuple[str, Severity, str, str]) -> dict[str, Check]:
    return {code: Check(code, sev, summary, by) for code, sev, summary, by in rows}  # type: ignore[arg-type]


#: Every code ``terrainkit validate`` can report (documented in ``docs/validation.md``).
CHECKS: dict[str, Check] = _checks(
    # bytes and JSON
    ("file-missing", "error", "the file does not exist", "validate"),
    ("file-unreadable", "error", "the file cannot be read (a folder, no permission)", "validate"),
    ("file-empty", "error", "the file is empty or only whitespace", "validate"),
    ("file-encoding", "error", "the bytes are not UTF-8 (UTF-16, Latin-1, ...)", "validate"),
    ("encoding-bom", "warning", "a UTF-8 byte-order mark, which RFC 8259 forbids", "validate"),
    ("json-invalid", "error", "not JSON (syntax error, or nested too deeply)", "validate"),
    ("json-nonstandard", "error", "NaN or Infinity tokens, which are not JSON", "validate"),
    ("json-duplicate-key", "warning", "an object repeats a key (the last one wins)", "validate"),
    ("schema", "error", "breaks the terrain JSON Schema where the core found nothing", "validate"),
    # structure (terrainkit.terrain.read_terrain)
    ("not-feature-collection", "error", "the top level is not a FeatureCollection", "core"),
    ("features-invalid", "error", '"features" is not a list', "core"),
    ("feature-invalid", "error", "a member of features is not a Feature", "core"),
    ("properties-invalid", "error", '"properties" is neither an object nor null', "core"),
    ("id-invalid", "error", "an id that is neither a string nor a number", "core"),
    ("geometry-missing", "warning", "a feature without geometry (ignored)", "core"),
    ("geometry-type-unknown", "error", "a geometry type GeoJSON does not have", "core"),
    ("geometry-empty", "error", "a polygon or MultiPolygon without rings", "core"),
    ("geometry-invalid", "error", "a polygon shapely finds invalid, with reason and place", "core"),
    ("kind-unknown", "error", "a kind other than obstacle, start, lane", "core"),
    ("kind-geometry", "error", "a start that is not a Point, an obstacle not polygonal", "core"),
    ("coordinates-invalid", "error", "positions that are not lists of 2 or 3 numbers", "core"),
    ("coordinates-nonfinite", "error", "NaN or infinite coordinates", "core"),
    ("ring-too-short", "error", "a ring of fewer than 4 positions", "core"),
    ("ring-unclosed", "error", "a ring whose last position is not its first", "core"),
    ("height-invalid", "error", "a height that is not a finite number", "core"),
    ("heading-invalid", "error", "a start heading that is not a finite number", "core"),
    ("distance-invalid", "error", "a start distance that is not a finite number >= 0", "core"),
    ("start-multiple", "error", "more than one start feature", "core"),
    ("units-degrees", "error", "the whole map looks like longitude/latitude degrees", "core"),
    # dataset checks
    ("id-duplicate", "error", "two features share an id", "validate"),
    ("id-missing", "warning", "an obstacle without id (known by its index only)", "validate"),
    ("obstacle-overlap", "warning", "two obstacles overlap (area > 0)", "validate"),
    ("units-tiny", "warning", "obstacles far smaller than a step: metres, not mm?", "validate"),
    (
        "units-far",
        "warning",
        "obstacles over 1 km from the start: a projected CRS?",
        "validate",
    ),
    ("crs-member", "warning", 'a "crs" member: coordinates must be local millimetres', "validate"),
    # the path, for the robot and distance (terrainkit.classify)
    ("start-on-obstacle", "error", "a foot of the start pose stands on an obstacle", "validate"),
    ("impassable-on-path", "error", "an obstacle on the path over max_crossing long", "validate"),
    (
        "opposite-workspace",
        "error",
        "large obstacles in both LWs of a pair at once",
        "validate",
    ),
    ("internal-error", "error", "terrainkit itself failed on this file (a bug)", "validate"),
)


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
            "problems": [_problem_dict(p) for p in self.problems],
        }


def _problem_dict(problem: Problem) -> dict[str, Any]:
    return {
        "code": problem.code,
        "severity": problem.severity,
        "message": problem.message,
        "feature": problem.feature,
        "id": problem.id,
    }


# --------------------------------------------------------------------------------------------
# Files


def find_terrain_files(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """The terrain files named by ``paths``: files as given, folders searched recursively.

    Folders yield ``*.geojson`` and ``*.json`` files (not ``*.schema.json``), sorted, without
    duplicates; the order is the order of ``paths``.

    Raises
    ------
    ParameterError
        A path that does not exist.
    """
    found: dict[Path, None] = {}
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            # Dangling links are kept (and reported as file-missing); folders are not files.
            matches = {
                p
                for pattern in PATTERNS
                for p in path.rglob(pattern)
                if p.is_file() or (p.is_symlink() and not p.exists())
            }
            for match in sorted(matches):
                if not match.name.endswith(".schema.json"):
                    found.setdefault(match)
        elif path.exists() or path.is_symlink():
            found.setdefault(path)
        else:
            raise ParameterError(f"{path}: no such file or folder")
    return list(found)


def validate_file(
    path: str | os.PathLike[str], robot: Robot | None = None, distance: float | None = None
) -> FileReport:
    """Validate one terrain file; never raises for anything the file contains.

    Parameters
    ----------
    path
        The file.
    robot
        The robot the path checks are for (default: the bundled default robot).
    distance
        The walked distance D of the path checks; ``None``: the start feature's distance, else the
        classification's default (:func:`terrainkit.classify.default_distance`).
    """
    source = str(path)
    robot = default_robot() if robot is None else robot
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        return FileReport(source, (Problem("file-missing", "error", "no such file"),))
    except IsADirectoryError:
        problem = Problem("file-unreadable", "error", "is a directory, not a terrain file")
        return FileReport(source, (problem,))
    except OSError as exc:
        problem = Problem("file-unreadable", "error", f"cannot read: {exc.strerror or exc}")
        return FileReport(source, (problem,))
    return FileReport(source, tuple(validate_bytes(raw, source, robot, distance)))


def validate_bytes(
    raw: bytes, source: str, robot: Robot | None = None, distance: float | None = None
) -> list[Problem]:
    """Every problem of a terrain file's bytes (decoding, JSON, then :func:`validate_document`)."""
    robot = default_robot() if robot is None else robot
    try:
        problems, data = _decode(raw)
        if data is _UNREADABLE:
            return problems
        return problems + validate_document(data, source, robot, distance)
    except Exception as exc:  # one broken file must never stop the others
        return [_internal(exc, "terrainkit.validate")]


def _internal(exc: BaseException, where: str) -> Problem:
    return Problem(
        "internal-error",
        "error",
        f"terrainkit failed in {where} ({type(exc).__name__}: {exc}); "
        "please report it with the file",
    )


_UNREADABLE = object()

_BOMS: tuple[tuple[bytes, str, str], ...] = (
    (codecs.BOM_UTF32_LE, "utf-32-le", "UTF-32 LE"),
    (codecs.BOM_UTF32_BE, "utf-32-be", "UTF-32 BE"),
    (codecs.BOM_UTF16_LE, "utf-16-le", "UTF-16 LE"),
    (codecs.BOM_UTF16_BE, "utf-16-be", "UTF-16 BE"),
)


def _guess_encoding(raw: bytes) -> tuple[str, str]:
    """``(codec, name)`` a non-UTF-8 file most likely uses, to go on checking what it says."""
    for bom, codec, name in _BOMS:
        if raw.startswith(bom):
            return codec, name
    # JSON text starts with ASCII, so UTF-16 without a BOM shows a zero byte next to it.
    if len(raw) >= 2 and raw[0] and not raw[1]:
        return "utf-16-le", "UTF-16 LE"
    if len(raw) >= 2 and not raw[0] and raw[1]:
        return "utf-16-be", "UTF-16 BE"
    return "latin-1", "Latin-1 (or another 8-bit code page)"


_HUGE_INT = re.compile(r"\d{309}")


def _parse_int(digits: str) -> int | float:
    if len(digits.lstrip("-")) < 309:
        return int(digits)
    value = math.inf if len(digits.lstrip("-")) > 400 else int(digits)
    if isinstance(value, int) and abs(value) <= sys.float_info.max:
        return value
    return -math.inf if digits.startswith("-") else math.inf


def _decode(raw: bytes) -> tuple[list[Problem], Any]:
    """Bytes -> parsed JSON, with the problems found on the way (the data may still be read)."""
    problems: list[Problem] = []
    if not raw.strip():
        return [Problem("file-empty", "error", "file is empty")], _UNREADABLE
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        codec, name = _guess_encoding(raw)
        problems.append(
            Problem(
                "file-encoding",
                "error",
                f"not UTF-8 text (byte {exc.start}: {exc.reason}); it looks like {name}, "
                "but GeoJSON files are UTF-8 (RFC 8259); the rest was checked as decoded "
                f"from {name}",
            )
        )
        try:
            text = raw.decode(codec)
        except UnicodeDecodeError:
            text = raw.decode("latin-1", errors="replace")
    if text.startswith("\ufeff"):
        text = text[1:]
        if not problems:
            problems.append(
                Problem(
                    "encoding-bom",
                    "warning",
                    "starts with a UTF-8 byte-order mark; JSON text must not (RFC 8259), and "
                    "some readers refuse it",
                )
            )
    duplicates: list[tuple[int, str]] = []
    constants: list[str] = []

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        obj = dict(items)
        if len(obj) != len(items):
            seen: set[str] = set()
            for key, _ in items:
                if key in seen:
                    duplicates.append((id(obj), key))
                seen.add(key)
        return obj

    def constant(name: str) -> float:
        constants.append(name)
        return float(name)

    # Integers beyond a double's range (or beyond Python's 4300-digit limit) are read as
    # infinite, so the structural checks report them where they are as non-finite numbers.
    parse_int = _parse_int if _HUGE_INT.search(text) else None
    try:
        data = json.loads(
            text, object_pairs_hook=pairs, parse_constant=constant, parse_int=parse_int
        )
    except json.JSONDecodeError as exc:
        problems.append(
            Problem(
                "json-invalid",
                "error",
                f"not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}",
            )
        )
        return problems, _UNREADABLE
    except RecursionError:
        problems.append(Problem("json-invalid", "error", "not valid JSON: nested too deeply"))
        return problems, _UNREADABLE
    if constants:
        names = ", ".join(sorted(set(constants)))
        problems.append(
            Problem(
                "json-nonstandard",
                "error",
                f"uses {names} ({_times(len(constants))}), which is not JSON (RFC 8259); "
                "other readers refuse the file",
            )
        )
    if duplicates:
        problems.extend(_duplicate_key_problems(data, duplicates))
    return problems, data


def _times(n: int) -> str:
    return "once" if n == 1 else f"{n} times"


def _duplicate_key_problems(data: Any, duplicates: list[tuple[int, str]]) -> list[Problem]:
    owner: dict[int, int] = {}
    features = data.get("features") if isinstance(data, dict) else None
    if isinstance(features, list):
        for index, feature in enumerate(features):
            stack = [feature]
            while stack:
                obj = stack.pop()
                if isinstance(obj, dict):
                    owner.setdefault(id(obj), index)
                    stack.extend(v for v in obj.values() if isinstance(v, dict))
    problems = []
    for obj_id, key in duplicates:
        index = owner.get(obj_id)
        problems.append(
            Problem(
                "json-duplicate-key",
                "warning",
                f"key {json.dumps(key)} appears more than once in an object; readers keep "
                "different ones (terrainkit keeps the last)",
                index,
            )
        )
    return sorted(problems, key=lambda p: (p.feature is None, p.feature or 0))


# --------------------------------------------------------------------------------------------
# Documents


@lru_cache(maxsize=3)
def _schema_validator(part: str = "document") -> Any:
    """The terrain schema's validator: of a whole ``document``, of one ``feature``, or of the
    ``features`` list as a whole (without its items)."""
    import jsonschema  # imported on first use: validation is the only user

    schema = json.loads(data_path("schema", "terrain.schema.json").read_text("utf-8"))
    base = {key: schema[key] for key in ("$schema", "$defs")}
    if part == "feature":
        schema = base | {"$ref": "#/$defs/feature"}
    elif part == "features":  # what the schema says of the list as a whole (one start at most)
        features = schema["properties"]["features"]
        schema = base | {key: value for key, value in features.items() if key != "items"}
    return jsonschema.Draft202012Validator(schema)


#: Signatures of features known to be valid under the schema (per process, bounded).
_VALID_FEATURES: dict[Any, None] = {}
_VALID_FEATURES_MAX = 4096


def _signature(value: Any, key: Any = None) -> Any:
    """What the schema can see of a value: its structure, types, array lengths, number signs
    and the strings of ``type`` and ``kind`` members (the only strings it constrains)."""
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, int | float):
        sign = "nan" if value != value else (value > 0) - (value < 0)
        return (type(value).__name__, sign, math.isinf(value) if sign != "nan" else False)
    if isinstance(value, str):
        return value if key in ("type", "kind") else ("str",)
    if isinstance(value, list):
        return ("list", tuple(_signature(item) for item in value))
    if isinstance(value, dict):
        return ("dict", tuple(sorted((k, _signature(v, k)) for k, v in value.items())))
    return ("other", type(value).__name__)


def _schema_errors(
    data: Any, covered: set[int | None], vetted: bool = True
) -> Iterator[tuple[list[Any], str, str]]:
    """``(path, message, keyword)`` of every schema error outside the ``covered`` features.

    Features are checked one by one, and a feature whose :func:`_signature` has passed before
    is not walked again: datasets repeat a handful of feature shapes thousands of times.
    ``vetted``: the core has read every feature (so :func:`_skeleton` may skip coordinates).
    """
    skeleton = _skeleton(data, covered) if vetted else data
    if not isinstance(skeleton, dict) or not isinstance(skeleton.get("features"), list):
        for error in _schema_validator().iter_errors(skeleton):
            yield list(error.absolute_path), error.message, str(error.validator)
        return
    for error in _schema_validator().iter_errors({**skeleton, "features": []}):
        yield list(error.absolute_path), error.message, str(error.validator)
    for error in _schema_validator("features").iter_errors(data["features"]):
        yield ["features", *error.absolute_path], error.message, str(error.validator)
    feature_validator = _schema_validator("feature")
    for index, feature in enumerate(skeleton["features"]):
        if index in covered:
            continue
        signature = _signature(feature)
        if signature in _VALID_FEATURES:
            continue
        errors = list(feature_validator.iter_errors(feature))
        if not errors and len(_VALID_FEATURES) < _VALID_FEATURES_MAX:
            _VALID_FEATURES[signature] = None
        for error in errors:
            yield ["features", index, *error.absolute_path], error.message, str(error.validator)


def validate_document(
    data: Any, source: str, robot: Robot | None = None, distance: float | None = None
) -> list[Problem]:
    """Every problem of a parsed terrain document, in feature order within each stage.

    The core reads the document (:func:`terrainkit.terrain.read_terrain`); the schema, identity,
    overlap and unit checks come next; the path checks (:mod:`terrainkit.classify`) run when the
    core could build the terrain. A stage that fails unexpectedly becomes an ``internal-error``
    problem naming it; the other stages still run.
    """
    robot = default_robot() if robot is None else robot
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        # Overflowing arithmetic on absurd coordinates is reported as problems, not as warnings.
        warnings.simplefilter("ignore", RuntimeWarning)
        return _validate_document(data, source, robot, distance)


def _validate_document(
    data: Any, source: str, robot: Robot, distance: float | None
) -> list[Problem]:
    problems: list[Problem] = []
    terrain: Terrain | None = None
    core: list[Problem] = []

    def read() -> list[Problem]:
        nonlocal terrain, core
        terrain, core = read_terrain(data, source)
        return list(core)

    stages: list[tuple[str, Callable[[], list[Problem]]]] = [
        ("terrainkit.terrain.read_terrain", read),
        ("the schema check", lambda: _schema_problems(data, core)),
        ("the id check", lambda: _id_problems(data)),
        ("the crs check", lambda: _crs_problems(data)),
    ]
    for name, stage in stages:
        problems += _run(name, stage)
    if terrain is not None:
        built = terrain
        problems += _run("the overlap check", lambda: _overlap_problems(built))
        problems += _run("the unit check", lambda: _unit_problems(built, robot))
        problems += _run("terrainkit.classify", lambda: _path_problems(built, robot, distance))
    return problems


def _run(name: str, stage: Callable[[], list[Problem]]) -> list[Problem]:
    try:
        return stage()
    except RecursionError:
        return [Problem("json-invalid", "error", "nested too deeply to be checked")]
    except Exception as exc:  # reported as internal-error, never raised: the run goes on
        return [_internal(exc, name)]


def _schema_problems(data: Any, core: Sequence[Problem]) -> list[Problem]:
    """Schema errors the core has not already reported (the core's messages are more precise)."""
    covered = {p.feature for p in core if p.severity == "error" or p.code == "geometry-missing"}
    top_level = any(p.feature is None and p.severity == "error" for p in core)
    problems = []
    # The core reads no feature of a document it refuses at the top level.
    vetted = not any(p.code in _UNREAD_CODES for p in core)
    # The schema's "at most one start" is the core's start-multiple, which names the feature.
    starts_reported = any(p.code == "start-multiple" for p in core)
    for where, text, keyword in _schema_errors(data, covered, vetted):
        feature = where[1] if len(where) > 1 and where[0] == "features" else None
        if (feature is None and top_level) or (feature is not None and feature in covered):
            continue
        if starts_reported and where == ["features"] and keyword == "maxContains":
            continue
        pointer = "/" + "/".join(str(p) for p in where)
        message = text if len(text) <= 120 else text[:117] + "..."
        problems.append(Problem("schema", "error", f"at {pointer}: {message}", feature))
    return sorted(problems, key=lambda p: (p.feature is None, p.feature or 0, p.message))


_UNREAD_CODES = ("not-feature-collection", "features-invalid")
_STAND_IN = {"type": "Feature", "geometry": None, "properties": {"kind": "lane"}}
_PLACEHOLDER = {
    "Point": [0.0, 0.0],
    "Polygon": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]],
    "MultiPolygon": [[[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]]],
}


def _skeleton(data: Any, covered: set[int | None]) -> Any:
    """What the schema still has to look at, with the same JSON pointers as ``data``.

    Features the core reported are replaced by a valid stand-in (their schema errors would be
    dropped anyway), and the coordinates of obstacles and starts the core accepted by a valid
    placeholder: the core's coordinate rules include the schema's, and walking every position
    through the schema was three quarters of the time validation took.
    """
    if not isinstance(data, dict) or not isinstance(data.get("features"), list):
        return data
    features = []
    for index, feature in enumerate(data["features"]):
        if index in covered:
            features.append(_STAND_IN)
            continue
        geometry = feature.get("geometry") if isinstance(feature, dict) else None
        properties = feature.get("properties") if isinstance(feature, dict) else None
        lane = isinstance(properties, dict) and properties.get("kind") == "lane"
        gtype = geometry.get("type") if isinstance(geometry, dict) else None
        if lane or not isinstance(gtype, str) or gtype not in _PLACEHOLDER:
            features.append(feature)
            continue
        geometry = {**geometry, "coordinates": _PLACEHOLDER[gtype]}
        features.append({**feature, "geometry": geometry})
    return {**data, "features": features}


def _features(data: Any) -> list[tuple[int, dict[str, Any], dict[str, Any]]]:
    """``(index, feature, properties)`` of every Feature object (others are the core's concern)."""
    features = data.get("features") if isinstance(data, dict) else None
    if not isinstance(features, list):
        return []
    rows = []
    for index, feature in enumerate(features):
        if isinstance(feature, dict) and feature.get("type") == "Feature":
            properties = feature.get("properties")
            rows.append((index, feature, properties if isinstance(properties, dict) else {}))
    return rows


def _is_obstacle(feature: dict[str, Any], properties: dict[str, Any]) -> bool:
    geometry = feature.get("geometry")
    gtype = geometry.get("type") if isinstance(geometry, dict) else None
    default = "obstacle" if gtype in ("Polygon", "MultiPolygon") else None
    return properties.get("kind", default) == "obstacle"


def _explicit_id(feature: dict[str, Any], properties: dict[str, Any]) -> Any:
    """The feature's identity by the terrain format's rule (None when it has no id)."""
    if "id" in feature:
        return feature["id"]
    return properties.get("id")


def _id_problems(data: Any) -> list[Problem]:
    problems = []
    first: dict[Any, int] = {}
    for index, feature, properties in _features(data):
        fid = _explicit_id(feature, properties)
        if fid is None:
            if _is_obstacle(feature, properties):
                problems.append(
                    Problem(
                        "id-missing",
                        "warning",
                        "obstacle has no id (neither the Feature's id nor properties.id); it is "
                        f"known by its index {index}, which changes when features are reordered",
                        index,
                        index,
                    )
                )
            fid = index  # the index is then its identity, and may clash with an explicit id
        if not _hashable_id(fid):
            continue  # id-invalid, reported by the core
        key = (str(fid),) if isinstance(fid, str) else (float(fid),)
        if key in first:
            problems.append(
                Problem(
                    "id-duplicate",
                    "error",
                    f"id {json.dumps(fid)} is also the id of feature {first[key]}; records and "
                    "violations name obstacles by id",
                    index,
                    fid,
                )
            )
        else:
            first[key] = index
    return problems


def _hashable_id(value: Any) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, float):
        return math.isfinite(value)
    return isinstance(value, str | int)


def _crs_problems(data: Any) -> list[Problem]:
    if not isinstance(data, dict) or "crs" not in data:
        return []
    crs = json.dumps(data["crs"])
    crs = crs if len(crs) <= 60 else crs[:57] + "..."
    return [
        Problem(
            "crs-member",
            "warning",
            f'has a "crs" member ({crs}): RFC 7946 removed it, and terrainkit reads every file '
            "as planar millimetres in a local frame, whatever it says",
        )
    ]


def _overlap_problems(terrain: Terrain) -> list[Problem]:
    geometries = terrain.geometries
    if len(geometries) < 2:
        return []
    tree = shapely.STRtree(geometries)
    left, right = tree.query(geometries, predicate="intersects")
    keep = left < right
    left, right = left[keep], right[keep]
    if not len(left):
        return []
    areas = shapely.area(shapely.intersection(geometries[left], geometries[right]))
    smaller = np.minimum(shapely.area(geometries[left]), shapely.area(geometries[right]))
    overlapping = areas > smaller * _OVERLAP_FRACTION
    problems = []
    for i, j, area in zip(left[overlapping], right[overlapping], areas[overlapping], strict=True):
        a_index, b_index = terrain.indices[i], terrain.indices[j]
        problems.append(
            Problem(
                "obstacle-overlap",
                "warning",
                f"overlaps obstacle {_name(terrain.ids[i], a_index)} by {area:.4g} mm²; the "
                "classification merges them, but a dataset usually means one of them",
                b_index,
                terrain.ids[j],
            )
        )
    return sorted(problems, key=lambda p: (p.feature, p.message))


def _name(fid: Any, index: int) -> str:
    return f"feature {index}" if fid == index else f"{json.dumps(fid)} (feature {index})"


def _unit_problems(terrain: Terrain, robot: Robot) -> list[Problem]:
    geometries = terrain.geometries
    if not len(geometries):
        return []
    problems = []
    bounds = shapely.bounds(geometries)
    sizes = np.maximum(bounds[:, 2] - bounds[:, 0], bounds[:, 3] - bounds[:, 1])
    median = float(np.median(sizes))
    if median < robot.max_step * _TINY_FRACTION:
        problems.append(
            Problem(
                "units-tiny",
                "warning",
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
            Problem(
                "units-far",
                "warning",
                f"the obstacle lies {far[worst]:.3g} mm from the start, more than 1 km: the "
                "coordinates look like a projected CRS (e.g. UTM metres), not a local "
                "millimetre frame",
                terrain.indices[worst],
                terrain.ids[worst],
            )
        )
    return problems


def _path_problems(terrain: Terrain, robot: Robot, distance: float | None) -> list[Problem]:
    intervals = obstacle_intervals(terrain, robot)
    result = classify(terrain, robot, distance, intervals=intervals)
    index_of: dict[Any, int] = {}
    for fid, index in zip(terrain.ids, terrain.indices, strict=True):
        index_of.setdefault(fid, index)
    problems = []
    for leg, ids in start_conflicts(terrain, robot, intervals):
        rear, _ = robot.workspace(int(leg[1]) - 1)
        problems.append(
            Problem(
                "start-on-obstacle",
                "error",
                f"the start pose puts the foot of leg {leg} (u = {rear:g}, the rear of its "
                f"workspace) on obstacle {_names(ids)}",
                index_of.get(ids[0]),
                ids[0],
            )
        )
    records = result.records
    impassable = records["class"].to_numpy() == "impassable"
    for row in records[impassable].to_dict("records") if impassable.any() else ():
        ids = tuple(row["ids"])
        problems.append(
            Problem(
                "impassable-on-path",
                "error",
                f"impassable obstacle {_names(ids)} on the {row['side']} side within distance "
                f"{result.distance:g}: {row['length']:g} mm along the path (u {row['u_start']:g} "
                f"to {row['u_end']:g}), longer than max_crossing ({robot.max_crossing:g})",
                row["features"][0],
                ids[0],
            )
        )
    for violation in result.violations:
        problems.append(
            Problem(
                "opposite-workspace",
                "error",
                f"large obstacles {_names(violation.left)} (left) and "
                f"{_names(violation.right)} (right) are in the workspaces of both legs of pair "
                f"{violation.pair} at trunk position u = {violation.at:g}, within distance "
                f"{result.distance:g}",
                index_of.get(violation.left[0]),
                violation.left[0],
            )
        )
    return problems


def _names(ids: Sequence[Any]) -> str:
    return " + ".join(json.dumps(i) for i in ids)


# --------------------------------------------------------------------------------------------
# Many files


def _validate_one(
    item: tuple[Path, Path | None], robot: Robot, distance: float | None
) -> FileReport:
    path, fix_target = item
    try:
        report = validate_file(path, robot, distance)
        if fix_target is not None:
            fix = fix_file(path, fix_target, robot, distance)
            report = FileReport(report.path, report.problems, fix)
        return report
    except Exception as exc:  # one broken file never stops the others
        return FileReport(str(path), (_internal(exc, "terrainkit.validate"),))


def validate_paths(
    paths: Sequence[str | os.PathLike[str]],
    robot: Robot | None = None,
    distance: float | None = None,
    *,
    jobs: int | None = None,
    fix_to: dict[Path, Path] | None = None,
) -> Iterator[FileReport]:
    """Validate files, in the order given, in parallel when there are many.

    Parameters
    ----------
    paths
        Files (see :func:`find_terrain_files` to expand folders).
    robot, distance
        As for :func:`validate_file`.
    jobs
        Worker processes; ``None`` or 0: one per CPU when there are at least 64 files, else 1.
        The reports always come back in the order of ``paths``.
    fix_to
        Also write a repaired copy of each file to ``fix_to[path]`` (see :func:`fix_file` and
        :func:`fix_targets`); each report then carries its :class:`FixResult`.
    """
    robot = default_robot() if robot is None else robot
    files = [Path(p) for p in paths]
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 0):
        raise ParameterError(f"The 'jobs' parameter must be an int >= 0. Got {jobs!r} instead.")
    workers = jobs or ((os.cpu_count() or 1) if len(files) >= 64 else 1)
    workers = min(workers, max(1, len(files)))
    items = [(f, None if fix_to is None else fix_to[f]) for f in files]
    one = partial(_validate_one, robot=robot, distance=distance)
    if workers == 1:
        yield from map(one, items)
        return
    chunk = max(1, min(64, len(items) // (workers * 8)))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        yield from pool.map(one, items, chunksize=chunk)


# --------------------------------------------------------------------------------------------
# Repair


@dataclass(frozen=True)
class FixResult:
    """What ``--fix`` did to one file: where the copy went, what changed, what is left.

    ``written`` is False when the file could not be read as JSON at all (``reason`` says why);
    ``remaining`` are the problems of the repaired copy.
    """

    source: str
    target: str
    written: bool
    changes: tuple[str, ...] = ()
    remaining: tuple[Problem, ...] = ()
    reason: str | None = None


def fix_targets(files: Sequence[Path], outdir: str | os.PathLike[str]) -> dict[Path, Path]:
    """Where ``--fix OUTDIR`` writes each file: its path relative to the inputs' common folder.

    Raises
    ------
    ParameterError
        When a copy would land on an input file (inputs are never modified).
    """
    if not files:
        return {}
    resolved = [f.resolve() for f in files]
    root = Path(os.path.commonpath([r.parent for r in resolved]))
    out = Path(outdir)
    targets = {f: out / r.relative_to(root) for f, r in zip(files, resolved, strict=True)}
    inputs = set(resolved)
    for source, target in targets.items():
        if target.resolve() in inputs:
            raise ParameterError(
                f"--fix {outdir}: the repaired copy of {source} would overwrite an input file; "
                "choose an output folder outside the inputs' folder"
            )
    return targets


def fix_file(
    path: str | os.PathLike[str],
    target: str | os.PathLike[str],
    robot: Robot | None = None,
    distance: float | None = None,
) -> FixResult:
    """Write a repaired copy of ``path`` to ``target`` (never touching ``path``).

    Repairs: re-encoded as UTF-8 without byte-order mark; unclosed rings closed; invalid polygons
    made valid (:func:`shapely.make_valid`, polygonal parts only); degenerate rings dropped;
    obstacles sharing an id merged into one; exact duplicate features removed. A file that needs
    none of these is copied byte for byte.
    """
    from terrainkit._io import write_atomic

    source = str(path)
    robot = default_robot() if robot is None else robot
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        return FixResult(source, str(target), False, reason=f"cannot read: {exc}")
    problems, data = _decode(raw)
    if data is _UNREADABLE:
        return FixResult(source, str(target), False, reason=problems[0].message)
    changes = _decode_changes(raw, problems)
    repaired, repairs = repair_document(data)
    changes += repairs
    if changes:
        out = json.dumps(repaired, ensure_ascii=False, indent=1) + "\n"
        write_atomic(target, out)
        remaining = validate_bytes(out.encode("utf-8"), str(target), robot, distance)
    else:
        write_atomic(target, raw)
        remaining = [p for p in validate_bytes(raw, str(target), robot, distance)]
    return FixResult(source, str(target), True, tuple(changes), tuple(remaining))


def _decode_changes(raw: bytes, problems: Sequence[Problem]) -> list[str]:
    changes = []
    for problem in problems:
        if problem.code == "file-encoding":
            changes.append(f"re-encoded as UTF-8 (it was {_guess_encoding(raw)[1]})")
        elif problem.code == "encoding-bom":
            changes.append("removed the UTF-8 byte-order mark")
        elif problem.code == "json-duplicate-key":
            key = problem.message.split(" appears")[0].removeprefix("key ")
            where = "" if problem.feature is None else f"feature {problem.feature}: "
            changes.append(f"{where}kept the last value of the repeated key {key}")
    return changes


def repair_document(data: Any) -> tuple[Any, list[str]]:
    """A repaired copy of a parsed terrain document and the list of what was changed.

    Only obstacle geometries are touched (and exact duplicate features removed); anything the
    repairs cannot mend (say a string for a coordinate) is left for validation to report.

    Examples
    --------
    >>> doc = {"type": "FeatureCollection", "features": [{"type": "Feature", "id": "a",
    ...     "properties": {}, "geometry": {"type": "Polygon",
    ...     "coordinates": [[[0, 0], [4, 0], [4, 4], [0, 4]]]}}]}
    >>> fixed, changes = repair_document(doc)
    >>> changes
    ['feature 0 ("a"): closed the exterior ring (appended its first position (0, 0))']
    """
    document = json.loads(json.dumps(data, allow_nan=True))  # a deep copy
    if not isinstance(document, dict) or not isinstance(document.get("features"), list):
        return document, []
    features = document["features"]
    changes: list[str] = []
    geometries: dict[int, Any] = {}
    dropped: set[int] = set()
    for index, feature, properties in _features(document):
        if not _is_obstacle(feature, properties):
            continue
        label = _label(index, _explicit_id(feature, properties))
        geometry = feature.get("geometry")
        if not isinstance(geometry, dict) or geometry.get("type") not in (
            "Polygon",
            "MultiPolygon",
        ):
            continue
        fixed = _repair_geometry(geometry, label, changes)
        if fixed is None:
            continue
        if fixed.is_empty:
            dropped.add(index)
            changes.append(f"{label}: removed the obstacle: no area is left after the repairs")
            continue
        geometries[index] = fixed
    _merge_duplicates(document, geometries, dropped, changes)
    document["features"] = [f for i, f in enumerate(features) if i not in dropped]
    return document, changes


def _label(index: int, fid: Any) -> str:
    return (
        f"feature {index}"
        if fid is None or fid == index
        else f"feature {index} ({json.dumps(fid)})"
    )


def _numeric_ring(ring: Any) -> bool:
    return (
        isinstance(ring, list)
        and bool(ring)
        and all(
            isinstance(p, list)
            and len(p) in (2, 3)
            and all(
                isinstance(c, int | float) and not isinstance(c, bool) and math.isfinite(c)
                for c in p
            )
            for p in ring
        )
    )


def _repair_geometry(geometry: dict[str, Any], label: str, changes: list[str]) -> Any:
    """Close rings, drop degenerate ones, make it valid; ``None`` when it is beyond repair."""
    gtype = geometry["type"]
    coordinates = geometry.get("coordinates")
    polygons = [coordinates] if gtype == "Polygon" else coordinates
    if not isinstance(polygons, list) or not all(isinstance(p, list) for p in polygons):
        return None
    if not all(_numeric_ring(ring) for polygon in polygons for ring in polygon):
        return None
    kept_polygons = []
    for part, polygon in enumerate(polygons):
        kept_rings = []
        for number, ring in enumerate(polygon):
            name = "exterior ring" if number == 0 else f"interior ring {number}"
            name = name if gtype == "Polygon" else f"polygon {part} {name}"
            if ring[0][:2] != ring[-1][:2]:
                ring.append(list(ring[0]))
                first = ", ".join(f"{c:g}" for c in ring[0][:2])
                changes.append(
                    f"{label}: closed the {name} (appended its first position ({first}))"
                )
            if len(ring) < 4:
                if number == 0:
                    changes.append(
                        f"{label}: dropped {_part(gtype, part)}: its exterior ring has only "
                        f"{len(ring)} positions"
                    )
                    kept_rings = []
                    break
                changes.append(f"{label}: dropped the {name}: only {len(ring)} positions")
                continue
            kept_rings.append(ring)
        if kept_rings:
            kept_polygons.append(kept_rings)
    if gtype == "Polygon":
        geometry["coordinates"] = kept_polygons[0] if kept_polygons else []
    else:
        geometry["coordinates"] = kept_polygons
    if not kept_polygons:
        return shapely.Polygon()
    shapes = [shapely.Polygon(rings[0], rings[1:]) for rings in kept_polygons]
    shape = shapes[0] if gtype == "Polygon" else shapely.MultiPolygon(shapes)
    if shape.is_valid:
        return shape
    reason = re.sub(r"\[(\S+) (\S+)\]$", r" at (\1, \2)", shapely.is_valid_reason(shape))
    made = _polygonal(shapely.make_valid(shape))
    if not made.is_empty:
        geometry.clear()
        geometry.update(_to_geojson(made))
        n = len(shapely.get_parts(made))
        what = "a Polygon" if n == 1 else f"a MultiPolygon of {n} parts"
        changes.append(f"{label}: made the polygon valid ({reason}); it is now {what}")
    return made


def _part(gtype: str, part: int) -> str:
    return "the polygon" if gtype == "Polygon" else f"polygon {part}"


def _polygonal(geometry: Any) -> Any:
    """The polygonal parts of a geometry, as one Polygon or MultiPolygon (empty if none)."""
    parts, stack = [], [geometry]
    while stack:
        item = stack.pop()
        if isinstance(item, shapely.Polygon):
            if item.area > 0:
                parts.append(item)
        elif isinstance(item, shapely.MultiPolygon | shapely.GeometryCollection):
            stack.extend(reversed(list(item.geoms)))
    if not parts:
        return shapely.Polygon()
    return parts[0] if len(parts) == 1 else shapely.MultiPolygon(parts)


def _to_geojson(geometry: Any) -> dict[str, Any]:
    """GeoJSON geometry, exterior rings counter-clockwise as RFC 7946 asks."""
    return json.loads(shapely.to_geojson(shapely.orient_polygons(geometry)))


def _merge_duplicates(
    document: dict[str, Any], geometries: dict[int, Any], dropped: set[int], changes: list[str]
) -> None:
    features = document["features"]
    seen_exact: dict[str, int] = {}
    for index, feature, _ in _features(document):
        if index in dropped:
            continue
        key = json.dumps(feature, sort_keys=True, allow_nan=True)
        if key in seen_exact:
            dropped.add(index)
            changes.append(
                f"{_label(index, feature.get('id'))}: removed it, an exact copy of feature "
                f"{seen_exact[key]}"
            )
        else:
            seen_exact[key] = index
    groups: dict[Any, list[int]] = {}
    for index, feature, properties in _features(document):
        fid = _explicit_id(feature, properties)
        if index in dropped or index not in geometries or not _hashable_id(fid):
            continue
        groups.setdefault((str(fid),) if isinstance(fid, str) else (float(fid),), []).append(index)
    for members in groups.values():
        if len(members) < 2:
            continue
        first, rest = members[0], members[1:]
        merged = _polygonal(shapely.union_all([geometries[i] for i in members]))
        features[first]["geometry"] = _to_geojson(merged)
        geometries[first] = merged
        dropped.update(rest)
        fid = _explicit_id(features[first], features[first].get("properties") or {})
        others = ", ".join(str(i) for i in rest)
        changes.append(f"{_label(first, fid)}: merged features {others} (same id) into it")
