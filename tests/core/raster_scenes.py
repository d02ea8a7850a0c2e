"""Heightmap scenes for the raster tests: boxes and pits on a sloping, noisy ground, as a height
grid and as the polygon map of the same boxes (import as ``tests.core.raster_scenes``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import shapely

from terrainkit import Classification, load_terrain
from terrainkit import classify as classify_terrain

#: (x0, x1, y0, y1, height) in mm, start at (0, 0) heading +x; lanes are 20 to 50 mm either side.
BOXES = (
    (5.0, 15.0, 26.0, 44.0, 8.0),  # left, 10 mm: small
    (30.0, 44.0, 24.0, 46.0, -7.0),  # left pit, 14 mm: large
    (60.0, 66.0, -44.0, -26.0, 9.0),  # right, 6 mm: small
    (80.0, 96.0, -47.0, -23.0, -8.0),  # right pit, 16 mm: large
    (110.0, 140.0, 25.0, 45.0, 10.0),  # left, 30 mm: impassable
    (150.0, 158.0, -45.0, -25.0, 7.0),  # right, 8 mm: small
)
#: A scene the default robot can walk: no impassable box, no foot on a box at the start.
WALKABLE = (BOXES[2], BOXES[3], BOXES[5])
STEP = 3.0
#: The raster's extent (mm): west, east, south, north; 1 mm cells.
WEST, EAST, SOUTH, NORTH = -20.0, 200.0, -80.0, 80.0
SLOPE = (0.05, -0.03)  # mm per mm, along x and y
NOISE = 0.4  # mm, standard deviation


def polygon_map(boxes: tuple = BOXES) -> dict[str, Any]:
    """The boxes as a terrain map (mm), start at the origin heading +x."""
    features = [
        {
            "type": "Feature",
            "id": f"box-{k}",
            "properties": {"kind": "obstacle"},
            "geometry": shapely.geometry.mapping(shapely.box(x0, y0, x1, y1)),
        }
        for k, (x0, x1, y0, y1, _) in enumerate(boxes)
    ]
    start = {"type": "Feature", "properties": {"kind": "start", "heading": 0.0}}
    start["geometry"] = {"type": "Point", "coordinates": [0.0, 0.0]}
    return {"type": "FeatureCollection", "features": [*features, start]}


def scene(x: np.ndarray, y: np.ndarray, boxes: tuple = BOXES) -> np.ndarray:
    """Heights (mm) at points (mm): the sloping ground and the boxes."""
    z = 100.0 + SLOPE[0] * x + SLOPE[1] * y
    for x0, x1, y0, y1, height in boxes:
        z = np.where((x >= x0) & (x < x1) & (y >= y0) & (y < y1), z + height, z)
    return z


def grid(
    turned: bool = False, seed: int = 7, cell: float = 1.0, boxes: tuple = BOXES
) -> np.ndarray:
    """The scene sampled at cell centres, row 0 north, noisy; ``turned``: rotated by +90 deg
    about the origin (the walk then heads +y), over the turned extent."""
    west, east, south, north = extent(turned)
    cols = round((east - west) / cell)
    rows = round((north - south) / cell)
    x = west + (np.arange(cols) + 0.5) * cell
    y = north - (np.arange(rows) + 0.5) * cell
    xx, yy = np.meshgrid(x, y)
    # a point q of the turned scene is the point R^-1 q = (y, -x) of the scene
    z = scene(yy, -xx, boxes) if turned else scene(xx, yy, boxes)
    return z + np.random.default_rng(seed).normal(0.0, NOISE, z.shape)


def extent(turned: bool = False) -> tuple[float, float, float, float]:
    """west, east, south, north (mm)."""
    if turned:  # (x, y) -> (-y, x)
        return -NORTH, -SOUTH, WEST, EAST
    return WEST, EAST, SOUTH, NORTH


def write_geotiff(
    path: Path,
    heights: np.ndarray,
    west: float,
    north: float,
    cell: float,
    crs: str | None = None,
    nodata: float | None = None,
    transform: Any = None,
) -> Path:
    import rasterio
    from rasterio.transform import Affine

    rows, cols = heights.shape
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        height=rows,
        width=cols,
        count=1,
        dtype="float64",
        crs=crs,
        nodata=nodata,
        transform=transform if transform is not None else Affine(cell, 0, west, 0, -cell, north),
    ) as dataset:
        dataset.write(heights, 1)
    return path


def write_asc(path: Path, heights: np.ndarray, west: float, south: float, cell: float) -> Path:
    rows, cols = heights.shape
    header = f"ncols {cols}\nnrows {rows}\nxllcorner {west!r}\nyllcorner {south!r}\n"
    header += f"cellsize {cell!r}\nNODATA_value -9999\n"
    body = "\n".join(" ".join(repr(float(v)) for v in row) for row in heights)
    path.write_text(header + body + "\n", "ascii")
    return path


def reference() -> Classification:
    """The polygon map's classification for the default robot."""
    from terrainkit import load_robot

    return classify_terrain(load_terrain(polygon_map(), name="boxes"), load_robot(), None)


def rows_of(result: Classification) -> list[tuple[str, str, float, float]]:
    """(side, class, length, u_start) per obstacle on the path, in walking order."""
    records = result.records.sort_values(["u_start", "side"], kind="stable")
    return [
        (r["side"], r["class"], float(r["length"]), float(r["u_start"]))
        for r in records.to_dict("records")
    ]


def assert_same_classification(
    result: Classification, expected: Classification, cell: float = 1.0
) -> None:
    """Counts, side and class per obstacle equal; lengths and positions within one cell."""
    assert result.counts == expected.counts
    got, want = rows_of(result), rows_of(expected)
    assert [(s, c) for s, c, _, _ in got] == [(s, c) for s, c, _, _ in want]
    for (_, _, length, u), (_, _, length0, u0) in zip(got, want, strict=True):
        assert abs(length - length0) <= cell + 1e-9, (length, length0)
        assert abs(u - u0) <= cell + 1e-9, (u, u0)
    assert result.passable == expected.passable
