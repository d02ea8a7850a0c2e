"""The repairs of ``--fix``: each on a document whose repaired form is known by hand."""

from __future__ import annotations

import json
from pathlib import Path

import shapely

from terrainkit.io import load_terrain
from terrainkit.repair import fix_file, repair_document
from terrainkit.validate import validate_document, validate_file

CHECKS_DIR = Path(__file__).resolve().parent.parent / "data" / "checks"


def collection(*features: dict) -> dict:
    return {"type": "FeatureCollection", "features": list(features)}


def polygon(fid: object, ring: list, **extra: object) -> dict:
    feature = {
        "type": "Feature",
        "properties": {"kind": "obstacle"},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
        **extra,
    }
    if fid is not None:
        feature["id"] = fid
    return feature


def test_an_unclosed_ring_is_closed_and_the_input_left_alone() -> None:
    data = collection(polygon("a", [[100, 0], [104, 0], [104, 4], [100, 4]]))
    original = json.dumps(data)
    fixed, changes = repair_document(data)
    assert json.dumps(data) == original
    assert fixed["features"][0]["geometry"]["coordinates"][0][-1] == [100, 0]
    assert changes == [
        'feature 0 ("a"): closed the exterior ring (appended its first position (100, 0))'
    ]
    assert validate_document(fixed, "fixed") == []


def test_a_bow_tie_becomes_its_two_triangles() -> None:
    # (100,0)-(106,20)-(106,0)-(100,20) crosses itself at (103, 10): two triangles of
    # base 20 and height 3, 30 mm² each.
    data = collection(polygon("tie", [[100, 0], [106, 20], [106, 0], [100, 20], [100, 0]]))
    fixed, changes = repair_document(data)
    assert changes == [
        'feature 0 ("tie"): made the polygon valid (Self-intersection at (103, 10)); '
        "it is now a MultiPolygon of 2 parts"
    ]
    terrain = load_terrain(fixed, name="fixed")
    (geometry,) = terrain.geometries
    assert geometry.geom_type == "MultiPolygon"
    assert [round(p.area, 9) for p in geometry.geoms] == [30.0, 30.0]
    # RFC 7946: exterior rings counter-clockwise.
    assert all(p.exterior.is_ccw for p in geometry.geoms)


def test_make_valid_keeps_only_polygonal_parts() -> None:
    # A square with a spike out to (120, 2): make_valid gives the square and a line.
    ring = [[100, 0], [110, 0], [120, 2], [110, 0], [110, 10], [100, 10], [100, 0]]
    fixed, _ = repair_document(collection(polygon("spike", ring)))
    geometry = shapely.from_geojson(json.dumps(fixed["features"][0]["geometry"]))
    assert geometry.geom_type == "Polygon"
    assert geometry.area == 100.0


def test_obstacles_sharing_an_id_are_merged_into_the_first() -> None:
    data = collection(
        polygon("rock", [[100, 0], [104, 0], [104, 4], [100, 4], [100, 0]]),
        polygon("other", [[200, 0], [201, 0], [201, 1], [200, 0]]),
        polygon("rock", [[102, 0], [106, 0], [106, 4], [102, 4], [102, 0]]),
    )
    fixed, changes = repair_document(data)
    assert changes == ['feature 0 ("rock"): merged features 2 (same id) into it']
    assert [f["id"] for f in fixed["features"]] == ["rock", "other"]
    merged = shapely.from_geojson(json.dumps(fixed["features"][0]["geometry"]))
    assert merged.area == 6 * 4  # the union of two overlapping 4 x 4 squares
    assert validate_document(fixed, "fixed") == []


def test_exact_copies_are_removed() -> None:
    square = polygon(None, [[100, 0], [104, 0], [104, 4], [100, 4], [100, 0]])
    fixed, changes = repair_document(collection(square, square))
    assert changes == ["feature 1: removed it, an exact copy of feature 0"]
    assert len(fixed["features"]) == 1


def test_too_short_rings_are_dropped() -> None:
    hole = [[101, 1], [102, 1], [101, 1]]
    outer = [[100, 0], [104, 0], [104, 4], [100, 4], [100, 0]]
    feature = polygon("a", outer)
    feature["geometry"]["coordinates"].append(hole)
    fixed, changes = repair_document(collection(feature))
    assert changes == ['feature 0 ("a"): dropped the interior ring 1: only 3 positions']
    assert fixed["features"][0]["geometry"]["coordinates"] == [outer]


def test_what_cannot_be_repaired_is_left_for_validation() -> None:
    data = collection(polygon("a", [[100, 0], ["104", 0], [104, 4], [100, 0]]))
    fixed, changes = repair_document(data)
    assert changes == []
    assert fixed == data


def test_fix_file_copies_a_clean_file_byte_for_byte(tmp_path: Path) -> None:
    source = CHECKS_DIR / "ring-unclosed.pass.geojson"
    result = fix_file(source, tmp_path / "copy.geojson")
    assert result.written and result.changes == () and result.remaining == ()
    assert (tmp_path / "copy.geojson").read_bytes() == source.read_bytes()


def test_every_repairable_example_validates_after_fix(tmp_path: Path) -> None:
    repairable = [
        "ring-unclosed",
        "geometry-invalid",
        "id-duplicate",
        "file-encoding",
        "encoding-bom",
        "json-duplicate-key",
    ]
    for code in repairable:
        (source,) = CHECKS_DIR.glob(f"{code}.fail.*")
        target = tmp_path / source.name
        result = fix_file(source, target)
        assert result.changes, code
        assert result.remaining == (), (code, result.remaining)
        assert validate_file(target).problems == (), code
