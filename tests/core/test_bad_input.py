"""Bad input: exit code 2 and one clear line naming the file, the feature and what is wrong."""

from __future__ import annotations

import json

import pytest

from terrainkit import TerrainFileError, load_terrain, read_terrain
from tests.core.builders import collection, start, write_json

SQUARE = [[0, 20], [10, 20], [10, 30], [0, 30], [0, 20]]


def polygon(ring, fid="rock-1", **props):
    return {
        "type": "Feature",
        "id": fid,
        "properties": props,
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }


GOOD = polygon([[60, 25], [70, 25], [70, 35], [60, 35], [60, 25]], "ok")

# name -> (file content, expected code, text the message must contain)
CASES = {
    "malformed-json": (
        '{"type": "FeatureCollection", "features": [',
        "json-invalid",
        "not valid JSON",
    ),
    "empty": ("", "file-empty", "file is empty"),
    "whitespace-only": ("  \n", "file-empty", "file is empty"),
    "not-a-collection": ({"type": "Feature"}, "not-feature-collection", '"Feature"'),
    "a-list": ([1, 2], "not-feature-collection", "list"),
    "features-not-a-list": (
        {"type": "FeatureCollection", "features": {}},
        "features-invalid",
        '"features" must be a list',
    ),
    "unknown-geometry": (
        collection(
            GOOD,
            {
                "type": "Feature",
                "properties": {},
                "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]},
            },
        ),
        "geometry-type-unknown",
        'feature 1: unsupported geometry type "LineString"',
    ),
    "made-up-geometry": (
        collection({"type": "Feature", "properties": {}, "geometry": {"type": "Circle"}}),
        "geometry-type-unknown",
        '"Circle"',
    ),
    "unclosed-ring": (
        collection(GOOD, polygon([[10, 5], [20, 5], [20, 15], [10, 6]])),
        "ring-unclosed",
        'feature 1 ("rock-1"): exterior ring is not closed (first point (10, 5), '
        "last point (10, 6))",
    ),
    "too-short-ring": (
        collection(polygon([[0, 0], [1, 1], [0, 0]])),
        "ring-too-short",
        "exterior ring has 3 positions; a closed ring needs at least 4",
    ),
    "self-intersecting": (
        collection(polygon([[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]], "bowtie")),
        "geometry-invalid",
        'feature 0 ("bowtie"): polygon is not valid: Self-intersection at (5, 5)',
    ),
    "nan-coordinate": (
        '{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},'
        ' "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [NaN, 1], [1, 1], [0, 0]]]}}]}',
        "json-nonstandard",
        "feature 0: uses NaN (once), which is not JSON",
    ),
    "infinite-coordinate": (
        '{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},'
        ' "geometry": {"type": "Polygon",'
        ' "coordinates": [[[0, 0], [1e999, 1], [1, 1], [0, 0]]]}}]}',
        "coordinates-nonfinite",
        "coordinate is not finite (inf, 1)",
    ),
    "string-coordinates": (
        collection(polygon([["0", "20"], ["10", "20"], ["10", "30"], ["0", "20"]])),
        "coordinates-invalid",
        'coordinates must be numbers; got "0"',
    ),
    "longitude-latitude": (
        collection(
            start(14.4201, 50.0874),
            polygon(
                [
                    [14.4203, 50.0875],
                    [14.4204, 50.0875],
                    [14.4204, 50.0876],
                    [14.4203, 50.0876],
                    [14.4203, 50.0875],
                ]
            ),
        ),
        "units-degrees",
        "look like longitude/latitude degrees",
    ),
    "two-starts": (
        collection(start(), GOOD, start(5, 5)),
        "start-multiple",
        "feature 2: a second start feature (the first is feature 0)",
    ),
    "heading-not-a-number": (
        collection(start(heading="north"), GOOD),
        "heading-invalid",
        'heading must be a finite number; got "north"',
    ),
    "unknown-kind": (
        collection(polygon(SQUARE, kind="rock")),
        "kind-unknown",
        'unknown kind "rock"',
    ),
    "point-obstacle": (
        collection(
            {
                "type": "Feature",
                "properties": {"kind": "obstacle"},
                "geometry": {"type": "Point", "coordinates": [1, 2]},
            }
        ),
        "kind-geometry",
        "an obstacle must be a Polygon or MultiPolygon, not a Point",
    ),
    "deep-nesting": ("[" * 100_000 + "]" * 100_000, "json-invalid", "nested too deeply"),
    "boolean-coordinate": (
        collection(polygon([[0, 20], [10, 20], [True, 30], [0, 20]])),
        "coordinates-invalid",
        "coordinates must be numbers; got true/false",
    ),
    "empty-ring": (collection(polygon([])), "ring-too-short", "exterior ring has 0 positions"),
    "integer-too-large-for-a-float": (
        collection(polygon([[0, 20], [10**400, 20], [10, 30], [0, 20]])),
        "coordinates-nonfinite",
        "coordinate is not finite (inf, 20)",
    ),
    "heading-too-large": (
        collection(start(heading=10**400), GOOD),
        "heading-invalid",
        "heading must be a finite number",
    ),
    "coordinate-of-5000-digits": (
        '{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},'
        ' "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [' + "1" * 5000 + ", 1],"
        " [1, 1], [0, 0]]]}}]}",
        "coordinates-nonfinite",
        "feature 0: exterior ring: coordinate is not finite (inf, 1)",
    ),
    "lone-surrogate-id": (
        collection(polygon(SQUARE, fid="\ud800")),
        "json-lone-surrogate",
        'feature 0: the string "\\ud800" holds a lone UTF-16 surrogate',
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_cli_refuses_bad_terrain_with_one_line(name, cli, tmp_path):
    content, _, expected = CASES[name]
    path = write_json(tmp_path, content, f"{name}.geojson")
    result = cli("classify", path)
    assert result.exit_code == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"terrainkit: error: {path}: ")
    assert expected in lines[0]
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("name", sorted(CASES))
def test_api_raises_terrain_file_error_with_a_stable_code(name, tmp_path):
    content, code, _ = CASES[name]
    path = write_json(tmp_path, content, f"{name}.geojson")
    with pytest.raises(TerrainFileError) as info:
        load_terrain(path)
    assert info.value.code == code


def test_missing_file(cli, tmp_path):
    result = cli("classify", tmp_path / "nowhere.geojson")
    assert result.exit_code == 2
    assert result.stderr == f"terrainkit: error: {tmp_path / 'nowhere.geojson'}: no such file\n"


def test_utf16_file_is_refused_as_not_utf8(cli, tmp_path):
    path = tmp_path / "utf16.geojson"
    path.write_bytes(json.dumps(collection(GOOD)).encode("utf-16"))
    result = cli("classify", path)
    assert result.exit_code == 2
    assert "not UTF-8 text" in result.stderr


def test_utf8_bom_is_read_with_one_warning_line(cli, tmp_path):
    path = tmp_path / "bom.geojson"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps(collection(GOOD)).encode())
    result = cli("classify", path)
    assert result.exit_code == 0
    assert result.stderr == (
        f"terrainkit: warning: {path}: starts with a UTF-8 byte-order mark; JSON text must not "
        "(RFC 8259), and some readers refuse it\n"
    )


def test_a_number_of_5000_digits_outside_the_terrain_is_read(tmp_path):
    # Valid JSON, past Python's 4300-digit limit: read as infinite, and nothing of the terrain
    # depends on it.
    text = '{"type": "FeatureCollection", "features": [], "note": ' + "1" * 5000 + "}"
    reading = read_terrain(text.encode())
    terrain, problems = reading.terrain, list(reading.problems)
    assert problems == []
    assert terrain is not None and terrain.document["note"] == float("inf")


def test_every_problem_is_collected_not_only_the_first(tmp_path):
    data = collection(
        polygon([[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]], "a"),
        polygon([[0, 0], [1, 1], [0, 0]], "b"),
        start(heading=None),
        GOOD,
    )
    reading = read_terrain(write_json(tmp_path, data))
    terrain, problems = reading.terrain, list(reading.problems)
    assert terrain is None
    assert [(p.feature, p.code) for p in problems] == [
        (0, "geometry-invalid"),
        (1, "ring-too-short"),
        (2, "heading-invalid"),
    ]


ROBOT_CASES = {
    "max_crossing too small": (
        "max_step = 12.0\nmax_crossing = 12.0\n",
        "max_crossing: must be in",
    ),
    "max_crossing too large": (
        "max_crossing = 24.5\n",
        "max_crossing: must be in (max_step, 2 * max_step] = (12, 24]; got 24.5",
    ),
    "inner >= outer": (
        "[workspace]\ninner = 50.0\nouter = 50.0\n",
        "workspace.inner: must be less",
    ),
    "negative size": ("max_step = -3.0\n", "max_step: must be positive"),
    "zero outer": ("[workspace]\nouter = 0\n", "workspace.outer: must be positive"),
    "negative clearance": ("foot_clearance = -1.0\n", "foot_clearance: must not be negative"),
    "two centres": ("[workspace]\ncenters = [40.0, 0.0]\n", "workspace.centers: must list 3"),
    "unknown key": ("name = 'x'\nspeed = 3\n", "speed: unknown key"),
    "unknown workspace key": ("[workspace]\nwidth = 3\n", "workspace.width: unknown key"),
    "string size": ("max_step = 'twelve'\n", "max_step: must be a number"),
    "not toml": ("max_step = = 3\n", "not valid TOML"),
}


@pytest.mark.parametrize("name", sorted(ROBOT_CASES))
def test_cli_refuses_bad_robot_files(name, cli, tmp_path, paper_terrain_path):
    text, expected = ROBOT_CASES[name]
    robot = tmp_path / "robot.toml"
    robot.write_text(text)
    result = cli("classify", paper_terrain_path(2), "--robot", robot)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"terrainkit: error: {robot}: ")
    assert expected in lines[0]


def test_terrain_file_errors_survive_pickling_between_processes():
    import pickle

    error = TerrainFileError(
        "map.geojson", "ring is not closed", feature=3, feature_id="r", code="x"
    )
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is TerrainFileError
    assert str(again) == str(error) == 'map.geojson: feature 3 ("r"): ring is not closed'
    assert (again.feature, again.feature_id, again.code) == (3, "r", "x")


def test_unreadable_robot_file_is_a_clear_error(cli, tmp_path, paper_terrain_path):
    import os

    if os.geteuid() == 0:  # root reads anything; a directory stands in for an unreadable file
        robot = tmp_path / "robot.toml"
        robot.mkdir()
        expected = "is a directory, not a robot file"
    else:
        robot = tmp_path / "robot.toml"
        robot.write_text("name = 'x'\n")
        robot.chmod(0)
        expected = "cannot read"
    result = cli("classify", paper_terrain_path(1), "--robot", robot)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"terrainkit: error: {robot}: ")
    assert expected in result.stderr
