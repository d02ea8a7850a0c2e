"""Write the curved-path example maps of this folder: ``s-curve.geojson`` and ``arc-left.geojson``.

Each map holds one ``kind: "path"`` LineString (world mm, local frame) and rocks laid along it:
every rock is given by where it lies along the path (``s``, mm of arc length from the first
vertex) and beside it (``n``, mm to the path's left; negative to its right), its length along
the path and its width across it, and drawn as a quadrilateral whose edges along the path are
densified, so that it hugs the bend. The path's vertices are the pieces' junctions and points
at most :data:`STEP` mm of arc length apart between them (a chord of a 150 mm bend then strays
0.02 mm from the circle).

Run ``python examples/curved-path/make_maps.py`` after changing a map; the files are committed.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: Arc length between two path vertices (mm).
STEP = 5.0

#: A path as pieces: ``("line", length)`` or ``("arc", radius, turn in degrees, + = left)``.
S_CURVE = [("line", 40.0), ("arc", 150.0, 90.0), ("arc", 150.0, -90.0), ("line", 80.0)]
ARC_LEFT = [("line", 30.0), ("arc", 120.0, 120.0), ("line", 60.0)]

#: Rocks ``(id, s, n, length along the path, width across it)``, mm: small (< 12 mm) and large
#: (12-24 mm) on either side; ``rock-mid`` lies between the lanes, on no lane.
S_ROCKS = [
    ("rock-01", 70.0, 34.0, 8.0, 14.0),
    ("rock-02", 95.0, -30.0, 16.0, 12.0),
    ("rock-03", 150.0, 38.0, 14.0, 10.0),
    ("rock-04", 190.0, -36.0, 6.0, 16.0),
    ("rock-mid", 230.0, 0.0, 10.0, 12.0),
    ("rock-05", 265.0, 30.0, 10.0, 12.0),
    ("rock-06", 300.0, -32.0, 20.0, 14.0),
    ("rock-07", 360.0, 36.0, 18.0, 12.0),
    ("rock-08", 400.0, -28.0, 9.0, 10.0),
    ("rock-09", 445.0, 35.0, 7.0, 18.0),
]
ARC_ROCKS = [
    ("rock-01", 60.0, 34.0, 8.0, 14.0),
    ("rock-02", 85.0, -34.0, 15.0, 12.0),
    ("rock-03", 130.0, 30.0, 16.0, 12.0),
    ("rock-04", 170.0, -30.0, 7.0, 14.0),
    ("rock-05", 215.0, 36.0, 10.0, 12.0),
    ("rock-06", 250.0, -36.0, 20.0, 12.0),
]


def pose(pieces: list[tuple], s: float) -> tuple[float, float, float]:
    """``(x, y, heading in radians)`` of the exact curve at arc length ``s``, starting at the
    origin heading along +x (``s`` beyond the end continues the last piece)."""
    x = y = heading = 0.0
    for k, piece in enumerate(pieces):
        length = piece[1] if piece[0] == "line" else piece[1] * math.radians(abs(piece[2]))
        step = s if k == len(pieces) - 1 else min(s, length)
        if piece[0] == "line":
            x, y = x + step * math.cos(heading), y + step * math.sin(heading)
        else:
            radius, turn = piece[1], math.copysign(1.0, piece[2])
            cx = x - turn * radius * math.sin(heading)
            cy = y + turn * radius * math.cos(heading)
            heading += turn * step / radius
            x = cx + turn * radius * math.sin(heading)
            y = cy - turn * radius * math.cos(heading)
        s -= step
        if s <= 0:
            break
    return x, y, heading


def length_of(pieces: list[tuple]) -> float:
    return sum(p[1] if p[0] == "line" else p[1] * math.radians(abs(p[2])) for p in pieces)


def point(pieces: list[tuple], s: float, n: float) -> list[float]:
    """World ``[x, y]`` of the point ``n`` mm left of the exact curve at arc length ``s``,
    rounded to 1e-4 mm."""
    x, y, heading = pose(pieces, s)
    return [round(x - n * math.sin(heading), 4), round(y + n * math.cos(heading), 4)]


def rock(pieces: list[tuple], ident: str, s: float, n: float, length: float, width: float):
    """One rock: its outline through ``(s +- length/2, n +- width/2)``, edges along the path
    densified every mm."""
    s0, s1, n0, n1 = s - length / 2, s + length / 2, n - width / 2, n + width / 2
    count = max(2, math.ceil(length))
    along = [s0 + (s1 - s0) * k / count for k in range(count + 1)]
    ring = [point(pieces, a, n0) for a in along] + [point(pieces, a, n1) for a in reversed(along)]
    ring.append(ring[0])
    return {
        "type": "Feature",
        "id": ident,
        "properties": {"kind": "obstacle", "height": 10.0},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }


def curved_map(name: str, pieces: list[tuple], rocks: list[tuple], distance: float) -> dict:
    line = [point(pieces, 0.0, 0.0)]
    start = 0.0
    for piece in pieces:  # every junction of two pieces is a vertex
        length = length_of([piece])
        count = math.ceil(length / STEP)
        line += [point(pieces, start + length * k / count, 0.0) for k in range(1, count + 1)]
        start += length
    return {
        "type": "FeatureCollection",
        "name": name,
        "features": [
            {
                "type": "Feature",
                "id": "start",
                "properties": {"kind": "start", "heading": 0.0, "distance": distance},
                "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
            },
            {
                "type": "Feature",
                "id": "path",
                "properties": {"kind": "path"},
                "geometry": {"type": "LineString", "coordinates": line},
            },
            *(rock(pieces, *r) for r in rocks),
        ],
    }


MAPS = {
    "s-curve": (S_CURVE, S_ROCKS, 480.0),
    "arc-left": (ARC_LEFT, ARC_ROCKS, 280.0),
}


def main() -> None:
    for name, (pieces, rocks, distance) in MAPS.items():
        document = curved_map(name, pieces, rocks, distance)
        text = json.dumps(document, indent=1) + "\n"
        (HERE / f"{name}.geojson").write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
