"""Write data/terrains/paper-{1,2,3}.geojson, the paper's three terrains, and
tests/data/paper-3-table2.geojson.

Each obstacle is given by the interval ``[a, b]`` (mm along the walking direction) its part
inside a lane projects to; its outline varies (rectangles, hexagons, polygons that stick out of
the lane) so that the method, not the drawing, decides the lengths.
tests/core/test_paper_terrains.py checks every cell of the paper's Table 2 against these files.

Run: ``python tools/paper_terrains.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / "data" / "terrains"
TESTS = Path(__file__).resolve().parent.parent / "tests" / "data"

# (lane, a, b): lane +1 = left (v in [20, 50]), -1 = right (v in [-50, -20]).
# Placed so that the exact optimum of planner's walking model comes close to the paper's Table 3
# (found by a seeded search over positions and lengths within Table 2's constraints).
TERRAIN_2 = [
    (+1, 4.1, 15.4),
    (+1, 37.7, 45.5),
    (+1, 73.7, 84.9),
    (+1, 98.6, 108.8),
    (+1, 121.0, 132.6),
    (+1, 133.4, 145.3),
    (+1, 146.3, 155.7),
    (+1, 183.7, 193.5),
    (-1, 72.9, 82.2),
    (-1, 90.6, 100.3),
    (-1, 101.7, 111.5),
    (-1, 120.9, 131.2),
    (-1, 144.8, 155.4),
    (-1, 177.3, 186.1),
]
# Table 2 wants one large obstacle per side entering between D = 49 and D = 66; no placement can
# do that without an opposite-workspace violation (docs/method.md). This terrain keeps the method's
# condition: its right-hand large obstacle enters at D = 74 instead, one cell off Table 2.
TERRAIN_3 = [
    (+1, 6.2, 12.1),
    (+1, 38.6, 49.6),
    (+1, 76.9, 85.8),
    (+1, 95.5, 107.7),
    (+1, 153.7, 159.0),
    (+1, 185.1, 192.5),
    (-1, 90.2, 100.7),
    (-1, 120.0, 132.2),
    (-1, 134.0, 146.5),
    (-1, 154.0, 159.2),
    (-1, 170.6, 175.6),
]
# Every cell of Table 2 exactly, and therefore the unavoidable violation: tests/data only.
TERRAIN_3_TABLE_2 = [
    (+1, 12, 18),
    (+1, 52, 58),
    (+1, 76, 82),
    (+1, 98, 114),
    (+1, 145, 151),
    (+1, 170, 176),
    (-1, 84, 90),
    (-1, 100, 115),
    (-1, 128, 142),
    (-1, 150, 156),
    (-1, 175, 181),
]
# Obstacles no foot meets: under the trunk (between the lanes) and beyond the lanes' outer edges.
DISTRACTORS = [
    [(60, -8), (74, -6), (72, 9), (62, 7)],
    [(120, 64), (140, 66), (138, 78), (118, 74)],
    [(30, -58), (44, -56), (40, -70)],
]


def outline(kind: int, lane: int, a: float, b: float) -> list[tuple[float, float]]:
    """A polygon whose part inside the lane projects onto [a, b]."""
    w = b - a
    if kind == 0:  # rectangle inside the lane
        v0, v1 = 24, 44
        pts = [(a, v0), (b, v0), (b, v1), (a, v1)]
    elif kind == 1:  # hexagon inside the lane
        pts = [(a, 34), (a + w / 4, 26), (b - w / 4, 26), (b, 34), (b - w / 4, 44), (a + w / 4, 44)]
    elif kind == 2:  # rectangle reaching out past the outer edge
        pts = [(a, 30), (b, 30), (b, 62), (a, 62)]
    else:  # irregular quadrilateral inside the lane
        pts = [(a, 28), (b, 23), (b - w / 3, 47), (a + w / 5, 40)]
    return [(u, lane * v) for u, v in pts]


def feature(fid: str, ring: list[tuple[float, float]], height: float) -> dict:
    ring = [[float(u), float(v)] for u, v in ring]
    if (
        sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(ring, ring[1:] + ring[:1], strict=True))
        < 0
    ):
        ring.reverse()  # RFC 7946: exterior rings counter-clockwise
    return {
        "type": "Feature",
        "id": fid,
        "properties": {"kind": "obstacle", "height": height},
        "geometry": {"type": "Polygon", "coordinates": [ring + ring[:1]]},
    }


def terrain(name: str, description: str, placed: list, distractors: bool) -> dict:
    start = {
        "type": "Feature",
        "id": "start",
        "properties": {"kind": "start", "heading": 0.0, "distance": 140.0},
        "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
    }
    features = [start]
    for n, (lane, a, b) in enumerate(sorted(placed, key=lambda p: (p[1], -p[0])), start=1):
        features.append(feature(f"rock-{n:02d}", outline(n % 4, lane, a, b), 3.0 + n % 3))
    if distractors:
        for n, ring in enumerate(DISTRACTORS, start=1):
            features.append(feature(f"off-lane-{n}", ring, 5.0))
    return {
        "type": "FeatureCollection",
        "name": name,
        "description": description,
        "features": features,
    }


def main() -> None:
    terrains = {
        "paper-1": terrain("paper-1", "The paper's 1st terrain: flat, no obstacles.", [], False),
        "paper-2": terrain(
            "paper-2", "The paper's 2nd terrain: small obstacles only.", TERRAIN_2, True
        ),
        "paper-3": terrain(
            "paper-3", "The paper's 3rd terrain: small and large obstacles.", TERRAIN_3, True
        ),
    }
    for name, document in terrains.items():
        (OUT / f"{name}.geojson").write_text(json.dumps(document, indent=1) + "\n")
    exact = terrain(
        "paper-3-table2",
        "Every cell of the paper's Table 2 for its 3rd terrain; violates the opposite-workspace "
        "condition, as any such placement must.",
        TERRAIN_3_TABLE_2,
        True,
    )
    (TESTS / "paper-3-table2.geojson").write_text(json.dumps(exact, indent=1) + "\n")


if __name__ == "__main__":
    main()
