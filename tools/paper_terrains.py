"""Draw the paper's terrains as terrain documents, and write data/terrains/paper-1.geojson.

Each obstacle is given by the interval ``[a, b]`` (mm along the walking direction) its part
inside a lane projects to; its outline varies (rectangles, hexagons, polygons that stick out of
the lane) so that the method, not the drawing, decides the lengths. Off-lane distractors that no
foot meets are added to terrains 2 and 3.

The placements of terrains 2 and 3 (and of tests/data/paper-3-table2.geojson) are not kept
here: ``tools/fit_paper_terrains.py`` searches them and draws its result with :func:`terrain`
(``nice -n 10 python tools/fit_paper_terrains.py --write DIR``, then copy the three files).
tests/core/test_paper_terrains.py and tests/core/test_paper_fit.py check the bundled files.

Run: ``python tools/paper_terrains.py`` (writes the flat terrain 1 only).
"""

from __future__ import annotations

import json
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / "data" / "terrains"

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
    flat = terrain("paper-1", "The paper's 1st terrain: flat, no obstacles.", [], False)
    (OUT / "paper-1.geojson").write_text(json.dumps(flat, indent=1) + "\n")


if __name__ == "__main__":
    main()
