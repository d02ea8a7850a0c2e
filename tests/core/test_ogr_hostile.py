"""Issue 22 items 2-4 on the OGR and Python-object surfaces: every geometry OGR hands over has
its documented result (docs/gis.md's table), CRS units are read with their factor, sources and
objects are bounded, and the API's smaller faults are one error of the hierarchy.

Each kind runs once as a real process (``python -m terrainkit``) within a time and memory
bound (tests/core/ogr_layers.py): exit 0, 1 or 2 as the verdict says, the one stderr line, no
traceback. The expected values are worked out by hand from the layers written here.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
import zipfile
from pathlib import Path

import pytest

pytest.importorskip("pyogrio")

import terrainkit
from terrainkit import ParameterError, RobotConfigError, load_terrain, read_terrain
from terrainkit.frame import crs_info, frame_of
from tests.core import ogr_layers as L
from tests.core.ogr_layers import bounded_python, bounded_run, error_line

# --------------------------------------------------------------------------------------------
# Every geometry kind: its result, as the reader gives it and as a command prints it

#: kind -> (WKB, the obstacle's area in mm² when it is read, else the refusal's words)
READ = {
    "polygon": (L.polygon, 100.0),
    "triangle": (L.triangle, 50.0),  # read as the Polygon it is: half the 10 x 10 square
    "polygon-zm": (L.polygon_zm, 100.0),  # Z and M dropped
    "curve-polygon": (L.circle, math.pi * 25),  # linearised by GDAL
    "multi-surface": (L.multi_surface, math.pi * 25),
    "collection-of-polygons": (
        lambda: L.wkt(
            "GEOMETRYCOLLECTION (POLYGON ((100 25, 110 25, 110 35, 100 35, 100 25)), "
            "MULTIPOLYGON (((120 25, 125 25, 125 30, 120 25))))"
        ),
        112.5,  # 100 + the half of 5 x 5: one MultiPolygon
    ),
}
REFUSED = {
    "empty-polygon": (lambda: L.wkt("POLYGON EMPTY"), "an empty Polygon (no coordinates)"),
    "tin": (L.tin, "a TIN is a surface of 3-D faces, not a footprint"),
    "polyhedral": (L.polyhedral_surface, "a PolyhedralSurface is a surface of 3-D faces"),
    "compound-curve": (L.compound_curve, 'unsupported geometry type "LineString"'),
    "line": (
        lambda: L.wkt("LINESTRING (100 30, 110 30)"),
        'unsupported geometry type "LineString"',
    ),
    "mixed-collection": (
        lambda: L.wkt(
            "GEOMETRYCOLLECTION (POINT (1 2), POLYGON ((100 25, 110 25, 110 35, 100 25)))"
        ),
        "a GeometryCollection of Point, Polygon: an obstacle is polygonal, the start one Point",
    ),
    "empty-collection": (lambda: L.wkt("GEOMETRYCOLLECTION EMPTY"), "an empty GeometryCollection"),
}


@pytest.mark.parametrize("kind", list(READ))
def test_a_geometry_kind_gdal_gives_is_read_as_its_polygon(tmp_path, kind) -> None:
    make, area = READ[kind]
    path = L.write_layer(tmp_path / "map.gpkg", [make()], ids=["rock"])
    terrain = load_terrain(path)
    assert terrain.ids == ("rock",)
    assert terrain.geometries[0].area == pytest.approx(area, rel=0.01)
    assert terrain.geometries[0].geom_type in ("Polygon", "MultiPolygon")
    assert not terrain.geometries[0].has_z


@pytest.mark.parametrize("kind", list(REFUSED))
def test_a_geometry_kind_terrains_cannot_hold_is_refused_naming_the_feature(tmp_path, kind) -> None:
    make, words = REFUSED[kind]
    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon(), make()], ids=["ok", "odd"])
    reading = read_terrain(path)
    assert reading.terrain is None
    errors = [p for p in reading.problems if p.severity == "error"]
    assert [(p.feature, p.id) for p in errors] == [(1, "odd")]
    assert words in errors[0].message
    # the refused geometry reached the reader as none: no "no geometry" warning beside it
    assert [p.code for p in reading.problems if p.code == "geometry-missing"] == []


def test_wkb_that_gdal_would_not_write_is_refused_naming_its_type() -> None:
    from terrainkit._ogr_geometry import geometries_of

    found = geometries_of([L.polygon(), b"\x01\x63\x00\x00\x00junk", None], 4, ["a", "b", "c"])
    assert [(p.code, p.feature, p.id) for p in found.problems] == [("geometry-invalid", 5, "b")]
    assert "the geometry (WKB type 99) cannot be read" in found.problems[0].message
    assert [s and s["type"] for s in found.shapes] == ["Polygon", None, None]
    assert found.vertices == 5


#: The kinds geopandas itself can read (GEOS has no Triangle, TIN, PolyhedralSurface).
IN_GEOPANDAS = [k for k in [*READ, *REFUSED] if k not in ("triangle", "tin", "polyhedral")]


@pytest.mark.parametrize("kind", IN_GEOPANDAS)
def test_a_geodataframe_read_from_a_layer_has_the_layers_verdict(tmp_path, kind) -> None:
    geopandas = pytest.importorskip("geopandas")
    make = {**READ, **REFUSED}[kind][0]
    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon(), make()], ids=["ok", "odd"])
    layer = read_terrain(path)
    frame = read_terrain(geopandas.read_file(path))
    assert [(p.code, p.feature, p.message) for p in frame.problems] == [
        (p.code, p.feature, p.message) for p in layer.problems
    ]
    assert (frame.terrain is None) == (layer.terrain is None)


@pytest.mark.parametrize("kind", ["polygon", "triangle", "curve-polygon", "polygon-zm"])
def test_classify_reads_the_kind_as_a_process(tmp_path, kind) -> None:
    path = L.write_layer(tmp_path / "map.gpkg", [READ[kind][0]()], ids=["rock"])
    proc = bounded_run("classify", "--format", "json", path)
    assert (proc.returncode, proc.stderr) == (0, "")
    result = json.loads(proc.stdout)
    assert [o["ids"] for o in result["obstacles"]] == [["rock"]]


@pytest.mark.parametrize("kind", list(REFUSED))
def test_classify_refuses_the_kind_in_one_line_as_a_process(tmp_path, kind) -> None:
    make, words = REFUSED[kind]
    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon(), make()], ids=["ok", "odd"])
    line = error_line(bounded_run("classify", path))
    assert line.startswith(f'terrainkit: error: {path}: feature 1 ("odd"): ')
    assert words in line


@pytest.mark.parametrize(
    "driver, suffix", [("GPKG", "gpkg"), ("ESRI Shapefile", "shp"), ("FlatGeobuf", "fgb")]
)
def test_a_null_geometry_is_skipped_with_one_warning_in_every_driver(tmp_path, driver, suffix):
    # was a TypeError traceback, exit 1 (which scripts read as "impassable")
    path = L.write_layer(
        tmp_path / f"map.{suffix}", [L.polygon(), None], ids=["rock", "void"], driver=driver
    )
    proc = bounded_run("classify", "--format", "json", path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines() == [
        f'terrainkit: warning: {path}: feature 1 ("void"): feature has no geometry; it is ignored'
    ]
    assert [o["ids"] for o in json.loads(proc.stdout)["obstacles"]] == [["rock"]]
    proc = bounded_run("validate", "--format", "json", path)
    assert "Traceback" not in proc.stderr
    codes = [p["code"] for f in json.loads(proc.stdout)["files"] for p in f["problems"]]
    assert "geometry-missing" in codes and "internal-error" not in codes


def test_a_null_geometry_map_is_written_as_a_geopackage(tmp_path) -> None:
    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon(), None], ids=["rock", "void"])
    out = tmp_path / "out.gpkg"
    proc = bounded_run("classify", "--format", "gpkg", "-o", out, path)
    assert proc.returncode == 0, proc.stderr
    assert load_terrain(out).ids == ("rock",)


def test_validate_reports_a_refused_kind_as_a_problem_not_internal_error(tmp_path) -> None:
    path = L.write_layer(tmp_path / "map.gpkg", [L.tin()], ids=["tin"])
    proc = bounded_run("validate", "--format", "json", path)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    problems = [p for f in json.loads(proc.stdout)["files"] for p in f["problems"]]
    assert [(p["code"], p["feature"]) for p in problems] == [("geometry-type-unknown", 0)]


def test_a_start_in_a_one_point_multipoint_layer_is_that_point(tmp_path) -> None:
    path = L.write_layer(
        tmp_path / "map.gpkg",
        [L.polygon(), L.wkt("MULTIPOINT ((5 -3))")],
        ids=["rock", "start"],
        kinds=["obstacle", "start"],
    )
    start = load_terrain(path).start
    assert (start.x, start.y) == (5.0, -3.0)
    path = L.write_layer(
        tmp_path / "two.gpkg",
        [L.polygon(), L.wkt("MULTIPOINT ((5 -3), (6 -3))")],
        ids=["rock", "start"],
        kinds=["obstacle", "start"],
    )
    line = error_line(bounded_run("classify", path))
    assert 'feature 1 ("start"): a MultiPoint start must hold one point (2 points)' in line


def test_a_text_of_100000_brackets_is_text_not_a_recursion_error(tmp_path) -> None:
    deep = "[" * 100_000
    path = L.write_layer(
        tmp_path / "map.gpkg", [L.polygon()], ids=["rock"], extra={"records": [deep]}
    )
    proc = bounded_run("classify", "--format", "json", path)
    assert (proc.returncode, proc.stderr) == (0, "")
    terrain = load_terrain(path)
    assert terrain.features[0]["properties"]["records"] == deep


# --------------------------------------------------------------------------------------------
# CRS units with their factor; non-horizontal CRSs refused

KM = 'LOCAL_CS["k",LOCAL_DATUM["t",32767],UNIT["metre",{}],AXIS["X",EAST],AXIS["Y",NORTH]]'


@pytest.mark.parametrize("factor", ["1000", "1e3", "1E3", "1000.0"])
def test_a_wkt_unit_of_metre_1000_is_the_kilometre(factor) -> None:
    info = crs_info(KM.format(factor))
    assert (info.kind, info.units, info.mm) == ("local", "km", 1_000_000.0)


def test_a_unit_of_any_name_is_read_by_its_factor() -> None:
    chain = (
        'LOCAL_CS["c",LOCAL_DATUM["t",32767],UNIT["chain",20.1168],AXIS["X",EAST],AXIS["Y",NORTH]]'
    )
    info = crs_info(chain)
    assert (info.units, info.mm) == ("chain", pytest.approx(20_116.8))


def test_a_km_map_classifies_in_millimetres(tmp_path) -> None:
    # the 10 mm square at 100..110 mm, written in kilometres: 1e-4 .. 1.1e-4 km
    km = [(x / 1e6, y / 1e6) for x, y in L.SQUARE]
    path = tmp_path / "km.gpkg"
    L.write_layer(
        path,
        [L.polygon(km), L.wkt("POINT (0 0)")],
        ids=["rock", "s"],
        kinds=["obstacle", "start"],
        crs=KM.format("1000"),
    )
    proc = bounded_run("classify", "--format", "json", path)
    assert proc.returncode == 0, proc.stderr
    (rock,) = json.loads(proc.stdout)["obstacles"]
    assert rock["length"] == pytest.approx(10.0)  # read as metres it was 0.01 mm


@pytest.mark.parametrize("crs, what", [("EPSG:5773", "vertical"), ("EPSG:4978", "geocentric")])
def test_a_non_horizontal_crs_is_refused_in_one_line(tmp_path, crs, what) -> None:
    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon()], crs=crs)
    line = error_line(bounded_run("classify", path))
    assert line == (
        f"terrainkit: error: {path}: the map's CRS {crs} is a {what} CRS, not a horizontal one; "
        "an obstacle map is in a projected or engineering (local) CRS"
    )


@pytest.mark.parametrize(
    "crs",
    [
        "EPSG:32633+5773",  # compound: UTM 33N + EGM96 height
        "+proj=utm +zone=33 +ellps=WGS84 +towgs84=0,0,0 +units=m +type=crs",  # a bound CRS
    ],
)
def test_a_compound_or_bound_crs_is_read_by_its_horizontal_part(crs) -> None:
    info = crs_info(crs)
    assert (info.kind, info.units, info.mm) == ("projected", "m", 1000.0)


def test_a_collection_of_one_point_is_the_start(tmp_path) -> None:
    path = L.write_layer(
        tmp_path / "map.gpkg",
        [L.polygon(), L.wkt("GEOMETRYCOLLECTION (POINT (4 -2))")],
        ids=["rock", "s"],
        kinds=["obstacle", "start"],
    )
    start = load_terrain(path).start
    assert (start.x, start.y) == (4.0, -2.0)


def test_the_docs_table_quotes_the_real_messages() -> None:
    table = (Path(__file__).parents[2] / "docs" / "gis.md").read_text("utf-8")
    table = table.split("### Every geometry OGR hands over", 1)[1].split("## Bounds", 1)[0]
    quoted = [q for q in table.split('"')[1::2] if " " in q]
    assert quoted, "the table quotes messages"
    words = [w for _, w in REFUSED.values()]
    for message in quoted:
        assert any(message in w or w in message for w in words), message


def test_an_engineering_crs_in_millimetres_is_the_local_frame() -> None:
    wkt = (
        'ENGCRS["e",EDATUM["d"],CS[Cartesian,2],AXIS["x",east],AXIS["y",north],'
        'LENGTHUNIT["millimetre",0.001]]'
    )
    frame, problems = frame_of(
        {"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": wkt}}}
    )
    assert (problems, frame.units, frame.mm_per_unit, frame.needs_start) == ([], "mm", 1.0, False)


@pytest.mark.parametrize(
    "member, words",
    [
        ({"units": ["m"]}, "\"terrainkit.units\" is ['m']"),
        ({"crs": KM.format("e")}, "cannot tell the units of the CRS"),
        ({"crs": KM.format("0")}, "is 0 mm long; a map unit must be 1e-06 to 1e+09 mm"),
    ],
)
def test_a_frame_that_is_no_frame_is_one_line(tmp_path, member, words) -> None:
    path = tmp_path / "map.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "terrainkit": member, "features": []}))
    line = error_line(bounded_run("classify", path))
    assert words in line and "internal-error" not in line and "failed in" not in line


# --------------------------------------------------------------------------------------------
# Bounds for every source


def _recursive_view(path: Path, rows: int) -> Path:
    """A small GeoPackage whose only layer is an SQL view of ``rows`` computed rows."""
    L.write_layer(path, [L.polygon()], ids=["base"], layer="base")
    with sqlite3.connect(path) as db:
        db.executescript(
            f"""
            CREATE VIEW big AS WITH RECURSIVE c(i) AS
              (SELECT 1 UNION ALL SELECT i + 1 FROM c LIMIT {rows})
              SELECT c.i AS fid, t.geom AS geom, t.id || c.i AS id FROM c, base t;
            INSERT INTO gpkg_contents (table_name, data_type, identifier, srs_id)
              VALUES ('big', 'features', 'big', -1);
            INSERT INTO gpkg_geometry_columns VALUES ('big', 'geom', 'POLYGON', -1, 0, 0);
            """
        )
    db.close()
    return path


def test_a_recursive_sql_view_of_5m_rows_is_refused_at_the_features_limit(tmp_path) -> None:
    path = _recursive_view(tmp_path / "view.gpkg", 5_000_000)
    assert path.stat().st_size < 200_000
    line = error_line(bounded_run("classify", "--layer", "big", path))
    assert line == (
        f"terrainkit: error: {path}: layer 'big' has more than 1,000,000 features: over the "
        "limit of 1,000,000 features (features); raise it with TERRAINKIT_MAX_FEATURES=N"
    )


def test_a_view_within_the_limit_is_read(tmp_path) -> None:
    path = _recursive_view(tmp_path / "view.gpkg", 30)
    # an undefined Cartesian SRS (srs_id -1): GDAL says metres, so the start is needed
    assert len(load_terrain(path, layer="big", start=(0, 0, 0))) == 30


def test_a_table_over_the_features_limit_is_refused_by_its_count(tmp_path) -> None:
    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon()] * 6)
    line = error_line(bounded_run("classify", path, env={"TERRAINKIT_MAX_FEATURES": "5"}))
    assert line.endswith(
        "layer 'map' has 6 features: over the limit of 5 features (features); raise it with "
        "TERRAINKIT_MAX_FEATURES=N"
    )


def test_a_layer_over_the_vertices_limit_is_refused(tmp_path) -> None:
    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon()] * 3)  # 5 vertices each
    line = error_line(bounded_run("classify", path, env={"TERRAINKIT_MAX_VERTICES": "14"}))
    assert "layer 'map' has 15 vertices: over the limit of 14 vertices (vertices)" in line


def test_a_zip_of_a_million_features_is_refused_by_its_decompressed_size(tmp_path) -> None:
    feature = (
        '{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":'
        "[[[100,25],[110,25],[110,35],[100,25]]]}}"
    )
    body = '{"type":"FeatureCollection","features":[' + ",".join([feature] * 1_000_000) + "]}"
    path = tmp_path / "million.zip"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as bundle:
        bundle.writestr("million.geojson", body)
    assert path.stat().st_size < 1_000_000 < 2**26 < len(body)
    for source in (path, f"/vsizip/{path}/million.geojson"):
        line = error_line(bounded_run("classify", source))
        assert line == (
            f"terrainkit: error: {source}: decompressed, larger than the limit of 67,108,864 "
            "bytes (input-bytes); raise it with TERRAINKIT_MAX_INPUT_BYTES=N"
        )


def test_a_geopackage_over_input_bytes_is_refused_like_a_geojson(tmp_path) -> None:
    limit = {"TERRAINKIT_MAX_INPUT_BYTES": "50000"}
    gpkg = L.write_layer(tmp_path / "map.gpkg", [L.polygon()])
    assert gpkg.stat().st_size > 50_000  # a GeoPackage's own tables: ~70 KB
    geojson = tmp_path / "map.geojson"
    geojson.write_text(" " * 50_001 + "{}")
    lines = [error_line(bounded_run("classify", p, env=limit)) for p in (gpkg, geojson)]
    assert [line.split(": ", 3)[3] for line in lines] == [
        "larger than the limit of 50,000 bytes (input-bytes); raise it with "
        "TERRAINKIT_MAX_INPUT_BYTES=N"
    ] * 2


def test_a_shapefile_counts_with_its_sidecars(tmp_path) -> None:
    path = L.write_layer(tmp_path / "map.shp", [L.polygon()], driver="ESRI Shapefile")
    sizes = {p.suffix: p.stat().st_size for p in tmp_path.iterdir()}
    limit = str(sizes[".shp"] + 1)  # over the .shp alone, under it with .dbf and .shx
    line = error_line(bounded_run("classify", path, env={"TERRAINKIT_MAX_INPUT_BYTES": limit}))
    assert "larger than the limit" in line


@pytest.mark.parametrize(
    "source, words",
    [
        ("/vsicurl/http://127.0.0.1:9/map.gpkg", "GDAL's /vsicurl/ is not read"),
        ("PG:dbname=terrain", "not a local file: network sources and connections are not read"),
        ("missing.gpkg", "no such file"),
    ],
)
def test_sources_gdal_would_open_but_are_not_files_are_refused(source, words) -> None:
    line = error_line(bounded_run("classify", "--layer", "x", source))
    assert line == f"terrainkit: error: {source}: {words}" or words in line


def test_a_fifo_and_a_vrt_are_refused_without_opening_them(tmp_path) -> None:
    fifo = tmp_path / "map.gpkg"
    os.mkfifo(fifo)
    assert "not a regular file" in error_line(bounded_run("classify", fifo))  # never blocks
    vrt = tmp_path / "map.gml"
    vrt.write_text(
        '<OGRVRTDataSource><OGRVRTLayer name="x"><SrcDataSource>/etc/passwd'
        "</SrcDataSource></OGRVRTLayer></OGRVRTDataSource>"
    )
    assert "an OGR VRT file reads other files" in error_line(bounded_run("classify", vrt))


# --------------------------------------------------------------------------------------------
# Python objects: cycles, depth and size bounded


OBJECTS = """
import terrainkit
class Geo:
    def __init__(self, data): self.data = data
    @property
    def __geo_interface__(self): return self.data
square = [[[100, 25], [110, 25], [110, 35], [100, 25]]]
geometry = {"type": "Polygon", "coordinates": square}
feature = {"type": "Feature", "properties": {}, "geometry": geometry}
CASE
reading = terrainkit.read_terrain(Geo(data))
import json
print(json.dumps([(p.code, p.message) for p in reading.problems]))
"""


@pytest.mark.parametrize(
    "case, code, words",
    [
        (
            'data = {"type": "FeatureCollection", "features": []}; data["features"].append(data)',
            "json-too-deep",
            "a dict inside itself (a cycle)",
        ),
        (
            'feature["properties"]["me"] = feature\n'
            'data = {"type": "FeatureCollection", "features": [feature]}',
            "json-too-deep",
            "a dict inside itself (a cycle)",
        ),
        (
            "deep = []\nnode = deep\nfor _ in range(200_000):\n"
            "    node.append([]); node = node[0]\n"
            'feature["properties"]["deep"] = deep\n'
            'data = {"type": "FeatureCollection", "features": [feature]}',
            "json-too-deep",
            "nested more than 72 levels deep",
        ),
        (
            'data = {"type": "FeatureCollection", "features": [feature] * 1_000_001}',
            "file-too-large",
            "1,000,001 features: over the limit of 1,000,000 features (features)",
        ),
        (
            "class Bad:\n    @property\n    def __geo_interface__(self): raise KeyError('x')\n"
            "Geo = lambda data: Bad()\ndata = None",
            "file-unreadable",
            "its __geo_interface__ raised KeyError: 'x'",
        ),
    ],
    ids=["self", "feature-in-its-properties", "200k-deep", "too-many-features", "raises"],
)
def test_a_hostile_geo_interface_is_one_problem_in_bounded_time_and_memory(case, code, words):
    proc = bounded_python(OBJECTS.replace("CASE", case))
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    ((found, message),) = json.loads(proc.stdout)
    assert found == code and words in message


def test_a_plain_dict_with_a_cycle_in_its_properties_is_refused() -> None:
    feature = {
        "type": "Feature",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [L.SQUARE]},
    }
    feature["properties"]["me"] = feature
    reading = read_terrain({"type": "FeatureCollection", "features": [feature]})
    assert [p.code for p in reading.problems] == ["json-too-deep"]


# --------------------------------------------------------------------------------------------
# The API's smaller faults: the one hierarchy


PAPER = terrainkit._data.data_path("terrains", "paper-1.geojson")


@pytest.mark.parametrize(
    "start", [(0, 0), (0, 0, 10**400), "abc", (1, 2, math.nan), [1, 2, True], iter([1, 2, 3])]
)
def test_a_start_that_is_not_three_finite_numbers_is_a_parameter_error(start) -> None:
    with pytest.raises(ParameterError, match=r"The 'start' parameter of read_terrain must be"):
        load_terrain(PAPER, start=start)
    assert load_terrain(PAPER, start=[1, 2, 3]).start.heading == 3.0


@pytest.mark.parametrize("distance", [10**400, 10**5000], ids=["10**400", "10**5000"])
def test_a_distance_past_a_float_is_a_parameter_error(distance) -> None:
    terrain = load_terrain(PAPER)
    with pytest.raises(ParameterError, match=r"The 'distance' parameter of classify must be"):
        terrainkit.classify(terrain, terrainkit.Robot(), distance=distance)


@pytest.mark.parametrize(
    "keywords, key",
    [
        ({"max_step": 1e-300, "max_crossing": 2e-300}, "max_step"),
        ({"inner": 1e-300}, "workspace.inner"),
        ({"max_step": 0.05, "max_crossing": 0.08, "centers": (1, 0, -1)}, "max_step"),
        ({"max_step": 10**400}, "max_step"),
    ],
)
def test_robot_lengths_have_a_lower_and_an_upper_bound(keywords, key) -> None:
    with pytest.raises(RobotConfigError, match=rf"^{key}: "):
        terrainkit.Robot(**keywords)
    assert terrainkit.Robot(max_step=0.1, max_crossing=0.2, centers=(1, 0, -1)).max_step == 0.1


def test_the_robots_shortest_length_is_far_above_the_methods_tolerance() -> None:
    from terrainkit.robot import MIN_LENGTH

    assert MIN_LENGTH >= 100 * terrainkit.TOLERANCE


def test_paths_the_os_cannot_name_are_errors_of_the_hierarchy() -> None:
    with pytest.raises(ParameterError, match=r"The 'path' parameter of load_robot"):
        terrainkit.load_robot(123)
    with pytest.raises(RobotConfigError, match="the path holds a NUL character"):
        terrainkit.load_robot("robot\x00.toml")
    reading = read_terrain("map\x00.geojson")
    assert [(p.code, p.message) for p in reading.problems] == [
        ("file-unreadable", "the path holds a NUL character")
    ]
    reading = read_terrain("map\x00.gpkg")
    assert [(p.code, p.message) for p in reading.problems] == [
        ("file-unreadable", "the path holds a NUL character")
    ]


def test_a_gzip_stream_is_bounded_by_its_inflated_size(tmp_path) -> None:
    import gzip

    path = tmp_path / "map.geojson.gz"
    body = b'{"type": "FeatureCollection", "features": []}' + b" " * 200_000
    path.write_bytes(gzip.compress(body))
    assert path.stat().st_size < 100_000 < len(body)
    source = f"/vsigzip/{path}"
    line = error_line(bounded_run("classify", source, env={"TERRAINKIT_MAX_INPUT_BYTES": "100000"}))
    assert line == (
        f"terrainkit: error: {source}: decompressed, larger than the limit of 100,000 bytes "
        "(input-bytes); raise it with TERRAINKIT_MAX_INPUT_BYTES=N"
    )


def test_a_robot_file_with_a_step_of_1e300_is_one_line(tmp_path) -> None:
    robot = tmp_path / "tiny.toml"
    robot.write_text("max_step = 1e-300\nmax_crossing = 2e-300\n")
    line = error_line(bounded_run("classify", "--robot", robot, PAPER))
    assert line == (
        f"terrainkit: error: {robot}: max_step: shorter than 0.1 mm, the shortest robot length "
        "(lengths are decided within 1e-3 mm); got 1e-300"
    )


def test_a_layer_whose_driver_cannot_count_is_bounded_while_read(tmp_path, monkeypatch) -> None:
    import pyogrio

    path = L.write_layer(tmp_path / "map.gpkg", [L.polygon()] * 6)
    monkeypatch.setenv("TERRAINKIT_MAX_FEATURES", "5")
    monkeypatch.setattr(pyogrio, "read_info", lambda *a, **k: {"features": -1})  # GML, KML...
    reading = read_terrain(path)
    assert [(p.code, p.message) for p in reading.problems] == [
        (
            "file-too-large",
            "layer 'map' has more than 5 features: over the limit of 5 features (features); "
            "raise it with TERRAINKIT_MAX_FEATURES=N",
        )
    ]
    monkeypatch.setenv("TERRAINKIT_MAX_FEATURES", "6")
    assert len(load_terrain(path)) == 6
