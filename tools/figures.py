"""Draw the figures of the README and docs/method.md from the project's own output.

``python tools/figures.py`` runs ``terrainkit classify --format geojson`` on the bundled paper
terrain 3 and draws the result from above (docs/images/classified-paper-3.png), and draws the
method's projection on a hand-made non-convex obstacle (docs/images/method-projection.png).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import FancyArrow, Rectangle
from matplotlib.patches import Polygon as Patch

ROOT = Path(__file__).resolve().parent.parent
IMAGES = ROOT / "docs" / "images"
COLOURS = {"small": "#4c9be8", "large": "#f28e2b", "impassable": "#d62728", None: "#b0b0b0"}


def _rings(geometry: dict) -> list[list[list[float]]]:
    polygons = (
        [geometry["coordinates"]] if geometry["type"] == "Polygon" else geometry["coordinates"]
    )
    return [polygon[0] for polygon in polygons]


def classified_terrain(distance: float = 114.0) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "classified.geojson"
        subprocess.run(
            [
                sys.executable,
                "-m",
                "terrainkit",
                "classify",
                str(ROOT / "data/terrains/paper-3.geojson"),
                "--distance",
                str(distance),
                "--format",
                "geojson",
                "-o",
                str(out),
            ],
            check=False,
        )
        doc = json.loads(out.read_text())
    fig, ax = plt.subplots(figsize=(10, 4.2))
    for f in doc["features"]:
        props = f["properties"]
        if props.get("kind") == "lane":
            for ring in _rings(f["geometry"]):
                ax.add_patch(
                    Patch(
                        ring,
                        closed=True,
                        facecolor="#f3f0e6",
                        edgecolor="#a89f80",
                        lw=0.8,
                        zorder=0,
                    )
                )
    for f in doc["features"]:
        props = f["properties"]
        if f["geometry"]["type"] == "Point" or props.get("kind") == "lane":
            continue
        colour = COLOURS[props.get("class")]
        for ring in _rings(f["geometry"]):
            ax.add_patch(
                Patch(
                    ring,
                    closed=True,
                    facecolor=colour,
                    edgecolor="black",
                    lw=0.6,
                    alpha=0.9,
                    zorder=2,
                )
            )
            cx = sum(p[0] for p in ring[:-1]) / (len(ring) - 1)
            ax.text(cx, max(p[1] for p in ring) + 2, f.get("id", ""), ha="center", fontsize=6)
    # The start pose: trunk centre, heading and the six leg workspaces.
    for center in (40, 0, -40):
        for v0 in (20, -50):
            ax.add_patch(
                Rectangle(
                    (center - 6, v0),
                    12,
                    30,
                    fill=False,
                    ls="--",
                    lw=0.8,
                    edgecolor="#555555",
                    zorder=3,
                )
            )
    ax.add_patch(FancyArrow(0, 0, 25, 0, width=1.2, head_width=5, color="black", zorder=4))
    ax.plot([0], [0], "ko", zorder=5)
    ax.text(-44, 53, "left lane", fontsize=8, color="#6b6247")
    ax.text(-44, -57, "right lane", fontsize=8, color="#6b6247")
    handles = [Rectangle((0, 0), 1, 1, color=COLOURS[c]) for c in ("small", "large", None)]
    ax.legend(
        handles,
        ["small (≤ d_kSmax = 12 mm)", "large (≤ l_max = 24 mm)", "not on the path section"],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.16),
        fontsize=7,
        ncol=3,
        frameon=False,
    )
    ax.set_xlim(-55, 200)
    ax.set_ylim(-75, 80)
    ax.set_aspect("equal")
    ax.set_xlabel("u [mm] (walking direction)")
    ax.set_ylabel("v [mm]")
    ax.set_title(
        f"paper-3.geojson classified for a walk of {distance:g} mm "
        "(dashed: leg workspaces at the start)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(IMAGES / "classified-paper-3.png", dpi=130, bbox_inches="tight")
    plt.close(fig)


def method_projection() -> None:
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.axhspan(20, 50, color="#f3f0e6", zorder=0)
    ax.text(-8, 46, "left lane  v ∈ [inner, outer]", fontsize=8, color="#6b6247")
    u_shape = [(10, 5), (40, 5), (40, 42), (32, 42), (32, 15), (18, 15), (18, 42), (10, 42)]
    ax.add_patch(Patch(u_shape, closed=True, facecolor="#4c9be8", edgecolor="black", alpha=0.8))
    other = [(36, 30), (52, 26), (55, 44), (44, 47)]
    ax.add_patch(Patch(other, closed=True, facecolor="#f28e2b", edgecolor="black", alpha=0.8))
    ax.text(12, 8, "obstacle A", fontsize=8)
    ax.text(45, 36, "B", fontsize=8)
    for lo, hi, label in ((10, 18, "A: 8 mm"), (32, 55, "A+B merged: 23 mm")):
        ax.annotate(
            "", xy=(hi, 12 - 30), xytext=(lo, 12 - 30), arrowprops={"arrowstyle": "|-|", "lw": 1.5}
        )
        ax.text((lo + hi) / 2, -14, label, ha="center", fontsize=8)
        for u in (lo, hi):
            ax.plot([u, u], [-18, 20], ls=":", color="#777777", lw=0.8)
    ax.axhline(-18, color="black", lw=0.8)
    ax.text(58, -17, "u", fontsize=9)
    ax.set_xlim(-10, 62)
    ax.set_ylim(-24, 52)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(
        "Only the part inside the lane is projected onto u; overlapping projections merge",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(IMAGES / "method-projection.png", dpi=130, bbox_inches="tight")
    plt.close(fig)


if __name__ == "__main__":
    IMAGES.mkdir(parents=True, exist_ok=True)
    classified_terrain()
    method_projection()
