"""Write tests/data/checks/: a failing and a passing file for every check of validation.

``<code>.fail.<ext>`` must report ``<code>``; ``<code>.pass.<ext>`` is the same terrain with that
one thing put right and validates with no problem at all (default robot, its own start distance).
Run ``python tests/data/make_examples.py`` after changing a case; the files are committed.
"""

from __future__ import annotations

import copy
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent / "checks"


def box(u0: float, u1: float, v0: float, v1: float) -> list[list[list[float]]]:
    return [[[u0, v0], [u1, v0], [u1, v1], [u0, v1], [u0, v0]]]


def obstacle(fid: str, coords: Any, gtype: str = "Polygon", **props: Any) -> dict[str, Any]:
    return {
        "type": "Feature",
        "id": fid,
        "properties": {"kind": "obstacle", **props},
        "geometry": {"type": gtype, "coordinates": coords},
    }


def large(fid: str, u0: float, u1: float, side: str) -> dict[str, Any]:
    v0, v1 = (25, 45) if side == "left" else (-45, -25)
    return obstacle(fid, box(u0, u1, v0, v1), height=10.0)


START = {
    "type": "Feature",
    "id": "start",
    "properties": {"kind": "start", "heading": 0.0, "distance": 40.0},
    "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
}

# With the default robot the start feet stand at u = -46, -6 and 34; the path section for
# D = 40 is u in [-46, 86]. rock-1 is a small obstacle on the left, rock-2 on the right.
BASE = {
    "type": "FeatureCollection",
    "features": [
        START,
        obstacle("rock-1", box(10, 16, 25, 45), height=4.0),
        obstacle("rock-2", box(50, 58, -45, -25), height=6.0),
    ],
}


def doc(*extra: dict[str, Any], **top: Any) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    data["features"] += [copy.deepcopy(e) for e in extra]
    data.update(top)
    return data


def dumps(data: Any) -> str:
    return json.dumps(data, indent=1, allow_nan=True) + "\n"


def edit(fn: Callable[[dict[str, Any]], None]) -> str:
    data = copy.deepcopy(BASE)
    fn(data)
    return dumps(data)


def feature(i: int) -> Callable[[dict[str, Any]], dict[str, Any]]:
    return lambda data: data["features"][i]


def _set(path: list[Any], value: Any) -> Callable[[dict[str, Any]], None]:
    def apply(data: dict[str, Any]) -> None:
        target = data
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value

    return apply


GOOD = dumps(BASE)
ring = ["features", 1, "geometry", "coordinates", 0]

#: code -> (failing content, passing content, extension); bytes are written as they are.
CASES: dict[str, tuple[str | bytes, str | bytes, str]] = {
    "file-empty": ("", GOOD, "geojson"),
    "file-encoding": (GOOD.replace("rock-1", "röck-1").encode("utf-16"), GOOD, "geojson"),
    "encoding-bom": (b"\xef\xbb\xbf" + GOOD.encode(), GOOD, "geojson"),
    "json-invalid": (GOOD[: len(GOOD) // 2], GOOD, "json"),
    "json-nonstandard": (GOOD.replace('"height": 4.0', '"height": NaN'), GOOD, "geojson"),
    "json-duplicate-key": (
        GOOD.replace('"height": 4.0', '"height": 4.0, "height": 5.0'),
        GOOD,
        "geojson",
    ),
    "schema": (edit(_set(["bbox"], "everywhere")), edit(_set(["bbox"], [10, -45, 58, 45])), "json"),
    "not-feature-collection": (dumps(BASE["features"][1]), GOOD, "geojson"),
    "features-invalid": (edit(_set(["features"], {"rock-1": BASE["features"][1]})), GOOD, "json"),
    "feature-invalid": (edit(lambda d: d["features"].append([1, 2])), GOOD, "geojson"),
    "properties-invalid": (edit(_set(["features", 1, "properties"], "obstacle")), GOOD, "geojson"),
    "id-invalid": (edit(_set(["features", 1, "id"], True)), GOOD, "geojson"),
    "geometry-missing": (
        edit(lambda d: d["features"].append({"type": "Feature", "id": "x", "geometry": None})),
        GOOD,
        "geojson",
    ),
    "geometry-type-unknown": (
        edit(_set(["features", 1, "geometry", "type"], "Circle")),
        GOOD,
        "geojson",
    ),
    "geometry-empty": (
        edit(_set(["features", 1, "geometry"], {"type": "MultiPolygon", "coordinates": []})),
        edit(
            _set(
                ["features", 1, "geometry"],
                {"type": "MultiPolygon", "coordinates": [box(10, 16, 25, 45)]},
            )
        ),
        "geojson",
    ),
    "geometry-invalid": (
        # a bow tie: the edges cross at (13, 35)
        edit(_set(ring, [[10, 25], [16, 45], [16, 25], [10, 45], [10, 25]])),
        GOOD,
        "geojson",
    ),
    "kind-unknown": (edit(_set(["features", 1, "properties", "kind"], "rock")), GOOD, "geojson"),
    "kind-geometry": (
        edit(
            _set(["features", 0, "geometry"], {"type": "Polygon", "coordinates": box(-1, 1, -1, 1)})
        ),
        GOOD,
        "geojson",
    ),
    "coordinates-invalid": (edit(_set([*ring, 1], ["16", 25])), GOOD, "geojson"),
    "coordinates-nonfinite": (
        # 1e999 is valid JSON syntax but no finite double
        edit(_set([*ring, 1], ["__HUGE__", 25])).replace('"__HUGE__"', "1e999"),
        GOOD,
        "geojson",
    ),
    "coordinates-range": (
        # a finite double, but past the coordinate limit (1e9 mm): the method's areas overflow
        edit(_set([*ring, 1], [2e9, 25])),
        GOOD,
        "geojson",
    ),
    "json-too-deep": (
        # 70 nested arrays in a property: past the nesting limit (64 levels in all)
        edit(_set(["features", 1, "properties", "note"], "__DEEP__")).replace(
            '"__DEEP__"', "[" * 70 + "]" * 70
        ),
        GOOD,
        "geojson",
    ),
    "ring-too-short": (edit(_set(ring, [[10, 25], [16, 25], [10, 25]])), GOOD, "geojson"),
    "ring-unclosed": (edit(_set(ring, box(10, 16, 25, 45)[0][:-1])), GOOD, "geojson"),
    "height-invalid": (
        edit(_set(["features", 1, "properties", "height"], "tall")),
        GOOD,
        "geojson",
    ),
    "heading-invalid": (
        edit(_set(["features", 0, "properties", "heading"], "north")),
        GOOD,
        "geojson",
    ),
    "distance-invalid": (
        edit(_set(["features", 0, "properties", "distance"], -5)),
        GOOD,
        "geojson",
    ),
    "start-multiple": (
        dumps(
            doc(
                {**START, "id": "start-2", "geometry": {"type": "Point", "coordinates": [5.0, 0.0]}}
            )
        ),
        GOOD,
        "geojson",
    ),
    "units-degrees": (
        dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {**START, "geometry": {"type": "Point", "coordinates": [14.4194, 50.0880]}},
                    obstacle("rock-1", box(14.4195, 14.4196, 50.0881, 50.0883)),
                ],
            }
        ),
        GOOD,
        "geojson",
    ),
    "frame-invalid": (dumps(doc(terrainkit={"units": "furlong"})), GOOD, "geojson"),
    "start-missing": (
        # metres: a map that says its units must say where the walk starts
        dumps(
            {
                "type": "FeatureCollection",
                "terrainkit": {"units": "m"},
                "features": [obstacle("rock-1", box(0.010, 0.016, 0.025, 0.045))],
            }
        ),
        dumps(
            {
                "type": "FeatureCollection",
                "terrainkit": {"units": "m"},
                "features": [
                    {**START, "properties": {"kind": "start", "heading": 0.0, "distance": 0.04}},
                    obstacle("rock-1", box(0.010, 0.016, 0.025, 0.045)),
                ],
            }
        ),
        "geojson",
    ),
    "id-duplicate": (edit(_set(["features", 2, "id"], "rock-1")), GOOD, "geojson"),
    "id-missing": (edit(lambda d: d["features"][2].pop("id")), GOOD, "geojson"),
    "obstacle-overlap": (
        # overlaps rock-1 (u 10..16, v 25..45) in u 14..16, v 40..45: 10 mm²
        dumps(doc(obstacle("rock-3", box(14, 20, 40, 60)))),
        dumps(doc(obstacle("rock-3", box(17, 20, 40, 60)))),
        "geojson",
    ),
    "units-tiny": (
        # metres: a 6 mm stone drawn as 0.006 units, 5 units (m) ahead
        dumps(
            {
                "type": "FeatureCollection",
                "features": [START, obstacle("rock-1", box(5.0, 5.006, 0.025, 0.045))],
            }
        ),
        GOOD,
        "geojson",
    ),
    "units-far": (
        dumps(doc(obstacle("rock-3", box(2.0e6, 2.0e6 + 6, 25, 45)))),
        dumps(doc(obstacle("rock-3", box(2000, 2006, 25, 45)))),
        "geojson",
    ),
    "crs-member": (
        dumps(doc(crs={"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::3857"}})),
        GOOD,
        "geojson",
    ),
    "start-on-obstacle": (
        # covers u = 34, where the front-left foot stands at the start
        dumps(doc(obstacle("rock-3", box(30, 36, 25, 45)))),
        dumps(doc(obstacle("rock-3", box(36, 42, 25, 45)))),
        "geojson",
    ),
    "impassable-on-path": (
        # 30 mm along the path > max_crossing 24
        dumps(doc(obstacle("rock-3", box(60, 90, 25, 45)))),
        dumps(doc(obstacle("rock-3", box(60, 80, 25, 45)))),
        "geojson",
    ),
    "opposite-workspace": (
        # large obstacles left u 50..64 and right u 70..84, 6 mm apart along u: the front pair's
        # LWs (u + 34 .. u + 46) meet the left one for trunk u in [4, 30], the right one for
        # u in [24, 50]: both at once from u = 24 on
        dumps(doc(large("rock-3", 50, 64, "left"), large("rock-4", 70, 84, "right"))),
        # 14 mm apart (more than max_step 12): the right one's window starts at u = 32 > 30
        dumps(doc(large("rock-3", 50, 64, "left"), large("rock-4", 78, 92, "right"))),
        "geojson",
    ),
    "path-misses-map": (
        # the start 100 m past every obstacle (a start in the wrong place, or a map in other
        # units): the walk sees flat ground; the start put back passes
        edit(_set(["features", 0, "geometry", "coordinates"], [100000.0, 0.0])),
        dumps(doc()),
        "geojson",
    ),
    "walk-blocked": (
        # a 24 mm log on the left, u 62..86: "large" (<= max_crossing), yet L1, stopped at
        # u <= 61, finds no free ground within 24 mm (87 is 26 mm away): the walker is stuck at
        # u = 27; at 22 mm (62..84) L1 crosses (61 -> 85). Found by validate --walk only.
        dumps(doc(large("log", 62, 86, "left"))),
        dumps(doc(large("log", 62, 84, "left"))),
        "geojson",
    ),
}

#: Codes that need something other than a file's content.
SPECIAL = ("file-missing", "file-unreadable", "file-too-large")


def main() -> None:
    if HERE.exists():
        shutil.rmtree(HERE)
    HERE.mkdir(parents=True)
    for code, (bad, good, ext) in CASES.items():
        for name, content in ((f"{code}.fail.{ext}", bad), (f"{code}.pass.{ext}", good)):
            path = HERE / name
            path.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
    # A dangling symbolic link, and a folder where a file is expected.
    os.symlink("no-such-terrain.geojson", HERE / "file-missing.fail.geojson")
    (HERE / "file-missing.pass.geojson").write_text(GOOD, "utf-8")
    (HERE / "file-unreadable.fail.geojson").mkdir()
    (HERE / "file-unreadable.fail.geojson" / "README").write_text(
        "A folder named like a terrain file: validating it explicitly is file-unreadable.\n"
    )
    (HERE / "file-unreadable.pass.geojson").write_text(GOOD, "utf-8")
    # Endless bytes: the reader stops one byte past the input-bytes limit.
    os.symlink("/dev/zero", HERE / "file-too-large.fail.geojson")
    (HERE / "file-too-large.pass.geojson").write_text(GOOD, "utf-8")


if __name__ == "__main__":
    main()
