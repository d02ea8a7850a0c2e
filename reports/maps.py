"""Terrain maps and walks over them, drawn as plain SVG (no matplotlib).

Two pictures: a terrain from above in its own frame (obstacles coloured by class and side, with
their ids, both lanes, the start, the heading and the six leg workspaces at the start), and one
strip per best walk in the path frame (``u`` along the walking direction, ``v`` to the left, trunk
at ``u = 0`` at the start) with the footholds and the trunk after each action. Each SVG carries a
``viewBox`` and an inline size (:func:`size_style`) so that it scales with the page but never
below :data:`MIN_SCALE` of its natural size (its figure scrolls instead); text is
:data:`FONT_PX` px at natural size. Strings from files are escaped with ``markupsafe.escape``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from markupsafe import Markup, escape

from reports.feet import RecordedWalks, Walk
from terrainkit.robot import LEG_NAMES, LEGS, Robot

__all__ = [
    "CATEGORY_COLOURS",
    "FONT_PX",
    "MIN_SCALE",
    "PAIR_COLOURS",
    "categories",
    "obstacle_category",
    "size_style",
    "terrain_map",
    "walk_figures",
    "walk_strip",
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
_clips = itertools.count()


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
        if properties.get("kind", "obstacle") in ("lane", "start"):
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


def terrain_map(name: str, document: Mapping[str, Any], robot: Mapping[str, Any] | None) -> Markup:
    """A terrain from above in its own frame: obstacles with ids coloured by class and side, the
    lanes (dashed), the start (dot), the heading (arrow) and the leg workspaces at the start."""
    x0, y0, heading = _start(document)
    cos, sin = math.cos(heading), math.sin(heading)

    def frame(u: float, v: float) -> tuple[float, float]:
        return x0 + u * cos - v * sin, y0 + u * sin + v * cos

    obstacles = _obstacles(document)
    lanes = [
        ring
        for feature in document.get("features", [])
        if (feature.get("properties") or {}).get("kind") == "lane"
        for ring in _rings(feature.get("geometry") or {})
    ]
    spaces = [
        (leg, [frame(u, v) for u, v in ((a, c), (b, c), (b, d), (a, d))])
        for leg, a, b, c, d in _workspaces(robot)
    ]
    points = [tuple(p[:2]) for _, _, rings in obstacles for ring in rings for p in ring]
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
    labels = []
    for ident, category, rings in obstacles:
        colour = CATEGORY_COLOURS[category]
        for ring in rings:
            parts.append(
                _polygon(
                    (px(*p[:2]) for p in ring), f'fill="{colour}" stroke="#333" stroke-width="0.8"'
                )
            )
        ring = max(rings, key=len)
        cx = sum(p[0] for p in ring) / len(ring)
        labels.append(
            f'<text class="obstacle-id" x="{px(cx, 0)[0]:.1f}" '
            f'y="{px(0, max(p[1] for p in ring))[1] - 3:.1f}" text-anchor="middle">'
            f"{escape(ident)}</text>"
        )
    for leg, corners in spaces:
        parts.append(
            _polygon(
                (px(*p) for p in corners),
                'fill="none" stroke="#222" stroke-width="1" stroke-dasharray="3 2"',
            )
        )
        cx, cy = px(*frame(*_centre(robot or {}, leg)))
        parts.append(
            f'<text x="{cx:.1f}" y="{cy + 4:.1f}" text-anchor="middle" fill="#222">{leg}</text>'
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


def walk_strip(
    title: str,
    document: Mapping[str, Any],
    robot: Mapping[str, Any],
    walk: Walk,
    u_range: tuple[float, float],
) -> Markup:
    """One best walk over its terrain in the path frame: the obstacles, the lanes, every foothold
    of every leg (numbered by the action after which the foot stood there, 0 = the start), each
    swing as a line from take-off to landing, the trunk after each action and the leg workspaces
    at the end of the walk (dashed)."""
    x0, y0, heading = _start(document)
    cos, sin = math.cos(heading), math.sin(heading)
    outer = float(robot.get("outer", 50.0))
    inner = float(robot.get("inner", 20.0))
    umin, umax = u_range
    vmin, vmax = -outer - 4, outer + 4
    scale = 3.0
    left, top, bottom = 16.0, 24.0, 44.0
    width = left + (umax - umin) * scale + 16
    height = top + (vmax - vmin) * scale + bottom

    def px(u: float, v: float) -> tuple[float, float]:
        return left + (u - umin) * scale, top + (vmax - v) * scale

    def path_frame(x: float, y: float) -> tuple[float, float]:
        dx, dy = x - x0, y - y0
        return dx * cos + dy * sin, -dx * sin + dy * cos

    clip = f"walk-clip-{next(_clips)}"
    parts = [
        _open(width, height, title).replace("<svg ", '<svg class="walk" ', 1),
        f'<text x="{left:.1f}" y="16" font-weight="600">{escape(title)}</text>',
        f'<clipPath id="{clip}"><rect x="{left}" y="{top}" width="{(umax - umin) * scale:.1f}" '
        f'height="{(vmax - vmin) * scale:.1f}"/></clipPath><g clip-path="url(#{clip})">',
    ]
    for sign in (1.0, -1.0):
        (ax, ay), (bx, by) = px(umin, sign * outer), px(umax, sign * inner)
        parts.append(
            f'<rect x="{min(ax, bx):.1f}" y="{min(ay, by):.1f}" width="{abs(bx - ax):.1f}" '
            f'height="{abs(by - ay):.1f}" fill="{_LANE_FILL}"/>'
        )
    for _, category, rings in _obstacles(document):
        for ring in rings:
            parts.append(
                _polygon(
                    (px(*path_frame(*p[:2])) for p in ring),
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
    parts.extend(_trunk(walk, px))
    parts.extend(_footholds(walk, robot, px))
    parts.extend(
        _axes(umin, umax, vmin, vmax, px, "u [mm] along the walking direction", None, width, height)
    )
    parts.append("</svg>")
    return Markup("".join(parts))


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


def _trunk(walk: Walk, px: Any) -> list[str]:
    parts = []
    (ax, ay), (bx, by) = px(walk.trunk[0], 0.0), px(walk.trunk[-1], 0.0)
    parts.append(
        f'<line x1="{ax:.1f}" y1="{ay:.1f}" x2="{bx:.1f}" y2="{by:.1f}" stroke="#222" '
        'stroke-width="2"/>'
    )
    for j, (u, text) in enumerate(_labels([(u, k) for k, u in enumerate(walk.trunk)])):
        x, y = px(u, 0.0)
        # neighbouring labels alternate below and above the trunk line, so close ones do not meet
        y_text = y + 20 if j % 2 == 0 else y - 11
        parts.append(
            f'<rect class="trunk" x="{x - 3:.1f}" y="{y - 6:.1f}" width="6" height="12" '
            'fill="#222"/>'
            f'<text x="{x:.1f}" y="{y_text:.1f}" text-anchor="middle">{text}</text>'
        )
    return parts


def _footholds(walk: Walk, robot: Mapping[str, Any], px: Any) -> list[str]:
    parts = []
    for i, leg in enumerate(LEG_NAMES):
        colour = PAIR_COLOURS[int(leg[1]) - 1]
        v = _row(robot, leg)
        stood = [(walk.feet[0][i], 0)]
        for k in range(1, len(walk.feet)):
            if leg in walk.swung[k]:
                (ax, ay), (bx, by) = px(walk.feet[k - 1][i], v), px(walk.feet[k][i], v)
                parts.append(
                    f'<line x1="{ax:.1f}" y1="{ay:.1f}" x2="{bx:.1f}" y2="{by:.1f}" '
                    f'stroke="{colour}" stroke-width="1.2"/>'
                )
                stood.append((walk.feet[k][i], k))
        x_end, y_end = px(walk.feet[-1][i], v)
        x_leg = px(walk.feet[0][i], v)[0]
        parts.append(
            f'<text x="{x_leg - 7:.1f}" y="{y_end + 4:.1f}" text-anchor="end" fill="{colour}" '
            f'font-weight="600">{leg}</text>'
        )
        for j, (u, text) in enumerate(_labels(stood)):
            x, y = px(u, v)
            y_text = y - 6 if j % 2 == 0 else y + 15  # alternate above and below the dots
            parts.append(
                f'<circle class="foothold" cx="{x:.1f}" cy="{y:.1f}" r="3.5" fill="{colour}"/>'
                f'<text x="{x:.1f}" y="{y_text:.1f}" text-anchor="middle">{text}</text>'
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
    recorded = RecordedWalks(data.folder) if recorded is None else recorded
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
        for m, g, walk in mine:
            best = optimum.get((name, m))
            title = f"m = {m}: run {g['run']} walked {g['distance']:g} mm"
            if best is not None:
                title += f" (exact optimum {best:g} mm)"
            strips.append(walk_strip(title, data.terrains[name], robot, walk, u_range))
        figures.append((name, Markup("".join(strips))))
    return figures, problems
