"""The Python API meets geopandas and shapely: load_terrain takes mappings with tuples and any
object with ``__geo_interface__`` (ids from an ``id`` column or the index); Terrain and
Classification expose ``__geo_interface__`` and ``to_geodataframe()``."""

from __future__ import annotations

import sys

import pytest
import shapely
import shapely.geometry

from terrainkit import Robot, classify, load_terrain
from terrainkit._data import data_path
from terrainkit.gis import GisUnavailable

PAPER_3 = data_path("terrains", "paper-3.geojson")


@pytest.fixture(scope="module")
def paper():
    return load_terrain(PAPER_3)


def test_a_mapping_with_tuples_reads_as_with_lists() -> None:
    box = shapely.box(50, -45, 62, -25)  # a large obstacle on the right, 12 mm long
    mapping = shapely.geometry.mapping(box)
    assert isinstance(mapping["coordinates"][0][0], tuple)
    feature = {"type": "Feature", "id": "rock", "properties": {}, "geometry": mapping}
    terrain = load_terrain({"type": "FeatureCollection", "features": (feature,)})
    assert terrain.ids == ("rock",)
    assert shapely.equals(terrain.geometries[0], box)
    assert classify(terrain, Robot(), 10).counts["small_right"] == 1


def test_a_shapely_geometry_is_a_one_obstacle_terrain() -> None:
    terrain = load_terrain(shapely.box(50, 25, 60, 45))
    assert (len(terrain), terrain.ids, terrain.source) == (1, (0,), "<Polygon>")


def test_terrain_geo_interface_feeds_shapely_and_geopandas(paper) -> None:
    gpd = pytest.importorskip("geopandas")
    interface = paper.__geo_interface__
    assert interface["type"] == "FeatureCollection"
    shapes = [shapely.geometry.shape(f["geometry"]) for f in interface["features"]]
    obstacles = [s for s in shapes if s.geom_type == "Polygon"]
    assert all(shapely.equals(a, b) for a, b in zip(obstacles, paper.geometries, strict=True))
    frame = gpd.GeoDataFrame.from_features(paper)  # reads __geo_interface__
    assert len(frame) == len(interface["features"])


def test_to_geodataframe_and_back(paper) -> None:
    pytest.importorskip("geopandas")
    frame = paper.to_geodataframe()
    assert list(frame["id"][1:4]) == ["rock-01", "rock-02", "rock-03"]
    assert frame.crs.axis_info[0].unit_name == "millimetre" and not frame.crs.is_geographic
    again = load_terrain(frame)
    assert again.ids == paper.ids
    assert classify(again, Robot()).counts == classify(paper, Robot()).counts


def test_ids_come_from_the_id_column_else_the_index() -> None:
    gpd = pytest.importorskip("geopandas")
    rocks = gpd.GeoDataFrame(
        {"height": [4.0, None]},
        geometry=[shapely.box(50, 25, 60, 45), shapely.box(80, -45, 86, -25)],
        index=["left-rock", "right-rock"],
    )
    assert load_terrain(rocks).ids == ("left-rock", "right-rock")
    # via to_json() the ids would be '0', '1' ... here the index's own labels, ints stay ints
    assert load_terrain(rocks.reset_index(drop=True)).ids == (0, 1)
    rocks["id"] = ["a", "b"]
    terrain = load_terrain(rocks)
    assert terrain.ids == ("a", "b")
    assert terrain.heights == (4.0, None)  # a pandas null is no height, not a bad one
    series = load_terrain(rocks.geometry)  # a GeoSeries: its index
    assert series.ids == ("left-rock", "right-rock")


def test_a_geodataframe_in_utm_is_read_in_its_crs() -> None:
    gpd = pytest.importorskip("geopandas")
    frame = gpd.read_file(PAPER_3)
    frame.geometry = frame.geometry.scale(0.001, 0.001, origin=(0, 0)).translate(5e5, 5.5e6)
    frame = frame.set_crs(32633, allow_override=True)
    terrain = load_terrain(frame)  # its start row is in it, in metres
    assert (terrain.frame.crs, terrain.frame.units) == ("EPSG:32633", "m")
    # the start row's distance is in the map's units: 140 mm written as 140 (metres) here
    assert terrain.start.distance == 140_000
    result = classify(terrain, Robot(), 140)
    assert result.counts == classify(load_terrain(PAPER_3), Robot(), 140).counts
    out = result.to_geodataframe()
    assert out.crs.to_epsg() == 32633
    assert out.total_bounds[0] == pytest.approx(5e5, abs=1)


def test_classification_geo_interface_and_geodataframe(paper) -> None:
    pytest.importorskip("geopandas")
    result = classify(paper, Robot())
    interface = result.__geo_interface__
    assert interface["obstacle_counts"] == result.obstacle_counts
    frame = result.to_geodataframe()
    obstacles = frame[frame["kind"] == "obstacle"].set_index("id")
    for record in result.to_dict()["obstacles"]:
        (fid,) = record["ids"]
        assert obstacles.loc[fid, "class"] == record["class"]
    assert (frame["kind"] == "lane").sum() == 2


def test_to_geodataframe_without_geopandas_names_the_extra(paper, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "geopandas", None)
    with pytest.raises(GisUnavailable, match=r"pip install terrainkit\[gis\]"):
        paper.to_geodataframe()
    with pytest.raises(GisUnavailable, match="geopandas"):
        classify(paper, Robot()).to_geodataframe()
