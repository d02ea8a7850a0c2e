"""Draw the figure of docs/paths.md from the core itself.

    python docs/images/paths_figure.py

Writes ``paths-s-curve.png``: ``examples/curved-path/s-curve.geojson`` from above (the path, both
lanes of the walk's path section and the leg workspaces at three trunk positions, all mapped from
the path frame) and straightened in ``(s, n)``, with every obstacle's measured interval on its
side: the stretch of ``s`` its part in the lane covers, drawn in the lane's middle and bounded by
the two lines of constant ``s`` through its ends (in the world, those lines are the frame's
miter lines across the lane). The numbers are the classification's own
(:func:`terrainkit.classify.survey` at the map's distance).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import shapely
from matplotlib.patches import Polygon as PolygonPatch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from walking_figures import SIDE_COLOUR, save_png  # noqa: E402  (the house style of the figures)

from terrainkit import load_robot, load_terrain  # noqa: E402
from terrainkit.classify import survey  # noqa: E402
from terrainkit.lanes import lane_bounds  # noqa: E402
from terrainkit.robot import LEGS  # noqa: E402

MAP = ROOT / "examples" / "curved-path" / "s-curve.geojson"
CLASS_COLOUR = {"small": "#9ecae1", "large": "#2171b5", "impassable": "#cb181d"}
#: Trunk positions (s, mm) at which the workspaces are drawn.
STATIONS = (0.0, 200.0, 400.0)


def _box(s0: float, s1: float, n0: float, n1: float, step: float = 1.0) -> np.ndarray:
    """The outline of a box of the frame, cut every ``step`` mm (to bend with the path)."""
    box = shapely.segmentize(shapely.box(s0, min(n0, n1), s1, max(n0, n1)), step)
    return shapely.get_coordinates(box)


def _outline(ax: plt.Axes, xy: np.ndarray, **style) -> None:
    ax.add_patch(PolygonPatch(xy, closed=True, **style))


def main() -> None:
    terrain, robot = load_terrain(MAP), load_robot()
    frame = terrain.path
    measured = survey(terrain, robot)
    distance = float(measured.default_distance)
    records = measured.classify(distance).records
    rear, front = robot.reach
    worst = {}
    for ids, cls in zip(records["ids"], records["class"], strict=True):
        for ident in ids:
            order = list(CLASS_COLOUR)
            if order.index(cls) >= order.index(worst.get(ident, "small")):
                worst[ident] = cls
    local = terrain.to_local(terrain.geometries)

    fig, (world, flat) = plt.subplots(
        2, 1, figsize=(9.5, 10.5), gridspec_kw={"height_ratios": [2.6, 1.0]}, layout="constrained"
    )
    for ax, to_xy in ((world, frame.to_world), (flat, lambda sn: np.asarray(sn))):
        for side in ("left", "right"):
            lo, hi = lane_bounds(robot, side)
            lane = to_xy(_box(rear, front + distance, lo, hi))
            _outline(ax, lane, facecolor="#f3f0e6", edgecolor="#a89f80", ls="--", lw=0.8)
        for k, station in enumerate(STATIONS):
            for leg in LEGS:
                a, b = robot.leg_workspace(leg)
                sign = 1.0 if leg.side == "left" else -1.0
                space = to_xy(
                    _box(station + a, station + b, sign * robot.inner, sign * robot.outer)
                )
                first = k == 0 and leg.name == "L1"
                label = "leg workspaces (trunk at s = 0, 200, 400)" if first else None
                _outline(ax, space, fill=False, edgecolor="#222", ls=":", lw=0.9, label=label)
        line = to_xy(np.column_stack([np.linspace(0, frame.length, 400), np.zeros(400)]))
        ax.plot(line[:, 0], line[:, 1], color="#000", lw=1.4, label="path (n = 0)")
    for s in range(100, int(frame.length) + 1, 100):
        (x0, y0), (x1, y1) = frame.to_world([[s, -6.0], [s, 6.0]])
        world.plot([x0, x1], [y0, y1], color="#000", lw=1.2)
        x, y = frame.to_world([[s, -robot.outer - 12]])[0]
        world.text(x, y, f"s {s}", ha="center", va="center", fontsize=9)
    for ident, geometry, shape in zip(terrain.ids, terrain.geometries, local, strict=True):
        colour = CLASS_COLOUR.get(worst.get(ident, ""), "#d9d9d9")
        for part in shapely.get_parts(geometry):
            _outline(world, shapely.get_coordinates(part.exterior), fc=colour, ec="#333", lw=0.6)
        for part in shapely.get_parts(shapely.union_all(shapely.get_parts(shape), grid_size=1e-4)):
            _outline(flat, shapely.get_coordinates(part.exterior), fc=colour, ec="#333", lw=0.6)
        s, n = np.asarray(shapely.get_coordinates(shape)).mean(axis=0)
        beside = n + 11 if abs(n) < robot.inner else np.sign(n) * (robot.outer + 8)
        flat.text(s, beside, str(ident), ha="center", va="center", fontsize=8)
    for side, u0, u1 in records[["side", "u_start", "u_end"]].itertuples(index=False):
        lo, hi = lane_bounds(robot, side)
        mid = (lo + hi) / 2
        for ax, to_xy in ((world, frame.to_world), (flat, lambda sn: np.asarray(sn))):
            arc = to_xy(np.column_stack([np.linspace(u0, u1, 30), np.full(30, mid)]))
            ax.plot(arc[:, 0], arc[:, 1], color=SIDE_COLOUR[side], lw=2, solid_capstyle="butt")
            for u in (u0, u1):
                ends = to_xy([[u, lo], [u, hi]])
                ax.plot(ends[:, 0], ends[:, 1], color=SIDE_COLOUR[side], lw=0.8)
    for side in ("left", "right"):
        flat.plot([], [], color=SIDE_COLOUR[side], lw=2, label=f"measured interval, {side} lane")
    for cls, colour in CLASS_COLOUR.items():
        if cls in set(records["class"]):
            flat.add_patch(PolygonPatch([[0, 0]], fc=colour, ec="#333", lw=0.6, label=cls))
    world.set(aspect="equal", xlabel="x [mm]", ylabel="y [mm]", title="from above (world mm)")
    flat.set(
        aspect="equal",
        xlabel="s [mm] along the path",
        ylabel="n [mm] to its left",
        title="straightened: the frame the method measures in",
        ylim=(-robot.outer - 22, robot.outer + 22),
    )
    world.autoscale_view()
    flat.autoscale_view(scaley=False)
    flat.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=3, fontsize=8)
    fig.suptitle(f"{MAP.name}: a walk of {distance:g} mm along an S-curve", fontsize=11)
    save_png(fig, "paths-s-curve.png")


if __name__ == "__main__":
    main()
