"""The schema check's plain walk (``terrainkit._schema._plainly_valid``) against jsonschema.

``validate`` asks the plain walk first and builds no validator for a document it passes; it
must pass only documents the schema has nothing to say of (but for the features the core
reported), so that every message still comes from jsonschema. Checked on every schema keyword
that can fail (hand-built documents, each of which jsonschema must fail on that keyword), on
mutated files (hypothesis) and on the terrains it must pass (else it would be dead code).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings

from terrainkit import _schema
from terrainkit._data import data_path
from terrainkit.io import read_terrain
from tests.datasets.test_fuzz import mutated

DATA = Path(__file__).resolve().parent.parent / "data"
BASE = json.loads((DATA / "checks" / "opposite-workspace.pass.geojson").read_text("utf-8"))
START, ROCK = 0, 1  # the base's start feature and an obstacle


def _covered(data: Any) -> set[int | None]:
    core = read_terrain(copy.deepcopy(data), name="x").problems
    return {p.feature for p in core if p.severity == "error" or p.code == "geometry-missing"}


def _full_errors(data: Any, covered: set[int | None]) -> list[tuple[list[Any], str, str]]:
    """What a plain jsonschema walk of the whole document says outside ``covered``."""
    errors = [
        (list(e.absolute_path), e.message, str(e.validator))
        for e in _schema._schema_validator().iter_errors(data)
    ]
    return [
        error
        for error in errors
        if not (len(error[0]) > 1 and error[0][0] == "features" and error[0][1] in covered)
    ]


def _reference(data: Any) -> list[Any]:
    """``schema_problems`` without the plain walk: jsonschema on everything."""
    core = read_terrain(copy.deepcopy(data), name="x").problems
    with mock.patch.object(_schema, "_plainly_valid", lambda data, covered: False):
        return _schema.schema_problems(data, core)


def _with(*changes: tuple[tuple[Any, ...], Any]) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    for path, value in changes:
        *parents, last = path
        target = data
        for key in parents:
            target = target[key]
        if value is _DELETE:
            del target[last]
        elif isinstance(target, list) and last == len(target):
            target.append(value)
        else:
            target[last] = value
    return data


_DELETE = object()
_LANE = {"type": "Feature", "properties": {"kind": "lane"}, "geometry": None}
_PATH = {
    "type": "Feature",
    "properties": {"kind": "path"},
    "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [300.0, 0.0]]},
}
_ROCK_GEOMETRY = ("features", ROCK, "geometry")
_START_PROPERTIES = ("features", START, "properties")

#: (name, document, the jsonschema keyword that must fail on it)
CASES: list[tuple[str, dict[str, Any], str]] = [
    ("top-type-const", _with((("type",), "featurecollection")), "const"),
    ("top-features-required", _with((("features",), _DELETE)), "required"),
    ("top-features-type", _with((("features",), {})), "type"),
    ("top-bbox-type", _with((("bbox",), "everywhere")), "type"),
    ("top-bbox-short", _with((("bbox",), [0, 0, 1])), "minItems"),
    ("top-bbox-item", _with((("bbox",), [0, 0, "1", 1])), "type"),
    ("feature-type", _with((("features", ROCK, "type"), "feature")), "const"),
    ("feature-not-object", _with((("features", ROCK), [1, 2])), "type"),
    ("feature-geometry-required", _with((_ROCK_GEOMETRY, _DELETE)), "required"),
    ("feature-id-bool", _with((("features", ROCK, "id"), True)), "type"),
    ("feature-id-list", _with((("features", ROCK, "id"), ["a"])), "type"),
    ("feature-bbox", _with((("features", ROCK, "bbox"), [1, 2])), "minItems"),
    ("properties-type", _with((("features", ROCK, "properties"), 7)), "type"),
    ("properties-kind", _with((("features", ROCK, "properties", "kind"), "rock")), "enum"),
    ("properties-id", _with((("features", ROCK, "properties", "id"), [1])), "type"),
    ("height-type", _with((("features", ROCK, "properties", "height"), "tall")), "type"),
    ("obstacle-geometry-null", _with((_ROCK_GEOMETRY, None)), "type"),
    ("obstacle-geometry-type", _with(((*_ROCK_GEOMETRY, "type"), "Point")), "enum"),
    ("obstacle-coordinates", _with(((*_ROCK_GEOMETRY, "coordinates"), _DELETE)), "required"),
    ("obstacle-rings", _with(((*_ROCK_GEOMETRY, "coordinates"), [])), "minItems"),
    ("obstacle-geometry-bbox", _with(((*_ROCK_GEOMETRY, "bbox"), [0, 1, 2])), "minItems"),
    ("heading-type", _with(((*_START_PROPERTIES, "heading"), "north")), "type"),
    ("distance-type", _with(((*_START_PROPERTIES, "distance"), "far")), "type"),
    ("distance-minimum", _with(((*_START_PROPERTIES, "distance"), -3)), "minimum"),
    (
        "start-polygon",
        _with((("features", START, "geometry"), copy.deepcopy(BASE["features"][ROCK]["geometry"]))),
        "oneOf",
    ),
    (
        "start-two-points",
        _with(
            (("features", START, "geometry"), {"type": "MultiPoint", "coordinates": [[0, 0]] * 2})
        ),
        "oneOf",
    ),
    ("start-coordinates", _with((("features", START, "geometry", "coordinates"), [0])), "oneOf"),
    (
        "two-starts",
        _with((("features", len(BASE["features"])), copy.deepcopy(BASE["features"][START]))),
        "maxContains",
    ),
    (
        "two-paths",
        _with(*((("features", len(BASE["features"]) + k), copy.deepcopy(_PATH)) for k in (0, 1))),
        "maxContains",
    ),
    (
        "lane-geometry",
        _with((("features", len(BASE["features"])), {**_LANE, "geometry": {"type": "Blob"}})),
        "anyOf",
    ),
    (
        "lane-geometry-type",
        _with((("features", len(BASE["features"])), {**_LANE, "geometry": 3})),
        "anyOf",
    ),
]


def test_every_case_fails_the_keyword_it_is_named_for() -> None:
    for name, data, keyword in CASES:
        keywords = {k for _, _, k in _full_errors(data, set())}
        assert keyword in keywords, (name, keywords)


#: Cases whose error the skeleton hides: it gives every geometry placeholder coordinates.
_STRICTER = {"obstacle-coordinates"}


@pytest.mark.parametrize("name", [name for name, _, _ in CASES])
def test_the_plain_walk_fails_each_keyword_on_its_own(name: str) -> None:
    # Without the core's help (nothing covered): the plain walk answers what jsonschema answers
    # of the skeleton (the coordinates the core vetted replaced by valid placeholders).
    data = next(d for n, d, _ in CASES if n == name)
    skeleton_errors = _full_errors(_schema._skeleton(data, set()), set())
    assert _schema._plainly_valid(data, set()) is (not skeleton_errors and name not in _STRICTER)


@pytest.mark.parametrize("name", [name for name, _, _ in CASES])
def test_the_plain_walk_passes_no_schema_error(name: str) -> None:
    data = next(d for n, d, _ in CASES if n == name)
    covered = _covered(data)
    if _full_errors(data, covered):  # not all reported by the core already
        assert not _schema._plainly_valid(data, covered)
    core = read_terrain(copy.deepcopy(data), name="x").problems
    assert _schema.schema_problems(data, core) == _reference(data)


PLAIN = [
    data_path("terrains", "paper-1.geojson"),
    data_path("terrains", "paper-3.geojson"),
    DATA / "generated-any.geojson",
    DATA / "checks" / "opposite-workspace.pass.geojson",
    DATA / "checks" / "start-multiple.pass.geojson",
]
VALID_VARIANTS = [
    _with((("features", ROCK, "properties"), None)),
    _with((("features", ROCK, "properties"), {})),
    _with((("features", ROCK, "properties", "height"), None)),
    _with((("features", ROCK, "id"), 3.5)),
    _with(((*_START_PROPERTIES, "distance"), None)),
    _with(((*_START_PROPERTIES, "distance"), 0)),
    _with((("bbox",), [0, 0, 1, 1]), ((*_ROCK_GEOMETRY, "bbox"), [0, 0, 1, 1])),
    _with((("features", len(BASE["features"])), _LANE)),
    _with((("features", len(BASE["features"])), {**_LANE, "geometry": {"type": "LineString"}})),
    _with((("extra",), {"anything": [1, None]})),
]


@pytest.mark.parametrize("path", PLAIN, ids=lambda p: p.name)
def test_the_plain_walk_passes_the_terrains_the_schema_passes(path: Path) -> None:
    data = json.loads(path.read_bytes())
    assert _full_errors(data, set()) == []
    assert _schema._plainly_valid(data, set())


def test_the_plain_walk_passes_valid_variants() -> None:
    for data in VALID_VARIANTS:
        assert _full_errors(data, set()) == [], data
        assert _schema._plainly_valid(data, _covered(data)), data


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(raw=mutated())
def test_fuzz_the_plain_walk_passes_only_what_jsonschema_passes(raw: bytes) -> None:
    reading = read_terrain(raw, name="x")
    data = reading.data
    if not isinstance(data, dict | list):
        return
    try:
        covered = _covered(data)
        full = _full_errors(data, covered)
    except (RecursionError, ValueError, OverflowError):
        return  # too deep for jsonschema, or a known core crash (test_fuzz.py)
    vetted = not any(p.code in _schema._UNREAD_CODES for p in reading.problems)
    if vetted and _schema._plainly_valid(data, covered):
        assert full == []
        assert _reference(data) == []


def test_the_list_checks_count_paths_as_the_full_walk_does() -> None:
    # "at most one path" (as "at most one start") is judged on the features that may be one
    data = next(d for n, d, _ in CASES if n == "two-paths")
    covered = _covered(data)
    fast = list(_schema._schema_errors(data, covered, True))
    assert sorted(fast, key=repr) == sorted(_full_errors(data, covered), key=repr)
    assert [keyword for _, _, keyword in fast] == ["maxContains"]
    # the core's path-multiple names the feature: the schema's line is not repeated
    core = read_terrain(copy.deepcopy(data), name="x").problems
    assert [p.code for p in core] == ["path-multiple"]
    assert _schema.schema_problems(data, core) == []
