"""Draw the figures of docs/walking-model.md from the model itself.

    python docs/images/walking_figures.py

Writes ``walking-model.png`` (the robot's workspaces, feet and support polygon on paper-3),
``walking-gait.png`` (the optimal gait on paper-3 with the feet's ground positions) and
``walking-learning.png`` (Q-learning curves against the optimum on paper-1 and paper-2).
"""

from __future__ import annotations

import io
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import shapely
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.patches import Rectangle

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from planner import get_evaluator  # noqa: E402
from planner.model import WalkingModel  # noqa: E402
from terrainkit import load_robot, load_terrain  # noqa: E402
from terrainkit._data import data_path  # noqa: E402
from terrainkit._io import write_atomic  # noqa: E402
from terrainkit.robot import LEGS as _LEGS  # noqa: E402

LEGS = tuple(leg.name for leg in _LEGS)  # "R1" ... "L3", the paper's order

OUT = Path(__file__).resolve().parent
plt.rcParams.update({"font.size": 9})
SIDE_COLOUR = {"left": "#1f77b4", "right": "#d62728"}


def save_png(fig: plt.Figure, name: str) -> None:
    """Write ``fig`` as OUT/name (PNG, 110 dpi, no timestamp: the same figure, the same bytes)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    write_atomic(OUT / name, buffer.getvalue())
    print(OUT / name)


def _terrain(n: int):
    return load_terrain(data_path("terrains", f"paper-{n}.geojson"))


def model_figure() -> None:
    terrain, robot = _terrain(3), load_robot()
    model = WalkingModel(terrain, robot)
    result = get_evaluator("optimal").evaluate(terrain, robot, 9, model=model)
    steps = model.walk(result.actions)
    k = 6  # draw the state before action k + 1
    step = steps[k]
    trunk = step.trunk_before
    fig, ax = plt.subplots(figsize=(8, 4.2))
    lo, hi = trunk - 70, trunk + 90
    for geometry in terrain.to_local(terrain.geometries):
        for part in shapely.get_parts(geometry):
            xy = np.asarray(part.exterior.coords)
            ax.add_patch(PolygonPatch(xy, closed=True, fc="#999999", ec="#555555", lw=0.6))
    for side, (v0, v1) in {"left": (robot.inner, robot.outer),
                           "right": (-robot.outer, -robot.inner)}.items():  # fmt: skip
        ax.axhspan(v0, v1, color=SIDE_COLOUR[side], alpha=0.06)
        ax.text(lo + 1, (v0 + v1) / 2, f"{side} lane", va="center", fontsize=8,
                color=SIDE_COLOUR[side])  # fmt: skip
    stance = []
    for i, leg in enumerate(LEGS):
        side = "right" if leg[0] == "R" else "left"
        rear, front = robot.workspace(int(leg[1]) - 1)
        v0, v1 = (robot.inner, robot.outer) if side == "left" else (-robot.outer, -robot.inner)
        ax.add_patch(Rectangle((trunk + rear, v0), front - rear, v1 - v0, fill=False,
                               ec=SIDE_COLOUR[side], lw=1.2))  # fmt: skip
        v = (v0 + v1) / 2
        u = step.feet_before[i]
        swinging = leg in step.action
        ax.plot(u, v, "o", ms=7, mfc="white" if swinging else "black", mec="black")
        ax.annotate(leg, (u, v), xytext=(0, 8), textcoords="offset points", ha="center")
        if swinging:
            ax.annotate("", xy=(step.feet_after[i], v), xytext=(u, v),
                        arrowprops={"arrowstyle": "->", "color": "black", "lw": 1})  # fmt: skip
        else:
            stance.append((u, v))
    hull = shapely.MultiPoint(stance).convex_hull
    ax.add_patch(PolygonPatch(np.asarray(hull.exterior.coords), closed=True, fill=False,
                              ls="--", ec="#2ca02c", lw=1.2))  # fmt: skip
    ax.plot(trunk, 0, "+", color="#2ca02c", ms=12, mew=2)
    ax.annotate(f"trunk centre u = {trunk:g}", (trunk, 0), xytext=(8, -12),
                textcoords="offset points", color="#2ca02c")  # fmt: skip
    ax.set_xlim(lo, hi)
    ax.set_ylim(-60, 60)
    ax.set_aspect("equal")
    ax.set_xlabel("u (mm, walking direction)")
    ax.set_ylabel("v (mm, to the left)")
    ax.set_title(
        f"paper-3, optimal walk before action {k + 1} ({'+'.join(step.action)} swings, "
        f"trunk advances {step.advance:g} mm): leg workspaces, stance feet (filled), "
        "support polygon (dashed)",
        fontsize=8,
    )
    save_png(fig, "walking-model.png")


def gait_figure() -> None:
    terrain, robot = _terrain(3), load_robot()
    model = WalkingModel(terrain, robot)
    m = 9
    result = get_evaluator("optimal").evaluate(terrain, robot, m, model=model)
    steps = model.walk(result.actions)
    fig, (gait, track) = plt.subplots(
        2, 1, figsize=(8, 6), sharex=True, gridspec_kw={"height_ratios": [1, 2.2]}
    )
    for row, leg in enumerate(LEGS):
        for k, action in enumerate(result.actions):
            if leg in action:
                gait.add_patch(Rectangle((k + 0.55, row - 0.35), 0.9, 0.7, color="black"))
    gait.set_yticks(range(len(LEGS)), LEGS)
    gait.set_ylim(len(LEGS) + 0.1, -0.5)
    gait.set_title(f"paper-3, optimal walk of m = {m} actions: {result.distance:g} mm "
                   "(black = swing)")  # fmt: skip
    for k, advance in enumerate(result.advances):
        gait.text(k + 1, len(LEGS) - 0.05, f"+{advance:g}", ha="center", va="top", fontsize=8)
    xs = np.arange(0, m + 1)
    for side in ("left", "right"):
        intervals = model.intervals.side(side)
        for a, b in zip(intervals.starts, intervals.ends, strict=True):
            track.axhspan(a, b, color=SIDE_COLOUR[side], alpha=0.15)
    for i, leg in enumerate(LEGS):
        side = "right" if leg[0] == "R" else "left"
        us = [steps[0].feet_before[i]] + [s.feet_after[i] for s in steps]
        track.step(xs, us, where="post", color=SIDE_COLOUR[side],
                   ls={"1": "-", "2": "--", "3": ":"}[leg[1]], label=leg)  # fmt: skip
    trunk = [0.0] + [s.trunk_after for s in steps]
    track.step(xs, trunk, where="post", color="#2ca02c", lw=2, label="trunk")
    track.set_ylabel("ground position u (mm)")
    track.set_xlabel("after action")
    track.legend(ncol=7, fontsize=7, loc="upper left")
    track.set_ylim(-50, max(trunk) + 70)
    track.set_title("feet and trunk along the path; shaded: obstacle intervals "
                    "(blue left lane, red right lane)", fontsize=8)  # fmt: skip
    save_png(fig, "walking-gait.png")


def learning_figure() -> None:
    robot = load_robot()
    fig, axes = plt.subplots(1, 2, figsize=(8, 3), sharey=False)
    for ax, n, m in zip(axes, (1, 2), (9, 9), strict=True):
        terrain = _terrain(n)
        model = WalkingModel(terrain, robot)
        best = get_evaluator("optimal").evaluate(terrain, robot, m, model=model).distance
        for seed in range(3):
            result = get_evaluator("qlearning").evaluate(terrain, robot, m, seed, model=model)
            curve = np.maximum.accumulate(result.learning_curve)
            ax.plot(np.arange(1, len(curve) + 1), curve, lw=1,
                    label=f"seed {seed}: t* walks {result.distance:g}")  # fmt: skip
        ax.axhline(best, color="black", ls=":", label=f"optimum {best:g}")
        ax.set_xscale("log")
        ax.set_xlabel("learning cycle")
        ax.set_ylabel("best learning walk so far (mm)")
        ax.set_title(f"paper-{n}, m = {m}, qlearning defaults", fontsize=9)
        ax.legend(fontsize=7)
    save_png(fig, "walking-learning.png")


if __name__ == "__main__":
    model_figure()
    gait_figure()
    learning_figure()
