"""The reader's fast path for bytes (terrainkit._plain, issue 18 item 3) gives the Terrain, the
problems and the parsed JSON the exact path gives, on the hand-drawn maps, the bundled ones,
generated ones and hostile variants; what it does not read goes the exact way."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import terrainkit._plain
import terrainkit.io as tio
from terrainkit._plain import decode_spans, polygon_rings, read_plain_bytes, split_coordinates
from terrainkit.io import Reading, read_terrain

ROOT = Path(__file__).resolve().parents[2]
MAPS = [
    ROOT / "tests" / "data" / "strip.geojson",
    ROOT / "tests" / "data" / "barrier.geojson",
    *sorted((ROOT / "data" / "terrains").glob("paper-*.geojson")),
]


@pytest.fixture(autouse=True)
def fast_path_for_every_size(monkeypatch: pytest.MonkeyPatch) -> None:
    """These small files take the fast path (by default only files of 1 MiB and more do)."""
    monkeypatch.setattr(terrainkit._plain, "MIN_BYTES", 0)


def exact(raw: bytes, **options: Any) -> Reading:
    """The reading of the exact path alone (the fast path switched off)."""
    with mock.patch.object(tio, "read_plain_bytes", lambda *args, **kwargs: None):
        return read_terrain(raw, name="map", **options)


def assert_same(fast: Reading, reference: Reading) -> None:
    assert fast.problems == reference.problems
    assert fast.parsed == reference.parsed
    assert json.dumps(fast.data) == json.dumps(reference.data)  # NaN equal to NaN
    a, b = fast.terrain, reference.terrain
    assert (a is None) == (b is None)
    if a is None or b is None:
        return
    for name in ("source", "start", "ids", "indices", "heights", "features", "document", "frame"):
        assert getattr(a, name) == getattr(b, name), name
    # the same coordinates, bit for bit, in the same rings and parts
    assert shapely.to_wkb(a.geometries).tolist() == shapely.to_wkb(b.geometries).tolist()


def took_fast_path(raw: bytes) -> bool:
    return type(read_terrain(raw, name="map")).__name__ == "_PlainReading"


@pytest.mark.parametrize("path", MAPS, ids=lambda p: p.name)
def test_hand_drawn_and_bundled_maps_read_the_same(path: Path) -> None:
    raw = path.read_bytes()
    assert took_fast_path(raw)
    assert_same(read_terrain(raw, name="map"), exact(raw))


def test_a_start_given_apart_reads_the_same() -> None:
    raw = MAPS[0].read_bytes()
    pose = (3.0, -2.0, 15.0)
    assert_same(read_terrain(raw, name="map", start=pose), exact(raw, start=pose))


def generated(seed: int, n: int = 60) -> dict[str, Any]:
    """A random map: convex obstacles with holes now and then, heights and int ids sometimes."""
    rng = np.random.default_rng(seed)
    features: list[dict[str, Any]] = [
        {
            "type": "Feature",
            "properties": {"kind": "start", "heading": float(rng.uniform(0, 360))},
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
        }
    ]
    for i in range(n):
        centre = rng.uniform(-300, 300, 2)
        hull = shapely.convex_hull(shapely.multipoints(centre + rng.uniform(-9, 9, (7, 2))))
        if hull.geom_type != "Polygon":
            continue
        if i % 7 == 0:
            hull = hull.difference(shapely.Point(*hull.centroid.coords[0]).buffer(0.5))
        properties: dict[str, Any] = {"height": float(rng.uniform(1, 30))} if i % 3 else {}
        features.append(
            {
                "type": "Feature",
                "id": i if i % 4 == 0 else f"o{i}",
                "properties": properties,
                "geometry": json.loads(shapely.to_geojson(hull)),
            }
        )
    return {"type": "FeatureCollection", "name": f"gen-{seed}", "features": features}


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([None, 2]), st.booleans())
def test_generated_maps_read_the_same(seed: int, indent: int | None, reorder: bool) -> None:
    document = generated(seed)
    if reorder:  # "coordinates" before "type", and a bbox member after it
        for feature in document["features"]:
            geometry = feature["geometry"]
            feature["geometry"] = {"coordinates": geometry["coordinates"], **geometry}
            feature["geometry"]["bbox"] = [0, 0, 1, 1]
    raw = json.dumps(document, indent=indent).encode()
    assert took_fast_path(raw)
    assert_same(read_terrain(raw, name="map"), exact(raw))


SQUARE = "[[[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]]]"


def one_obstacle(coordinates: str = SQUARE, *, geometry: str = "Polygon", extra: str = "") -> bytes:
    return (
        '{"type": "FeatureCollection", "features": [{"type": "Feature", "id": "r\\u00e9"'
        f', "properties": {{{extra}}}, "geometry": {{"type": "{geometry}", '
        f'"coordinates": {coordinates}}}}}]}}'
    ).encode()


#: Files the fast path must leave to the exact path, or read as it does: (name, bytes).
HOSTILE = [
    ("nan", one_obstacle("[[[0, 0], [4, NaN], [4, 4], [0, 0]]]")),
    ("infinity-number", one_obstacle("[[[0, 0], [1e999, 0], [4, 4], [0, 0]]]")),
    ("huge-int", one_obstacle("[[[0, 0], [" + "9" * 400 + ", 0], [4, 4], [0, 0]]]")),
    ("int-past-64-bits", one_obstacle("[[[0, 0], [18446744073709551617, 0], [4, 4], [0, 0]]]")),
    ("boolean", one_obstacle("[[[0, 0], [true, 0], [4, 4], [0, 0]]]")),
    ("null", one_obstacle("[[[0, 0], [null, 0], [4, 4], [0, 0]]]")),
    ("string", one_obstacle('[[[0, 0], ["4", 0], [4, 4], [0, 0]]]')),
    ("three-d", one_obstacle("[[[0, 0, 1], [4, 0, 1], [4, 4, 1], [0, 0, 1]]]")),
    ("one-number", one_obstacle("[[[0, 0], [4], [4, 4], [0, 0]]]")),
    ("too-deep", one_obstacle("[[[[0, 0], [4, 0], [4, 4], [0, 0]]]]")),
    ("too-shallow", one_obstacle("[[0, 0], [4, 0], [4, 4], [0, 0]]")),
    ("empty", one_obstacle("[]")),
    ("empty-ring", one_obstacle("[[]]")),
    ("unclosed", one_obstacle("[[[0, 0], [4, 0], [4, 4], [0, 1]]]")),
    ("leading-zero", one_obstacle("[[[0, 0], [04, 0], [4, 4], [0, 0]]]")),
    ("trailing-comma", one_obstacle("[[[0, 0], [4, 0], [4, 4], [0, 0],]]")),
    ("plus-sign", one_obstacle("[[[0, 0], [+4, 0], [4, 4], [0, 0]]]")),
    ("unbalanced", one_obstacle("[[[0, 0], [4, 0], [4, 4], [0, 0]]")),
    ("bowtie", one_obstacle("[[[0, 0], [4, 4], [4, 0], [0, 4], [0, 0]]]")),
    ("beyond-limit", one_obstacle("[[[0, 0], [4e300, 0], [4, 4], [0, 0]]]")),
    ("multipolygon", one_obstacle("[" + SQUARE + "]", geometry="MultiPolygon")),
    ("deep-multipolygon", one_obstacle("[" * 900 + "1" + "]" * 900, geometry="MultiPolygon")),
    ("deeper-polygon", one_obstacle("[" * 1100 + "1" + "]" * 1100)),
    ("deep-point", one_obstacle("[" * 50 + "1" + "]" * 50, geometry="Point")),
    ("lane", one_obstacle(extra='"kind": "lane"')),
    ("height-nan-token", one_obstacle(extra='"height": NaN')),
    ("coordinates-in-properties", one_obstacle(extra='"coordinates": [1, 2]')),
    ("coordinates-as-text", one_obstacle(extra='"note": "\\"coordinates\\": [1, 2]"')),
    ("coordinates-string-value", one_obstacle(extra='"name": "coordinates"')),
    ("duplicate-key", one_obstacle(extra='"height": 1, "height": 2')),
    ("lone-surrogate", one_obstacle(extra='"name": "\\ud800"')),
    ("bom", b"\xef\xbb\xbf" + one_obstacle()),
    ("latin-1", one_obstacle(extra='"name": "\xe9"'.encode("latin-1").decode("latin-1"))),
    ("not-json", one_obstacle()[:-3]),
    ("degrees", one_obstacle("[[[0, 0], [0.0001, 0], [0.0001, 0.0001], [0, 0]]]")),
]


@pytest.mark.parametrize(("name", "raw"), HOSTILE, ids=[h[0] for h in HOSTILE])
def test_hostile_files_read_as_the_exact_path_reads_them(name: str, raw: bytes) -> None:
    assert_same(read_terrain(raw, name="map"), exact(raw))


def test_plain_obstacles_take_the_fast_path_and_others_do_not() -> None:
    assert took_fast_path(one_obstacle())
    assert took_fast_path(one_obstacle(extra='"height": 3'))
    for name in ("nan", "lane", "bowtie", "coordinates-in-properties", "string"):
        assert not took_fast_path(dict(HOSTILE)[name]), name


def test_split_cuts_only_arrays_of_numbers() -> None:
    raw = b'{"a": {"coordinates" : [1, 2] , "b": 1}, "c": {"coordinates": [[3]]}}'
    skeleton, where = split_coordinates(raw)
    assert skeleton == b'{"a": {"coordinates" : 0 , "b": 1}, "c": {"coordinates": 1}}'
    assert [raw[b:e] for b, e in where.tolist()] == [b"[1, 2]", b"[[3]]"]
    assert decode_spans(raw, where) == [[1, 2], [[3]]]
    # an array with a string is not cut; one cut short does not balance
    skeleton, where = split_coordinates(b'{"coordinates": [1, "x"]}')
    assert skeleton == b'{"coordinates": [1, "x"]}' and not len(where)
    assert split_coordinates(b'{"coordinates": [[1], "x"]}') is None
    for raw in (b'{"coordinates": [1, "x"]}', b'{"coordinates": [[1]] true}'):
        assert read_plain_bytes(raw, "map") is None


def test_polygon_rings_view_one_array_of_the_positions() -> None:
    square = [[0, 0], [4, 0], [4, 4], [0, 0]]
    rings = polygon_rings([[square], [square, [[1, 1], [2, 1], [1.5, 2.5], [1, 1]]]])
    assert rings is not None and [len(r) for r in rings] == [1, 2]
    assert rings[1][1].tolist() == [[1, 1], [2, 1], [1.5, 2.5], [1, 1]]
    assert rings[0][0].base is rings[1][1].base  # no array per ring of its own
    assert polygon_rings([[[[0, 0, 0]]]]) is None
    assert polygon_rings([[]]) is None


def test_the_parsed_json_is_made_on_demand_and_kept() -> None:
    raw = MAPS[0].read_bytes()
    reading = read_terrain(raw, name="map")
    assert "_data" not in reading.__dict__
    assert reading.data == json.loads(raw) and reading.data is reading.data


def test_small_files_are_read_the_exact_way_by_default(monkeypatch: pytest.MonkeyPatch) -> None:
    raw = MAPS[0].read_bytes()
    monkeypatch.setattr(terrainkit._plain, "MIN_BYTES", len(raw) + 1)
    assert not took_fast_path(raw)
    monkeypatch.setattr(terrainkit._plain, "MIN_BYTES", len(raw))
    assert took_fast_path(raw)
