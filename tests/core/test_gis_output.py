"""classify's GIS output habits (issue 21 item 2), checked with the real tools: GDAL through
pyogrio, SQLite for the GeoPackage's header and layer_styles, geopandas, ElementTree for the
QGIS styles; fio's rule (no list-valued property) on the GeoJSON."""

from __future__ import annotations

import csv
import io
import json
import shutil
import sqlite3
import subprocess
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from terrainkit import Robot, classify, load_terrain
from tests.core.cli_checks import one_error_line, one_process_error_line, run

pyogrio = pytest.importorskip("pyogrio")

ROOT = Path(__file__).resolve().parents[2]
PAPER_3 = ROOT / "data" / "terrains" / "paper-3.geojson"
#: GeoPackage's application_id ("GPKG") and the user_version of version 1.2 / 1.4 (spec 1.2.1).
GPKG_ID, V12, V14 = 0x47504B47, 10200, 10400


@pytest.fixture(scope="module")
def expected() -> dict:
    """paper-3's classification, computed in Python (not through the CLI)."""
    result = classify(load_terrain(PAPER_3), Robot())
    classes = result.to_geojson()
    by_id = {
        f["id"]: f["properties"]["class"]
        for f in classes["features"]
        if f["properties"].get("kind") == "obstacle"
    }
    return {"counts": result.counts, "class_of": by_id}


def _gpkg_header(path: Path) -> tuple[int, int]:
    with sqlite3.connect(path) as db:
        return db.execute("PRAGMA application_id").fetchone()[0], db.execute(
            "PRAGMA user_version"
        ).fetchone()[0]


@pytest.mark.parametrize(
    ("suffix", "driver"),
    [(".gpkg", "GPKG"), (".fgb", "FlatGeobuf"), (".shp", "ESRI Shapefile")],
)
def test_the_suffix_says_the_ogr_format(cli, tmp_path: Path, expected, suffix, driver) -> None:
    out = tmp_path / f"classified{suffix}"
    result = cli("classify", PAPER_3, "-o", out)
    assert result.exit_code == 0, result.stderr
    assert pyogrio.read_info(out, layer=0)["driver"] == driver
    frame = pyogrio.read_dataframe(out, layer=0)
    classes = dict(zip(frame["id"], frame["class"], strict=True))
    # a null class (off the path) reads as None or NaN
    got = {k: (v if isinstance(v, str) else None) for k, v in classes.items()}
    assert got == expected["class_of"]


@pytest.mark.parametrize("suffix", [".json", ".geojson", ".csv", ".txt"])
def test_the_suffix_says_the_text_format(cli, tmp_path: Path, expected, suffix) -> None:
    out = tmp_path / f"classified{suffix}"
    assert cli("classify", PAPER_3, "-o", out).exit_code == 0
    text = out.read_text("utf-8")
    if suffix == ".json":
        assert json.loads(text)["counts"] == expected["counts"]
    elif suffix == ".geojson":
        assert json.loads(text)["type"] == "FeatureCollection"
    elif suffix == ".csv":
        rows = list(csv.DictReader(io.StringIO(text)))
        assert {r["ids"] for r in rows if r["placement"] == "on_path"} <= set(expected["class_of"])
    else:
        assert text.startswith(f"{PAPER_3}: robot 'default'")


def test_a_suffix_the_format_contradicts_is_one_line(tmp_path: Path) -> None:
    cases = [
        (("--format", "geojson", "-o", tmp_path / "x.gpkg"), "does not match -o"),
        (("--format", "csv", "-o", tmp_path / "x.json"), "does not match -o"),
        (("--driver", "GPKG", "-o", tmp_path / "x.fgb"), "does not match -o"),
        (("--format", "json", "--driver", "GPKG", "-o", tmp_path / "x.gpkg"), "two formats"),
        (("--format", "shp", "--driver", "GPKG", "-o", tmp_path / "x.gpkg"), "not --driver"),
    ]
    for args, words in cases:
        line = one_process_error_line(run("classify", PAPER_3, *args))
        assert words in line, line
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.parametrize("args", [("--format", "gpkg"), ("-f", "FlatGeobuf"), ("--format", "shp")])
def test_binary_formats_are_refused_on_standard_output(args) -> None:
    for target in (("-o", "-"), ()):
        proc = run("classify", PAPER_3, *args, *target)
        line = one_process_error_line(proc)
        assert "binary" in line and "-o FILE" in line
        assert proc.stdout == b""


def test_dash_is_standard_output_for_text(tmp_path: Path) -> None:
    to_file = tmp_path / "x.json"
    assert run("classify", PAPER_3, "--format", "json", "-o", to_file).returncode == 0
    proc = run("classify", PAPER_3, "--format", "json", "-o", "-")
    assert proc.returncode == 0 and proc.stdout == to_file.read_bytes()
    assert not Path("-").exists()


def test_a_driver_gdal_lacks_is_one_line_naming_it(tmp_path: Path) -> None:
    line = one_process_error_line(run("classify", PAPER_3, "-f", "NoSuchDriver", "-o", "x.xyz"))
    assert "cannot write 'NoSuchDriver'" in line and "FlatGeobuf" in line


def test_geoparquet_through_gdal_or_pyarrow(cli, tmp_path: Path, expected) -> None:
    if "Parquet" not in pyogrio.list_drivers(write=True):
        pytest.importorskip("pyarrow", reason="GeoParquet needs GDAL's Parquet driver or pyarrow")
    geopandas = pytest.importorskip("geopandas")
    out = tmp_path / "classified.parquet"
    assert cli("classify", PAPER_3, "-o", out).exit_code == 0
    assert {p.name for p in tmp_path.glob("*.parquet")} == {
        "classified.parquet",
        "classified-start.parquet",
        "classified-lanes.parquet",
    }
    frame = geopandas.read_parquet(out)
    assert frame.crs is not None and frame.crs.axis_info[0].unit_name == "millimetre"
    pairs = zip(frame["id"], frame["class"], strict=True)
    got = {k: (v if isinstance(v, str) else None) for k, v in pairs}
    assert got == expected["class_of"]
    assert sorted(geopandas.read_parquet(tmp_path / "classified-lanes.parquet")["side"]) == [
        "left",
        "right",
    ]


def test_gpkg_is_version_1_2_unless_asked(cli, tmp_path: Path) -> None:
    plain, newer = tmp_path / "plain.gpkg", tmp_path / "newer.gpkg"
    assert cli("classify", PAPER_3, "-o", plain).exit_code == 0
    assert cli("classify", PAPER_3, "-o", newer, "--co", "VERSION=1.4").exit_code == 0
    assert _gpkg_header(plain) == (GPKG_ID, V12)
    assert _gpkg_header(newer) == (GPKG_ID, V14)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pyogrio.read_dataframe(plain, layer="obstacles")
    assert [str(w.message) for w in caught] == []
    ogrinfo = shutil.which("ogrinfo")  # GDAL's own tool, where installed (Debian: gdal-bin)
    if ogrinfo is not None:
        done = subprocess.run([ogrinfo, "-so", "-al", plain], capture_output=True, text=True)
        assert done.returncode == 0 and "warning" not in done.stderr.lower(), done.stderr
    line = one_error_line(cli("classify", PAPER_3, "--format", "json", "--co", "VERSION=1.4"))
    assert "--co" in line


def test_shapefile_is_one_file_set_per_layer(cli, tmp_path: Path, expected) -> None:
    out = tmp_path / "survey.shp"
    assert cli("classify", PAPER_3, "-o", out).exit_code == 0
    stems = {p.stem for p in tmp_path.iterdir() if p.suffix == ".shp"}
    assert stems == {"survey", "survey-start", "survey-lanes"}
    for stem in stems:
        for sidecar in (".shx", ".dbf", ".prj"):
            assert (tmp_path / f"{stem}{sidecar}").is_file()
    lanes = pyogrio.read_dataframe(tmp_path / "survey-lanes.shp")
    assert sorted(lanes["side"]) == ["left", "right"]
    start = pyogrio.read_dataframe(tmp_path / "survey-start.shp")
    assert list(start.geometry.x) == [0.0] and list(start.geometry.y) == [0.0]
    # the obstacles read back as the terrain: the same classification
    again = cli("classify", out, "--format", "json", "--distance", "140")
    assert json.loads(again.stdout)["counts"] == expected["counts"]


def _no_lists(value) -> bool:
    return not isinstance(value, list | dict)


def test_geojson_properties_are_what_fio_load_takes(expected) -> None:
    proc = run("classify", PAPER_3, "--format", "geojson")
    document = json.loads(proc.stdout)
    for feature in document["features"]:
        assert all(_no_lists(v) for v in feature["properties"].values()), feature["properties"]
    # GDAL's GeoJSON driver (what fio and geopandas use) reads every feature, records as text
    frame = pyogrio.read_dataframe(io.BytesIO(proc.stdout))
    obstacles = frame[frame["kind"] == "obstacle"]
    assert len(obstacles) == len(expected["class_of"])
    decoded = [json.loads(text) for text in obstacles["records"]]
    on_path = [r for r in decoded if r]
    assert all({"side", "class", "length", "ids"} <= set(r[0]) for r in on_path)
    try:  # fio itself where it is installed
        import fiona  # noqa: F401
    except ImportError:
        return
    from fiona import open as fiona_open  # pragma: no cover - not installed here

    with fiona_open(io.BytesIO(proc.stdout)) as source:  # pragma: no cover
        assert all(_no_lists(v) for f in source for v in f["properties"].values())


def _categories(qml_text: str) -> dict[str, str]:
    root = ET.fromstring(qml_text)
    assert root.tag == "qgis"
    renderer = root.find("renderer-v2")
    assert renderer is not None
    symbols = {s.get("name"): s for s in renderer.iter("symbol")}
    out = {}
    for category in renderer.iter("category"):
        assert category.get("symbol") in symbols  # every category has its symbol
        out[category.get("value")] = renderer.get("attr")
    return out


def test_qgis_styles_in_the_gpkg_and_beside_other_files(cli, tmp_path: Path, expected) -> None:
    gpkg = tmp_path / "classified.gpkg"
    assert cli("classify", PAPER_3, "-o", gpkg).exit_code == 0
    with sqlite3.connect(gpkg) as db:
        rows = db.execute(
            "SELECT f_table_name, f_geometry_column, styleQML, useAsDefault FROM layer_styles"
        ).fetchall()
        columns = {r[1] for r in db.execute("PRAGMA table_info(obstacles)")}
        geometry = db.execute("SELECT column_name FROM gpkg_geometry_columns").fetchall()
    assert sorted(r[0] for r in rows) == ["lanes", "obstacles", "start"]
    assert {r[1] for r in rows} == {g[0] for g in geometry}
    assert all(r[3] == 1 for r in rows)
    styles = {r[0]: r[2] for r in rows}
    categories = _categories(styles["obstacles"])
    assert set(categories.values()) == {"class"} and "class" in columns
    # every class in the data has its category ("" for the obstacles off the path)
    assert {c or "" for c in expected["class_of"].values()} <= set(categories)
    assert set(_categories(styles["lanes"])) == {"left", "right"}
    fgb = tmp_path / "classified.fgb"
    assert cli("classify", PAPER_3, "-o", fgb).exit_code == 0
    assert {p.name for p in tmp_path.glob("classified*.qml")} == {
        "classified.qml",
        "classified-start.qml",
        "classified-lanes.qml",
    }
    assert _categories((tmp_path / "classified.qml").read_text("utf-8")) == categories
    bare = tmp_path / "bare"
    bare.mkdir()
    assert cli("classify", PAPER_3, "-o", bare / "x.fgb", "--no-style").exit_code == 0
    assert not list(bare.glob("*.qml"))


def _two_layer_gpkg(path: Path, start_geometry) -> None:
    geopandas = pytest.importorskip("geopandas")
    terrain = json.loads(PAPER_3.read_text("utf-8"))
    rocks = [f for f in terrain["features"] if f["properties"]["kind"] == "obstacle"]
    local = pyogrio.read_info(PAPER_3)["crs"]  # the bundled map's local mm
    frame = geopandas.GeoDataFrame.from_features(rocks, crs=local)
    frame.insert(0, "ID", [f["id"] for f in rocks])
    frame.to_file(path, layer="rocks", driver="GPKG")
    start = geopandas.GeoDataFrame({"Heading": [0.0]}, geometry=[start_geometry], crs=local)
    start.to_file(path, layer="start", driver="GPKG")


def test_start_layer_point_and_multipoint(cli, tmp_path: Path, expected) -> None:
    shapely = pytest.importorskip("shapely")
    for name, geometry in (
        ("point", shapely.Point(0, 0)),
        ("multipoint", shapely.MultiPoint([(0, 0)])),
    ):
        path = tmp_path / f"{name}.gpkg"
        _two_layer_gpkg(path, geometry)
        result = cli(
            "classify", path, "--layer", "rocks", "--start-layer", "start",
            "--distance", "140", "--format", "json",
        )  # fmt: skip
        assert result.exit_code == 0, result.stderr
        assert json.loads(result.stdout)["counts"] == expected["counts"]
    two = tmp_path / "two.gpkg"
    _two_layer_gpkg(two, shapely.MultiPoint([(0, 0), (5, 5)]))
    line = one_error_line(cli("classify", two, "--layer", "rocks", "--start-layer", "start"))
    assert "MultiPoint of 2 points" in line
    line = one_error_line(
        cli("classify", two, "--layer", "rocks", "--start-layer", "start", "--start", "0,0")
    )
    assert "give one" in line
    line = one_error_line(cli("classify", two, "--layer", "rocks", "--start-layer", "nope"))
    assert "nope" in line


def test_the_bundled_maps_declare_local_millimetres_to_gdal() -> None:
    geopandas = pytest.importorskip("geopandas")
    for n in (1, 2, 3):
        path = ROOT / "data" / "terrains" / f"paper-{n}.geojson"
        crs = pyogrio.read_info(path)["crs"]
        assert crs.startswith("LOCAL_CS[") and 'UNIT["millimetre",0.001]' in crs
        frame = geopandas.read_file(path)
        assert not frame.crs.is_geographic
        assert frame.crs.axis_info[0].unit_name == "millimetre"
        # and geopandas' frame is the same terrain to terrainkit
        direct = classify(load_terrain(path), Robot())
        through = classify(load_terrain(frame), Robot(), direct.distance)
        assert through.counts == direct.counts


def test_id_columns_are_matched_in_any_case(cli, tmp_path: Path) -> None:
    geopandas = pytest.importorskip("geopandas")
    terrain = json.loads(PAPER_3.read_text("utf-8"))
    rocks = [f for f in terrain["features"] if f["properties"]["kind"] == "obstacle"]
    frame = geopandas.GeoDataFrame.from_features(rocks, crs=pyogrio.read_info(PAPER_3)["crs"])
    frame.insert(0, "ID", [f["id"] for f in rocks])  # as a Shapefile from ArcGIS names it
    shp = tmp_path / "rocks.shp"
    frame.to_file(shp)
    result = cli("classify", shp, "--format", "json", "--distance", "140")
    ids = [i for record in json.loads(result.stdout)["records"] for i in record["ids"]]
    assert ids and set(ids) <= {f["id"] for f in rocks}
    assert list(load_terrain(frame).ids) == [f["id"] for f in rocks]  # a GeoDataFrame's ID


def test_plan_takes_the_start_layer_too(cli, tmp_path: Path) -> None:
    shapely = pytest.importorskip("shapely")
    path = tmp_path / "survey.gpkg"
    _two_layer_gpkg(path, shapely.MultiPoint([(0, 0)]))
    args = ("-m", "6", "--evaluator", "optimal", "--format", "json")
    layered = cli("plan", path, "--layer", "rocks", "--start-layer", "start", *args)
    direct = cli("plan", PAPER_3, *args)
    assert layered.exit_code == direct.exit_code == 0, layered.stderr
    a, b = json.loads(layered.stdout), json.loads(direct.stdout)
    assert (a["distance"], a["actions"]) == (b["distance"], b["actions"])
