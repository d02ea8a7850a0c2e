"""The best walks drawn over their terrains: one SVG strip per walk in the path frame (``u`` along
the walking direction, ``v`` to the left, trunk at ``u = 0`` at the start), with the obstacles
and their ids, the footholds and the trunk after each action, every label placed where it
overlaps no other (:class:`reports.labels.Placer`). The terrain's own drawing helpers (colours,
frame, axes) are :mod:`reports.maps`'s. A walk along a curved path is drawn straightened: ``u``
is the arc length ``s`` along the path and ``v`` the distance ``n`` to its left, the obstacles
mapped into that frame by the core's path frame (:func:`reports.maps.path_terrain`), the frame
in which the walk was planned and measured. Strings from files are escaped with
``markupsafe.escape``.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from markupsafe import Markup, escape

from reports.feet import RecordedWalks, Walk
from reports.labels import Box, Placer, text_box, text_width
from reports.maps import (
    _LANE_FILL,
    CATEGORY_COLOURS,
    FONT_PX,
    PAIR_COLOURS,
    _axes,
    _obstacles,
    _open,
    _polygon,
    _robot,
    _start,
    _workspaces,
    obstacle_category,
    path_terrain,
    thinned,
)
from terrainkit.robot import LEG_NAMES

if TYPE_CHECKING:
    from terrainkit.terrain import Terrain

__all__ = ["walk_figures", "walk_strip"]


def _clip_id(
    document: Mapping[str, Any], title: str, u_range: tuple[float, float], walk: Walk
) -> str:
    """A strip's clip-path id, from what it draws (terrain, title, range, trunk): the same in
    every process and report (a process-wide counter numbered strips by how many had been drawn
    before), distinct between the strips of a page."""
    name = (document.get("terrainkit") or {}).get("name")
    key = repr((name, title, tuple(u_range), tuple(walk.trunk)))
    return "walk-clip-" + hashlib.sha256(key.encode("utf-8")).hexdigest()[:16]


def walk_strip(
    title: str,
    document: Mapping[str, Any],
    robot: Mapping[str, Any],
    walk: Walk,
    u_range: tuple[float, float],
    terrain: Terrain | None = None,
) -> Markup:
    """One best walk over its terrain in the path frame: the obstacles with their ids (in a band
    above the strip for those left of the centre line, below it for those right of it), the
    lanes, every foothold of every leg (numbered by the action after which the foot stood there,
    0 = the start), each swing as a line from take-off to landing, the trunk after each action
    and the leg workspaces at the end of the walk (dashed). No two labels overlap
    (:class:`reports.labels.Placer`). On a curved path (``terrain``: the document's
    :func:`~reports.maps.path_terrain`, read here when not given) the strip is the path
    straightened, ``u`` its arc length."""
    if terrain is None:
        terrain = path_terrain(document)
    x0, y0, heading = _start(document)
    cos, sin = math.cos(heading), math.sin(heading)
    outer = float(robot.get("outer", 50.0))
    inner = float(robot.get("inner", 20.0))
    umin, umax = u_range
    vmin, vmax = -outer - 4, outer + 4
    scale = 3.0
    left, top, bottom = 16.0, 24.0, 44.0

    def path_frame(x: float, y: float) -> tuple[float, float]:
        dx, dy = x - x0, y - y0
        return dx * cos + dy * sin, -dx * sin + dy * cos

    if terrain is None:
        obstacles = [
            (ident, category, [[path_frame(*p[:2]) for p in ring] for ring in rings])
            for ident, category, rings in _obstacles(document)
        ]
    else:
        obstacles = _local_obstacles(document, terrain)
    bands = _id_bands(obstacles, (umin, umax), (vmin, vmax), lambda u: left + (u - umin) * scale)
    extra = {side: len(rows) * _ROW + (4 if rows else 0) for side, rows in bands.items()}
    v_top, v_bottom = vmax + extra["left"] / scale, vmin - extra["right"] / scale
    width = left + (umax - umin) * scale + 16
    height = top + (v_top - v_bottom) * scale + bottom

    def px(u: float, v: float) -> tuple[float, float]:
        return left + (u - umin) * scale, top + (v_top - v) * scale

    clip = _clip_id(document, title, u_range, walk)
    (cx0, cy0), (cx1, cy1) = px(umin, vmax), px(umax, vmin)
    parts = [
        _open(width, height, title).replace("<svg ", '<svg class="walk" ', 1),
        f'<text x="{left:.1f}" y="16" font-weight="600">{escape(title)}</text>',
        f'<clipPath id="{clip}"><rect x="{cx0:.1f}" y="{cy0:.1f}" width="{cx1 - cx0:.1f}" '
        f'height="{cy1 - cy0:.1f}"/></clipPath><g clip-path="url(#{clip})">',
    ]
    for sign in (1.0, -1.0):
        (ax, ay), (bx, by) = px(umin, sign * outer), px(umax, sign * inner)
        parts.append(
            f'<rect x="{min(ax, bx):.1f}" y="{min(ay, by):.1f}" width="{abs(bx - ax):.1f}" '
            f'height="{abs(by - ay):.1f}" fill="{_LANE_FILL}"/>'
        )
    for _, category, rings in obstacles:
        for ring in rings:
            parts.append(
                _polygon(
                    (px(*p) for p in ring),
                    f'fill="{CATEGORY_COLOURS[category]}" stroke="#333" stroke-width="0.6"',
                )
            )
    end = walk.trunk[-1]
    for _leg, a, b, c, d in _workspaces(robot):
        corners = [px(end + u, v) for u, v in ((a, c), (b, c), (b, d), (a, d))]
        parts.append(
            _polygon(corners, 'fill="none" stroke="#222" stroke-width="1" stroke-dasharray="3 2"')
        )
    parts.append("</g>")
    for side, rows in bands.items():
        edge = cy0 if side == "left" else cy1
        for r, row in enumerate(rows):
            y = edge - 5 - r * _ROW if side == "left" else edge + 4 + FONT_PX + r * _ROW
            for x_obstacle, x_label, ident in row:
                y_line = y + 3 if side == "left" else y - FONT_PX
                parts.append(
                    f'<line x1="{x_obstacle:.1f}" y1="{edge:.1f}" x2="{x_label:.1f}" '
                    f'y2="{y_line:.1f}" stroke="#8c959f" stroke-width="0.8"/>'
                    f'<text class="obstacle-id" x="{x_label:.1f}" y="{y:.1f}" '
                    f'text-anchor="middle" fill="#333">{escape(ident)}</text>'
                )
    placer = Placer(FONT_PX)
    parts.extend(_trunk(walk, px, placer))
    parts.extend(_footholds(walk, robot, px, placer))
    parts.extend(
        _axes(
            umin,
            umax,
            v_bottom,
            v_top,
            px,
            "u [mm] along the walking direction"
            if terrain is None
            else "s [mm] along the path (drawn straightened)",
            None,
            width,
            height,
        )
    )
    parts.append("</svg>")
    return Markup("".join(parts))


#: Pieces of an obstacle mapped from neighbouring path segments meet within this (mm): they are
#: drawn as one outline.
_SEAM = 1e-4


def _local_obstacles(
    document: Mapping[str, Any], terrain: Terrain
) -> list[tuple[str, str, list[list[tuple[float, float]]]]]:
    """``(id, category, rings)`` of every obstacle in the path frame ``(s, n)``: the terrain's
    own geometries mapped by its :meth:`~terrainkit.terrain.Terrain.to_local` (points the
    frame cannot map, far off the path, are left out)."""
    import numpy as np
    import shapely

    features = document.get("features", [])
    found = []
    for index, geometry in zip(terrain.indices, terrain.to_local(terrain.geometries), strict=True):
        feature = features[index]
        rings = []
        parts = shapely.get_parts(geometry)
        if len(parts) > 1:  # pieces mapped per path segment: their seams are no edges
            parts = shapely.get_parts(shapely.union_all(parts, grid_size=_SEAM))
        for part in parts:
            ring = shapely.get_coordinates(shapely.get_exterior_ring(part))
            if len(ring) and np.isfinite(ring).all():
                rings.append([(float(u), float(v)) for u, v in thinned(ring)])
        if rings:
            category = obstacle_category(feature.get("properties") or {})
            found.append((str(feature.get("id", "")), category, rings))
    return found


#: Height of one row of obstacle ids in a walk strip's bands (px).
_ROW = FONT_PX + 3


def _id_bands(
    obstacles: Sequence[tuple[str, str, list[list[tuple[float, float]]]]],
    u_range: tuple[float, float],
    v_range: tuple[float, float],
    x_of: Any,
) -> dict[str, list[list[tuple[float, float, str]]]]:
    """The ids of the obstacles seen in a strip, packed into rows per band (``left``: above the
    strip, for obstacles whose centre is left of the centre line; ``right``: below it): each
    row's ``(x of the obstacle, x of its label, id)``, labels a gap apart. A label goes in the
    first row where it fits at its obstacle; in none of three, it moves right in the row that
    ends first (its line still points at the obstacle)."""
    seen: dict[str, list[tuple[float, str]]] = {"left": [], "right": []}
    for ident, _, rings in obstacles:
        us = [u for ring in rings for u, _ in ring]
        vs = [v for ring in rings for _, v in ring]
        lo, hi = max(min(us), u_range[0]), min(max(us), u_range[1])
        if not ident or lo >= hi or max(vs) <= v_range[0] or min(vs) >= v_range[1]:
            continue
        side = "left" if (min(vs) + max(vs)) / 2 >= 0 else "right"
        seen[side].append((x_of((lo + hi) / 2), ident))
    bands: dict[str, list[list[tuple[float, float, str]]]] = {}
    gap = 6.0
    for side, labels in seen.items():
        rows: list[list[tuple[float, float, str]]] = []
        ends: list[float] = []
        for x, ident in sorted(labels):
            half = text_width(ident, FONT_PX) / 2
            row = next((r for r, e in enumerate(ends) if e + gap <= x - half), None)
            if row is None and len(rows) < 3:
                rows.append([])
                ends.append(-math.inf)
                row = len(rows) - 1
            x_label = x
            if row is None:
                row = min(range(len(ends)), key=ends.__getitem__)
                x_label = ends[row] + gap + half
            rows[row].append((x, x_label, ident))
            ends[row] = x_label + half
        bands[side] = rows
    return bands


def _row(robot: Mapping[str, Any], leg: str) -> float:
    """The ``v`` at which a leg's footholds are drawn: its pair's third of its side's lane."""
    inner, outer = float(robot.get("inner", 20.0)), float(robot.get("outer", 50.0))
    pair = int(leg[1]) - 1
    v = outer - (pair + 0.5) * (outer - inner) / 3
    return v if leg[0] == "L" else -v


def _labels(points: Sequence[tuple[float, int]]) -> list[tuple[float, str]]:
    """``(u, "1, 2")``: the actions after which something stood at each distinct ``u``."""
    grouped: dict[float, list[str]] = {}
    for u, k in points:
        grouped.setdefault(round(u, 6), []).append(str(k))
    return [(u, ", ".join(ks)) for u, ks in grouped.items()]


def _trunk(walk: Walk, px: Any, placer: Placer) -> list[str]:
    parts = []
    (ax, ay), (bx, by) = px(walk.trunk[0], 0.0), px(walk.trunk[-1], 0.0)
    parts.append(
        f'<line x1="{ax:.1f}" y1="{ay:.1f}" x2="{bx:.1f}" y2="{by:.1f}" stroke="#222" '
        'stroke-width="2"/>'
    )
    labels = _labels([(u, k) for k, u in enumerate(walk.trunk)])
    for u, _ in labels:
        x, y = px(u, 0.0)
        placer.block(Box(x - 3, y - 6, x + 3, y + 6))
    for u, text in labels:
        x, y = px(u, 0.0)
        # below and above the trunk line, then farther out: the first free place
        spot = placer.place(text, [(x, y + dy) for dy in (20, -10, 33, -23, 46, -36)])
        x_text, y_text = spot if spot is not None else (x, y + 20)
        parts.append(
            f'<rect class="trunk" x="{x - 3:.1f}" y="{y - 6:.1f}" width="6" height="12" '
            'fill="#222"/>'
            f'<text x="{x_text:.1f}" y="{y_text:.1f}" text-anchor="middle">{text}</text>'
        )
    return parts


def _footholds(walk: Walk, robot: Mapping[str, Any], px: Any, placer: Placer) -> list[str]:
    parts = []
    rows = []
    for i, leg in enumerate(LEG_NAMES):
        v = _row(robot, leg)
        stood = [(walk.feet[0][i], 0)]
        for k in range(1, len(walk.feet)):
            if leg in walk.swung[k]:
                stood.append((walk.feet[k][i], k))
        rows.append((i, leg, v, _labels(stood)))
        for u, _ in rows[-1][3]:
            x, y = px(u, v)
            placer.block(Box(x - 3.5, y - 3.5, x + 3.5, y + 3.5))
        x_leg, y_leg = px(walk.feet[0][i], v)
        placer.block(text_box(leg, x_leg - 7, y_leg + 4, FONT_PX, "end", bold=True))
    for i, leg, v, labels in rows:
        colour = PAIR_COLOURS[int(leg[1]) - 1]
        for k in range(1, len(walk.feet)):
            if leg in walk.swung[k]:
                (ax, ay), (bx, by) = px(walk.feet[k - 1][i], v), px(walk.feet[k][i], v)
                parts.append(
                    f'<line x1="{ax:.1f}" y1="{ay:.1f}" x2="{bx:.1f}" y2="{by:.1f}" '
                    f'stroke="{colour}" stroke-width="1.2"/>'
                )
        x_end, y_end = px(walk.feet[-1][i], v)
        x_leg = px(walk.feet[0][i], v)[0]
        parts.append(
            f'<text x="{x_leg - 7:.1f}" y="{y_end + 4:.1f}" text-anchor="end" fill="{colour}" '
            f'font-weight="600">{leg}</text>'
        )
        for u, text in labels:
            x, y = px(u, v)
            # above and below the dot, then beside it: the first free place
            half = text_width(text, FONT_PX) / 2 + 5
            spot = placer.place(
                text,
                [(x, y - 6), (x, y + 15), (x + half, y + 4), (x - half, y + 4), (x, y - 17)],
            )
            x_text, y_text = spot if spot is not None else (x, y - 6)
            parts.append(
                f'<circle class="foothold" cx="{x:.1f}" cy="{y:.1f}" r="3.5" fill="{colour}"/>'
                f'<text x="{x_text:.1f}" y="{y_text:.1f}" text-anchor="middle">{text}</text>'
            )
        parts.append(
            f'<circle cx="{x_end:.1f}" cy="{y_end:.1f}" r="6" fill="none" stroke="{colour}" '
            'stroke-width="1.5"/>'
        )
    return parts


def walk_figures(
    data: Any,
    numbers: Mapping[str, Any],
    drawn: Iterable[str],
    recorded: RecordedWalks | None = None,
) -> tuple[list[tuple[str, Markup]], dict[str, str]]:
    """Per terrain of ``drawn``, the strips of its best walks (``numbers["gaits"]``) as their
    run files recorded them, drawn over it (:func:`walk_strip`), and per terrain whose walks are
    not recorded, why.

    ``data``: the :class:`reports.data.StudyData`; ``recorded``: the run records already read
    for the report's numbers (:class:`reports.feet.RecordedWalks`).
    """
    robot = numbers["study"]["robot"]
    drawn = set(drawn)
    cells = [
        (entry["terrain"], g["m"], g["actions"], g)
        for entry in numbers["gaits"]
        if entry["terrain"] in drawn
        for g in entry["gaits"]
    ]
    primary = numbers["study"]["primary_evaluator"]
    recorded = RecordedWalks.of(data) if recorded is None else recorded
    walks, problems = recorded.walks((name, primary, m, g["run"]) for name, m, _, g in cells)
    optimum = {
        (row["terrain"], int(m)): cell["optimum"]
        for row in numbers["table3"]
        for m, cell in row["cells"].items()
    }
    figures = []
    for name in data.terrain_names:
        if name not in drawn:
            continue
        mine = [(m, g, walks[name, m]) for n, m, _, g in cells if n == name and (n, m) in walks]
        if not mine or name not in data.terrains:
            continue
        reach = _robot(robot).reach
        u_range = (
            min(reach[0] + w.trunk[0] for _, _, w in mine) - 8,
            max(max(reach[1] + w.trunk[-1], *w.feet[-1]) for _, _, w in mine) + 8,
        )
        strips = []
        terrain = path_terrain(data.terrains[name])
        for m, g, walk in mine:
            best = optimum.get((name, m))
            title = f"m = {m}: run {g['run']} walked {g['distance']:g} mm"
            if best is not None:
                title += f" (exact optimum {best:g} mm)"
            strips.append(walk_strip(title, data.terrains[name], robot, walk, u_range, terrain))
        figures.append((name, Markup("".join(strips))))
    return figures, problems
