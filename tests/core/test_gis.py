"""GIS round trips with the real tools: geopandas and pyogrio (GDAL) read what terrainkit writes,
with the right CRS; a GeoPackage and a Shapefile in UTM metres, with --start, classify to the
counts of the mm original (terrainkit.gis, classify --format gpkg, --layer)."""

from __future__ import annotations

import itertools
import json
import re
import shlex
import sys
from pathlib import Path

import pytest
import shapely

gpd = pytest.importorskip("geopandas")
pyogrio = pytest.importorskip("pyogrio")

from terrainkit._data import data_path  # noqa: E402

PAPER_3 = data_path("terrains", "paper-3.geojson")
EAST, NORTH = 500_000.0, 5_500_000.0
START = f"{EAST},{NORTH},0"


def utm_obstacles() -> gpd.GeoDataFrame:
    """The paper's third terrain's obstacles in metres, shifted to UTM zone 33N, as a GIS user
    would have them: no start feature, the CRS on the layer."""
    frame = gpd.read_file(PAPER_3)
    frame = frame[frame["kind"] == "obstacle"].copy()
    frame.geometry = frame.geometry.scale(0.001, 0.001, origin=(0, 0)).translate(EAST, NORTH)
    return frame.set_crs("EPSG:32633", allow_override=True)


def classify_json(cli, *args) -> dict:
    result = cli("classify", *args, "--format", "json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


@pytest.fixture(scope="module")
def original() -> dict:
    from click.testing import CliRunner

    from terrainkit.cli import main

    result = CliRunner().invoke(main, ["classify", str(PAPER_3), "--format", "json"])
    return json.loads(result.stdout)


@pytest.mark.parametrize("suffix", [".gpkg", ".shp", ".fgb"])
def test_a_utm_layer_with_start_classifies_as_the_mm_original(
    cli, tmp_path: Path, original, suffix
) -> None:
    path = tmp_path / f"utm{suffix}"
    utm_obstacles().to_file(path)
    refused = cli("classify", path)
    assert refused.exit_code == 2
    assert "EPSG:32633" in refused.stderr and "--start" in refused.stderr
    assert refused.stderr.count("\n") == 1
    found = classify_json(cli, path, "--start", START, "--distance", "140")
    assert found["counts"] == original["counts"]
    assert found["obstacle_counts"] == original["obstacle_counts"]
    assert [r["ids"] for r in found["obstacles"]] == [r["ids"] for r in original["obstacles"]]
    for mine, theirs in zip(found["obstacles"], original["obstacles"], strict=True):
        assert mine["length"] == pytest.approx(theirs["length"], abs=1e-6)


def test_a_utm_geojson_without_start_is_refused_naming_start(cli, tmp_path: Path) -> None:
    path = tmp_path / "utm.geojson"
    utm_obstacles().to_file(path, driver="GeoJSON")  # GDAL writes the crs member
    assert json.loads(path.read_text())["crs"]["properties"]["name"].endswith("32633")
    result = cli("classify", path)
    assert result.exit_code == 2 and "--start" in result.stderr
    validated = cli("validate", path)
    assert validated.exit_code == 1 and "start-missing" in validated.stdout
    assert cli("validate", path, "--start", START).exit_code == 0


def test_geojson_outputs_read_in_geopandas_with_their_crs(cli, tmp_path: Path) -> None:
    local = tmp_path / "local.geojson"
    assert cli("classify", PAPER_3, "--format", "geojson", "-o", local).exit_code == 0
    read = gpd.read_file(local)
    # an engineering CRS in millimetres, not degrees: x up to 192.5 is no longitude
    assert not read.crs.is_geographic and read.crs.axis_info[0].unit_name == "millimetre"
    with pytest.raises(Exception, match="Transformer"):
        read.to_crs(3857)
    assert pyogrio.read_info(local)["crs"].startswith('LOCAL_CS["terrainkit local frame (mm)"')
    # a UTM map's output is in EPSG:32633, where its input was
    source = tmp_path / "utm.gpkg"
    utm_obstacles().to_file(source)
    out = tmp_path / "utm-out.geojson"
    result = cli("classify", source, "--start", START, "--format", "geojson", "-o", out)
    assert result.exit_code == 0, result.stderr
    back = gpd.read_file(out)
    assert back.crs.to_epsg() == 32633
    obstacles = back[back["kind"] == "obstacle"].set_index("id")
    given = utm_obstacles().set_index("id")
    assert obstacles.geometry.geom_equals_exact(given.geometry.loc[obstacles.index], 1e-9).all()
    assert set(back["placement"].dropna()) == {"on_path", "off_path"}


def test_gpkg_output_layers_crs_and_round_trip(cli, tmp_path: Path, original) -> None:
    source = tmp_path / "utm.gpkg"
    utm_obstacles().to_file(source)
    out = tmp_path / "classified.gpkg"
    assert cli("classify", source, "--start", START, "--format", "gpkg").exit_code == 2  # no -o
    result = cli(
        "classify", source, "--start", START, "--distance", "140", "--format", "gpkg", "-o", out
    )  # the original's distance: a map without a start feature has no default of 140 mm
    assert result.exit_code == 0, result.stderr
    assert [tuple(layer) for layer in pyogrio.list_layers(out)] == [
        ("obstacles", "MultiPolygon"),
        ("start", "Point"),
        ("lanes", "MultiPolygon"),
        ("layer_styles", None),  # QGIS's default styles (issue 21 item 2)
    ]
    obstacles = gpd.read_file(out, layer="obstacles")
    assert obstacles.crs.to_epsg() == 32633
    by_class = obstacles["class"].value_counts().to_dict()
    classes = {}
    for record in original["obstacles"]:
        classes[record["class"]] = classes.get(record["class"], 0) + 1
    assert by_class == classes  # one record per obstacle in paper-3: each on one side
    lanes = gpd.read_file(out, layer="lanes")
    assert list(lanes["side"]) == ["left", "right"]
    # the GeoPackage reads back as the terrain (obstacles and start layers), same counts
    again = classify_json(cli, out, "--distance", "140")
    assert again["counts"] == original["counts"]
    # a mm map goes out with the local engineering CRS
    local = tmp_path / "local.gpkg"
    assert cli("classify", PAPER_3, "--format", "gpkg", "-o", local).exit_code == 0
    crs = gpd.read_file(local, layer="obstacles").crs
    assert crs.axis_info[0].unit_name == "millimetre" and not crs.is_geographic


def test_layer_chooses_among_several(cli, tmp_path: Path, original) -> None:
    path = tmp_path / "survey.gpkg"
    utm_obstacles().to_file(path, layer="rocks")
    utm_obstacles().iloc[:2].to_file(path, layer="other", mode="a")
    result = cli("classify", path, "--start", START)
    assert result.exit_code == 2
    assert "2 layers (rocks, other)" in result.stderr and "--layer" in result.stderr
    found = classify_json(cli, path, "--start", START, "--layer", "rocks", "--distance", "140")
    assert found["counts"] == original["counts"]
    missing = cli("classify", path, "--layer", "nope")
    assert missing.exit_code == 2 and "no layer 'nope'" in missing.stderr


def test_without_the_extra_one_line_names_it(cli, tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "utm.gpkg"
    utm_obstacles().to_file(path)
    monkeypatch.setitem(sys.modules, "pyogrio", None)  # import pyogrio -> ImportError
    result = cli("classify", path, "--start", START)
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1
    assert "pip install terrainkit[gis]" in result.stderr
    written = cli("classify", PAPER_3, "--format", "gpkg", "-o", tmp_path / "x.gpkg")
    assert written.exit_code == 2 and "pip install terrainkit[gis]" in written.stderr


@pytest.mark.filterwarnings("ignore:The filename extension should be:RuntimeWarning")
def test_a_geopackage_is_not_read_as_text(cli, tmp_path: Path) -> None:
    # named .geojson, but SQLite inside: read through OGR by its first bytes
    path = tmp_path / "misnamed.geojson"
    utm_obstacles().to_file(path, driver="GPKG")
    result = cli("classify", path, "--start", START)
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""


def test_stdin_reads_geojson(cli) -> None:
    text = PAPER_3.read_text("utf-8")
    from_stdin = cli("classify", "-", "--format", "json", input=text)
    from_file = cli("classify", PAPER_3, "--format", "json")
    assert from_stdin.exit_code == 0
    mine, theirs = json.loads(from_stdin.stdout), json.loads(from_file.stdout)
    assert mine["terrain"] == "<stdin>"
    assert {**mine, "terrain": None} == {**theirs, "terrain": None}


def test_shapes_survive_the_gpkg(cli, tmp_path: Path) -> None:
    out = tmp_path / "paper.gpkg"
    assert cli("classify", PAPER_3, "--format", "gpkg", "-o", out).exit_code == 0
    written = gpd.read_file(out, layer="obstacles").set_index("id")
    given = gpd.read_file(PAPER_3)
    given = given[given["kind"] == "obstacle"].set_index("id")
    for fid, geometry in given.geometry.items():
        assert shapely.equals(written.geometry[fid], geometry), fid


README = Path(__file__).resolve().parents[2] / "README.md"


def readme_section(title: str) -> list[tuple[str, str]]:
    """The fenced blocks ``(language, text)`` of one ``###`` section of the README."""
    text = README.read_text("utf-8").split(f"### {title}\n", 1)[1]
    text = re.split(r"\n#{2,3} ", text, maxsplit=1)[0]  # up to the next section or subsection
    return re.findall(r"```(\w+)\n(.*?)```", text, flags=re.S)


def test_the_readme_gis_round_trip_runs(cli, tmp_path: Path, monkeypatch) -> None:
    (tmp_path / "data").symlink_to(data_path("terrains").parent, target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    blocks = readme_section("A GIS round trip")
    assert [language for language, _ in blocks] == ["python", "console", "console", "python"]
    namespace: dict = {}
    exec(blocks[0][1], namespace)
    for _, console in blocks[1:3]:
        lines = console.splitlines()
        for k, line in enumerate(lines):
            if not line.startswith("$ terrainkit "):
                continue
            shown = list(itertools.takewhile(lambda s: not s.startswith("$ "), lines[k + 1 :]))
            result = cli(*shlex.split(line[len("$ terrainkit ") :]))
            printed = (result.stdout + result.stderr).splitlines()
            assert result.exit_code == (2 if shown[:1] and "error" in shown[0] else 0)
            for expected, got in zip(shown, printed, strict=False):
                if expected == "...":
                    break
                assert got == expected
    assert Path("classified.gpkg").exists()
    namespace = {}
    exec(blocks[3][1], namespace)
    assert namespace["result"].obstacle_counts == {
        "total": 16,
        "on_path": 11,
        "off_path": 3,
        "outside_section": 2,
    }
    assert gpd.read_file("classified.geojson").crs.to_epsg() == 32633


def test_generated_terrains_read_as_millimetres(cli, tmp_path: Path) -> None:
    path = tmp_path / "generated.geojson"
    result = cli("generate", "-o", path, "--small-left", "2", "--distance", "40", "--seed", "0")
    assert result.exit_code == 0, result.stderr
    read = gpd.read_file(path)
    assert read.crs.axis_info[0].unit_name == "millimetre" and not read.crs.is_geographic
    assert len(read) == 3  # the start and two small obstacles
    assert cli("validate", "--strict", path).exit_code == 0  # its crs member is terrainkit's own


def test_gpkg_of_a_map_without_obstacles_and_bad_targets(cli, tmp_path: Path) -> None:
    empty = tmp_path / "empty.gpkg"
    paper_1 = data_path("terrains", "paper-1.geojson")  # a start, no obstacles
    assert cli("classify", paper_1, "--format", "gpkg", "-o", empty).exit_code == 0
    layers = [str(row[0]) for row in pyogrio.list_layers(empty)]
    assert layers == ["obstacles", "start", "lanes", "layer_styles"]
    assert classify_json(cli, empty)["obstacle_counts"]["total"] == 0  # reads back
    folder = tmp_path / "folder.gpkg"
    folder.mkdir()
    result = cli("classify", PAPER_3, "--format", "gpkg", "-o", folder)
    assert result.exit_code == 2 and result.stderr.count("\n") == 1
    assert "is a directory" in result.stderr
    source = tmp_path / "utm.gpkg"
    utm_obstacles().to_file(source)
    before = source.read_bytes()
    onto = cli("classify", source, "--start", START, "--format", "gpkg", "-o", source)
    assert onto.exit_code == 2 and "input" in onto.stderr
    assert source.read_bytes() == before


def test_plan_reads_a_chosen_layer_like_classify(cli, tmp_path: Path) -> None:
    path = tmp_path / "survey.gpkg"
    utm_obstacles().to_file(path, layer="rocks")
    utm_obstacles().iloc[:2].to_file(path, layer="other", mode="a")
    assert cli("plan", path, "--start", START, "-m", "6", "--evaluator", "optimal").exit_code == 2
    args = ("-m", "6", "--evaluator", "optimal", "--format", "json")
    walked = json.loads(cli("plan", path, "--start", START, "--layer", "rocks", *args).stdout)
    mm = json.loads(cli("plan", PAPER_3, *args).stdout)
    assert walked["distance"] == mm["distance"]
