"""The report's figures, drawn with matplotlib/seaborn and returned as inline SVG markup."""

from __future__ import annotations

import io
import itertools
import math
import re
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
import seaborn as sns
from markupsafe import Markup, escape
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Polygon

from reports.analysis import Gait, cycles_to_optimum

__all__ = [
    "CATEGORY_COLOURS",
    "complexity_figure",
    "cycles_figure",
    "distance_figure",
    "gait_figure",
    "obstacle_category",
    "terrain_figure",
    "to_svg",
]

LEG_ORDER = ("L1", "L2", "L3", "R1", "R2", "R3")
#: Scatter plots with more points than this are rasterized inside their SVG.
RASTER_ABOVE = 1500

#: Obstacle colours by class and side (on the path at the terrain's described distance).
CATEGORY_COLOURS: dict[str, str] = {
    "small, left": "#9ecae1",
    "large, left": "#2171b5",
    "small, right": "#fdae6b",
    "large, right": "#d94801",
    "small, both sides": "#bcbddc",
    "large, both sides": "#6a51a3",
    "impassable": "#cb181d",
    "off the path": "#d9d9d9",
}

_STYLE = {
    "svg.fonttype": "none",  # text stays text: smaller files, selectable labels
    "svg.hashsalt": "terrainkit",  # the same data give the same SVG
    "text.parse_math": False,  # a "$" in a terrain id is a dollar sign, not TeX
    "font.size": 9,
    "axes.titlesize": 10,
}
_counter = itertools.count()


def to_svg(fig: Any, label: str) -> Markup:
    """The figure as ``<svg>`` markup for inlining, with its ids made unique in the page.

    Text from terrain and study files is escaped by matplotlib's SVG writer; the markup is then
    trusted by the template.
    """
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", bbox_inches="tight", metadata={"Date": None})
    svg = buffer.getvalue()
    svg = svg[svg.index("<svg") :]
    prefix = f"f{next(_counter)}-"
    svg = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}{m.group(1)}"', svg)
    svg = svg.replace("url(#", f"url(#{prefix}").replace('href="#', f'href="#{prefix}')
    svg = svg.replace("<svg ", f'<svg role="img" aria-label="{_attr(label)}" ', 1)
    return Markup(svg)


def _attr(text: str) -> str:
    return (
        str(text)
        .replace("&", "&amp;")
        .replace('"', "&quot;")
        .replace("<", "&lt;")
        .replace(">", "&gt;")
    )


def obstacle_category(properties: Mapping[str, Any]) -> str:
    """The legend entry of one classified obstacle feature (its class per side)."""
    records = properties.get("records") or []
    by_side: dict[str, str] = {}
    order = {"small": 0, "large": 1, "impassable": 2}
    for record in records:
        side, cls = record.get("side"), record.get("class")
        known = side in ("left", "right") and cls in order
        if known and order[cls] > order.get(by_side.get(side, ""), -1):
            by_side[side] = cls
    if not by_side:
        return "off the path"
    classes = set(by_side.values())
    if "impassable" in classes:
        return "impassable"
    worst = "large" if "large" in classes else "small"
    if len(by_side) == 2:
        return f"{worst}, both sides"
    return f"{worst}, {next(iter(by_side))}"


def _rings(geometry: Mapping[str, Any]) -> list[list[list[float]]]:
    if geometry.get("type") == "Polygon":
        return [geometry["coordinates"][0]]
    if geometry.get("type") == "MultiPolygon":
        return [polygon[0] for polygon in geometry["coordinates"]]
    return []


def terrain_figure(name: str, document: Mapping[str, Any]) -> Markup:
    """A terrain from above: obstacles coloured by class and side, the lanes, start and heading."""
    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=(7.5, 3.2))
        ax = fig.subplots()
        patches: list[Polygon] = []
        colours: list[str] = []
        used: list[str] = []
        start = None
        for feature in document.get("features", []):
            properties = feature.get("properties") or {}
            kind = properties.get("kind", "obstacle")
            geometry = feature.get("geometry") or {}
            if kind == "lane":
                for ring in _rings(geometry):
                    ax.add_patch(
                        Polygon(
                            ring,
                            closed=True,
                            facecolor="#f0f0f0",
                            edgecolor="#888888",
                            linestyle="--",
                            linewidth=0.8,
                            zorder=1,
                        )
                    )
            elif kind == "start":
                start = (geometry.get("coordinates"), properties)
            else:
                category = obstacle_category(properties)
                if category not in used:
                    used.append(category)
                for ring in _rings(geometry):
                    patches.append(Polygon(ring, closed=True))
                    colours.append(CATEGORY_COLOURS[category])
        if patches:
            ax.add_collection(
                PatchCollection(
                    patches, facecolor=colours, edgecolor="#333333", linewidth=0.5, zorder=2
                )
            )
        if start is not None:
            (x, y), properties = start
            heading = math.radians(float(properties.get("heading", 0.0)))
            ax.plot([x], [y], marker="o", color="black", zorder=3)
            length = max(20.0, 0.15 * float(properties.get("distance") or 0.0))
            ax.annotate(
                "",
                xy=(x + length * math.cos(heading), y + length * math.sin(heading)),
                xytext=(x, y),
                arrowprops={"arrowstyle": "->", "color": "black", "lw": 1.5},
                zorder=3,
            )
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title(f"{name}: from above (start ●, heading →, lanes dashed)")
        order = [c for c in CATEGORY_COLOURS if c in used]
        handles = [
            Patch(facecolor=CATEGORY_COLOURS[c], edgecolor="#333333", label=c) for c in order
        ]
        handles.append(
            Patch(facecolor="#f0f0f0", edgecolor="#888888", linestyle="--", label="lane")
        )
        ax.legend(
            handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False
        )
        return to_svg(fig, f"terrain {name} from above")


def distance_figure(curves: pd.DataFrame) -> Markup:
    """Fig. 4 analogue: maximum walked distance vs m, per terrain (``terrain, m, distance,
    source``)."""
    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=(6.5, 3.8))
        ax = fig.subplots()
        sns.lineplot(
            data=curves,
            x="m",
            y="distance",
            hue="terrain",
            style="source",
            markers=True,
            dashes=True,
            ax=ax,
        )
        ax.set_xlabel("predefined number m of actions")
        ax.set_ylabel("maximum walked distance [mm]")
        ax.set_xticks(sorted(curves["m"].unique()))
        ax.set_title("Maximum walked distance vs m (cf. the paper's Fig. 4)")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
        return to_svg(fig, "maximum walked distance against m")


def cycles_figure(
    cycles: pd.DataFrame, terrains: Sequence[str], paper_medians: pd.DataFrame | None
) -> Markup:
    """Fig. 5 analogue: box plots of cycles to the maximum vs m, one panel per terrain."""
    with matplotlib.rc_context(_STYLE):
        n = max(1, len(terrains))
        fig = Figure(figsize=(3.0 * n + 0.5, 3.4))
        axes = fig.subplots(1, n, sharey=True, squeeze=False)
        ms = sorted(cycles["m"].unique())
        for ax, (letter, name) in zip(
            axes[0], zip("ABCDEFGHIJKLMNOPQRSTUVWXYZ", terrains, strict=False), strict=False
        ):
            part = cycles[cycles["terrain"] == name].assign(
                cycles_to_max=lambda f: f["cycles_to_max"].astype(float)
            )
            with warnings.catch_warnings():  # seaborn 0.13 passes matplotlib's deprecated vert=
                warnings.simplefilter("ignore", DeprecationWarning)
                sns.boxplot(
                    data=part,
                    x="m",
                    y="cycles_to_max",
                    order=ms,
                    color="#9ecae1",
                    ax=ax,
                    fliersize=2,
                )
            _mark_censored(ax, part, ms)
            if paper_medians is not None and not paper_medians.empty:
                ref = paper_medians[paper_medians["terrain"] == name]
                positions = [ms.index(m) for m in ref["m"] if m in ms]
                values = [v for m, v in zip(ref["m"], ref["median"], strict=True) if m in ms]
                if positions:
                    ax.plot(positions, values, "x", color="#cb181d", label="paper's median")
            if letter == "A" and ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7, loc="upper left", frameon=False)
            ax.set_title(f"({letter}) {name}", pad=14)
            ax.set_xlabel("m")
            ax.set_ylabel("cycles to reach the maximum")
        fig.suptitle(
            "Cycles to reach the maximum distance vs m (cf. the paper's Fig. 5); above each box: "
            "runs censored for the exact optimum",
            y=1.04,
        )
        return to_svg(fig, "box plots of learning cycles against m per terrain")


def _mark_censored(ax: Any, part: pd.DataFrame, ms: Sequence[int]) -> None:
    """Every run as a dot over its box, hollow where it never reached the exact optimum (its
    cycles to the optimum are censored), and per m how many were censored."""
    if "optimal_distance" not in part.columns or part["optimal_distance"].isna().all():
        return
    runs = cycles_to_optimum(part)
    jitter = np.random.default_rng(1).uniform(-0.18, 0.18, len(runs))  # fixed: stable SVG
    x = np.array([ms.index(m) for m in runs["m"]], dtype=float) + jitter
    y = runs["cycles_to_max"].astype(float).to_numpy()
    censored = runs["censored_at"].notna().to_numpy(dtype=bool)
    ax.scatter(
        x[~censored], y[~censored], s=9, color="#08519c", zorder=3, label="reached the optimum"
    )
    if censored.any():
        ax.scatter(
            x[censored],
            y[censored],
            s=16,
            facecolors="none",
            edgecolors="#cb181d",
            linewidths=0.9,
            zorder=3,
            label="never reached it (censored)",
        )
    for m, group in runs.groupby("m", sort=True):
        k = int(group["censored_at"].notna().sum())
        ax.text(
            ms.index(m),
            1.01,
            f"{k}/{len(group)}",
            transform=ax.get_xaxis_transform(),  # x in data, y just above the axes
            ha="center",
            va="bottom",
            fontsize=7,
            color="#cb181d" if k else "#59636e",
        )


def complexity_figure(runs: pd.DataFrame) -> Markup:
    """Walked distance and cycles against the obstacles each run overcame."""
    runs = runs.assign(
        obstacles=runs["small_left"]
        + runs["small_right"]
        + runs["large_left"]
        + runs["large_right"],
        cycles=pd.to_numeric(runs["cycles_to_max"], errors="coerce").astype(float),
    )
    panels = [("distance", "walked distance [mm]")]
    if runs["cycles"].notna().any():
        panels.append(("cycles", "cycles to reach the maximum"))
    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=(4.2 * len(panels) + 1.2, 3.4))
        axes = fig.subplots(1, len(panels), squeeze=False)
        jitter = np.random.default_rng(0).uniform(-0.15, 0.15, len(runs))  # fixed: stable SVG
        shown = runs.assign(obstacles_jittered=runs["obstacles"] + jitter)
        for i, (ax, (column, label)) in enumerate(zip(axes[0], panels, strict=True)):
            sns.scatterplot(
                data=shown,
                x="obstacles_jittered",
                y=column,
                hue="terrain",
                style="m",
                ax=ax,
                s=18,
                legend=(i == len(panels) - 1),
                # thousands of markers as SVG paths would make the page heavy: embed them as an
                # image inside the SVG instead (axes and text stay vector)
                rasterized=len(shown) > RASTER_ABOVE,
            )
            ax.set_xlabel("obstacles overcome (small + large, both sides)")
            ax.set_ylabel(label)
        axes[0][-1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
        fig.suptitle("Terrain complexity and outcomes (each point one run)")
        return to_svg(fig, "walked distance and cycles against obstacles overcome")


def gait_figure(name: str, gaits: Sequence[tuple[int, Gait, float]]) -> Markup:
    """Gait diagrams of one terrain's best runs: per m, legs by actions; black = stance.

    Drawn as SVG rectangles directly (no matplotlib): a study has one per terrain and m, and
    this keeps a report of many cells fast and light.
    """
    cell_w, cell_h, left, top, gap, title_h = 22, 11, 34, 30, 22, 16
    width = max((len(g.actions) for _, g, _ in gaits), default=1)
    block = title_h + cell_h * len(LEG_ORDER) + gap
    total_w = max(left + cell_w * width + 12, 560)  # room for the titles
    total_h = top + block * len(gaits) + 20
    label = f"gait diagrams of the best runs on {name}"
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" role="img" width="{total_w}" height="{total_h}" '
        f'viewBox="0 0 {total_w} {total_h}" aria-label="{escape(label)}" '
        'font-family="sans-serif" font-size="9">',
        f'<text x="0" y="14" font-size="12" font-weight="bold">{escape(name)}: gaits of the best '
        "runs (black: stance, white: swing)</text>",
    ]
    for row, (m, g, distance) in enumerate(gaits):
        y0 = top + row * block
        parts.append(
            f'<text x="0" y="{y0 + 11}" font-size="10">m = {m}: {distance:g} mm, '
            f"{escape(g.verdict)}</text>"
        )
        y1 = y0 + title_h
        for k, leg in enumerate(LEG_ORDER):
            y = y1 + k * cell_h
            parts.append(
                f'<text x="{left - 6}" y="{y + cell_h - 2}" text-anchor="end">{leg}</text>'
            )
            for j, action in enumerate(g.actions):
                fill = "#ffffff" if leg in action else "#222222"
                parts.append(
                    f'<rect x="{left + j * cell_w}" y="{y}" width="{cell_w}" height="{cell_h}" '
                    f'fill="{fill}" stroke="#999999" stroke-width="0.5"/>'
                )
        # the trunk's two sides: left legs above the line, right legs below
        y_mid = y1 + 3 * cell_h
        x_end = left + cell_w * len(g.actions)
        parts.append(
            f'<line x1="{left}" y1="{y_mid}" x2="{x_end}" y2="{y_mid}" stroke="#cb181d" '
            'stroke-width="1"/>'
        )
        for j in range(len(g.actions)):
            if j == 0 or (j + 1) % 5 == 0:
                x = left + j * cell_w + cell_w / 2
                y_label = y1 + len(LEG_ORDER) * cell_h + 9
                parts.append(f'<text x="{x}" y="{y_label}" text-anchor="middle">{j + 1}</text>')
    parts.append("</svg>")
    return Markup("".join(parts))
