"""GeoDataFrames of terrainkit's own millimetre files, which GDAL reads as WGS 84 when they
declare no crs (issue 21 item 2): recognised with a warning, read as local mm; anything else in
WGS 84 is refused as before."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import pytest

from terrainkit import Robot, TerrainFileError, classify, load_terrain
from terrainkit._own_frame import OwnFrameWarning

geopandas = pytest.importorskip("geopandas")
pytest.importorskip("pyogrio")

ROOT = Path(__file__).resolve().parents[2]
STRIP = ROOT / "tests" / "data" / "strip.geojson"  # terrainkit's format, no crs member


def test_an_own_file_read_by_geopandas_is_local_mm_with_a_warning() -> None:
    frame = geopandas.read_file(STRIP)
    assert frame.crs.to_epsg() == 4326  # what GDAL makes of it
    with pytest.warns(OwnFrameWarning, match="local millimetres"):
        terrain = load_terrain(frame)
    assert terrain.frame.crs is None and terrain.frame.units == "mm"
    direct = classify(load_terrain(STRIP), Robot())
    assert classify(terrain, Robot(), direct.distance).counts == direct.counts


def test_real_degrees_and_foreign_data_are_still_refused(tmp_path: Path) -> None:
    document = json.loads(STRIP.read_text("utf-8"))
    # the same map shrunk into longitude/latitude: degrees it could be, so it is refused
    for feature in document["features"]:
        geometry = feature["geometry"]
        if geometry["type"] == "Point":
            geometry["coordinates"] = [c / 1000 for c in geometry["coordinates"]]
        else:
            geometry["coordinates"] = [
                [[x / 1000, y / 1000] for x, y in ring] for ring in geometry["coordinates"]
            ]
    small = tmp_path / "small.geojson"
    small.write_text(json.dumps(document), encoding="utf-8")
    small_frame = geopandas.read_file(small)
    # a geographic CRS the user chose (not GDAL's default for a file without one) stands
    etrs = geopandas.read_file(STRIP).set_crs("EPSG:4258", allow_override=True)
    for frame in (small_frame, etrs):
        with warnings.catch_warnings():
            warnings.simplefilter("error", OwnFrameWarning)
            with pytest.raises(TerrainFileError, match="geographic"):
                load_terrain(frame)
