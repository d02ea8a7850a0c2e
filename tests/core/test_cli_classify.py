"""`terrainkit classify` output formats, output files and exit codes."""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

from shapely.geometry import box

from terrainkit import load_terrain
from tests.core.builders import collection, feature, start, write_json


def test_table_shows_the_counts_and_each_record(cli, paper_terrain_path):
    result = cli("classify", paper_terrain_path(2), "--distance", "24")
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert lines[3].split() == ["left", "2", "0", "0"]
    assert lines[4].split() == ["right", "0", "0", "0"]
    assert sum(1 for line in lines if line.split()[:2] == ["left", "small"]) == 2
    assert lines[-2:] == [
        "the paper's conditions hold: no impassable obstacle, no opposite-workspace violation",
        "(whether the walker gets through is for `terrainkit plan` or `terrainkit validate "
        "--walk` to say)",
    ]


EXACT = Path(__file__).resolve().parent.parent / "data" / "paper-3-table2.geojson"


def test_json_has_the_documented_shape(cli):
    result = cli("classify", EXACT, "--distance", "66", "--format", "json")
    assert result.exit_code == 1  # Table 2's terrain 3 forces an opposite-workspace violation
    data = json.loads(result.stdout)
    assert data["terrain"].endswith("paper-3-table2.geojson")
    assert data["robot"]["max_step"] == 12.0 and data["robot"]["max_crossing"] == 24.0
    assert data["distance"] == 66.0
    assert data["counts"] == {
        "small_left": 3,
        "large_left": 1,
        "small_right": 1,
        "large_right": 1,
        "impassable_left": 0,
        "impassable_right": 0,
    }
    first = data["obstacles"][0]
    assert first == {
        "ids": ["rock-01"],
        "side": "left",
        "length": 10.0,
        "class": "small",
        "u_start": 4.5,
        "u_end": 14.5,
        "enters_at": 0.0,
    }
    assert data["violations"] == [
        {"pair": 1, "left": ["rock-05"], "right": ["rock-06"], "at": 55.5}
    ]  # pair 2 meets them at trunk u = 95.5, beyond D = 66


def test_csv_lists_the_records(cli, paper_terrain_path):
    result = cli("classify", paper_terrain_path(2), "--distance", "49", "--format", "csv")
    every = list(csv.DictReader(io.StringIO(result.stdout)))
    rows = [row for row in every if row["placement"] == "on_path"]
    assert len(rows) == 5  # Table 2, terrain 2, m = 6: 3 small left, 2 small right
    # then the other obstacles of the map, each once, saying where it lies
    assert len(every) == 5 + sum(row["placement"] != "on_path" for row in every)
    assert {row["placement"] for row in every[5:]} <= {"off_path", "outside_section"}
    assert rows[0] == {
        "ids": "rock-01",
        "side": "left",
        "length": str(15.5 - 5.0),
        "class": "small",
        "u_start": "5.0",
        "u_end": "15.5",
        "enters_at": "0.0",
        "placement": "on_path",
    }
    assert [row["side"] for row in rows] == ["left", "left", "right", "left", "right"]


def test_geojson_adds_class_side_length_and_lanes(cli, tmp_path):
    data = collection(
        start(),
        feature(box(60, 25, 70, 30), "a", height=4.0),
        feature(box(80, -45, 86, 45), "both"),
        feature(box(60, -5, 70, 5), "under"),
    )
    path = write_json(tmp_path, data)
    out = tmp_path / "classified.geojson"
    result = cli("classify", path, "--distance", "100", "--format", "geojson", "-o", out)
    assert result.exit_code == 0 and result.stdout == ""
    doc = json.loads(out.read_text())
    props = {f.get("id"): f["properties"] for f in doc["features"]}
    assert (props["a"]["class"], props["a"]["side"], props["a"]["length"]) == ("small", "left", 10)
    assert props["a"]["height"] == 4.0
    assert json.loads(props["a"]["records"]) == [  # JSON text: fio load takes no lists
        {"side": "left", "class": "small", "length": 10.0, "ids": ["a"]}
    ]
    assert props["both"]["side"] == "both"
    assert props["under"]["class"] is None and props["under"]["side"] is None
    lanes = [f for f in doc["features"] if f["properties"].get("kind") == "lane"]
    assert [lane["properties"]["side"] for lane in lanes] == ["left", "right"]
    assert lanes[0]["geometry"]["type"] == "Polygon"
    # The output is a terrain file again, and the input is untouched.
    assert len(load_terrain(out)) == 3
    assert json.loads(path.read_text()) == data


def test_output_refuses_to_overwrite_the_input(cli, tmp_path):
    path = write_json(tmp_path, collection(feature(box(60, 25, 70, 30), "a")))
    before = path.read_bytes()
    result = cli("classify", path, "--format", "geojson", "-o", path)
    assert result.exit_code == 2
    assert "refusing to overwrite" in result.stderr
    assert path.read_bytes() == before


def test_output_is_written_atomically_without_leftovers(cli, tmp_path):
    path = write_json(tmp_path, collection(feature(box(60, 25, 70, 30), "a")))
    out = tmp_path / "out" / "result.json"
    assert cli("classify", path, "--format", "json", "-o", out).exit_code == 0
    assert json.loads(out.read_text())["counts"]["small_left"] == 1
    assert os.listdir(out.parent) == ["result.json"]


def test_exit_code_1_for_impassable_obstacles(cli, tmp_path):
    path = write_json(tmp_path, collection(feature(box(60, 25, 90, 30), "wall")))
    result = cli("classify", path)
    assert result.exit_code == 1
    assert result.stdout.splitlines()[-1] == (
        "impassable obstacles: no single action carries a leg across them"
    )


def test_violations_say_the_counts_do_not_describe_the_path(cli):
    # The paper's rule: two large obstacles in opposite workspaces at once leave the counts
    # without meaning; passing is the planner's statement, not classify's.
    result = cli("classify", "tests/data/paper-3-table2.geojson")
    assert result.exit_code == 1
    last = result.stdout.splitlines()[-1]
    assert last.startswith("the counts do not describe the path: large obstacles sit in")
    assert "whether the walker can pass is for `terrainkit plan` to say" in last
    assert "NOT passable" not in result.stdout and "passable" not in result.stdout.splitlines()


def test_usage_errors_exit_2(cli, paper_terrain_path):
    assert cli("classify").exit_code == 2
    assert cli("classify", paper_terrain_path(1), "--format", "xml").exit_code == 2
    result = cli("classify", paper_terrain_path(1), "--distance", "-5")
    assert result.exit_code == 2
    # the library's check, naming the flag the user typed rather than the library's parameter
    (line,) = result.stderr.splitlines()
    assert line.startswith("terrainkit: error: --distance must be ")
    assert "a float in [0, inf); got -5.0 instead." in line
    assert "parameter of" not in line
