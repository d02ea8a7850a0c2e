"""Draw the paper's terrain 3 as a heightmap: its boxes on a gently sloping, noisy ground.

Every obstacle of ``data/terrains/paper-3.geojson`` becomes a box: the cells whose centre lies
in its polygon stand its ``height`` above the ground. The ground rises 2 % to the east and 1 % to
the north, bends a little (a 0.6 mm swell across the map) and carries Gaussian sensor noise of
0.15 mm, all from a seeded generator, so the file is the same on every run. Read with a step
height of 2 mm (the boxes are 3 to 5 mm high) it classifies as the polygon map does
(tests/core/test_paper_heightmap.py).

The grid: 0.5 mm cells (every box edge of the map but rock-03's slanted ones falls on a cell
edge), west edge x = -30 mm, north edge y = 85 mm, 330 rows × 510 columns; heights in mm,
rounded to 0.01 mm. It is written as an ESRI ASCII grid, ``data/terrains/paper-3-heights.asc``:
the cell size and the corner are in its header (no option has to say them), it has no CRS (so
it is in mm) and the default install reads it (terrainkit reads the format itself; QGIS and
GDAL read it too). The start is the default one, (0, 0) heading east, as in the polygon map.

Run: ``python tools/paper_heightmap.py`` (rewrites the file; ``--out DIR`` writes elsewhere).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import shapely

ROOT = Path(__file__).resolve().parent.parent
SOURCE = ROOT / "data" / "terrains" / "paper-3.geojson"
OUT = ROOT / "data" / "terrains"
STEM = "paper-3-heights"

#: The grid: cell side (mm), the north-west corner (mm), rows and columns.
CELL = 0.5
WEST, NORTH = -30.0, 85.0
ROWS, COLS = 330, 510
#: The ground: slopes (mm per mm) east and north, the swell's amplitude (mm), the noise (mm).
SLOPE_X, SLOPE_Y = 0.02, 0.01
SWELL = 0.6
NOISE = 0.15
SEED = 20
#: The step height (mm) the heightmap is meant to be read with.
STEP_HEIGHT = 2.0


def cell_centres() -> tuple[np.ndarray, np.ndarray]:
    """x and y (mm) of every cell's centre, row 0 the north edge."""
    x = WEST + (np.arange(COLS) + 0.5) * CELL
    y = NORTH - (np.arange(ROWS) + 0.5) * CELL
    return np.meshgrid(x, y)


def ground(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The sloping, gently bent, noisy ground (mm) under the points."""
    swell = SWELL * np.sin(2 * np.pi * x / 400.0) * np.cos(2 * np.pi * y / 500.0)
    return SLOPE_X * x + SLOPE_Y * y + swell + rng.normal(0.0, NOISE, x.shape)


def heights(document: dict) -> np.ndarray:
    """The heightmap (mm) of a terrain document: its obstacles as boxes on :func:`ground`."""
    rng = np.random.default_rng(SEED)
    x, y = cell_centres()
    grid = ground(x, y, rng)
    for feature in document["features"]:
        if feature["properties"].get("kind") != "obstacle":
            continue
        polygon = shapely.geometry.shape(feature["geometry"])
        shapely.prepare(polygon)
        inside = shapely.contains_xy(polygon, x.ravel(), y.ravel()).reshape(x.shape)
        grid[inside] += float(feature["properties"]["height"])
    return np.round(grid, 2)


def write_asc(grid: np.ndarray, path: Path) -> None:
    """``grid`` as an ESRI ASCII grid (lower-left corner in the header, row 0 the north edge)."""
    rows, cols = grid.shape
    header = (
        f"ncols {cols}\nnrows {rows}\n"
        f"xllcorner {WEST:.6f}\nyllcorner {NORTH - rows * CELL:.6f}\n"
        f"cellsize {CELL:.6f}\nNODATA_value -9999\n"
    )
    body = "\n".join(" ".join(f"{v:.2f}" for v in row) for row in grid)
    path.write_text(header + body + "\n", encoding="ascii")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT, help="folder to write to")
    args = parser.parse_args()
    document = json.loads(SOURCE.read_text(encoding="utf-8"))
    grid = heights(document)
    args.out.mkdir(parents=True, exist_ok=True)
    write_asc(grid, args.out / f"{STEM}.asc")


if __name__ == "__main__":
    main()
