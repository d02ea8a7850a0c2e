"""Draw the figure of docs/method.md's "What the classes do not tell" from the model itself.

    python docs/images/method_limits.py

Writes ``method-limits.png``: where the tripod gait gets stuck on ``tests/data/barrier.geojson``
(a 24 mm "large" log) and on ``tests/data/strip.geojson`` (an 11 mm small rock beside a 15 mm
large one), with the front legs' workspaces, their feet, the ground each could reach and the
trunk positions that landing would need (``WalkingModel.blockage``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Rectangle

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from walking_figures import SIDE_COLOUR, save_png  # noqa: E402  (the house style of the figures)

from planner import get_evaluator  # noqa: E402
from planner.model import WalkingModel  # noqa: E402
from terrainkit import load_robot, load_terrain  # noqa: E402
from terrainkit.robot import LEG_NAMES, leg_named  # noqa: E402

MAPS = ROOT / "tests" / "data"
ROW = {"left": 1.0, "right": 0.0}  # lane rows of a panel


def _panel(ax: plt.Axes, name: str, m: int) -> None:
    terrain, robot = load_terrain(MAPS / f"{name}.geojson"), load_robot()
    model = WalkingModel(terrain, robot)
    result = get_evaluator("tripod").evaluate(terrain, robot, m, model=model)
    end = model.replay(result.actions).end
    blockage = model.blockage(end)
    trunk = blockage.u
    feet = model.feet(end)
    legs = {leg.leg: leg for leg in blockage.legs}
    front = ("R1", "L1")
    lo = trunk + min(robot.leg_workspace(leg_named(leg))[0] for leg in front) - 8
    hi = trunk + max(robot.leg_workspace(leg_named(leg))[1] for leg in front) + robot.max_crossing
    for side in ("left", "right"):
        y = ROW[side]
        intervals = model.intervals.side(side)
        for ids, a, b, length in zip(
            intervals.ids, intervals.starts, intervals.ends, intervals.lengths, strict=True
        ):
            if b < lo or a > hi:
                continue
            ax.add_patch(Rectangle((a, y - 0.3), b - a, 0.6, color="#999999", alpha=0.6))
            label = f"{' + '.join(map(str, ids))}: {length:g} mm"
            ax.text((a + b) / 2, y + 0.34, label, ha="center", va="bottom", fontsize=7)
        ax.text(lo + 0.5, y, f"{side} lane", va="center", fontsize=8, color=SIDE_COLOUR[side])
    for leg in front:
        i = LEG_NAMES.index(leg)
        side = "right" if leg[0] == "R" else "left"
        y = ROW[side]
        rear, tip = robot.leg_workspace(leg_named(leg))
        ax.add_patch(
            Rectangle((trunk + rear, y - 0.22), tip - rear, 0.44, fill=False,
                      ec=SIDE_COLOUR[side], lw=1.4)
        )  # fmt: skip
        foot = feet[i]
        ax.plot(foot, y, "o", ms=7, color="black")
        ax.annotate(f"{leg} at {foot:g}", (foot, y), xytext=(0, -16), textcoords="offset points",
                    ha="center", fontsize=8)  # fmt: skip
        reach = foot + robot.max_crossing
        ax.annotate("", xy=(reach, y - 0.1), xytext=(foot, y - 0.1),
                    arrowprops={"arrowstyle": "->", "color": "#555555", "lw": 0.8,
                                "ls": "--"})  # fmt: skip
        blocked = legs[leg]
        if blocked.reason == "no foothold" and blocked.needs is not None:
            # where the workspace would have to be for the first free landing
            ax.add_patch(
                Rectangle((trunk + blocked.needs + rear, y - 0.16), tip - rear, 0.32, fill=False,
                          ec=SIDE_COLOUR[side], lw=1, ls=":")
            )  # fmt: skip
        if blocked.reason == "no foothold":
            need = (
                "no free ground within reach"
                if blocked.needs is None
                else (f"lands only with T >= {trunk + blocked.needs:g}")
            )
            text = f"{leg}: may take T to {trunk + blocked.room:g}; {need}"
        else:
            text = f"{leg}: waits, held by {', '.join(blocked.held_by)}"
        ax.text(hi, y - 0.42, text, ha="right", va="top", fontsize=7, color=SIDE_COLOUR[side])
    ax.set_xlim(lo, hi)
    ax.set_ylim(-0.8, 1.8)
    ax.set_yticks([])
    ax.set_xlabel("u (mm, walking direction)")
    ax.set_title(
        f"{name}: tripod stuck after {len(result.actions)} of {m} actions, trunk T = {trunk:g} mm;"
        " boxes: front workspaces (dotted: where a landing would need it), dashed: max_crossing"
        " reach",
        fontsize=8,
    )


def limits_figure() -> None:
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.2))
    _panel(axes[0], "barrier", 15)
    _panel(axes[1], "strip", 15)
    fig.tight_layout()
    save_png(fig, "method-limits.png")


if __name__ == "__main__":
    limits_figure()
