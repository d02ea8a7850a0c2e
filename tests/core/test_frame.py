"""Units and CRS: a map in its own frame is measured in mm from its start and written back in its
own coordinates; degrees are refused naming reprojection; a map in a CRS without start is refused
naming --start (terrainkit.frame, the reader, classify's outputs)."""

from __future__ import annotations

import builtins
import copy
import json
from pathlib import Path

import numpy as np
import pytest
import shapely

from terrainkit import Robot, TerrainFileError, classify, load_terrain, read_terrain
from terrainkit._data import data_path
from terrainkit.frame import LOCAL_MM_WKT, Frame, crs_info, frame_of, local_wkt

PAPER_3 = data_path("terrains", "paper-3.geojson")
#: UTM-like shift of the paper's terrain once it is in metres (zone 33N: EPSG:32633).
EAST, NORTH = 500_000.0, 5_500_000.0
UTM = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}


def in_metres(document: dict, *, crs: dict | None = UTM, start: bool = True) -> dict:
    """The paper terrain in metres, shifted to UTM-like coordinates (the start's distance too)."""
    data = copy.deepcopy(document)
    for member in ("terrainkit", "crs"):  # the bundled map's own frame (local mm) goes
        data.pop(member, None)
    kept = []
    for feature in data["features"]:
        geometry, properties = feature["geometry"], feature["properties"]
        if geometry["type"] == "Point":
            if not start:
                continue
            x, y = geometry["coordinates"]
            geometry["coordinates"] = [x / 1000 + EAST, y / 1000 + NORTH]
            if "distance" in properties:
                properties["distance"] /= 1000
        else:
            geometry["coordinates"] = [
                [[x / 1000 + EAST, y / 1000 + NORTH] for x, y in ring]
                for ring in geometry["coordinates"]
            ]
        kept.append(feature)
    data["features"] = kept
    if crs is not None:
        data["crs"] = crs
    return data


@pytest.fixture(scope="module")
def paper() -> dict:
    return json.loads(PAPER_3.read_text("utf-8"))


def test_a_utm_map_classifies_as_the_mm_original(paper) -> None:
    original = classify(load_terrain(paper), Robot())
    terrain = load_terrain(in_metres(paper))
    assert terrain.frame == Frame("m", "EPSG:32633", (EAST, NORTH), declared=True)
    assert terrain.start.distance == pytest.approx(140.0)
    result = classify(terrain, Robot())
    assert result.counts == original.counts
    assert result.obstacle_counts == original.obstacle_counts
    np.testing.assert_allclose(result.records["length"], original.records["length"], atol=1e-6)
    # (map - start) * 1000: rock-01's first vertex, by hand
    (x, y), *_ = paper["features"][1]["geometry"]["coordinates"][0]
    first = shapely.get_coordinates(terrain.geometries[0])[0]
    np.testing.assert_allclose(first, [x, y], atol=1e-6)


def test_the_units_member_alone_declares_metres(paper) -> None:
    data = in_metres(paper, crs=None)
    data["terrainkit"] = {"units": "m"}
    terrain = load_terrain(data)
    assert (terrain.frame.units, terrain.frame.crs) == ("m", None)
    assert classify(terrain, Robot()).counts == classify(load_terrain(paper), Robot()).counts


def test_declared_units_are_not_taken_for_degrees(paper) -> None:
    # 0.2 m across near the origin: inside [-180, 180] x [-90, 90] and under 1 unit, which an
    # undeclared map would be refused for; the member says metres
    data = in_metres(paper, crs=None)
    for feature in data["features"]:
        feature["geometry"] = json.loads(
            shapely.to_geojson(
                shapely.transform(
                    shapely.geometry.shape(feature["geometry"]), lambda xy: xy - [EAST, NORTH]
                )
            )
        )
    with pytest.raises(TerrainFileError) as undeclared:
        load_terrain(data)
    assert undeclared.value.code == "units-degrees"
    assert "reproject" in str(undeclared.value)
    data["terrainkit"] = {"units": "m"}
    assert len(load_terrain(data)) == len(paper["features"]) - 1  # every obstacle, not the start


def test_a_map_in_a_crs_without_start_names_start(paper) -> None:
    data = in_metres(paper, start=False)
    with pytest.raises(TerrainFileError) as raised:
        load_terrain(data, name="utm.geojson")
    assert raised.value.code == "start-missing"
    assert "--start X,Y,HEADING" in str(raised.value) and "EPSG:32633" in str(raised.value)
    placed = load_terrain(data, start=(EAST, NORTH, 0.0))
    original = classify(load_terrain(paper), Robot(), 140)
    assert classify(placed, Robot(), 140).counts == original.counts


def test_a_far_map_without_crs_or_start_is_refused(paper) -> None:
    # a UTM export whose GeoJSON lost its crs: every obstacle over 1 km (of mm) from the origin
    reading = read_terrain(in_metres(paper, crs=None, start=False))
    terrain, problems = reading.terrain, list(reading.problems)
    assert terrain is None
    assert [p.code for p in problems] == ["start-missing"]
    assert "projected coordinates" in problems[0].message


def test_a_geographic_crs_is_refused_naming_reprojection(paper) -> None:
    data = in_metres(paper, crs={"type": "name", "properties": {"name": "EPSG:4326"}})
    with pytest.raises(TerrainFileError) as raised:
        load_terrain(data)
    assert raised.value.code == "units-degrees"
    assert "reproject" in str(raised.value) and "EPSG:4326" in str(raised.value)


@pytest.mark.parametrize(
    ("member", "problem"),
    [
        ({"terrainkit": {"units": "furlong"}}, "allowed: mm, cm, m"),
        ({"terrainkit": "m"}, "must be an object"),
        ({"crs": {"type": "name"}}, "names no CRS"),
    ],
)
def test_a_frame_that_names_nothing_usable_is_frame_invalid(member, problem) -> None:
    frame, problems = frame_of({"type": "FeatureCollection", **member})
    assert frame == Frame()
    ((code, message),) = problems
    assert code == "frame-invalid" and problem in message


def test_the_source_crs_wins_over_the_members() -> None:
    document = {"crs": {"type": "name", "properties": {"name": "EPSG:3857"}}}
    frame, problems = frame_of(document, "EPSG:32633")
    assert (frame.crs, frame.units, problems) == ("EPSG:32633", "m", [])


def test_start_replaces_the_start_feature_and_is_written_back(paper) -> None:
    moved = load_terrain(paper, start=(10.0, -5.0, 90.0))
    assert (moved.start.x, moved.start.y, moved.start.heading) == (10.0, -5.0, 90.0)
    assert moved.start.distance == 140.0  # the feature's distance is kept
    (start,) = [f for f in moved.to_geojson()["features"] if f["properties"]["kind"] == "start"]
    assert start["geometry"]["coordinates"] == [10.0, -5.0]
    assert start["properties"]["heading"] == 90.0
    assert paper["features"][0]["geometry"]["coordinates"] == [0.0, 0.0]  # input untouched


def test_outputs_are_in_the_maps_own_coordinates_and_crs(paper) -> None:
    data = in_metres(paper)
    output = classify(load_terrain(data), Robot()).to_geojson()
    assert output["crs"] == UTM
    assert output["terrainkit"] == {"units": "m", "crs": "EPSG:32633"}
    for given, written in zip(data["features"], output["features"], strict=False):
        np.testing.assert_allclose(
            shapely.get_coordinates(shapely.geometry.shape(written["geometry"])),
            shapely.get_coordinates(shapely.geometry.shape(given["geometry"])),
            atol=1e-9,
        )
    lanes = [f for f in output["features"] if f["properties"]["kind"] == "lane"]
    # the left lane, v in [inner, outer] = [20, 50] mm beside the start: metres from it
    xmin, ymin, _, ymax = shapely.geometry.shape(lanes[0]["geometry"]).bounds
    assert (ymin, ymax) == pytest.approx((NORTH + 0.020, NORTH + 0.050))
    assert xmin == pytest.approx(EAST - 0.046)  # the rear foot's reach: -40 - 12/2 mm


def test_a_local_map_is_written_with_an_engineering_crs_in_mm(paper) -> None:
    output = load_terrain(paper).to_geojson()
    assert output["crs"] == {"type": "name", "properties": {"name": LOCAL_MM_WKT}}
    assert output["terrainkit"] == {"units": "mm"}
    # and it reads back as the same local frame (no start needed: the origin is the map's)
    info = crs_info(LOCAL_MM_WKT)
    assert (info.kind, info.units) == ("local", "mm")
    no_start = {**output, "features": output["features"][1:]}
    assert load_terrain(no_start).frame.needs_start is False


def test_crs_units_without_pyproj(monkeypatch, request) -> None:
    real_import = builtins.__import__

    def without_pyproj(name, *args, **kwargs):
        if name == "pyproj":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", without_pyproj)
    crs_info.cache_clear()  # memoised: what pyproj said must not answer here, nor this later
    request.addfinalizer(crs_info.cache_clear)
    assert crs_info("urn:ogc:def:crs:EPSG::32633").units == "m"
    assert crs_info("EPSG:4326").kind == "geographic"
    assert crs_info(local_wkt("m")).units == "m"
    assert crs_info("EPSG:2263").units is None  # NY State Plane, US feet: unknown without pyproj
    feet = (
        'PROJCS["x",GEOGCS["y",UNIT["degree",0.0174532925199433]],'
        'UNIT["US survey foot",0.3048006096012192]]'
    )
    assert crs_info(feet).units == "us-ft"
    _, problems = frame_of({"crs": {"type": "name", "properties": {"name": "EPSG:2263"}}})
    assert problems and "pip install terrainkit[gis]" in problems[0][1]


def test_crs_units_with_pyproj() -> None:
    pytest.importorskip("pyproj")
    assert crs_info("EPSG:2263").units == "us-ft"
    assert crs_info("EPSG:27700").units == "m"


def test_cli_refuses_a_utm_map_without_start_naming_start(cli, paper, tmp_path: Path) -> None:
    path = tmp_path / "utm.geojson"
    path.write_text(json.dumps(in_metres(paper, start=False)))
    result = cli("classify", path)
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and "--start" in result.stderr
    placed = cli("classify", path, "--start", f"{EAST},{NORTH},0", "--distance", "140")
    original = cli("classify", PAPER_3, "--format", "json")
    assert placed.exit_code == 0
    # paper-3's last two rocks start past u = 140 + 46, the front reach of a 140 mm walk
    assert "11 on the path, 3 off the path, 2 outside the section" in placed.stdout
    assert json.loads(original.stdout)["obstacle_counts"]["on_path"] == 11


def test_cli_refuses_a_malformed_start(cli) -> None:
    result = cli("classify", PAPER_3, "--start", "1,2,3,4")
    assert result.exit_code == 2
    assert "X,Y,HEADING" in result.stderr


def test_obstacle_counts_by_hand(paper) -> None:
    result = classify(load_terrain(paper), Robot())
    off_lane = {f["id"] for f in paper["features"] if str(f["id"]).startswith("off-lane")}
    placements = dict(zip(result.terrain.ids, result.placements, strict=True))
    assert {i for i, p in placements.items() if p == "off_path"} == off_lane
    # at D = 0 the section ends at the front reach, 46 mm: what starts past it is outside
    short = classify(load_terrain(paper), Robot(), 0)
    terrain = short.terrain
    bounds = shapely.bounds(terrain.geometries)
    on_path = {i for ids in short.records["ids"] for i in ids}
    outside = {
        i for i, b in zip(terrain.ids, bounds, strict=True) if b[0] > 46 and i not in on_path
    }
    assert {
        i for i, p in zip(terrain.ids, short.placements, strict=True) if p == "outside_section"
    } == outside
    assert (
        short.obstacle_counts["total"]
        == len(paper["features"]) - 1
        == sum(short.obstacle_counts[k] for k in ("on_path", "off_path", "outside_section"))
    )
