"""Every validation check, on its failing and passing example file (tests/data/checks/)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import jsonschema
import pytest

from terrainkit._data import data_path
from terrainkit.classify import classify
from terrainkit.context import MapContext
from terrainkit.io import load_terrain
from terrainkit.problems import CATALOGUE, STAGES, Problem
from terrainkit.robot import Robot, default_robot
from terrainkit.validate import validate_file


def validate_bytes(raw: bytes, name: str) -> list[Problem]:
    return list(validate_file(raw, name=name).problems)


CHECKS_DIR = Path(__file__).resolve().parent.parent / "data" / "checks"
DOCS = Path(__file__).resolve().parents[2] / "docs" / "validation.md"
#: internal-error is not a property of a file but of a bug; it has no example file.
CODES = sorted(code for code in CATALOGUE if code != "internal-error")
#: Found only by ``validate --walk`` (a check the planner registers): its examples are walked.
WALK_CODES = ("walk-blocked",)


def example(code: str, which: str) -> Path:
    (path,) = [p for p in CHECKS_DIR.iterdir() if p.name.startswith(f"{code}.{which}.")]
    return path


@pytest.mark.parametrize("code", CODES)
def test_failing_example_reports_the_check_with_its_severity(code: str) -> None:
    report = validate_file(example(code, "fail"), walk=code in WALK_CODES)
    found = [p for p in report.problems if p.code == code]
    assert found, [p.code for p in report.problems]
    assert {p.severity for p in found} == {CATALOGUE[code].severity}
    assert report.valid() == (CATALOGUE[code].severity == "warning")
    assert not report.valid(strict=True)


@pytest.mark.parametrize("code", CODES)
def test_passing_example_has_no_problem_at_all(code: str) -> None:
    report = validate_file(example(code, "pass"), walk=code in WALK_CODES)
    assert report.problems == ()
    assert report.valid(strict=True)


def test_every_problem_raised_is_in_the_catalogue_with_its_severity() -> None:
    with pytest.raises(ValueError, match="unknown problem code"):
        Problem("made-up", "error", "x")
    with pytest.raises(ValueError, match="is an error in the catalogue"):
        Problem("ring-unclosed", "warning", "x")
    assert Problem.of("encoding-bom", "x").severity == "warning"


def documented_rows() -> dict[str, tuple[str, str, str]]:
    """code -> (severity, summary, stage) of every table row of docs/validation.md."""
    rows: dict[str, tuple[str, str, str]] = {}
    stage = ""
    titles = {f"### {title}": name for name, title in STAGES.items()}
    for line in DOCS.read_text("utf-8").splitlines():
        if line.startswith("### "):
            stage = titles.get(line, "")
        row = re.match(r"^\| `([a-z-]+)` \| (error|warning) \| (.*?) \|", line)
        if row:
            assert row.group(1) not in rows, f"{row.group(1)} is documented twice"
            rows[row.group(1)] = (row.group(2), row.group(3), stage)
    return rows


def test_the_docs_table_is_the_catalogue() -> None:
    rows = documented_rows()
    assert set(rows) == set(CATALOGUE)
    for code, entry in CATALOGUE.items():
        assert rows[code] == (entry.severity, entry.summary.replace("|", "\\|"), entry.stage), code


# Hand-computed details of the messages, feature indices and ids.


def problems_of(code: str) -> list:
    return [p for p in validate_file(example(code, "fail")).problems if p.code == code]


def test_geometry_invalid_names_the_self_intersection_point() -> None:
    (problem,) = problems_of("geometry-invalid")
    # The bow tie (10,25)-(16,45)-(16,25)-(10,45) crosses itself at (13, 35).
    assert "Self-intersection at (13, 35)" in problem.message
    assert (problem.feature, problem.id) == (1, "rock-1")


def test_ring_unclosed_names_first_and_last_point() -> None:
    (problem,) = problems_of("ring-unclosed")
    assert "first point (10, 25), last point (10, 45)" in problem.message


def test_opposite_workspace_gives_pair_and_first_trunk_position() -> None:
    (problem,) = problems_of("opposite-workspace")
    # Left u 50..64, right u 70..84, front pair LW centre 40 +- 6: the left one is in it for
    # trunk u in [50 - 46, 64 - 34] = [4, 30], the right one for [24, 50]; first both: 24.
    assert "pair 1 at trunk position u = 24" in problem.message
    assert '"rock-3" (left) and "rock-4" (right)' in problem.message
    assert (problem.feature, problem.id) == (3, "rock-3")


def test_impassable_gives_length_and_extent() -> None:
    (problem,) = problems_of("impassable-on-path")
    assert "30 mm along the path (u 60 to 90)" in problem.message
    assert "left side" in problem.message
    assert (problem.feature, problem.id) == (3, "rock-3")


def test_start_on_obstacle_names_the_leg_and_its_position() -> None:
    (problem,) = problems_of("start-on-obstacle")
    # Front pair: LW centre 40, rear edge 40 - 12/2 = 34, inside rock-3 (u 30..36), left lane.
    assert "leg L1 (u = 34" in problem.message
    assert (problem.feature, problem.id) == (3, "rock-3")


def test_overlap_gives_the_area() -> None:
    (problem,) = problems_of("obstacle-overlap")
    # rock-1 is u 10..16 x v 25..45, rock-3 u 14..20 x v 40..60: 2 x 5 = 10 mm².
    assert 'overlaps obstacle "rock-1" (feature 1) by 10 mm²' in problem.message
    assert (problem.feature, problem.id) == (3, "rock-3")


def test_duplicate_and_missing_ids_point_at_the_later_feature() -> None:
    (dup,) = problems_of("id-duplicate")
    assert (dup.feature, dup.id) == (2, "rock-1")
    assert "also the id of feature 1" in dup.message
    (missing,) = problems_of("id-missing")
    assert (missing.feature, missing.id) == (2, 2)


def test_an_implicit_index_clashing_with_an_explicit_id_is_a_duplicate() -> None:
    text = (
        '{"type": "FeatureCollection", "features": ['
        '{"type": "Feature", "id": 1, "properties": {}, "geometry": {"type": "Polygon", '
        '"coordinates": [[[100, 0], [101, 0], [101, 1], [100, 0]]]}},'
        '{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", '
        '"coordinates": [[[200, 0], [201, 0], [201, 1], [200, 0]]]}}]}'
    )
    codes = [(p.code, p.feature) for p in validate_bytes(text.encode(), "x")]
    assert ("id-duplicate", 1) in codes and ("id-missing", 1) in codes


def test_encoding_problems_name_the_encoding_and_go_on_checking() -> None:
    (problem,) = problems_of("file-encoding")
    assert "looks like UTF-16 LE" in problem.message
    latin = example("ring-unclosed", "fail").read_text("utf-8").replace("rock-1", "réck-1")
    problems = validate_bytes(latin.encode("latin-1"), "latin.geojson")
    assert [p.code for p in problems] == ["file-encoding", "ring-unclosed"]
    assert "Latin-1" in problems[0].message
    assert problems[1].id == "réck-1"  # decoded as Latin-1, the id reads as the author meant


def test_duplicate_key_is_located_in_its_feature() -> None:
    (problem,) = problems_of("json-duplicate-key")
    assert problem.feature == 1
    assert '"height"' in problem.message


def test_schema_problems_are_not_repeated_where_the_core_reported() -> None:
    # coordinates-invalid (core) and the schema's "'16' is not of type 'number'" are one problem.
    report = validate_file(example("coordinates-invalid", "fail"))
    assert [p.code for p in report.problems] == ["coordinates-invalid"]
    (schema,) = problems_of("schema")
    assert schema.message.startswith("at /bbox:")


def test_every_problem_of_a_file_is_reported() -> None:
    # One file, five unrelated problems in different features.
    text = example("opposite-workspace", "fail").read_text("utf-8")
    text = text.replace('"rock-2"', '"rock-1"', 1)  # id-duplicate
    text = text.replace('"height": 6.0', '"height": "six"')  # height-invalid
    text = text.replace('"heading": 0.0', '"heading": "north"')
    problems = validate_bytes(text.encode(), "many.geojson")
    codes = sorted(p.code for p in problems)
    assert codes == ["heading-invalid", "height-invalid", "id-duplicate"]
    assert [p.feature for p in problems if p.code != "id-duplicate"] == [0, 2]


def test_path_checks_follow_the_robot_and_the_distance() -> None:
    path = example("impassable-on-path", "fail")
    # The 30 mm obstacle starts at u = 60; the section ends at 46 + D: on the path from D = 14.
    assert [p.code for p in validate_file(path, distance=13).problems] == []
    assert [p.code for p in validate_file(path, distance=14).problems] == ["impassable-on-path"]
    # A robot that crosses 30 mm in one action finds it large, not impassable.
    long_legs = Robot(max_step=16, max_crossing=32, centers=(40, 0, -40))
    assert validate_file(path, MapContext(long_legs)).problems == ()


# The schema itself


def test_the_schema_is_valid_draft_2020_12_and_accepts_the_terrains_we_write(tmp_path) -> None:
    schema = json.loads(data_path("schema", "terrain.schema.json").read_text("utf-8"))
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    written = [
        CHECKS_DIR.parent / "generated-any.geojson",
        *data_path("terrains").glob("*.geojson"),
    ]
    for path in written:
        assert list(validator.iter_errors(json.loads(path.read_text("utf-8")))) == [], path
    # `terrainkit classify --format geojson` output (lanes, class/side/length) reads back clean.
    terrain = load_terrain(data_path("terrains", "paper-3.geojson"))
    output = classify(terrain, default_robot(), 49).to_geojson()
    assert [f["properties"]["kind"] for f in output["features"][-2:]] == ["lane", "lane"]
    assert list(validator.iter_errors(output)) == []
    target = tmp_path / "classified.geojson"
    target.write_text(json.dumps(output))
    assert validate_file(target, distance=49).problems == ()


@pytest.mark.parametrize(
    ("document", "pointer"),
    [
        ({"type": "FeatureCollection", "features": [], "bbox": [0, 0]}, "/bbox"),
        ({"type": "FeatureCollection", "features": "x"}, "/features"),
        (
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "geometry": {"type": "Point", "coordinates": [0, 0]},
                        "properties": {"kind": "start"},
                    },
                    {
                        "type": "Feature",
                        "geometry": {"type": "Point", "coordinates": [1, 0]},
                        "properties": {"kind": "start"},
                    },
                ],
            },
            "/features",  # at most one start
        ),
        (
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "properties": {"kind": "obstacle"},
                        "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 0]]]},
                    }
                ],
            },
            "/features/0/geometry/coordinates/0",  # a ring of 3 positions
        ),
    ],
)
def test_the_schema_refuses_what_the_format_forbids(document, pointer) -> None:
    schema = json.loads(data_path("schema", "terrain.schema.json").read_text("utf-8"))
    errors = list(jsonschema.Draft202012Validator(schema).iter_errors(document))
    assert pointer in ["/" + "/".join(str(p) for p in e.absolute_path) for e in errors]
