"""Draw docs/images/heightmaps.png: the bundled heightmap, its obstacles and the lanes.

``python docs/images/heightmaps_figures.py`` reads data/terrains/paper-3-heights.asc with a
2 mm step height (as ``terrainkit classify paper-3-heights.asc --step-height 2`` does), and
draws, left, the raster's heights and, right, the obstacle polygons found (coloured by class
for a walk of 140 mm) and both lanes.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyArrow, Rectangle
from matplotlib.patches import Polygon as Patch

import terrainkit
from terrainkit._raster import read_grid
from terrainkit.context import HeightmapOptions, MapContext
from terrainkit.heights import ground_height

ROOT = Path(__file__).resolve().parents[2]
HEIGHTMAP = ROOT / "data" / "terrains" / "paper-3-heights.asc"
OUT = Path(__file__).resolve().parent / "heightmaps.png"
STEP = 2.0
DISTANCE = 140.0
COLOURS = {"small": "#4c9be8", "large": "#f28e2b", "impassable": "#d62728", None: "#b0b0b0"}


def _rings(geometry: dict) -> list[list[list[float]]]:
    polygons = (
        [geometry["coordinates"]] if geometry["type"] == "Polygon" else geometry["coordinates"]
    )
    return [polygon[0] for polygon in polygons]


def main() -> None:
    robot = terrainkit.default_robot()
    context = MapContext(robot=robot, heights=HeightmapOptions(STEP))
    grid = read_grid(HEIGHTMAP)
    window = context.heights.window(robot)
    above = grid.heights - ground_height(grid.heights, grid.cell, window) > STEP
    rows, cols = grid.heights.shape
    x0, y0 = grid.origin
    extent = (x0, x0 + cols * grid.cell, y0 - rows * grid.cell, y0)
    document = terrainkit.classify(context.load(HEIGHTMAP), robot, distance=DISTANCE).to_geojson()

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained")
    shown = left.imshow(grid.heights, extent=extent, cmap="terrain", origin="upper")
    fig.colorbar(shown, ax=left, shrink=0.8, label="height [mm]")
    left.set_title(
        "paper-3-heights.asc: boxes on a sloping, noisy ground\n(0.5 mm cells)", fontsize=9
    )
    right.set_xlim(extent[0], extent[1])
    right.set_ylim(extent[2], extent[3])
    for feature in document["features"]:
        props = feature["properties"]
        if props.get("kind") == "lane":
            for ring in _rings(feature["geometry"]):
                right.add_patch(
                    Patch(ring, closed=True, fill=False, ls="--", lw=0.9, edgecolor="#6b6247")
                )
    for feature in document["features"]:
        props = feature["properties"]
        if props.get("kind") != "obstacle":
            continue
        for ring in _rings(feature["geometry"]):
            right.add_patch(
                Patch(
                    ring,
                    closed=True,
                    facecolor=COLOURS[props.get("class")],
                    edgecolor="black",
                    lw=0.6,
                    alpha=0.85,
                )
            )
    for ax in (left, right):
        ax.add_patch(FancyArrow(0, 0, 25, 0, width=1.2, head_width=5, color="black", zorder=4))
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
    left.set_ylabel("y [mm]")
    right.set_ylabel("y [mm]")
    right.set_title(
        f"step height {STEP:g} mm, ground window {window:g} mm: the obstacles found,\n"
        f"classified for a walk of {DISTANCE:g} mm (dashed: the lanes)",
        fontsize=9,
    )
    handles = [Rectangle((0, 0), 1, 1, color=COLOURS[c]) for c in ("small", "large", None)]
    right.legend(
        handles,
        ["small", "large", "not on the path section"],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.14),
        fontsize=7,
        ncol=3,
        frameon=False,
    )
    fig.savefig(OUT, dpi=100, bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)
    print(
        f"wrote {OUT.relative_to(ROOT)} ({np.count_nonzero(above):,} cells more than "
        f"{STEP:g} mm above the ground)"
    )


if __name__ == "__main__":
    main()
