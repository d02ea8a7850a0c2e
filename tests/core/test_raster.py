"""Heightmaps in (issue 20 item 1): a GeoTIFF (rasterio/GDAL), an ESRI ASCII grid, a .npy and an
array become the terrain of the same boxes' polygon map, in local mm, in UTM metres and turned
by 90 degrees; NoData cells are obstacles; flat noisy sloping ground has none."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

import terrainkit as tk
from terrainkit import HeightmapOptions, MapContext, load_robot, load_terrain, read_heightmap
from terrainkit.errors import ParameterError, TerrainFileError
from terrainkit.heights import heightmap_features
from tests.core import raster_scenes as rs
from tests.core.cli_checks import run

pytest.importorskip("rasterio")

ROBOT = load_robot()
OPTIONS = HeightmapOptions(rs.STEP)
UTM = "EPSG:32633"
E0, N0 = 500_000.0, 5_500_000.0  # the start in UTM metres


@pytest.fixture(scope="module")
def reference():
    return rs.reference()


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rasters")
    west, _, south, north = rs.extent()
    heights = rs.grid()
    turned_west, _, _, turned_north = rs.extent(turned=True)
    out = {
        "mm": rs.write_geotiff(folder / "mm.tif", heights, west, north, 1.0),
        "turned": rs.write_geotiff(
            folder / "turned.tif", rs.grid(turned=True), turned_west, turned_north, 1.0
        ),
        # metres: cells of 1 mm, heights in metres too, the start at (E0, N0)
        "utm": rs.write_geotiff(
            folder / "utm.tif", heights / 1000, E0 + west / 1000, N0 + north / 1000, 0.001, UTM
        ),
        "asc": rs.write_asc(folder / "boxes.asc", heights, west, south, 1.0),
    }
    # a .npy is placed with the middle of its west edge at (0, 0): the scene is symmetric in y
    np.save(folder / "boxes.npy", heights[:, round(-west) :])
    out["npy"] = folder / "boxes.npy"
    return out


def classified(terrain):
    return tk.classify(terrain, ROBOT, None)


def test_a_geotiff_in_mm_classifies_as_the_polygon_map(files, reference) -> None:
    terrain = load_terrain(files["mm"], heights=OPTIONS)
    assert len(terrain) == len(rs.BOXES)
    assert terrain.frame.crs is None and terrain.frame.units == "mm"
    rs.assert_same_classification(classified(terrain), reference)


def test_a_utm_geotiff_with_start_classifies_as_the_polygon_map(files, reference) -> None:
    terrain = load_terrain(files["utm"], heights=OPTIONS, start=(E0, N0, 0.0))
    assert terrain.frame.crs == UTM and terrain.frame.mm_per_unit == 1000.0
    assert len(terrain) == len(rs.BOXES)
    rs.assert_same_classification(classified(terrain), reference)
    # the polygons are the raster's own cell edges in metres: box 0 is x 5..15 mm
    bounds = shapely.bounds(terrain.to_map(terrain.geometries))
    first = bounds[np.argmin(bounds[:, 0])]
    assert first[0] == pytest.approx(E0 + 0.005, abs=1e-9)
    assert first[2] == pytest.approx(E0 + 0.015, abs=1e-9)


def test_a_heightmap_turned_by_90_degrees_classifies_the_same(files, reference) -> None:
    terrain = load_terrain(files["turned"], heights=OPTIONS, start=(0.0, 0.0, 90.0))
    rs.assert_same_classification(classified(terrain), reference)


def test_ascii_grid_npy_and_array_read_as_the_geotiff(files, reference) -> None:
    tif = load_terrain(files["mm"], heights=OPTIONS)
    asc = load_terrain(files["asc"], heights=OPTIONS)
    npy = load_terrain(files["npy"], heights=HeightmapOptions(rs.STEP, cell_size=1.0))
    west, _, _, north = rs.extent()
    array = read_heightmap(rs.grid(), step_height=rs.STEP, cell_size=1.0, origin=(west, north))
    for terrain in (asc, array):  # the same cells: the same polygons, bit for bit
        assert terrain.ids == tif.ids
        assert shapely.equals_exact(terrain.geometries, tif.geometries, 0.0).all()
    rs.assert_same_classification(classified(npy), reference)


def test_every_reading_is_deterministic(files) -> None:
    first = load_terrain(files["utm"], heights=OPTIONS, start=(E0, N0, 0.0)).to_geojson()
    again = load_terrain(files["utm"], heights=OPTIONS, start=(E0, N0, 0.0)).to_geojson()
    assert json.dumps(first) == json.dumps(again)


def test_the_map_context_carries_the_options_and_the_robot_window(files) -> None:
    # a window of 12 mm (3 cells' minimum aside) is narrower than the 30 mm box: its middle
    # becomes ground, so the box falls apart or shrinks; the default window (96 mm) keeps it
    narrow = MapContext(ROBOT, heights=HeightmapOptions(rs.STEP, ground_window=12.0))
    wide = MapContext(ROBOT, heights=OPTIONS)
    areas_narrow = sum(f["properties"]["area"] for f in narrow.load(files["mm"]).features)
    areas_wide = sum(f["properties"]["area"] for f in wide.load(files["mm"]).features)
    box_area = sum((x1 - x0) * (y1 - y0) for x0, x1, y0, y1, _ in rs.BOXES)
    assert areas_wide == box_area
    assert areas_narrow < box_area


def test_flat_noisy_sloping_ground_has_no_obstacle() -> None:
    rng = np.random.default_rng(3)
    rows, cols = 200, 400
    y, x = np.mgrid[0:rows, 0:cols].astype(float)
    ground = 0.1 * x - 0.08 * y + rng.normal(0.0, 0.4, (rows, cols))  # a 10 % slope
    assert heightmap_features(ground, 1.0, step_height=3.0)["features"] == []
    terrain = read_heightmap(ground, step_height=3.0, cell_size=1.0)
    assert len(terrain) == 0


def test_nodata_cells_are_obstacles(tmp_path) -> None:
    heights = np.zeros((160, 220))
    heights[40:60, 30:45] = -9999.0  # unknown ground in the left lane, 15 mm along
    path = rs.write_geotiff(tmp_path / "holes.tif", heights, -20.0, 80.0, 1.0, nodata=-9999.0)
    terrain = load_terrain(path, heights=OPTIONS)
    assert len(terrain) == 1
    (feature,) = terrain.features
    assert feature["properties"]["height_max"] is None
    assert feature["properties"]["area"] == 300.0
    records = classified(terrain).records
    assert list(records["side"]) == ["left"] and list(records["length"]) == [15.0]
    # NaN in a .npy is NoData too
    grid = np.zeros((40, 60))
    grid[5:10, 5:10] = np.nan
    assert len(read_heightmap(grid, step_height=2.0, cell_size=1.0)) == 1


def test_a_south_up_raster_reads_flipped(files, tmp_path) -> None:
    from rasterio.transform import Affine

    west, _, south, _ = rs.extent()
    flipped = rs.grid()[::-1]
    path = rs.write_geotiff(
        tmp_path / "south-up.tif", flipped, 0, 0, 1.0, transform=Affine(1, 0, west, 0, 1, south)
    )
    terrain = load_terrain(path, heights=OPTIONS)
    tif = load_terrain(files["mm"], heights=OPTIONS)
    assert shapely.equals_exact(terrain.geometries, tif.geometries, 0.0).all()


def test_the_python_api_refuses_in_its_parameters_names() -> None:
    with pytest.raises(ParameterError, match="'step_height' parameter of HeightmapOptions"):
        HeightmapOptions(0.0)
    with pytest.raises(ParameterError, match="over the step-height limit"):
        HeightmapOptions(1e7)
    with pytest.raises(ParameterError, match="'cell_size'"):
        read_heightmap(np.zeros((3, 3)), step_height=1.0)
    for tiny_or_huge in (1e-300, 1e7):  # no overflow in the ground window, no empty polygon
        with pytest.raises(TerrainFileError, match=r"a heightmap's cells are 0\.001 mm to 1 km"):
            read_heightmap(np.ones((3, 3)), step_height=1.0, cell_size=tiny_or_huge)
    with pytest.raises(ParameterError, match="'heights' parameter of MapContext"):
        MapContext(heights=3.0)
    with pytest.raises(TerrainFileError, match="a heightmap needs a step height"):
        load_terrain(rs.__file__.replace("raster_scenes.py", "x.tif"))  # missing: step first


# --------------------------------------------------------------------------------------------
# The CLI, as real processes


def test_classify_reads_a_utm_geotiff_with_start(files, reference) -> None:
    start = f"{E0},{N0},0"
    proc = run("classify", files["utm"], "--step-height", "3", "--start", start, "--format", "json")
    assert proc.returncode == 1, proc.stderr  # the 30 mm box is impassable: a path finding
    result = json.loads(proc.stdout)
    assert result["crs"] == UTM
    assert result["counts"] == reference.counts


def test_obstacles_writes_a_gpkg_that_classifies_the_same(files, reference, tmp_path) -> None:
    gpd = pytest.importorskip("geopandas")
    out = tmp_path / "boxes.gpkg"
    start = f"{E0},{N0},0"
    proc = run("obstacles", files["utm"], "--step-height", "3", "--start", start, "-o", out)
    assert proc.returncode == 0 and proc.stderr == b"", proc.stderr
    frame = gpd.read_file(out, layer="obstacles")
    assert frame.crs.to_epsg() == 32633
    assert len(frame) == len(rs.BOXES)
    assert sorted(frame["area"]) == sorted((x1 - x0) * (y1 - y0) for x0, x1, y0, y1, _ in rs.BOXES)
    start = gpd.read_file(out, layer="start")
    assert (start.geometry.x[0], start.geometry.y[0]) == (E0, N0)
    # read back without --start: the start layer is the start
    again = load_terrain(out)
    rs.assert_same_classification(classified(again), reference)


def test_obstacles_geojson_on_stdout_reads_back_as_the_map(files, reference) -> None:
    proc = run("obstacles", files["mm"], "--step-height", "3")
    assert proc.returncode == 0, proc.stderr
    document = json.loads(proc.stdout)
    kinds = [f["properties"]["kind"] for f in document["features"]]
    assert kinds == ["obstacle"] * len(rs.BOXES) + ["start"]
    rs.assert_same_classification(classified(load_terrain(document)), reference)


def test_validate_and_plan_read_a_heightmap(files, tmp_path) -> None:
    boxes = tmp_path / "boxes.geojson"
    boxes.write_text(json.dumps(rs.polygon_map()), "utf-8")

    def codes(*paths):
        proc = run("validate", *paths, "--step-height", "3", "--format", "json")
        assert proc.returncode == 1, proc.stderr  # the impassable box, a foot on box 0
        reports = json.loads(proc.stdout)["files"]
        return [sorted(p["code"] for p in report["problems"]) for report in reports]

    (expected,) = codes(boxes)
    assert "start-on-obstacle" in expected
    assert codes(files["mm"], files["asc"]) == [expected, expected]


def test_plan_finds_the_same_exact_optimum_on_the_heightmap(tmp_path) -> None:
    boxes = tmp_path / "walkable.geojson"
    boxes.write_text(json.dumps(rs.polygon_map(rs.WALKABLE)), "utf-8")
    west = rs.extent()[0]
    heights = rs.grid(boxes=rs.WALKABLE)[:, round(-west) :]  # the west edge's middle at (0, 0)
    np.save(tmp_path / "walkable.npy", heights)
    common = ("-m", "8", "--evaluator", "optimal", "--format", "json")
    raster = run("plan", tmp_path / "walkable.npy", "--step-height", "3", "--cell-size", "1",
                 *common)  # fmt: skip
    vector = run("plan", boxes, *common)
    assert raster.returncode == vector.returncode == 0, raster.stderr + vector.stderr
    got, want = json.loads(raster.stdout), json.loads(vector.stdout)
    assert got["distance"] == want["distance"] and got["distance"] > 0
    assert got["actions"] == want["actions"]


def test_validate_searches_a_folder_for_heightmaps_given_a_step_height(files) -> None:
    from terrainkit.datasets import find_terrain_files

    folder = files["mm"].parent
    assert find_terrain_files([folder]) == []
    found = {p.name for p in find_terrain_files([folder], rasters=True)}
    assert found == {"mm.tif", "turned.tif", "utm.tif", "boxes.asc", "boxes.npy"}


def test_an_ascii_grid_takes_its_crs_from_the_prj_beside_it(tmp_path, reference) -> None:
    pyproj = pytest.importorskip("pyproj")
    west, _, south, _ = rs.extent()
    heights = rs.grid() / 1000  # metres
    path = rs.write_asc(tmp_path / "utm.asc", heights, E0 + west / 1000, N0 + south / 1000, 0.001)
    (tmp_path / "utm.prj").write_text(pyproj.CRS(UTM).to_wkt("WKT1_ESRI"), "utf-8")
    terrain = load_terrain(path, heights=OPTIONS, start=(E0, N0, 0.0))
    assert terrain.frame.mm_per_unit == 1000.0 and terrain.frame.crs is not None
    rs.assert_same_classification(classified(terrain), reference)
    with pytest.raises(TerrainFileError, match="has no start"):
        load_terrain(path, heights=OPTIONS)


def test_an_array_in_a_crs_is_measured_from_its_start(reference) -> None:
    west, _, _, north = rs.extent()
    origin = (E0 + west / 1000, N0 + north / 1000)
    terrain = read_heightmap(
        rs.grid() / 1000, step_height=rs.STEP, cell_size=0.001, origin=origin, crs=UTM,
        start=(E0, N0, 0.0),
    )  # fmt: skip
    assert terrain.frame.crs == UTM
    rs.assert_same_classification(classified(terrain), reference)


def test_obstacles_leaves_the_dem_alone_and_writes_stdout_and_file_alike(files, tmp_path) -> None:
    import hashlib

    dem = files["mm"]
    before = hashlib.sha256(dem.read_bytes()).hexdigest()
    out = tmp_path / "map.geojson"
    to_file = run("obstacles", dem, "--step-height", "3", "-o", out)
    to_stdout = run("obstacles", dem, "--step-height", "3", "-o", "-")
    assert to_file.returncode == to_stdout.returncode == 0, to_file.stderr + to_stdout.stderr
    assert out.read_bytes() == to_stdout.stdout
    assert hashlib.sha256(dem.read_bytes()).hexdigest() == before
    onto_dem = run("obstacles", dem, "--step-height", "3", "-o", dem, "-f", "GeoJSON")
    assert onto_dem.returncode == 2 and b"is an input file" in onto_dem.stderr
    assert hashlib.sha256(dem.read_bytes()).hexdigest() == before
