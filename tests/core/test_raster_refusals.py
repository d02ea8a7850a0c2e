"""Every refusal of a heightmap is one line and exit 2, naming the file and what is wrong (issue 20
item 1): as real processes of classify, obstacles, validate and plan."""

from __future__ import annotations

import numpy as np
import pytest

from tests.core import raster_scenes as rs
from tests.core.cli_checks import one_process_error_line, run

pytest.importorskip("rasterio")


@pytest.fixture(scope="module")
def rasters(tmp_path_factory):
    from rasterio.transform import Affine

    folder = tmp_path_factory.mktemp("refused")
    heights = np.zeros((40, 60))
    heights[10:20, 10:20] = 9.0
    heights[25:30, 40:50] = -9.0

    def tif(name, **kw):
        return rs.write_geotiff(folder / name, heights, -5.0, 20.0, 1.0, **kw)

    files = {
        "mm": tif("mm.tif"),
        "utm": tif("utm.tif", crs="EPSG:32633"),
        "degrees": tif("degrees.tif", crs="EPSG:4326"),
        "rotated": tif("rotated.tif", transform=Affine(1, 0.2, 0, 0.1, -1, 20)),
        "oblong": tif("oblong.tif", transform=Affine(1, 0, 0, 0, -2, 20)),
        "mirrored": tif("mirrored.tif", transform=Affine(-1, 0, 0, 0, -1, 20)),
    }
    np.save(folder / "cells.npy", heights)
    np.save(folder / "cube.npy", np.zeros((2, 3, 4)))
    (folder / "corrupt.tif").write_bytes(b"II*\x00" + b"\x07" * 200)
    (folder / "short.asc").write_text(
        "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5\n", "ascii"
    )
    (folder / "oblong.asc").write_text(
        "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ndx 1\ndy 2\n1 2\n", "ascii"
    )
    for name in ("cells.npy", "cube.npy", "corrupt.tif", "short.asc", "oblong.asc"):
        files[name] = folder / name
    return files


CASES = {
    # name: (command arguments after the file, environment, file key, words of the line)
    "no step height": ([], {}, "mm", ["a heightmap needs a step height: --step-height H (mm)"]),
    "projected, no start": (
        ["--step-height", "3"],
        {},
        "utm",
        ["the map is in EPSG:32633 but has no start", "--start X,Y,HEADING"],
    ),
    "geographic": (["--step-height", "3"], {}, "degrees", ["EPSG:4326 is geographic"]),
    "rotated": (["--step-height", "3"], {}, "rotated", ["rotated or sheared cells"]),
    "non-square": (["--step-height", "3"], {}, "oblong", ["non-square cells (1 × 2)"]),
    "mirrored": (["--step-height", "3"], {}, "mirrored", ["mirrored east to west"]),
    "npy without cell size": (
        ["--step-height", "3"],
        {},
        "cells.npy",
        ["a .npy heightmap has no cell size: give --cell-size MM"],
    ),
    "3-D npy": (["--step-height", "3", "--cell-size", "1"], {}, "cube.npy", ["a 3-D array"]),
    "corrupt": (["--step-height", "3"], {}, "corrupt.tif", ["not a raster GDAL can read"]),
    "asc short": (["--step-height", "3"], {}, "short.asc", ["holds 5 values; its header says 2"]),
    "asc non-square": (["--step-height", "3"], {}, "oblong.asc", ["non-square cells (1 × 2)"]),
    "cell size of a geotiff": (
        ["--step-height", "3", "--cell-size", "2"],
        {},
        "mm",
        ["--cell-size is for a .npy", "has its own cell size"],
    ),
    "over raster-cells": (
        ["--step-height", "3"],
        {"TERRAINKIT_MAX_RASTER_CELLS": "2000"},
        "mm",
        [
            "40 × 60 = 2,400 cells: over the raster-cells limit of 2,000 cells",
            "TERRAINKIT_MAX_RASTER_CELLS=N",
        ],
    ),
    "over raster-bytes": (
        ["--step-height", "3"],
        {"TERRAINKIT_MAX_RASTER_BYTES": "1000"},
        "mm",
        ["bytes: over the raster-bytes limit of 1,000 bytes"],
    ),
    "over heightmap-polygons": (
        ["--step-height", "3"],
        {"TERRAINKIT_MAX_HEIGHTMAP_POLYGONS": "1"},
        "mm",
        ["2 obstacle regions: over the heightmap-polygons limit of 1 polygons"],
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_classify_refuses_in_one_line_naming_the_file(rasters, case) -> None:
    arguments, env, key, words = CASES[case]
    path = rasters[key]
    line = one_process_error_line(run("classify", path, *arguments, env=env))
    assert line.startswith(f"terrainkit: error: {path}: "), line
    for word in words:
        assert word in line, line


@pytest.mark.parametrize(
    ("arguments", "words"),
    [
        (["--step-height", "0"], "--step-height must be a finite number > 0 (mm); got 0.0"),
        (["--step-height", "nan"], "--step-height must be a finite number > 0 (mm); got nan"),
        (["--step-height", "1e7"], "--step-height: 1e+07 mm: over the step-height limit of "),
        (["--step-height", "3", "--ground-window", "-1"], "--ground-window must be a finite"),
        (["--cell-size", "1"], "--cell-size is for a heightmap, which needs --step-height H"),
    ],
)
def test_the_options_are_refused_in_one_line(rasters, arguments, words) -> None:
    line = one_process_error_line(run("classify", rasters["mm"], *arguments))
    assert line.startswith("terrainkit: error: ") and words in line, line


def test_obstacles_validate_and_plan_refuse_the_same(rasters, tmp_path) -> None:
    utm = rasters["utm"]
    for command in (["obstacles"], ["plan", "-m", "2", "--evaluator", "random"]):
        line = one_process_error_line(run(*command, utm, "--step-height", "3"))
        assert line.startswith(f"terrainkit: error: {utm}: the map is in EPSG:32633"), line
    line = one_process_error_line(run("obstacles", rasters["mm"]))
    assert "a heightmap needs a step height" in line
    vector = tmp_path / "map.geojson"
    vector.write_text('{"type": "FeatureCollection", "features": []}', "utf-8")
    line = one_process_error_line(run("obstacles", vector, "--step-height", "3"))
    assert line == f"terrainkit: error: {vector}: not a heightmap (a GeoTIFF, .asc, .npy or " + (
        "another GDAL raster); a vector map is a map already"
    )
    line = one_process_error_line(
        run("obstacles", rasters["mm"], "--step-height", "3", "-o", tmp_path / "x.csv")
    )
    assert "obstacles writes a map: GeoJSON (.geojson, .json) or an OGR format" in line
    assert not (tmp_path / "x.csv").exists()
    # validate reports the file's error in its own format, exit 1 for an invalid file
    proc = run("validate", rasters["degrees"], "--step-height", "3")
    assert proc.returncode == 1 and b"units-degrees" in proc.stdout, proc.stdout
