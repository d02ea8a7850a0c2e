"""The report's figures, drawn with matplotlib (its object API) and returned as inline SVG markup.

Every figure takes its colours from seaborn's "deep" palette (:func:`palette`), and seaborn
draws what matplotlib alone does not place: Fig. 5's runs as a swarm per m (``swarmplot``, in
:func:`_mark_censored`). seaborn is imported by the figures that use it, when first drawn:
importing this module does not. Two of its statistical marks are drawn here instead, at a
fraction of its time (measured on the paper study's report, docs/report.md): Fig. 5's violins
(the distribution of the cycles per m) with matplotlib's ``violinplot``, and the complexity
figure's regression bands as seaborn's ``regplot`` draws them but with the bootstrap batched
(:func:`_regression_band`).
"""

from __future__ import annotations

import functools
import io
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
from markupsafe import Markup, escape
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from reports._stats import (
    JITTER_OBSTACLES,
    REGRESSION_BANDS,
    RESAMPLES,
    bootstrap_least_squares,
    generator,
    percentile_tails,
)
from reports.analysis import Gait, cycles_to_optimum
from reports.maps import CATEGORY_COLOURS, FONT_PX, obstacle_category, size_style

__all__ = [
    "CATEGORY_COLOURS",
    "complexity_figure",
    "complexity_study_figure",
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
    svg = _tight_svg(fig)
    svg = svg[svg.index("<svg") :]
    prefix = f"f{next(_counter)}-"
    svg = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}{m.group(1)}"', svg)
    svg = svg.replace("url(#", f"url(#{prefix}").replace('href="#', f'href="#{prefix}')
    width_pt = float(re.search(r'<svg[^>]*\swidth="([0-9.]+)pt"', svg).group(1))
    style = size_style(width_pt * 4 / 3)  # 1 pt = 4/3 px
    svg = svg.replace("<svg ", f'<svg role="img" aria-label="{_attr(label)}" style="{style}" ', 1)
    return Markup(svg)


def _tight_svg(fig: Any) -> str:
    """matplotlib's SVG of ``fig`` cropped to its tight box plus ``savefig.pad_inches``, as
    ``savefig(bbox_inches="tight")`` gives it, but drawn once: the box is measured on the drawn
    figure and becomes the SVG's ``viewBox``, instead of a second draw that only measures (a
    third of the figure's time)."""
    from matplotlib.backends.backend_mixed import MixedModeRenderer
    from matplotlib.backends.backend_svg import FigureCanvasSVG, RendererSVG

    FigureCanvasSVG(fig)
    buffer = io.StringIO()
    dpi = fig.dpi
    fig.dpi = 72  # as FigureCanvasSVG.print_svg: 1 unit = 1 pt
    try:
        width, height = fig.get_size_inches()
        metadata = {"Date": None}
        vector = RendererSVG(width * 72, height * 72, buffer, image_dpi=dpi, metadata=metadata)
        renderer = MixedModeRenderer(fig, width, height, dpi, vector)
        fig.draw(renderer)
        renderer.finalize()
        box = fig.get_tightbbox(renderer).padded(matplotlib.rcParams["savefig.pad_inches"])
    finally:
        fig.dpi = dpi
    x0, y0, w, h = box.x0 * 72, box.y0 * 72, box.width * 72, box.height * 72
    top = height * 72 - (y0 + h)  # SVG's y runs down from the figure's top
    svg = buffer.getvalue()
    start = svg.index("<svg")
    end = svg.index(">", start)
    root = re.sub(r'\swidth="[^"]*"', f' width="{w:.6g}pt"', svg[start:end], count=1)
    root = re.sub(r'\sheight="[^"]*"', f' height="{h:.6g}pt"', root, count=1)
    root = re.sub(r'\sviewBox="[^"]*"', f' viewBox="{x0:.6g} {top:.6g} {w:.6g} {h:.6g}"', root)
    return svg[:start] + root + svg[end:]


def _attr(text: str) -> str:
    return (
        str(text)
        .replace("&", "&amp;")
        .replace('"', "&quot;")
        .replace("<", "&lt;")
        .replace(">", "&gt;")
    )


#: Markers of the m values or sources, as the figures cycle through them.
MARKERS = ("o", "X", "s", "P", "D", "^", "v", "*")
DASHES = ((), (4, 1.5), (1, 1), (3, 1.25, 1.5, 1.25), (5, 1, 1, 1))
#: A legend names at most this many terrains, one per colour of :func:`palette` (a large study's
#: terrains are told apart by the tables, not by colour).
LEGEND_TERRAINS = 8


@functools.cache
def palette() -> tuple[str, ...]:
    """The figures' colours: seaborn's "deep" palette (its 10 colours as hex, in its order)."""
    import seaborn as sns

    return tuple(sns.color_palette("deep").as_hex())


def _legend_entries(
    title: str, labels: Sequence[str], handle: Any, limit: int | None = None
) -> tuple[list[Any], list[str]]:
    """A titled block of legend entries (the title as an entry without a mark)."""
    shown = list(labels) if limit is None else list(labels)[:limit]
    handles = [Line2D([], [], linestyle="none")] + [handle(i) for i in range(len(shown))]
    names = [title, *map(str, shown)]
    if len(shown) < len(labels):
        handles.append(Line2D([], [], linestyle="none"))
        names.append(f"… {len(labels) - len(shown)} more")
    return handles, names


def _legend_below(fig: Any, ax: Any, *blocks: tuple[list[Any], list[str]]) -> None:
    """The legend's titled blocks side by side under the axes (one column each), so that the
    figure is no wider than its axes and the legend is seen with them on a narrow screen. The
    figure grows by the legend's height: what lies outside its canvas, matplotlib's SVG drops."""
    rows = max(len(handles) for handles, _ in blocks)
    handles, names = [], []
    for block_handles, block_names in blocks:  # ncol fills column by column: pad each block
        pad = rows - len(block_handles)
        handles += block_handles + [Line2D([], [], linestyle="none")] * pad
        names += block_names + [""] * pad
    width, height = fig.get_size_inches()
    extra = rows * 0.2 + 0.1  # inches: a legend row at 9 pt, and a gap
    fig.set_size_inches(width, height + extra)
    fig.subplots_adjust(bottom=(0.55 + extra) / (height + extra), top=1 - 0.4 / (height + extra))
    fig.legend(
        handles,
        names,
        loc="lower left",
        bbox_to_anchor=(ax.get_position().x0 - 0.02, 0.0),
        ncol=len(blocks),
        frameon=False,
        handlelength=2.2,
        columnspacing=1.2,
        borderaxespad=0.2,
    )


def distance_figure(curves: pd.DataFrame) -> Markup:
    """Fig. 4 analogue: maximum walked distance vs m, per terrain (``terrain, m, distance,
    source``): colour by terrain, line style and marker by source."""
    terrains = list(dict.fromkeys(curves["terrain"]))
    sources = list(dict.fromkeys(curves["source"]))
    colours = palette()[:LEGEND_TERRAINS]
    with matplotlib.rc_context(_STYLE):
        # narrow enough to fit a phone's width at reports.maps.MIN_SCALE, the legend below
        fig = Figure(figsize=(5.0, 3.4))
        ax = fig.subplots()
        for (terrain, source), part in curves.groupby(["terrain", "source"], sort=False):
            part = part.sort_values("m", kind="stable")
            t, k = terrains.index(terrain), sources.index(source)
            ax.plot(
                part["m"].to_numpy(float),
                part["distance"].to_numpy(float),
                color=colours[t % len(colours)],
                marker=MARKERS[k % len(MARKERS)],
                dashes=DASHES[k % len(DASHES)],
                markersize=6,
                markeredgecolor="white",
                markeredgewidth=0.75,
                linewidth=1.5,
            )
        ax.set_xlabel("predefined number m of actions")
        ax.set_ylabel("maximum walked distance [mm]")
        ax.set_xticks(sorted(curves["m"].unique()))
        ax.set_title("Maximum walked distance vs m (cf. the paper's Fig. 4)", loc="left")
        by_terrain = _legend_entries(
            "terrain",
            terrains,
            lambda i: Line2D([], [], color=colours[i % len(colours)], linewidth=1.5),
            LEGEND_TERRAINS,
        )
        by_source = _legend_entries(
            "source",
            sources,
            lambda k: Line2D(
                [], [], color="#333333", marker=MARKERS[k % len(MARKERS)], dashes=DASHES[k % 5]
            ),
        )
        _legend_below(fig, ax, by_terrain, by_source)
        return to_svg(fig, "maximum walked distance against m")


def cycles_figure(
    cycles: pd.DataFrame, terrains: Sequence[str], paper_medians: pd.DataFrame | None
) -> Markup:
    """Fig. 5 analogue: the cycles to the maximum vs m, one panel (SVG) per terrain on a common y
    scale, in a wrapping row: per m the distribution of the runs' cycles (a violin: the kernel
    density, Scott's bandwidth, between the smallest and the largest run) around its box plot.

    matplotlib's ``violinplot``, not seaborn's: the same density at a tenth of the time (0.013
    against 0.13 CPU s per panel, measured), which the paper study's report cannot spare."""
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
            groups = [part.loc[part["m"] == m, "cycles_to_max"].to_numpy(float) for m in ms]
            spread = [i for i, g in enumerate(groups) if len(np.unique(g)) > 1]
            if spread:  # a density needs two different values
                violins = ax.violinplot(
                    [groups[i] for i in spread],
                    positions=spread,
                    widths=0.9,
                    showextrema=False,
                    bw_method="scott",
                )
                for body in violins["bodies"]:
                    body.set(facecolor=palette()[0], edgecolor=palette()[0], alpha=0.3)
                    body.set_linewidth(0.6)
            filled = [i for i, g in enumerate(groups) if len(g)]
            if filled:
                ax.boxplot(
                    [groups[i] for i in filled],
                    positions=filled,
                    widths=0.3,
                    patch_artist=True,
                    boxprops={"facecolor": "#ffffff", "edgecolor": "#3f3f3f"},
                    medianprops={"color": "#3f3f3f", "linewidth": 1.5},
                    whiskerprops={"color": "#3f3f3f"},
                    capprops={"color": "#3f3f3f"},
                    showfliers=False,  # every run is drawn as a dot (_mark_censored)
                )
            ax.set_xticks(range(len(ms)), [str(m) for m in ms])
            ax.set_xlim(-0.5, len(ms) - 0.5)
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
            panels.append(to_svg(fig, f"learning cycles against m on {name}"))
    return Markup('<div class="panels">' + "".join(panels) + "</div>")


#: The dots of Fig. 5: runs that reached the exact optimum, and those that never did.
REACHED, CENSORED = "reached the optimum", "never reached it (censored)"
_DOT_COLOURS = {REACHED: "#08519c", CENSORED: "#cb181d"}


def _mark_censored(ax: Any, part: pd.DataFrame, ms: Sequence[int]) -> None:
    """Every run as a dot over its box, hollow where it never reached the exact optimum (its
    cycles to the optimum are censored), and per m how many were censored.

    The dots of each m are a swarm (seaborn's ``swarmplot``: each dot moved sideways just
    enough to touch no other, at its exact cycles), which matplotlib alone does not place: ties
    stay countable, and no random jitter is drawn."""
    import seaborn as sns

    if "optimal_distance" not in part.columns or part["optimal_distance"].isna().all():
        return
    runs = cycles_to_optimum(part)
    dots = pd.DataFrame(
        {
            "m": runs["m"].astype(int).to_numpy(),
            "cycles": runs["cycles_to_max"].astype(float).to_numpy(),
            "run": np.where(runs["censored_at"].notna().to_numpy(dtype=bool), CENSORED, REACHED),
        }
    )
    before = len(ax.collections)
    sns.swarmplot(
        data=dots,
        x="m",
        y="cycles",
        hue="run",
        order=list(ms),
        hue_order=[REACHED, CENSORED],
        palette=_DOT_COLOURS,
        size=3.6,
        linewidth=0.9,
        legend=False,
        warn_thresh=1.0,  # a crowded swarm is drawn as it is, without a warning
        zorder=3,
        ax=ax,
    )
    hollow = matplotlib.colors.to_rgba(_DOT_COLOURS[CENSORED])
    for k, points in enumerate(ax.collections[before:]):  # seaborn's swarms, one per m
        faces = np.asarray(points.get_facecolors())
        censored = np.all(np.isclose(faces, hollow), axis=1)
        points.set_edgecolors(faces.copy())
        faces[censored] = (0.0, 0.0, 0.0, 0.0)  # the censored hollow
        points.set_facecolors(faces)
        points.set_gid(f"swarm-{k}")
    for label, colour in _DOT_COLOURS.items():  # the legend's entries (no dots of their own)
        face = "none" if label == CENSORED else colour
        ax.scatter([], [], s=13, facecolors=face, edgecolors=colour, linewidths=0.9, label=label)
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


def _regression_band(
    ax: Any, x: np.ndarray, y: np.ndarray, colour: str, keys: tuple[int, ...]
) -> None:
    """The least-squares line of ``y`` on ``x`` and its 95 % percentile-bootstrap band, as
    seaborn's ``regplot`` draws them (the band between the 2.5th and 97.5th percentiles of the
    resampled lines over a grid of ``x``), with the resamples batched
    (:func:`reports._stats.bootstrap_least_squares`, every run its own group, seeded by
    :data:`reports._stats.REGRESSION_BANDS` and ``keys``): ``regplot`` fits its 1000 resamples
    one by one in Python, 0.85 CPU s for the paper study's ten bands."""
    design = np.column_stack([np.ones(len(x)), x.astype(float)])
    rng = generator(REGRESSION_BANDS, *keys)
    point, coef = bootstrap_least_squares(design, y, np.arange(len(x)), rng, RESAMPLES)
    grid = np.linspace(float(x.min()), float(x.max()), 100)
    lines = coef[:, :1] + coef[:, 1:] * grid
    low, high = np.percentile(lines, percentile_tails(), axis=0)
    ax.fill_between(grid, low, high, color=colour, alpha=0.15, linewidth=0)
    ax.plot(grid, point[0] + point[1] * grid, color=colour, linewidth=1.2)


def complexity_figure(runs: pd.DataFrame) -> Markup:
    """Walked distance and cycles against the obstacles each run overcame, one panel (SVG) per
    outcome in a wrapping row: the runs (colour by m, marker by terrain; obstacle counts jittered
    sideways) and per m the least-squares line with its 95 % bootstrap band
    (:func:`_regression_band`)."""
    runs = runs.assign(
        obstacles=(
            runs["small_left"] + runs["small_right"] + runs["large_left"] + runs["large_right"]
        ).astype(float),
        cycles=pd.to_numeric(runs["cycles_to_max"], errors="coerce").astype(float),
    )
    outcomes = [("distance", "walked distance [mm]")]
    if runs["cycles"].notna().any():
        outcomes.append(("cycles", "cycles to reach the maximum"))
    jitter = generator(JITTER_OBSTACLES).uniform(-0.15, 0.15, len(runs))  # a stable SVG
    x = runs["obstacles"].to_numpy(float) + jitter
    terrains = list(dict.fromkeys(runs["terrain"]))
    ms = sorted(runs["m"].unique())
    colours = palette()
    index = {name: i for i, name in enumerate(terrains)}
    marker_of = np.array([index[t] % len(MARKERS) for t in runs["terrain"]])
    m_of = runs["m"].to_numpy()
    panels = []
    for p, (column, label) in enumerate(outcomes):
        with matplotlib.rc_context(_STYLE):
            fig = Figure(figsize=(4.2, 3.4))
            ax = fig.subplots()
            y = runs[column].to_numpy(float)
            for k, m in enumerate(ms):
                colour = colours[k % len(colours)]
                for t in np.unique(marker_of[m_of == m]):
                    mine = (m_of == m) & (marker_of == t)
                    ax.scatter(
                        x[mine],
                        y[mine],
                        color=colour,
                        marker=MARKERS[t],
                        s=18,
                        linewidths=0.5,
                        edgecolors="white",
                        # thousands of markers as SVG paths would make the page heavy: embed
                        # them as an image inside the SVG instead (axes and text stay vector)
                        rasterized=len(runs) > RASTER_ABOVE,
                    )
                fit = (m_of == m) & np.isfinite(y)
                obstacles = runs["obstacles"].to_numpy()[fit]
                if fit.sum() >= 3 and len(np.unique(obstacles)) >= 2:
                    _regression_band(ax, obstacles, y[fit], colour, (p, int(m)))
            ax.set_xlabel("obstacles overcome (small + large, both sides)")
            ax.set_ylabel(label)
            if p == 0:
                by_m = _legend_entries(
                    "m",
                    [str(m) for m in ms],
                    lambda k: Line2D([], [], color=colours[k % len(colours)], linewidth=1.5),
                )
                by_terrain = _legend_entries(
                    "terrain",
                    terrains,
                    lambda t: Line2D(
                        [], [], linestyle="none", marker=MARKERS[t % len(MARKERS)], color="#333"
                    ),
                    LEGEND_TERRAINS,
                )
                _legend_below(fig, ax, by_m, by_terrain)
            ax.set_title(f"({'AB'[p]}) {label.split(' [')[0]}", loc="left")
            panels.append(to_svg(fig, f"{label} against obstacles overcome"))
    return Markup('<div class="panels">' + "".join(panels) + "</div>")


def complexity_study_figure(numbers: Mapping[str, Any]) -> Markup | None:
    """The complexity study's outcomes against their best measures, per m (mean per bin with its
    interval; ``numbers``: :func:`reports.complexity.answer`), as SVG; None without curves."""
    curves = [c for c in numbers["curves"] if c["points"]]
    if not curves:
        return None
    units = {o["name"]: o["unit"] for o in numbers["outcomes"]}
    with matplotlib.rc_context(_STYLE | {"font.size": 10, "axes.titlesize": 10}):
        columns = min(3, len(curves))
        rows = -(-len(curves) // columns)
        # Fixed margins in inches instead of a layout engine: constrained layout measured every
        # text again when the figure was drawn, 40 % of the figure's time.
        panel, gap_x, gap_y, left, bottom, top = (2.55, 2.2), 0.85, 0.7, 0.75, 0.55, 0.45
        width = left + columns * panel[0] + (columns - 1) * gap_x + 0.15
        height = bottom + rows * panel[1] + (rows - 1) * gap_y + top
        fig = Figure(figsize=(width, height))
        fig.subplots_adjust(
            left=left / width,
            right=1 - 0.15 / width,
            bottom=bottom / height,
            top=1 - top / height,
            wspace=gap_x / panel[0],
            hspace=gap_y / panel[1],
        )
        axes = np.atleast_1d(fig.subplots(rows, columns, squeeze=False)).ravel()
        for ax, curve in zip(axes, curves, strict=False):
            points = pd.DataFrame(curve["points"])
            for m, part in points.groupby("m", sort=True):
                ax.errorbar(
                    part["x"],
                    part["mean"],
                    yerr=[part["mean"] - part["low"], part["high"] - part["mean"]],
                    marker="o",
                    markersize=3,
                    capsize=2,
                    linewidth=1,
                    label=f"m = {m}",
                )
            ax.set_xlabel(curve["measure"])
            ax.set_ylabel(f"{curve['outcome']} [{units.get(curve['outcome'], '')}]")
        for ax in axes[len(curves) :]:
            ax.set_visible(False)
        axes[0].legend(fontsize=9, frameon=False)
        fig.suptitle("Each outcome against the measure that ranks it best (mean per bin, 95 % CI)")
        return to_svg(fig, "outcomes against their best complexity measures")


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
