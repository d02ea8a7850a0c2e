"""Each refusal of a path is one line and exit 2, from a real process, on every command that
reads a map (classify, plan; validate reports it as the file's error, exit 1)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.core.cli_checks import one_process_error_line, run
from tests.core.path_layouts import arc

BOX = {
    "type": "Feature",
    "id": "rock",
    "properties": {},
    "geometry": {
        "type": "Polygon",
        "coordinates": [[[100, 25], [110, 25], [110, 35], [100, 35], [100, 25]]],
    },
}


def _path(points, fid="path"):
    return {
        "type": "Feature",
        "id": fid,
        "properties": {"kind": "path"},
        "geometry": {"type": "LineString", "coordinates": np.asarray(points).tolist()},
    }


def _start(x, y, **properties):
    return {
        "type": "Feature",
        "properties": {"kind": "start", **properties},
        "geometry": {"type": "Point", "coordinates": [x, y]},
    }


GOOD = arc(400.0, 60.0)
#: Why each map is refused, and what the one line says.
MAPS = {
    # a 40 mm radius: tighter than the default robot's outer edge (50 mm)
    "tight-bend": ([BOX, _path(arc(40.0, 90.0))], "bends tighter than the workspaces' outer"),
    # a sharp U: two right-angle corners 60 mm apart, implied radius 30 mm
    "sharp-u": (
        [BOX, _path([(0, 0), (300, 0), (300, 60), (0, 60)])],
        "its radius is 30 mm, the outer edge 50 mm",
    ),
    "distance-past-end": (
        [BOX, _path(GOOD), _start(0, 0, distance=1000)],
        "distance 1000 mm runs past the path's end",
    ),
    "start-off-path": (
        [BOX, _path(GOOD), _start(3, 0)],
        "the start (3, 0) is 3 mm from the path's first vertex (0, 0)",
    ),
    "two-paths": ([BOX, _path(GOOD), _path(GOOD, "again")], "a second path feature"),
    "one-point": ([BOX, _path([(5, 5), (5, 5)])], "at least 2 distinct points; it has 1"),
    "not-a-line": (
        [BOX, {**_path(GOOD), "geometry": {"type": "Point", "coordinates": [0, 0]}}],
        'the path must be a LineString, not "Point"',
    ),
}


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    folder = tmp_path_factory.mktemp("paths")
    for name, (features, _) in MAPS.items():
        document = {"type": "FeatureCollection", "features": features}
        (folder / f"{name}.geojson").write_text(json.dumps(document))
    return folder


@pytest.mark.parametrize("name", sorted(MAPS))
@pytest.mark.parametrize("command", [("classify",), ("plan", "-m", "4")])
def test_each_refusal_is_one_line_and_exit_2(maps, name, command):
    source = maps / f"{name}.geojson"
    line = one_process_error_line(run(command[0], source, *command[1:]))
    assert line.startswith("terrainkit: error: ")
    assert str(source) in line
    assert MAPS[name][1] in line


@pytest.mark.parametrize("name", ["tight-bend", "start-off-path", "two-paths"])
def test_validate_names_the_refusal(maps, name):
    proc = run("validate", maps / f"{name}.geojson")
    assert proc.returncode == 1
    assert MAPS[name][1] in proc.stdout.decode()
    assert "internal-error" not in proc.stdout.decode()


def test_a_distance_past_the_end_from_the_command_line(maps, tmp_path):
    source = tmp_path / "ok.geojson"
    source.write_text(json.dumps({"type": "FeatureCollection", "features": [BOX, _path(GOOD)]}))
    assert run("classify", source, "--distance", "400").returncode in (0, 1)
    line = one_process_error_line(run("classify", source, "--distance", "500"))
    # 60 chords of 1 degree on a 400 mm radius: 60 * 800 sin(0.5 deg) = 418.874 mm
    assert "distance 500 mm runs past the path's end (the path is 418.874 mm long)" in line


def test_path_option_refusals(maps, tmp_path):
    plain = tmp_path / "plain.geojson"
    plain.write_text(json.dumps({"type": "FeatureCollection", "features": [BOX]}))
    path = tmp_path / "path.geojson"
    path.write_text(json.dumps(_path(GOOD)))
    both = tmp_path / "both.geojson"  # holds a path of its own
    both.write_text(json.dumps({"type": "FeatureCollection", "features": [BOX, _path(GOOD)]}))
    cases = {
        ("--path", tmp_path / "missing.geojson"): "missing.geojson: no such file",
        ("--path", maps / "one-point.geojson"): "at least 2 distinct points",
        ("--path", maps / "two-paths.geojson"): "holds 2 LineString features; the path is one",
        ("--start", "5,5,0", "--path", path): "is 7.07107 mm from the path's first vertex",
    }
    for args, said in cases.items():
        line = one_process_error_line(run("classify", plain, *args))
        assert said in line, line
    line = one_process_error_line(run("classify", both, "--path", path))
    assert "the map holds a path (feature 1) and --path" in line
    assert run("classify", plain, "--path", path).returncode in (0, 1)
