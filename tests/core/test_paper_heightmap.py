"""The bundled heightmap of the paper's terrain 3 (data/terrains/paper-3-heights.asc).

tools/paper_heightmap.py draws it from the polygon map: boxes on a sloping, bent, noisy
ground. Read with a 2 mm step height it must classify as the polygon map does — the same
counts, and per obstacle on the path the same side and class, its positions and length within
one cell (0.5 mm) — from Python and through the CLI; the script must give the bundled bytes.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest
import shapely

from terrainkit import classify, default_robot, load_terrain, read_heightmap
from terrainkit._data import data_path
from terrainkit.context import HeightmapOptions, MapContext
from tests.core.cli_checks import run

HEIGHTMAP = data_path("terrains", "paper-3-heights.asc")
POLYGONS = data_path("terrains", "paper-3.geojson")
CELL = 0.5
STEP = 2.0
DISTANCE = 140.0
TOOL = data_path().parent / "tools" / "paper_heightmap.py"


def _tool():
    spec = importlib.util.spec_from_file_location("paper_heightmap", TOOL)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("paper_heightmap", module)
    spec.loader.exec_module(module)
    return module


def _rows(records) -> list[tuple]:
    return [
        (r["side"], r["class"], r["u_start"], r["u_end"], r["length"])
        for r in sorted(records, key=lambda r: (r["u_start"], r["side"]))
    ]


def _same(got: list[tuple], expected: list[tuple]) -> None:
    assert [(s, c) for s, c, *_ in got] == [(s, c) for s, c, *_ in expected]
    for (_, _, a, b, n), (_, _, ea, eb, en) in zip(got, expected, strict=True):
        assert abs(a - ea) <= CELL and abs(b - eb) <= CELL and abs(n - en) <= CELL


@pytest.fixture(scope="module")
def polygon_map():
    return classify(load_terrain(POLYGONS), default_robot(), distance=DISTANCE)


def test_the_script_gives_the_bundled_bytes(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(TOOL), "--out", str(tmp_path)], capture_output=True, check=False
    )
    assert proc.returncode == 0, proc.stderr.decode()
    assert (tmp_path / "paper-3-heights.asc").read_bytes() == HEIGHTMAP.read_bytes()


def test_it_classifies_as_the_polygon_map_from_python(polygon_map):
    terrain = MapContext(heights=HeightmapOptions(STEP)).load(HEIGHTMAP)
    got = classify(terrain, default_robot(), distance=DISTANCE)
    assert len(terrain) == len(load_terrain(POLYGONS)) == 16
    assert got.counts == polygon_map.counts
    assert got.obstacle_counts == polygon_map.obstacle_counts
    _same(_rows(got.records.to_dict("records")), _rows(polygon_map.records.to_dict("records")))


def test_each_obstacle_is_its_box_within_a_cell():
    """Every region lies on one box of the map, and its area is the box's within the cells its
    outline crosses; the heights are the box's over the ground (2 % and 1 % slopes, 0.6 mm
    swell, noise): between height - 1.5 and height + 6 mm over the map's extent."""
    terrain = MapContext(heights=HeightmapOptions(STEP)).load(HEIGHTMAP)
    raster = terrain.to_geojson()["features"]
    boxes = [
        f
        for f in json.loads(POLYGONS.read_text())["features"]
        if f["properties"]["kind"] != "start"
    ]
    shapes = [shapely.geometry.shape(f["geometry"]) for f in boxes]
    matched = set()
    for feature in raster:
        if feature["properties"].get("kind") == "start":
            continue
        region = shapely.geometry.shape(feature["geometry"])
        hits = [k for k, s in enumerate(shapes) if s.contains(region.representative_point())]
        assert len(hits) == 1, feature["id"]
        box = shapes[hits[0]]
        assert abs(region.area - box.area) <= box.length * CELL
        height = boxes[hits[0]]["properties"]["height"]
        assert height - 1.5 < feature["properties"]["height_max"] < height + 6.0
        matched.add(hits[0])
    assert len(matched) == len(boxes)


def test_its_ground_alone_has_no_obstacle():
    tool = _tool()
    flat = tool.heights({"features": []})
    assert np.ptp(flat) > 3 * STEP  # the ground spans more than the highest box stands
    terrain = read_heightmap(flat, step_height=STEP, cell_size=CELL, name="ground")
    assert len(terrain) == 0


def test_it_classifies_as_the_polygon_map_through_the_cli(polygon_map):
    proc = run(
        "classify", HEIGHTMAP, "--step-height", str(STEP), "--distance", str(DISTANCE),
        "--format", "json",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr.decode()
    got = json.loads(proc.stdout)
    expected = json.loads(run("classify", POLYGONS, "--format", "json").stdout)
    assert got["counts"] == expected["counts"] == polygon_map.counts
    assert got["obstacle_counts"] == expected["obstacle_counts"]
    _same(_rows(got["records"]), _rows(expected["records"]))
