"""``classify --format geojson``'s writer (terrainkit._classified_geojson, issue 18 items 2-3)
writes, byte for byte, what the dict route wrote: ``json_bytes(flat_properties(
result.to_geojson()))``, on plain and odd maps alike, and leaves the terrain as it was."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import numpy as np
import pytest
import shapely

from terrainkit import load_robot, load_terrain
from terrainkit._classified_geojson import classified_geojson
from terrainkit._data import data_path
from terrainkit._io import _outside, json_bytes
from terrainkit._ogr_write import flat_properties
from terrainkit.classify import classify
from tests.core.path_layouts import arc, laid_along


def make_map(n: int) -> dict:
    """``n`` random quadrilaterals along a path heading 30 degrees, ids ``o0``, ``o1``, ..."""
    rng = np.random.default_rng(0)
    features = [
        {
            "type": "Feature",
            "properties": {"kind": "start", "heading": 30.0},
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
        }
    ]
    for i in range(n):
        u, v = rng.uniform(0, 2.5 * n), rng.uniform(-60, 60)
        c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
        x, y = u * c - v * s, u * s + v * c
        ring = np.round([[x, y], [x + 3, y], [x + 3, y + 2], [x, y + 4], [x, y]], 3).tolist()
        features.append(
            {
                "type": "Feature",
                "id": f"o{i}",
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            }
        )
    return {"type": "FeatureCollection", "features": features}


def _reference(result) -> bytes:  # type: ignore[no-untyped-def]
    return json_bytes(flat_properties(result.to_geojson()))


def _square(x: float, y: float, size: float = 4.0) -> list[list[list[float]]]:
    return [[[x, y], [x + size, y], [x + size, y + size], [x, y + size], [x, y]]]


def _odd_map() -> dict:
    """Every shape of feature the writer must copy as the dict route did."""
    hole = [[11.0, 1.0], [12.0, 1.0], [12.0, 2.0], [11.0, 1.0]]
    return {
        "type": "FeatureCollection",
        "name": "odd",
        "obstacle_counts": {"stale": 1},  # a classified file read back: replaced, in place
        "features": [
            {
                "properties": {"kind": "start", "heading": 0.0, "tags": ["a", 1]},
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
            },
            {
                "type": "Feature",
                "id": 'q"uo\\te\u00e9',
                "properties": {},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [
                        [[10.0, 0.5], [14.0, 0.5], [14.0, 4.0], [10.0, 4.0], [10.0, 0.5]],
                        hole,
                    ],
                },
            },
            {
                "type": "Feature",
                "id": 7,
                "geometry": {"type": "Polygon", "coordinates": _square(20, 30)},
            },
            {
                "type": "Feature",
                "id": "null-props",
                "properties": None,
                "geometry": {"type": "Polygon", "coordinates": _square(30, -40)},
            },
            {
                "geometry": {"type": "Polygon", "coordinates": _square(40, 45)},
                "type": "Feature",
                "id": "lists",
                "bbox": [40, 45, 44, 49],
                "properties": {
                    "class": "mine",
                    "note": {"a": [1, 2.5]},
                    "list": [1e16, 1e-05],
                    "height": 3.5,
                    "records": "old",
                    "x": "\u2028",
                },
            },
            {
                "type": "Feature",
                "id": "far",
                "properties": {"height": 1},
                "geometry": {"type": "Polygon", "coordinates": _square(5000, 0)},
            },
            {
                "type": "Feature",
                "id": "right",
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": _square(60, -50, 7.25)},
            },
        ],
    }


def _results():  # type: ignore[no-untyped-def]
    robot = load_robot()
    for name in ("paper-1", "paper-2", "paper-3"):
        terrain = load_terrain(data_path("terrains", f"{name}.geojson"))
        yield name, classify(terrain, robot, None)
    yield "odd", classify(load_terrain(_odd_map()), robot, None)
    yield "odd-short", classify(load_terrain(_odd_map()), robot, 20.0)


@pytest.mark.parametrize(("name", "result"), list(_results()), ids=lambda v: str(v)[:12])
def test_the_same_bytes_as_the_dict_route(name: str, result) -> None:  # type: ignore[no-untyped-def]
    features = copy.deepcopy(list(result.terrain.features))
    assert classified_geojson(result) == _reference(result)
    assert list(result.terrain.features) == features  # nothing of the terrain was modified


def test_a_map_along_a_curved_path() -> None:
    """A path feature (h3's LineString kind) is copied as the other non-obstacle features, and
    the lanes follow the path as :meth:`Classification.to_geojson` draws them."""
    straight = load_terrain(data_path("terrains", "paper-3.geojson"))
    data = laid_along(straight, arc(400.0, 60.0))
    result = classify(load_terrain(data), load_robot(), None)
    assert result.terrain.path is not None
    assert classified_geojson(result) == _reference(result)


def test_a_large_map_on_the_fast_path(tmp_path: Path) -> None:
    """A map past the fast reader's 1 MiB (its features are the plain path's dicts)."""
    path = tmp_path / "map.geojson"
    path.write_text(json.dumps(make_map(6000)))
    assert path.stat().st_size > 1 << 20
    result = classify(load_terrain(path), load_robot(), None)
    out = classified_geojson(result)
    assert out == _reference(result)
    document = json.loads(out)
    on_path = [f for f in document["features"] if f["properties"].get("placement") == "on_path"]
    assert on_path and all(json.loads(f["properties"]["records"]) for f in on_path)


def test_pieces_of_a_few_features_each(monkeypatch: pytest.MonkeyPatch) -> None:
    """Made a few features at a time, the pieces join to the same bytes."""
    import terrainkit._classified_geojson as writer

    result = classify(load_terrain(_odd_map()), load_robot(), None)
    whole = writer.classified_geojson(result)
    for at_once in (1, 2, 3, 100):
        monkeypatch.setattr(writer, "FEATURES_AT_ONCE", at_once)
        pieces = list(writer.geojson_chunks(result))
        assert b"".join(pieces) == whole == _reference(result)
        assert len(pieces) == 2 + -(-len(result.terrain.features) // at_once)


def test_write_atomic_takes_pieces(tmp_path: Path) -> None:
    from terrainkit._io import write_atomic

    target = write_atomic(tmp_path / "out.json", iter([b"[1, ", b"2", b"]\n"]))
    assert target.read_bytes() == b"[1, 2]\n"


def test_a_map_in_metres_with_a_crs(tmp_path: Path) -> None:
    data = _odd_map()
    data["terrainkit"] = {"units": "m"}
    for feature in data["features"]:
        coords = feature["geometry"]["coordinates"]
        feature["geometry"]["coordinates"] = json.loads(
            json.dumps(np.asarray(coords, dtype=object).tolist()).replace(".0", ".001")
        )
    result = classify(load_terrain(data), load_robot(), None)
    assert classified_geojson(result) == _reference(result)


def test_multipolygon_obstacles_take_the_geometry_route() -> None:
    parts = shapely.MultiPolygon([shapely.box(10, 1, 14, 5), shapely.box(20, -5, 24, -1)])
    data = _odd_map()
    data["features"].append(
        {
            "type": "Feature",
            "id": "multi",
            "properties": {},
            "geometry": json.loads(shapely.to_geojson(parts)),
        }
    )
    result = classify(load_terrain(data), load_robot(), None)
    assert classified_geojson(result) == _reference(result)


def test_arrays_are_written_as_their_lists() -> None:
    rng = np.random.default_rng(3)
    points = rng.normal(size=(500, 2)) * 10.0 ** rng.integers(-20, 20, (500, 1))
    points[:4] = [[0.0, -0.0], [1e16, 1e-05], [5e-324, 1.5], [123456789012345678.0, 0.1]]
    value = {"rings": [points[:250], points[250:]], "n": 2}
    listed = {"rings": [points[:250].tolist(), points[250:].tolist()], "n": 2}
    assert json_bytes(value, arrays=True) == json.dumps(listed).encode()
    # what orjson does not write itself (a strided view, an integer past 64 bits): the reference
    odd = {"ring": points[::2], "big": 2**70}
    expected = json.dumps({"ring": points[::2].tolist(), "big": 2**70}).encode()
    assert json_bytes(odd, arrays=True) == expected


_RUN = re.compile(rb'\\+"')


def _outside_by_regex(block: bytes, inside: bool) -> np.ndarray:
    """The scan as it was written first: each run of backslashes before a quote, by regex."""
    text = np.frombuffer(block, dtype=np.uint8)
    quote = text == ord('"')
    for match in _RUN.finditer(block):
        if (match.end() - match.start()) % 2 == 0:
            quote[match.end() - 1] = False
    within = np.logical_xor.accumulate(quote)
    return within if inside else ~within


def test_escaped_quotes_found_at_once_as_by_regex() -> None:
    rng = np.random.default_rng(5)
    for _ in range(3000):
        block = bytes(rng.choice(list(b'\\"a,'), size=int(rng.integers(1, 40))).tolist())
        for inside in (False, True):
            assert (_outside(block, inside) == _outside_by_regex(block, inside)).all(), block
