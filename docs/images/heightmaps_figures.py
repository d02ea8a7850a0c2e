"""Draw docs/images/heightmaps*.png: a heightmap, the obstacles found in it and the lanes.

``python docs/images/heightmaps_figures.py`` reads data/terrains/paper-3-heights.asc with a
2 mm step height (as ``terrainkit classify paper-3-heights.asc --step-height 2`` does), and
draws, left, the raster's heights and, right, the obstacle polygons found (coloured by class
for a walk of 140 mm) and both lanes; then the same for examples/heightfield.py's grid
(docs/images/heightmaps-heightfield.png).
"""

from __future__ import annotations

import importlib.util
import sys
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

ROOT = Path(__file__).resolve().parents[2]
HEIGHTMAP = ROOT / "data" / "terrains" / "paper-3-heights.asc"
OUT = Path(__file__).resolve().parent / "heightmaps.png"
EXAMPLE = ROOT / "examples" / "heightfield.py"
STEP = 2.0
DISTANCE = 140.0
COLOURS = {"small": "#4c9be8", "large": "#f28e2b", "impassable": "#d62728", None: "#b0b0b0"}


def _rings(geometry: dict) -> list[list[list[float]]]:
    polygons = (
        [geometry["coordinates"]] if geometry["type"] == "Polygon" else geometry["coordinates"]
    )
    return [polygon[0] for polygon in polygons]


def _figure(
    heights: np.ndarray,
    extent: tuple[float, float, float, float],
    document: dict,
    titles: tuple[str, str],
    out: Path,
    cmap: str = "terrain",
) -> None:
    """Heights left; the obstacles found, coloured by class, and the lanes right."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained")
    shown = left.imshow(heights, extent=extent, cmap=cmap, origin="upper")
    fig.colorbar(shown, ax=left, shrink=0.8, label="height [mm]")
    left.set_title(titles[0], fontsize=9)
    right.set_xlim(extent[0], extent[1])
    right.set_ylim(extent[2], extent[3])
    for feature in document["features"]:
        if feature["properties"].get("kind") == "lane":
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
        ax.set_ylabel("y [mm]")
    right.set_title(titles[1], fontsize=9)
    classes = ("small", "large", "impassable", None)
    handles = [Rectangle((0, 0), 1, 1, color=COLOURS[c]) for c in classes]
    right.legend(
        handles,
        ["small", "large", "impassable", "not on the path section"],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.14),
        fontsize=7,
        ncol=4,
        frameon=False,
    )
    fig.savefig(out, dpi=100, bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)
    print(f"wrote {out.relative_to(ROOT)}")


def bundled() -> None:
    """docs/images/heightmaps.png: the bundled heightmap of paper terrain 3."""
    robot = terrainkit.default_robot()
    context = MapContext(robot=robot, heights=HeightmapOptions(STEP))
    grid = read_grid(HEIGHTMAP)
    window = context.heights.window(robot)
    rows, cols = grid.heights.shape
    x0, y0 = grid.origin
    extent = (x0, x0 + cols * grid.cell, y0 - rows * grid.cell, y0)
    document = terrainkit.classify(context.load(HEIGHTMAP), robot, distance=DISTANCE).to_geojson()
    titles = (
        "paper-3-heights.asc: boxes on a sloping, noisy ground\n(0.5 mm cells)",
        f"step height {STEP:g} mm, ground window {window:g} mm: the obstacles found,\n"
        f"classified for a walk of {DISTANCE:g} mm (dashed: the lanes)",
    )
    _figure(grid.heights, extent, document, titles, OUT)


def heightfield() -> None:
    """docs/images/heightmaps-heightfield.png: examples/heightfield.py's legged_gym-style grid."""
    spec = importlib.util.spec_from_file_location("heightfield", EXAMPLE)
    example = importlib.util.module_from_spec(spec)
    sys.modules["heightfield"] = example  # its dataclass looks its module up
    spec.loader.exec_module(example)
    raw, _ = example.build()
    heights = example.heights_mm(raw)
    x0, y0 = example.X0, example.Y0
    extent = (x0, x0 + example.NX, y0, y0 + example.NY)  # 1 mm cells
    document = example.classify(raw).to_geojson()
    titles = (
        "examples/heightfield.py: discrete obstacles, pyramid stairs up (left lane)\n"
        "and down (right lane), int16 units of 0.5 mm on 1 mm cells",
        f"step height {example.STEP_HEIGHT:g} mm: each pyramid is one obstacle (its squares "
        "above the step height),\nclassified for the default robot (dashed: the lanes)",
    )
    _figure(
        heights, extent, document, titles, OUT.with_name("heightmaps-heightfield.png"), "RdBu_r"
    )


def main() -> None:
    bundled()
    heightfield()


if __name__ == "__main__":
    main()
