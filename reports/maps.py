"""Terrain maps, drawn as plain SVG (no matplotlib), and the drawing helpers the walk strips
(:mod:`reports.walks`) share with them.

A terrain from above in its own frame: obstacles coloured by class and side, with their ids
(placed where no label overlaps another, :class:`reports.labels.Placer`), both lanes, the start,
the heading and the six leg workspaces at the start. A terrain whose walk follows a curved path
(a ``kind: "path"`` LineString, ``docs/paths.md``) is drawn in world coordinates too: the path
with its arc length ``s`` marked every 100 mm, the lanes the classification wrote (curved along
it) and the workspaces mapped through the core's path frame (:func:`path_terrain`).

Each SVG carries a ``viewBox`` and an inline size (:func:`size_style`) so that it scales with
the page but never below :data:`MIN_SCALE` of its natural size (its figure scrolls instead);
text is :data:`FONT_PX` px at natural size. Strings from files are escaped with
``markupsafe.escape``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

from markupsafe import Markup, escape

from reports.labels import Placer, text_box
from terrainkit.robot import LEGS, Robot

if TYPE_CHECKING:
    from terrainkit.terrain import Terrain

__all__ = [
    "CATEGORY_COLOURS",
    "FONT_PX",
    "MIN_SCALE",
    "PAIR_COLOURS",
    "categories",
    "obstacle_category",
    "path_terrain",
    "size_style",
    "terrain_map",
    "thinned",
]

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

#: Smallest text in the figures at their natural size (px).
FONT_PX = 12
#: A figure shrinks with the page down to this share of its natural width, then scrolls.
MIN_SCALE = 0.7
#: Foothold colours by leg pair (front, middle, rear).
PAIR_COLOURS = ("#1b7837", "#7b3294", "#b35806")
_LANE_FILL = "#f3f0e6"
_LANE_EDGE = "#a89f80"
_FONT = 'font-family="system-ui, sans-serif"'
_PATH_COLOUR = "#000"
#: Arc length between two marks of ``s`` on a curved path (mm).
_S_MARKS = 100.0
#: Edges of a shape in the path frame are cut this short (mm) before they are mapped to the
#: world, so that a workspace follows the bend.
_SEGMENT = 2.0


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


def size_style(width: float) -> str:
    """The inline style of an SVG of natural width ``width`` px: natural size at most, shrinking
    with its box down to :data:`MIN_SCALE` of it."""
    return f"width:{width:.0f}px;max-width:100%;min-width:{width * MIN_SCALE:.0f}px;height:auto"


def _open(width: float, height: float, label: str) -> str:
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" role="img" aria-label="{escape(label)}" '
        f'viewBox="0 0 {width:.1f} {height:.1f}" width="{width:.0f}" height="{height:.0f}" '
        f'style="{size_style(width)}" {_FONT} font-size="{FONT_PX}">'
    )


def _rings(geometry: Mapping[str, Any]) -> list[list[list[float]]]:
    if geometry.get("type") == "Polygon":
        return [geometry["coordinates"][0]]
    if geometry.get("type") == "MultiPolygon":
        return [polygon[0] for polygon in geometry["coordinates"]]
    return []


def _start(document: Mapping[str, Any]) -> tuple[float, float, float]:
    """The start ``(x, y, heading in radians)`` of a classified terrain (origin, 0 if none)."""
    for feature in document.get("features", []):
        properties = feature.get("properties") or {}
        if properties.get("kind") == "start":
            x, y = (feature.get("geometry") or {}).get("coordinates", (0.0, 0.0))[:2]
            return float(x), float(y), math.radians(float(properties.get("heading", 0.0)))
    return 0.0, 0.0, 0.0


def _obstacles(document: Mapping[str, Any]) -> list[tuple[str, str, list[list[list[float]]]]]:
    """``(id, category, rings)`` of every obstacle feature."""
    found = []
    for feature in document.get("features", []):
        properties = feature.get("properties") or {}
        if properties.get("kind", "obstacle") in ("lane", "start", "path"):
            continue
        rings = _rings(feature.get("geometry") or {})
        if rings:
            found.append((str(feature.get("id", "")), obstacle_category(properties), rings))
    return found


def categories(document: Mapping[str, Any]) -> list[str]:
    """The legend entries of a classified terrain's obstacles, in :data:`CATEGORY_COLOURS`
    order."""
    used = {category for _, category, _ in _obstacles(document)}
    return [c for c in CATEGORY_COLOURS if c in used]


def _polygon(points: Iterable[tuple[float, float]], attributes: str) -> str:
    coordinates = " ".join(f"{x:.1f},{y:.1f}" for x, y in points)
    return f'<polygon points="{coordinates}" {attributes}/>'


def _ticks(lo: float, hi: float, step: float) -> list[float]:
    first = math.ceil(lo / step) * step
    return [first + k * step for k in range(int((hi - first) // step) + 1)]


def _robot(record: Mapping[str, Any] | None) -> Robot:
    """The study's robot (``study.json``'s record, as ``Robot.to_dict`` wrote it); the default
    robot when the study records none."""
    if not record:
        return Robot()
    from planner.study.results import robot_from_record

    return robot_from_record(record, "study.json: config.robot")


def _workspaces(robot: Mapping[str, Any] | None) -> list[tuple[str, float, float, float, float]]:
    """``(leg, u_rear, u_front, v_inner, v_outer)`` of each leg's workspace, trunk at u = 0, as
    the robot gives them (:meth:`terrainkit.robot.Robot.leg_workspace`)."""
    model = _robot(robot)
    out = []
    for leg in LEGS:
        rear, front = model.leg_workspace(leg)
        sign = 1.0 if leg.side == "left" else -1.0
        out.append((leg.name, rear, front, sign * model.inner, sign * model.outer))
    return out


def path_terrain(document: Mapping[str, Any]) -> Terrain | None:
    """The terrain of a classified copy whose walk follows a path (a ``kind: "path"``
    LineString), read by the core's reader so that the report maps ``(s, n)`` through the very
    frame the classification measured in; ``None`` for a straight walk (no path feature)."""
    features = document.get("features", [])
    if not any((f.get("properties") or {}).get("kind") == "path" for f in features):
        return None
    from terrainkit.io import load_terrain

    name = str((document.get("terrainkit") or {}).get("name", "terrain"))
    terrain = load_terrain(dict(document), name=name)
    return terrain if getattr(terrain, "path", None) is not None else None


def path_line(document: Mapping[str, Any]) -> list[tuple[float, float]]:
    """The vertices of a terrain's path feature, in its document's coordinates (none: ``[]``)."""
    for feature in document.get("features", []):
        if (feature.get("properties") or {}).get("kind") == "path":
            geometry = feature.get("geometry") or {}
            if geometry.get("type") == "LineString":
                return [(float(p[0]), float(p[1])) for p in geometry["coordinates"]]
    return []


def world_points(
    terrain: Terrain, points: Iterable[tuple[float, float]]
) -> list[tuple[float, float]]:
    """Points ``(s, n)`` of the terrain's path frame (``terrain.path``,
    :class:`terrainkit.path.PathFrame`) in the map's coordinates."""
    import numpy as np
    import shapely

    sn = np.array(list(points), dtype=float).reshape(-1, 2)
    world = terrain.to_map(shapely.points(terrain.path.to_world(sn)))
    return [(float(x), float(y)) for x, y in shapely.get_coordinates(world)]


def world_ring(
    terrain: Terrain, u0: float, u1: float, v0: float, v1: float
) -> list[tuple[float, float]]:
    """The box ``u0..u1`` x ``v0..v1`` of the path frame in the map's coordinates, its edges cut
    every :data:`_SEGMENT` mm so that it bends with the path."""
    import numpy as np
    import shapely

    box = shapely.box(min(u0, u1), min(v0, v1), max(u0, u1), max(v0, v1))
    ring = shapely.get_coordinates(shapely.segmentize(box, _SEGMENT))
    return world_points(terrain, map(tuple, np.asarray(ring)))


#: The largest distance (mm, in the figure's coordinates) a thinned outline strays from the
#: drawn one: a fifth of a pixel at the largest scale of a map (5 px/mm), a sixth in a strip.
THIN = 0.04


def thinned(ring: Iterable[Iterable[float]]) -> list[list[float]]:
    """A ring's positions with those dropped that lie within :data:`THIN` of the line through
    their neighbours (Douglas-Peucker, ``shapely.simplify``): a curved path's geometries are
    densified far below a pixel (``terrainkit.path.DENSIFY_ERROR``)."""
    import shapely

    points = [list(p[:2]) for p in ring]
    if len(points) < 5:
        return points
    line = shapely.simplify(shapely.LineString(points), THIN)
    return [list(p) for p in shapely.get_coordinates(line)]


def terrain_map(name: str, document: Mapping[str, Any], robot: Mapping[str, Any] | None) -> Markup:
    """A terrain from above in its own frame: obstacles with ids coloured by class and side, the
    lanes (dashed), the start (dot), the heading (arrow) and the leg workspaces at the start; on
    a curved path also the path (a line, ``s`` marked every :data:`_S_MARKS` mm), with the
    workspaces bent along it."""
    terrain = path_terrain(document)
    line = path_line(document) if terrain is not None else []
    if terrain is None:
        x0, y0, heading = _start(document)
        cos, sin = math.cos(heading), math.sin(heading)

        def frame(u: float, v: float) -> tuple[float, float]:
            return x0 + u * cos - v * sin, y0 + u * sin + v * cos

        spaces = [
            (leg, [frame(u, v) for u, v in ((a, c), (b, c), (b, d), (a, d))])
            for leg, a, b, c, d in _workspaces(robot)
        ]
    else:
        walking = terrain

        def frame(u: float, v: float) -> tuple[float, float]:
            return world_points(walking, [(u, v)])[0]

        x0, y0 = frame(0.0, 0.0)
        spaces = [(leg, world_ring(terrain, a, b, c, d)) for leg, a, b, c, d in _workspaces(robot)]

    obstacles = _obstacles(document)
    lanes = [
        ring
        for feature in document.get("features", [])
        if (feature.get("properties") or {}).get("kind") == "lane"
        for ring in _rings(feature.get("geometry") or {})
    ]
    if terrain is not None:  # bent outlines come densified far below a pixel: thin them
        obstacles = [(i, c, [thinned(r) for r in rings]) for i, c, rings in obstacles]
        lanes = _path_lanes(terrain, document, robot) or [thinned(ring) for ring in lanes]
    points = [tuple(p[:2]) for _, _, rings in obstacles for ring in rings for p in ring]
    points += line
    if terrain is not None:  # the s labels beside the path
        outer = _robot(robot).outer + 9
        marks = _marks(terrain)
        points += world_points(terrain, [(s, n) for s in marks for n in (-outer, outer)])
    points += [tuple(p[:2]) for ring in lanes for p in ring]
    points += [p for _, corners in spaces for p in corners] + [(x0, y0)]
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    xmin, xmax, ymin, ymax = min(xs) - 4, max(xs) + 4, min(ys) - 4, max(ys) + 10
    scale = max(2.0, min(5.0, 1000.0 / max(xmax - xmin, 1.0)))  # px per mm at natural size
    left, bottom, top = 52.0, 44.0, 8.0
    width = left + (xmax - xmin) * scale + 10
    height = top + (ymax - ymin) * scale + bottom

    def px(x: float, y: float) -> tuple[float, float]:
        return left + (x - xmin) * scale, top + (ymax - y) * scale

    parts = [_open(width, height, f"terrain {name} from above")]
    for ring in lanes:
        parts.append(
            _polygon(
                (px(*p[:2]) for p in ring),
                f'fill="{_LANE_FILL}" stroke="{_LANE_EDGE}" stroke-dasharray="5 3"',
            )
        )
    placer = Placer(FONT_PX)
    if terrain is not None:
        parts.extend(_path_marks(terrain, line, px, placer, float(_robot(robot).outer)))
    for _, category, rings in obstacles:
        colour = CATEGORY_COLOURS[category]
        for ring in rings:
            parts.append(
                _polygon(
                    (px(*p[:2]) for p in ring), f'fill="{colour}" stroke="#333" stroke-width="0.8"'
                )
            )
    for leg, corners in spaces:
        parts.append(
            _polygon(
                (px(*p) for p in corners),
                'fill="none" stroke="#222" stroke-width="1" stroke-dasharray="3 2"',
            )
        )
        cx, cy = px(*frame(*_centre(robot or {}, leg)))
        placer.block(text_box(leg, cx, cy + 4, FONT_PX))
        parts.append(
            f'<text x="{cx:.1f}" y="{cy + 4:.1f}" text-anchor="middle" fill="#222">{leg}</text>'
        )
    labels = []
    for ident, _, rings in sorted(obstacles, key=lambda o: -max(p[1] for r in o[2] for p in r)):
        ring = max(rings, key=len)
        cx = px(sum(p[0] for p in ring) / len(ring), 0)[0]
        above = px(0, max(p[1] for r in rings for p in r))[1] - 3
        below = px(0, min(p[1] for r in rings for p in r))[1] + FONT_PX + 1
        # above the obstacle, below it, then farther up or down: the first free place
        spot = placer.place(ident, [(cx, above), (cx, below), (cx, above - 13), (cx, below + 13)])
        x, y = spot if spot is not None else (cx, above)
        labels.append(
            f'<text class="obstacle-id" x="{x:.1f}" y="{y:.1f}" text-anchor="middle">'
            f"{escape(ident)}</text>"
        )
    sx, sy = px(x0, y0)
    ex, ey = px(*frame(24.0, 0.0))
    parts.append(
        f'<line x1="{sx:.1f}" y1="{sy:.1f}" x2="{ex:.1f}" y2="{ey:.1f}" stroke="#000" '
        'stroke-width="2"/>'
    )
    hx, hy = px(*frame(18.0, 4.0)), px(*frame(18.0, -4.0))
    parts.append(_polygon([(ex, ey), hx, hy], 'fill="#000"'))
    parts.append(f'<circle cx="{sx:.1f}" cy="{sy:.1f}" r="4" fill="#000"/>')
    parts.extend(labels)  # above the workspaces and the arrow
    parts.extend(_axes(xmin, xmax, ymin, ymax, px, "x [mm]", "y [mm]", width, height))
    parts.append("</svg>")
    return Markup("".join(parts))


def _marks(terrain: Terrain) -> list[float]:
    """The ``s`` marked along a path: every :data:`_S_MARKS` mm after the start, to its end."""
    length = float(terrain.path.length)
    return [k * _S_MARKS for k in range(1, int(length // _S_MARKS) + 1)]


def _path_lanes(
    terrain: Terrain, document: Mapping[str, Any], robot: Mapping[str, Any] | None
) -> list[list[tuple[float, float]]]:
    """Both lanes' path sections for the distance the copy was classified at, each one outline
    mapped from the path frame with its edges cut every :data:`_SEGMENT` mm (the
    classification's lane features are the same bands, densified to the frame's 1e-4 mm); none
    when the copy says no distance."""
    distance = (document.get("terrainkit") or {}).get("distance")
    if not isinstance(distance, int | float):
        return []
    model = _robot(robot)
    rear, front = model.reach
    return [
        world_ring(terrain, rear, front + float(distance), lo, hi)
        for lo, hi in ((model.inner, model.outer), (-model.outer, -model.inner))
    ]


def _path_marks(
    terrain: Terrain, line: list[tuple[float, float]], px: Any, placer: Placer, outer: float
) -> list[str]:
    """The path as a line, a tick across it every :data:`_S_MARKS` mm of ``s`` and each tick's
    ``s`` beside it, right of the path beyond the lanes (or left, where that is taken)."""

    coordinates = " ".join(f"{x:.1f},{y:.1f}" for x, y in (px(*p) for p in line))
    parts = [
        f'<polyline class="path" points="{coordinates}" fill="none" stroke="{_PATH_COLOUR}" '
        'stroke-width="1.4"/>'
    ]
    marks = _marks(terrain)
    ends = world_points(terrain, [(s, n) for s in marks for n in (-5.0, 5.0)])
    beside = world_points(terrain, [(s, n) for s in marks for n in (-outer - 9, outer + 9)])
    for k, s in enumerate(marks):
        (ax, ay), (bx, by) = px(*ends[2 * k]), px(*ends[2 * k + 1])
        parts.append(
            f'<line class="path-mark" x1="{ax:.1f}" y1="{ay:.1f}" x2="{bx:.1f}" y2="{by:.1f}" '
            f'stroke="{_PATH_COLOUR}" stroke-width="1.4"/>'
        )
        text = f"s {s:g}"
        spots = [px(*beside[2 * k]), px(*beside[2 * k + 1])]
        spot = placer.place(text, [(x, y + 4) for x, y in spots])
        if spot is not None:
            parts.append(
                f'<text class="path-s" x="{spot[0]:.1f}" y="{spot[1]:.1f}" '
                f'text-anchor="middle" fill="{_PATH_COLOUR}">{text}</text>'
            )
    return parts


def _centre(robot: Mapping[str, Any], leg: str) -> tuple[float, float]:
    _, a, b, c, d = next(w for w in _workspaces(robot) if w[0] == leg)
    return (a + b) / 2, (c + d) / 2


def _axes(
    xmin: float,
    xmax: float,
    ymin: float,
    ymax: float,
    px: Any,
    xlabel: str,
    ylabel: str | None,
    width: float,
    height: float,
) -> list[str]:
    """A frame with ticks every 20 or 50 mm and the axis labels."""
    x_lo, y_hi = px(xmin, ymax)
    x_hi, y_lo = px(xmax, ymin)
    parts = [
        f'<rect x="{x_lo:.1f}" y="{y_hi:.1f}" width="{x_hi - x_lo:.1f}" height="{y_lo - y_hi:.1f}" '
        'fill="none" stroke="#59636e" stroke-width="0.8"/>'
    ]
    step = 50.0 if xmax - xmin > 300 else 20.0
    for x in _ticks(xmin, xmax, step):
        tx = px(x, ymin)[0]
        parts.append(
            f'<line x1="{tx:.1f}" y1="{y_lo:.1f}" x2="{tx:.1f}" y2="{y_lo + 4:.1f}" '
            'stroke="#59636e"/>'
            f'<text x="{tx:.1f}" y="{y_lo + 17:.1f}" text-anchor="middle">{x:g}</text>'
        )
    parts.append(
        f'<text x="{(x_lo + x_hi) / 2:.1f}" y="{height - 6:.1f}" text-anchor="middle">'
        f"{escape(xlabel)}</text>"
    )
    if ylabel is not None:
        for y in _ticks(ymin, ymax, step):
            ty = px(xmin, y)[1]
            parts.append(
                f'<line x1="{x_lo - 4:.1f}" y1="{ty:.1f}" x2="{x_lo:.1f}" y2="{ty:.1f}" '
                f'stroke="#59636e"/><text x="{x_lo - 6:.1f}" y="{ty + 4:.1f}" '
                f'text-anchor="end">{y:g}</text>'
            )
        mid = (y_lo + y_hi) / 2
        parts.append(
            f'<text x="12" y="{mid:.1f}" text-anchor="middle" '
            f'transform="rotate(-90 12 {mid:.1f})">{escape(ylabel)}</text>'
        )
    return parts
