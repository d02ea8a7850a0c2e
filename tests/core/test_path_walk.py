"""Walking a curved path: the same obstacles laid along a left arc, a right arc and an S-curve
describe as on the straight path; lengths along an arc by hand; the outputs follow the path;
the path read from GeoJSON, a GeoPackage and ``--path``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely

from terrainkit import load_robot, load_terrain
from terrainkit.classify import TOLERANCE, classify
from terrainkit.context import MapContext
from terrainkit.path import DENSIFY_ERROR, PathFrame
from tests.core.path_layouts import PATHS, arc, laid_along

ROBOT = load_robot()
#: Obstacles turned in (s, n) have oblique edges, which bend in the world and are densified:
#: their lengths may differ by the densifying error at each end (terrainkit.path).
LENGTHS = 2 * DENSIFY_ERROR


def _turned_boxes():
    """Boxes turned by various angles on both lanes, some across a lane's edge."""
    boxes = []
    for k, (s, n, turn) in enumerate(
        [(60, 30, 20), (95, -35, 45), (140, 45, 10), (180, -25, 70), (230, 20, 33)]
    ):
        box = shapely.affinity.rotate(shapely.box(s, n - 6, s + 12, n + 6), turn)
        boxes.append(
            {
                "type": "Feature",
                "id": f"turned-{k}",
                "properties": {},
                "geometry": json.loads(shapely.to_geojson(box)),
            }
        )
    start = {
        "type": "Feature",
        "properties": {"kind": "start", "distance": 200},
        "geometry": {"type": "Point", "coordinates": [0, 0]},
    }
    return load_terrain({"type": "FeatureCollection", "features": [start, *boxes]}, name="t")


def _straight_maps(paper_terrain_path):
    return [load_terrain(paper_terrain_path(k)) for k in (1, 2, 3)] + [_turned_boxes()]


def _compare(straight, curved, distance):
    a, b = classify(straight, ROBOT, distance), classify(curved, ROBOT, distance)
    assert a.counts == b.counts
    assert a.passable == b.passable
    assert [v.to_dict() for v in a.violations] == [v.to_dict() for v in b.violations]
    ra, rb = a.records, b.records
    assert ra["side"].tolist() == rb["side"].tolist()
    assert ra["class"].tolist() == rb["class"].tolist()
    assert [tuple(i) for i in ra["ids"]] == [tuple(i) for i in rb["ids"]]
    for column in ("length", "u_start", "u_end"):
        assert np.abs(ra[column].to_numpy() - rb[column].to_numpy()).max(initial=0) < LENGTHS
    return a, b


@pytest.mark.parametrize("name", sorted(PATHS))
def test_obstacles_along_a_curve_describe_as_on_the_straight_path(name, paper_terrain_path):
    for straight in _straight_maps(paper_terrain_path):
        curved = load_terrain(laid_along(straight, PATHS[name]), name=straight.source)
        # the walk heads along the path's first chord
        assert abs(curved.start.heading) == pytest.approx(0.5, abs=1e-9)
        distance = straight.start.distance or 150.0
        for d in (0.0, 40.0, distance):
            _compare(straight, curved, d)
        assert curved.path.length > distance + ROBOT.reach[1]


def test_the_curves_bend_both_ways():
    # the three paths of the test really are a left arc, a right arc and an S
    def turns(points):
        d = np.diff(points, axis=0)
        cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
        return np.sign(np.where(np.abs(cross) < 1e-9, 0, cross)).astype(int)

    assert set(turns(PATHS["left-arc"])) == {1}
    assert set(turns(PATHS["right-arc"])) == {-1}
    s = turns(PATHS["s-curve"])
    assert s[0] == 1 and s[-1] == -1 and set(s) <= {-1, 0, 1}


def test_lengths_along_an_arc_are_the_arc_length_on_the_path():
    # a ring sector beside a 1-degree-chord arc of radius 400, bounded by the radial lines
    # through vertices 20 and 27 (the chords' bisectors): along the path it spans exactly 7
    # chords from the 20th, whatever its width across
    radius, chord = 400.0, 2 * 400.0 * math.sin(math.radians(0.5))
    path = arc(radius, 90.0)
    centre = np.array([0.0, radius])
    angles = np.radians(np.linspace(20, 27, 71))

    def ring(r):
        return centre + r * np.column_stack([np.sin(angles), -np.cos(angles)])

    inner, outer = ring(radius - 42.0), ring(radius - 28.0)  # n from 28 to 42: the left lane
    sector = shapely.Polygon(np.vstack([outer, inner[::-1]]))
    start = [
        {
            "type": "Feature",
            "properties": {"kind": "start"},
            "geometry": shapely.geometry.mapping(shapely.Point(0, 0)),
        }
    ]
    features = [
        {
            "type": "Feature",
            "id": "ring",
            "properties": {},
            "geometry": json.loads(shapely.to_geojson(sector)),
        },
        {
            "type": "Feature",
            "properties": {"kind": "path"},
            "geometry": {"type": "LineString", "coordinates": path.tolist()},
        },
        *start,
    ]
    terrain = load_terrain({"type": "FeatureCollection", "features": features})
    record = classify(terrain, ROBOT.__class__(foot_clearance=0), 100).records.iloc[0]
    assert record["side"] == "left"
    assert record["u_start"] == pytest.approx(20 * chord, abs=1e-9)
    assert record["length"] == pytest.approx(7 * chord, abs=1e-9)
    # on the straight path this would be the sector's extent in x, far less (it bends away)
    assert sector.bounds[2] - sector.bounds[0] < 7 * chord - 1


def test_classify_outputs_follow_the_path(paper_terrain_path, cli, tmp_path):
    straight = load_terrain(paper_terrain_path(3))
    path = PATHS["left-arc"]
    source = tmp_path / "arc.geojson"
    source.write_text(json.dumps(laid_along(straight, path)))
    result = cli("classify", str(source), "--distance", "66", "--format", "json")
    data = json.loads(result.output)
    plain = json.loads(cli("classify", "paper-3", "--distance", "66", "--format", "json").output)
    assert data["counts"] == plain["counts"]
    for ours, theirs in zip(data["records"], plain["records"], strict=True):
        assert ours["u_start"] == pytest.approx(theirs["u_start"], abs=LENGTHS)  # s, not x
    document = json.loads(
        cli("classify", str(source), "--distance", "66", "--format", "geojson").output
    )
    lanes = [f for f in document["features"] if f["properties"].get("kind") == "lane"]
    frame = PathFrame.of(path)
    rear, front = ROBOT.reach
    for lane in lanes:
        polygon = shapely.geometry.shape(lane["geometry"])
        assert polygon.is_valid and len(polygon.interiors) == 0
        local = frame.to_frame(shapely.get_coordinates(polygon))
        lo, hi = (ROBOT.inner, ROBOT.outer)
        if lane["properties"]["side"] == "right":
            lo, hi = -hi, -lo
        # every vertex is on the lane's offset curves or its ends: a curved band in the world
        assert np.abs(local[:, 1] - np.where(np.abs(local[:, 1] - lo) < 1e-6, lo, hi)).max() < 1e-6
        assert local[:, 0].min() == pytest.approx(rear, abs=1e-6)
        assert local[:, 0].max() == pytest.approx(front + 66, abs=1e-6)
        # and it bends: the world polygon is far from its chord box
        assert polygon.area < shapely.box(*polygon.bounds).area * 0.99
    assert any(f["properties"].get("kind") == "path" for f in document["features"])


def test_a_path_given_apart_from_the_map(paper_terrain_path, cli, tmp_path):
    straight = load_terrain(paper_terrain_path(3))
    document = laid_along(straight, PATHS["s-curve"])
    path_feature = next(f for f in document["features"] if f["properties"].get("kind") == "path")
    document["features"].remove(path_feature)
    (tmp_path / "map.geojson").write_text(json.dumps(document))
    (tmp_path / "path.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": [path_feature]})
    )
    (tmp_path / "bare.geojson").write_text(json.dumps(path_feature["geometry"]))
    for given in ("path.geojson", "bare.geojson"):
        terrain = MapContext(path=tmp_path / given).load(tmp_path / "map.geojson")
        _compare(straight, terrain, 66.0)
    out = cli(
        "classify",
        str(tmp_path / "map.geojson"),
        "--path",
        str(tmp_path / "path.geojson"),
        "--distance",
        "66",
    )
    assert out.exit_code == 0


def test_a_map_in_metres_walks_its_path_in_millimetres(paper_terrain_path):
    # the same map in metres, in a UTM-like frame: the path is in the map's units too
    straight = load_terrain(paper_terrain_path(3))
    document = laid_along(straight, PATHS["right-arc"])
    origin = np.array([500_000.0, 5_400_000.0])

    def to_metres(geometry):
        shape = shapely.geometry.shape(geometry)
        moved = shapely.transform(shape, lambda xy: xy / 1000 + origin)
        return json.loads(shapely.to_geojson(moved))

    for feature in document["features"]:
        feature["geometry"] = to_metres(feature["geometry"])
        if feature["properties"].get("kind") == "start":  # in the map's units too
            feature["properties"]["distance"] /= 1000
    document["crs"] = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}
    curved = load_terrain(document)
    assert curved.frame.crs and curved.path.length == pytest.approx(
        PathFrame.of(PATHS["right-arc"]).length, rel=1e-9
    )
    _compare(straight, curved, 66.0)


gpd = pytest.importorskip("geopandas")


@pytest.mark.filterwarnings("ignore:'crs' was not provided")
def test_a_geopackage_map_holds_its_path(paper_terrain_path, tmp_path, cli):
    pytest.importorskip("pyogrio")
    straight = load_terrain(paper_terrain_path(3))
    document = laid_along(straight, PATHS["left-arc"])
    frame = gpd.GeoDataFrame.from_features(document["features"])
    frame["kind"] = frame["kind"].where(frame["kind"].notna(), "obstacle")
    frame["id"] = [f.get("id") for f in document["features"]]
    target = tmp_path / "arc.gpkg"
    frame.to_file(target, driver="GPKG", engine="pyogrio")
    curved = load_terrain(target)
    assert curved.path is not None
    _compare(straight, curved, 66.0)
    # and the path alone as a GeoPackage line layer, for --path
    obstacles = frame[frame["kind"] != "path"]
    obstacles.to_file(tmp_path / "map.gpkg", driver="GPKG", engine="pyogrio")
    frame[frame["kind"] == "path"].to_file(tmp_path / "path.gpkg", driver="GPKG", engine="pyogrio")
    terrain = MapContext(path=str(tmp_path / "path.gpkg")).load(str(tmp_path / "map.gpkg"))
    _compare(straight, terrain, 66.0)
    written = tmp_path / "out.gpkg"
    out = cli("classify", str(target), "--distance", "66", "--format", "gpkg", "-o", str(written))
    assert out.exit_code == 0, out.output
    assert _layers(written)[:4] == ["obstacles", "start", "lanes", "path"]
    lanes = gpd.read_file(written, layer="lanes")
    assert len(lanes) == 2 and lanes.geometry.is_valid.all()
    line = gpd.read_file(written, layer="path").geometry.iloc[0]
    assert np.abs(shapely.get_coordinates(line) - PATHS["left-arc"]).max() < 1e-9
    _compare(straight, load_terrain(written), 66.0)  # the written map reads back, path and all


def _layers(path):
    import pyogrio

    return [name for name, _ in pyogrio.list_layers(path)]


def test_tolerance_is_the_method_s():
    assert TOLERANCE == 1e-3 and DENSIFY_ERROR <= TOLERANCE / 10
