"""The reader's two entry points (issue 17 item 6): ``read_terrain`` reports everything and never
raises for a source's content, ``load_terrain`` gives the terrain or raises its first error; and
what ``terrainkit`` exports."""

from __future__ import annotations

import json

import pytest

import terrainkit
from terrainkit import Reading, TerrainFileError, load_terrain, read_terrain

ROCK = {
    "type": "Feature",
    "id": "rock",
    "properties": {},
    "geometry": {"type": "Polygon", "coordinates": [[[60, 25], [70, 25], [70, 30], [60, 25]]]},
}
OPEN = {
    **ROCK,
    "geometry": {"type": "Polygon", "coordinates": [[[60, 25], [70, 25], [70, 30], [60, 30]]]},
}
GOOD = json.dumps({"type": "FeatureCollection", "features": [ROCK]}).encode()
UNCLOSED = json.dumps({"type": "FeatureCollection", "features": [OPEN]}).encode()


def test_read_terrain_tells_the_terrain_its_warnings_and_what_it_read() -> None:
    reading = read_terrain(b"\xef\xbb\xbf" + GOOD, name="bom.geojson")
    assert isinstance(reading, Reading)
    assert [p.code for p in reading.problems] == ["encoding-bom"]
    assert reading.terrain is not None and reading.terrain.ids == ("rock",)
    assert reading.raw == b"\xef\xbb\xbf" + GOOD and reading.parsed
    assert reading.checked_terrain() is reading.terrain


def test_an_error_is_reported_by_one_entry_point_and_raised_by_the_other() -> None:
    reading = read_terrain(UNCLOSED, name="open.geojson")
    assert reading.terrain is None
    assert [p.code for p in reading.problems] == ["ring-unclosed"]
    with pytest.raises(TerrainFileError) as raised:
        load_terrain(UNCLOSED, name="open.geojson")
    assert raised.value.code == "ring-unclosed"
    assert str(raised.value).startswith('open.geojson: feature 0 ("rock"): ')
    with pytest.raises(TerrainFileError) as again:
        reading.checked_terrain()
    assert str(again.value) == str(raised.value)


def test_the_package_exports_one_name_per_concept_and_no_alias() -> None:
    exported = set(terrainkit.__all__)
    assert {"read_terrain", "load_terrain", "MapContext", "TOLERANCE", "OutputError"} <= exported
    for gone in ("obstacle_intervals", "default_distance", "start_conflicts", "parse_terrain"):
        assert not hasattr(terrainkit, gone)
        assert not hasattr(terrainkit.classify, gone)
    assert not hasattr(terrainkit.io, "read_source")
    assert not hasattr(terrainkit.io, "load_terrain_and_warnings")
    assert terrainkit.TOLERANCE == terrainkit.lanes.TOLERANCE == 1e-3
    assert all(hasattr(terrainkit, name) for name in terrainkit.__all__)
