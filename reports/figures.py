"""The report's figures, drawn with matplotlib/seaborn and returned as inline SVG markup."""

from __future__ import annotations

import io
import itertools
import math
import re
import warnings
from collections.abc import Sequence
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
import seaborn as sns
from markupsafe import Markup, escape
from matplotlib.figure import Figure

from reports.analysis import Gait, cycles_to_optimum
from reports.maps import CATEGORY_COLOURS, FONT_PX, obstacle_category, size_style

__all__ = [
    "CATEGORY_COLOURS",
    "complexity_figure",
    "cycles_figure",
    "distance_figure",
    "gait_figure",
    "obstacle_category",
    "to_svg",
]

LEG_ORDER = ("L1", "L2", "L3", "R1", "R2", "R3")
#: Scatter plots with more points than this are rasterized inside their SVG.
RASTER_ABOVE = 1500

_STYLE = {
    "svg.fonttype": "none",  # text stays text: smaller files, selectable labels
    "svg.hashsalt": "terrainkit",  # the same data give the same SVG
    "text.parse_math": False,  # a "$" in a terrain id is a dollar sign, not TeX
    # 9 pt = 12 px at the figure's natural size, which the page shows it at (or at least
    # reports.maps.MIN_SCALE of it): no text under 10 px on a wide screen
    "font.size": 9.5,
    "axes.titlesize": 10.5,
    "legend.fontsize": 9,
    "font.family": "sans-serif",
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
    width_pt = float(re.search(r'<svg[^>]*\swidth="([0-9.]+)pt"', svg).group(1))
    style = size_style(width_pt * 4 / 3)  # 1 pt = 4/3 px
    svg = svg.replace("<svg ", f'<svg role="img" aria-label="{_attr(label)}" style="{style}" ', 1)
    return Markup(svg)


def _attr(text: str) -> str:
    return (
        str(text)
        .replace("&", "&amp;")
        .replace('"', "&quot;")
        .replace("<", "&lt;")
        .replace(">", "&gt;")
    )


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
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        return to_svg(fig, "maximum walked distance against m")


def cycles_figure(
    cycles: pd.DataFrame, terrains: Sequence[str], paper_medians: pd.DataFrame | None
) -> Markup:
    """Fig. 5 analogue: box plots of cycles to the maximum vs m, one panel (SVG) per terrain on
    a common y scale, in a wrapping row."""
    ms = sorted(cycles["m"].unique())
    top = float(pd.to_numeric(cycles["cycles_to_max"], errors="coerce").max())
    panels = []
    for letter, name in zip("ABCDEFGHIJKLMNOPQRSTUVWXYZ", terrains, strict=False):
        with matplotlib.rc_context(_STYLE):
            fig = Figure(figsize=(4.0, 3.4))
            ax = fig.subplots()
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
                ax.legend(loc="upper left", frameon=False)
            if math.isfinite(top):
                ax.set_ylim(0, top * 1.08 + 1)
            ax.set_title(f"({letter}) {name}", pad=16)
            ax.set_xlabel("predefined number m of actions")
            ax.set_ylabel("cycles to reach the maximum")
            panels.append(to_svg(fig, f"box plots of learning cycles against m on {name}"))
    return Markup('<div class="panels">' + "".join(panels) + "</div>")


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
            fontsize=9,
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
        axes[0][-1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        fig.suptitle("Terrain complexity and outcomes (each point one run)")
        return to_svg(fig, "walked distance and cycles against obstacles overcome")


def gait_figure(name: str, gaits: Sequence[tuple[int, Gait, float]]) -> Markup:
    """Gait diagrams of one terrain's best runs, one panel per m: legs (left legs above the gap,
    right legs below) by action number; black = stance, white = swing.

    Drawn as SVG rectangles directly (no matplotlib): a study has one per terrain and m, and
    this keeps a report of many cells fast and light. The panels sit in a wrapping row.
    """
    panels = [_gait_panel(name, m, g, distance) for m, g, distance in gaits]
    return Markup('<div class="panels">' + "".join(panels) + "</div>")


def _gait_panel(name: str, m: int, g: Gait, distance: float) -> str:
    cell_w, cell_h, gap, left, top = 20, 16, 8, 52, 44
    n = len(g.actions)
    grid_h = cell_h * len(LEG_ORDER) + gap
    title, verdict = f"m = {m}: {distance:g} mm", str(g.verdict)
    width = max(left + cell_w * n + 10, 7.0 * max(len(title), len(verdict)) + 10, 200)
    height = top + grid_h + 44
    label = f"gait diagram of the best run on {name} for m = {m}"
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" role="img" class="gait" '
        f'viewBox="0 0 {width:.0f} {height}" width="{width:.0f}" height="{height}" '
        f'style="{size_style(width)}" aria-label="{escape(label)}" '
        f'font-family="system-ui, sans-serif" font-size="{FONT_PX}">',
        f'<text x="0" y="15" font-weight="600">{escape(title)}</text>',
        f'<text x="0" y="32">{escape(verdict)}</text>',
    ]
    for k, leg in enumerate(LEG_ORDER):
        y = top + k * cell_h + (gap if k >= 3 else 0)
        parts.append(f'<text x="{left - 6}" y="{y + cell_h - 4}" text-anchor="end">{leg}</text>')
        for j, action in enumerate(g.actions):
            fill = "#ffffff" if leg in action else "#222222"
            parts.append(
                f'<rect x="{left + j * cell_w}" y="{y}" width="{cell_w}" height="{cell_h}" '
                f'fill="{fill}" stroke="#999999" stroke-width="0.5"/>'
            )
    mid = top + grid_h / 2
    parts.append(
        f'<text x="12" y="{mid:.0f}" text-anchor="middle" transform="rotate(-90 12 {mid:.0f})">'
        "legs</text>"
    )
    y_ticks = top + grid_h + 15
    for j in range(n):
        if n <= 15 or j == 0 or (j + 1) % 5 == 0:
            x = left + j * cell_w + cell_w / 2
            parts.append(f'<text x="{x:.0f}" y="{y_ticks}" text-anchor="middle">{j + 1}</text>')
    parts.append(
        f'<text x="{left + cell_w * n / 2:.0f}" y="{y_ticks + 18}" text-anchor="middle">'
        "action number</text>"
    )
    parts.append("</svg>")
    return "".join(parts)
