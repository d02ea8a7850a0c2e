"""Terrains of a chosen complexity: exactly the requested counts, walkable, random under a seed.

A generated terrain starts at the origin with heading 0 (so the walking frame is the map frame:
u = x, v = y) and carries its distance D in the start feature. Obstacles are laid out per side as
intervals of the along-track coordinate u, in the *grown* space the classification measures
(obstacle plus ``foot_clearance`` on each side), and then drawn as polygons inside the lane:

- every obstacle lies wholly inside the path section ``[reach_rear, reach_front + D]`` and wholly
  inside its lane, so its class is decided by the length drawn for it;
- the start pose is free: no obstacle comes within ``min_gap / 2`` of a foot at the rear of its leg
  workspace (u = centre - max_step / 2);
- small obstacles are at least ``min_gap = max_step / 4`` apart, so a foot can stand between them;
- a large obstacle has at least ``max_step`` of free ground before and after it in its lane, and
  no large obstacle on the other side closer than ``max_step`` along u, which is exactly the
  condition for no leg pair ever having large obstacles in both of its workspaces (no
  opposite-workspace violation);
- no two legs can deadlock: a foot stopped behind an obstacle holds the trunk back, and no other
  leg may need the trunk further on to cross its own obstacle at the same time (see
  :func:`_deadlocks`); and every obstacle stays crossable within ``max_crossing`` on a walking
  model's 1 mm grid (lengths up to ``max_crossing - 2 mm``, when the robot leaves that room).

Every candidate is then classified with :func:`terrainkit.classify.classify` exactly as it will be
written (after the JSON round trip); a candidate that does not classify to the requested counts,
passable, with a free start, is discarded and another layout is drawn under the same random stream.

The module is longer than most (about 650 lines) because layout, drawing and verification share
one set of limits (``_Limits``) and one random stream; split up they would pass both around.

Examples
--------
>>> from terrainkit.generate import generate_terrain
>>> data = generate_terrain(small_left=2, large_right=1, distance=60, seed=1)
>>> data["type"], len(data["features"])
('FeatureCollection', 4)
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import shapely
from shapely.geometry import MultiPoint, MultiPolygon, Polygon
from shapely.geometry.polygon import orient

from terrainkit import _validation
from terrainkit.classify import survey
from terrainkit.errors import ParameterError
from terrainkit.frame import LOCAL
from terrainkit.io import load_terrain
from terrainkit.robot import Robot, default_robot

__all__ = [
    "COUNT_KEYS",
    "SHAPES",
    "Layout",
    "Placed",
    "dumps_terrain",
    "generate_terrain",
    "generate_terrains",
    "plan_layout",
]

#: The four requested counts, in the paper's order (Table 2).
COUNT_KEYS: tuple[str, ...] = ("small_left", "large_left", "small_right", "large_right")

#: Shape families of ``--shapes``: axis-aligned rectangles, random convex polygons, or anything
#: (convex, star-shaped non-convex, with a hole, or a MultiPolygon whose parts overlap along u).
SHAPES: tuple[str, ...] = ("rect", "convex", "any")

Shape = Literal["rect", "convex", "any"]

_MAX_ATTEMPTS = 200
#: Grid (mm) of the walking models the terrains must be walkable by (the planner's default).
_GRID = 1.0


@dataclass(frozen=True)
class Placed:
    """One obstacle of a layout: its side, class and grown along-track interval ``[start, end]``."""

    side: str
    kind: str  # "small" | "large"
    start: float
    end: float

    @property
    def length(self) -> float:
        """Grown along-track length (what the classification measures)."""
        return self.end - self.start


@dataclass(frozen=True)
class Layout:
    """The along-track plan of a generated terrain, before shapes are drawn."""

    distance: float
    obstacles: tuple[Placed, ...]


@dataclass(frozen=True)
class _Limits:
    """Derived geometry of a request: lengths, gaps and the placement domain."""

    robot: Robot
    distance: float
    section: tuple[float, float]
    feet: tuple[float, ...]
    min_gap: float
    foot_margin: float
    large_gap: float
    small_length: tuple[float, float]
    large_length: tuple[float, float]
    decimals: int
    walk_margin: float


def _limits(robot: Robot, distance: float) -> _Limits:
    s, lmax, c = robot.max_step, robot.max_crossing, robot.foot_clearance
    rear, front = robot.reach
    # Keep every drawn length this far from a class boundary, so rounding never changes a class.
    tol = min(0.02 * s, (lmax - s) / 10)
    min_gap = s / 4
    base = 2 * c + 0.05 * s  # a drawn polygon keeps a positive size once the clearance is taken off
    # A walking model on a grid loses up to a grid step at each end of an obstacle (the foot
    # takes off a step before it and lands a step after it): keep every obstacle crossable in
    # max_crossing with that slack, for grids up to _GRID mm.
    slack = 2 * _GRID + tol
    if lmax - slack <= s + 2 * tol:  # no room for that slack: walkability is not guaranteed
        slack = (lmax - s) / 3
    small = (max(0.25 * s, base), min(s - tol, lmax - slack))
    large = (max(s + tol, base), lmax - slack)
    if small[0] >= small[1]:
        raise ParameterError(
            f"cannot draw small obstacles for robot {robot.name!r}: with foot_clearance "
            f"{c:g} every obstacle grows by {2 * c:g} mm along the path, which leaves no length "
            f"<= max_step ({s:g})",
            parameter="robot",
        )
    if large[0] >= large[1]:
        raise ParameterError(
            f"cannot draw large obstacles for robot {robot.name!r}: with foot_clearance {c:g} "
            f"no obstacle can measure in (max_step, max_crossing] = ({s:g}, {lmax:g}]",
            parameter="robot",
        )
    decimals = max(3, math.ceil(-math.log10(s)) + 5)
    feet = tuple(sorted(center - s / 2 for center in robot.centers))
    return _Limits(
        robot=robot,
        distance=distance,
        section=(rear, front + distance),
        feet=feet,
        min_gap=min_gap,
        foot_margin=min_gap / 2,
        large_gap=s * 1.01 + 10.0**-decimals * 4,
        small_length=small,
        large_length=large,
        decimals=decimals,
        walk_margin=min(2.5 * _GRID, s / 4),
    )


#: What a requested count may be: a number of obstacles.
_COUNT = _validation.Integral(0)
_COUNT_OR_RANGE = _validation.Custom(
    lambda value: (
        _COUNT.accepts(value)
        or (
            isinstance(value, tuple)
            and len(value) == 2
            and all(map(_COUNT.accepts, value))
            and value[0] <= value[1]
        )
    ),
    f"{_COUNT} or a range (lo, hi) of them with lo <= hi",
)
_SEED = _validation.Custom(
    lambda value: (
        _validation.SHARED["seed"].accepts(value)
        or isinstance(value, np.random.Generator | np.random.SeedSequence)
    ),
    f"{_validation.SHARED['seed']}, a numpy.random.Generator or a numpy.random.SeedSequence",
)


_ROBOT = _validation.NoneOr(_validation.Instance(Robot))
_SHAPES = _validation.Options(SHAPES)
_COUNTS = _validation.Custom(
    lambda value: value is None or (isinstance(value, Mapping) and set(value) <= set(COUNT_KEYS)),
    "None or a mapping with keys among {" + ", ".join(repr(k) for k in COUNT_KEYS) + "}",
)
_SEEDS = _validation.Custom(
    lambda value: (
        _validation.SHARED["seed"].accepts(value) or isinstance(value, np.random.SeedSequence)
    ),
    f"{_validation.SHARED['seed']} or a numpy.random.SeedSequence",
)


def _check_counts(owner: str, counts: Mapping[str, int], distance: object) -> float:
    for key in COUNT_KEYS:
        _validation.check(owner, key, counts[key], _COUNT)
    _validation.check(owner, "distance", distance, _validation.SHARED["distance"])
    return float(distance)  # type: ignore[arg-type]


def _room_needed(n_small: int, n_large: int, lim: _Limits) -> float:
    """A lower bound of the along-track room that the obstacles of one side need."""
    n = n_small + n_large
    if n == 0:
        return 0.0
    # Gaps next to a large obstacle need max_step of free ground, the others a foot's gap; the
    # fewest large-adjacent gaps come from putting the large obstacles side by side at one end.
    large_gaps = (n_large if n_small else n_large - 1) if n_large else 0
    small_gaps = n - 1 - large_gaps
    return (
        n_small * lim.small_length[0]
        + n_large * lim.large_length[0]
        + small_gaps * lim.min_gap
        + large_gaps * lim.large_gap
        + lim.foot_margin
    )


def _refuse_impossible(counts: Mapping[str, int], lim: _Limits) -> None:
    s = lim.robot.max_step
    available = lim.section[1] - lim.section[0]
    for side in ("left", "right"):
        n_small, n_large = counts[f"small_{side}"], counts[f"large_{side}"]
        needed = _room_needed(n_small, n_large, lim)
        if needed > available:
            raise ParameterError(
                f"cannot fit {n_small} small and {n_large} large obstacles on the {side} side "
                f"within distance {lim.distance:g}: the path section u in "
                f"[{lim.section[0]:g}, {lim.section[1]:g}] is {available:g} mm long, but they "
                f"need at least {needed:g} mm (each obstacle needs its length - small >= "
                f"{lim.small_length[0]:g}, large > max_step {s:g} - plus a free gap for a foot: "
                f">= {lim.min_gap:g} between small obstacles, >= max_step {s:g} before and after "
                f"a large one); use a longer --distance or fewer obstacles"
            )
    n_large = counts["large_left"] + counts["large_right"]
    if counts["large_left"] and counts["large_right"]:
        needed = n_large * lim.large_length[0] + (n_large - 1) * lim.large_gap + lim.foot_margin
        if needed > available:
            raise ParameterError(
                f"cannot fit {counts['large_left']} large obstacles on the left and "
                f"{counts['large_right']} on the right within distance {lim.distance:g}: no "
                f"two large obstacles on opposite sides may share a leg pair's workspace window, "
                f"so they need more than max_step ({s:g}) between them along the path - at least "
                f"{needed:g} mm of the {available:g} mm section; use a longer --distance or "
                f"fewer large obstacles"
            )


def _free_segments(
    lo: float, hi: float, forbidden: list[tuple[float, float]]
) -> list[tuple[float, float]]:
    """``[lo, hi]`` minus the open intervals ``forbidden``, as closed segments."""
    segments = [(lo, hi)] if hi >= lo else []
    for f_lo, f_hi in forbidden:
        cut: list[tuple[float, float]] = []
        for a, b in segments:
            if f_hi <= a or f_lo >= b:
                cut.append((a, b))
                continue
            if f_lo > a:
                cut.append((a, f_lo))
            if f_hi < b:
                cut.append((f_hi, b))
        segments = cut
    return [(a, b) for a, b in segments if b >= a]


def _place_one(
    side: str,
    kind: str,
    length: float,
    placed: list[Placed],
    lim: _Limits,
    rng: np.random.Generator,
    pack: bool,
) -> Placed | None:
    lo, hi = lim.section[0] + lim.foot_margin, lim.section[1] - length
    forbidden = [(f - lim.foot_margin - length, f + lim.foot_margin) for f in lim.feet]
    for other in placed:
        if other.side == side:
            gap = lim.large_gap if "large" in (kind, other.kind) else lim.min_gap
        elif kind == "large" and other.kind == "large":
            gap = lim.large_gap
        else:
            continue
        forbidden.append((other.start - gap - length, other.end + gap))
    forbidden += _deadlocks(side, length, placed, lim)
    # Open forbidden intervals leave their end points allowed; nudge them inwards a hair so that
    # rounding the written coordinates can never bring two intervals into contact.
    eps = 10.0**-lim.decimals * 4
    forbidden = [(a - eps, b + eps) for a, b in forbidden]
    segments = _free_segments(lo, hi, forbidden)
    if not segments:
        return None
    if pack:  # first fit, with a little jitter inside the first free segment
        a, b = segments[0]
        start = a + (b - a) * rng.uniform(0, 0.1)
    else:
        widths = np.array([b - a for a, b in segments])
        if widths.sum() <= 0:
            a, _ = segments[int(rng.integers(len(segments)))]
            start = a
        else:
            k = int(rng.choice(len(segments), p=widths / widths.sum()))
            a, b = segments[k]
            start = rng.uniform(a, b)
    return Placed(side, kind, float(start), float(start + length))


def _deadlocks(
    side: str, length: float, placed: list[Placed], lim: _Limits
) -> list[tuple[float, float]]:
    """Starts of a new obstacle that would let two legs wait for each other for ever.

    A foot stopped behind an obstacle ``[p, q]`` holds the trunk at ``T <= p - a`` (``a``, ``b``:
    the rear and front of its workspace relative to the trunk) and can only swing over it while
    the trunk reaches ``T >= q - b``. Two legs that do not swing together deadlock when each
    needs the trunk beyond where the other holds it: ``lo_j < hi_i`` and ``lo_i < hi_j`` for
    their windows ``(lo, hi) = (p - a, q - b)``. ``walk_margin`` allows for the walking model's
    grid. Pairs of legs of one side, or of one pair, never swing together; others may, but this
    does not count on it.
    """
    s, delta = lim.robot.max_step, lim.walk_margin
    rears = [c - s / 2 for c in lim.robot.centers]
    forbidden = []
    for other in placed:
        for i, rear_i in enumerate(rears):
            if other.start <= rear_i:
                continue  # that foot starts ahead of the obstacle: it never has to cross it
            lo_i, hi_i = other.start - rear_i, other.end - (rear_i + s)
            for j, rear_j in enumerate(rears):
                if other.side == side and i == j:
                    continue  # one leg crosses its obstacles one after the other
                lo = max(lo_i - length + rear_j + s - delta, rear_j)
                hi = hi_i + rear_j + delta
                if hi > lo:
                    forbidden.append((lo, hi))
    return forbidden


def plan_layout(
    counts: Mapping[str, int],
    robot: Robot,
    distance: float,
    rng: np.random.Generator,
    *,
    pack: float = 0.0,
) -> Layout | None:
    """Draw one along-track layout of the requested obstacles, or ``None`` if this draw got stuck.

    Parameters
    ----------
    counts
        ``small_left``, ``large_left``, ``small_right``, ``large_right``.
    robot, distance
        The robot and the walked distance D the counts are for.
    rng
        The random stream; the same stream gives the same layout.
    pack
        Probability of placing an obstacle first-fit instead of uniformly (dense requests).
    """
    lim = _limits(robot, distance)
    todo = [(side, kind) for key in COUNT_KEYS for side, kind in [_side_kind(key)] * counts[key]]
    order = rng.permutation(len(todo))
    # Large obstacles are the most constrained: place them first.
    items = sorted((todo[i] for i in order), key=lambda item: item[1] != "large")
    placed: list[Placed] = []
    for side, kind in items:
        lo, hi = lim.small_length if kind == "small" else lim.large_length
        # Dense requests: the more packing is asked for, the closer the lengths stay to the minimum.
        length = float(rng.uniform(lo, hi - (hi - lo) * 0.9 * pack))
        item = _place_one(side, kind, length, placed, lim, rng, pack=bool(rng.random() < pack))
        if item is None:
            return None
        placed.append(item)
    return Layout(distance, tuple(sorted(placed, key=lambda p: (p.start, p.side))))


def _side_kind(key: str) -> tuple[str, str]:
    kind, side = key.split("_")
    return side, kind


def _band(side: str, robot: Robot, rng: np.random.Generator) -> tuple[float, float]:
    """A random band ``(v0, v1)`` of v inside the side's lane."""
    margin = 0.02 * (robot.outer - robot.inner)
    lo, hi = robot.inner + margin, robot.outer - margin
    width = (hi - lo) * rng.uniform(0.25, 0.9)
    v0 = rng.uniform(lo, hi - width)
    v0, v1 = v0, v0 + width
    if side == "right":
        v0, v1 = -v1, -v0
    return float(v0), float(v1)


def _rect(u0: float, u1: float, v0: float, v1: float) -> Polygon:
    return Polygon([(u0, v0), (u1, v0), (u1, v1), (u0, v1)])


def _convex(u0: float, u1: float, v0: float, v1: float, rng: np.random.Generator) -> Polygon:
    k = int(rng.integers(2, 7))
    points = [(u0, rng.uniform(v0, v1)), (u1, rng.uniform(v0, v1))]
    points += list(zip(rng.uniform(u0, u1, k), rng.uniform(v0, v1, k), strict=True))
    # Two points on the band's lower and upper edge keep the polygon from collapsing to a sliver.
    points += [(rng.uniform(u0, u1), v0), (rng.uniform(u0, u1), v1)]
    hull = MultiPoint(points).convex_hull
    return hull if isinstance(hull, Polygon) and hull.area > 0 else _rect(u0, u1, v0, v1)


def _star(u0: float, u1: float, v0: float, v1: float, rng: np.random.Generator) -> Polygon:
    """A star-shaped (generally non-convex) polygon stretched to the box: simple by construction."""
    n = int(rng.integers(5, 11))
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    radii = rng.uniform(0.35, 1.0, n)
    x, y = radii * np.cos(angles), radii * np.sin(angles)
    if np.ptp(x) <= 0 or np.ptp(y) <= 0:
        return _rect(u0, u1, v0, v1)
    us = u0 + (x - x.min()) / np.ptp(x) * (u1 - u0)
    vs = v0 + (y - y.min()) / np.ptp(y) * (v1 - v0)
    poly = Polygon(list(zip(us, vs, strict=True)))
    return poly if poly.is_valid and poly.area > 0 else _rect(u0, u1, v0, v1)


def _shape(
    u0: float, u1: float, v0: float, v1: float, shapes: str, rng: np.random.Generator
) -> Polygon | MultiPolygon:
    if shapes == "rect":
        return _rect(u0, u1, v0, v1)
    if shapes == "convex":
        return _convex(u0, u1, v0, v1, rng)
    family = rng.choice(
        ["rect", "convex", "star", "hole", "multi"], p=[0.15, 0.25, 0.3, 0.15, 0.15]
    )
    if family == "rect":
        return _rect(u0, u1, v0, v1)
    if family == "convex":
        return _convex(u0, u1, v0, v1, rng)
    if family == "star":
        return _star(u0, u1, v0, v1, rng)
    if family == "hole":
        outer = _convex(u0, u1, v0, v1, rng)
        hole = shapely.affinity.scale(outer, 0.4, 0.4, origin=outer.centroid)
        return Polygon(outer.exterior.coords, [hole.exterior.coords])
    # Two parts, one above the other, whose along-track extents overlap: one interval for the side.
    length = u1 - u0
    split_hi = u0 + length * rng.uniform(0.55, 0.9)
    split_lo = u0 + length * rng.uniform(0.1, 0.45)
    mid, gap = (v0 + v1) / 2, (v1 - v0) * 0.1
    return MultiPolygon(
        [_convex(u0, split_hi, v0, mid - gap, rng), _convex(split_lo, u1, mid + gap, v1, rng)]
    )


def _rounded(coords: Any, decimals: int) -> Any:
    if isinstance(coords, tuple | list) and coords and isinstance(coords[0], int | float):
        return [round(float(x), decimals) + 0.0 for x in coords[:2]]
    return [_rounded(c, decimals) for c in coords]


def _geometry_json(geom: Polygon | MultiPolygon, decimals: int) -> dict[str, Any]:
    if isinstance(geom, MultiPolygon):
        geom = MultiPolygon([orient(part, 1.0) for part in geom.geoms])
    else:
        geom = orient(geom, 1.0)  # RFC 7946: exterior rings counter-clockwise
    mapping = shapely.geometry.mapping(geom)
    return {"type": mapping["type"], "coordinates": _rounded(mapping["coordinates"], decimals)}


def _draw(
    layout: Layout, robot: Robot, shapes: str, rng: np.random.Generator, lim: _Limits
) -> dict[str, Any]:
    c = robot.foot_clearance
    features: list[dict[str, Any]] = [
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
            "properties": {"kind": "start", "heading": 0.0, "distance": layout.distance},
        }
    ]
    for number, item in enumerate(layout.obstacles, start=1):
        v0, v1 = _band(item.side, robot, rng)
        geom = _shape(item.start + c, item.end - c, v0, v1, shapes, rng)
        features.append(
            {
                "type": "Feature",
                "id": f"rock-{number}",
                "geometry": _geometry_json(geom, lim.decimals),
                "properties": {
                    "kind": "obstacle",
                    "height": round(float(rng.uniform(2.0, 30.0)), 1),
                },
            }
        )
    # local millimetres, said so that GDAL and geopandas do not read them as degrees
    return {"type": "FeatureCollection", **LOCAL.members(), "features": features}


def dumps_terrain(data: Mapping[str, Any]) -> str:
    """Serialize a terrain: one feature per line, stable key order (same terrain, same bytes)."""
    head = {key: value for key, value in data.items() if key != "features"}
    lines = [json.dumps(feature, allow_nan=False) for feature in data["features"]]
    body = ",\n".join(lines)
    prefix = json.dumps(head, allow_nan=False)[:-1]
    sep = ", " if head else ""
    return f'{prefix}{sep}"features": [\n{body}\n]}}\n'


def _as_rng(seed: int | np.random.Generator | np.random.SeedSequence | None) -> np.random.Generator:
    _validation.check("generate_terrain", "seed", seed, _SEED)
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def generate_terrain(
    robot: Robot | None = None,
    *,
    small_left: int = 0,
    large_left: int = 0,
    small_right: int = 0,
    large_right: int = 0,
    distance: float = 140.0,
    seed: int | np.random.Generator | np.random.SeedSequence | None = None,
    shapes: Shape = "any",
) -> dict[str, Any]:
    """A terrain (GeoJSON dict) that classifies at ``distance`` to exactly the requested counts.

    The terrain is passable, has no opposite-workspace violation and a free start pose, and is
    verified with :func:`terrainkit.classify.classify` before it is returned.

    Parameters
    ----------
    robot
        The robot the counts are for (default: the bundled default robot).
    small_left, large_left, small_right, large_right
        The requested counts (Table 2 of the paper).
    distance
        The walked distance D [mm]; written as the start feature's ``distance``.
    seed
        Seed (int), ``numpy.random.Generator`` or ``SeedSequence``; the same seed gives the same
        terrain, byte for byte once written with :func:`dumps_terrain`.
    shapes
        ``"rect"``, ``"convex"`` or ``"any"`` (also non-convex polygons, holes, MultiPolygons).

    Raises
    ------
    ParameterError
        A bad parameter, or a request that cannot be met (too many obstacles for the distance),
        with the reason.

    Examples
    --------
    >>> data = generate_terrain(small_left=1, small_right=1, distance=20, seed=7, shapes="rect")
    >>> [f["properties"]["kind"] for f in data["features"]]
    ['start', 'obstacle', 'obstacle']
    """
    _validation.check("generate_terrain", "robot", robot, _ROBOT)
    robot = default_robot() if robot is None else robot
    counts = {
        "small_left": small_left,
        "large_left": large_left,
        "small_right": small_right,
        "large_right": large_right,
    }
    distance = _check_counts("generate_terrain", counts, distance)
    _validation.check("generate_terrain", "shapes", shapes, _SHAPES)
    rng = _as_rng(seed)
    lim = _limits(robot, distance)
    _refuse_impossible(counts, lim)
    for attempt in range(_MAX_ATTEMPTS):
        layout = plan_layout(counts, robot, distance, rng, pack=attempt / _MAX_ATTEMPTS)
        if layout is None:
            continue
        data = json.loads(dumps_terrain(_draw(layout, robot, shapes, rng, lim)))
        if _verify(data, robot, counts, distance):
            return data
    n = sum(counts.values())
    raise ParameterError(
        f"could not place {n} obstacles ({', '.join(f'{k} {v}' for k, v in counts.items())}) "
        f"within distance {distance:g} in {_MAX_ATTEMPTS} attempts: the request is close to the "
        f"limit of the along-track room (each obstacle needs its length plus a free gap for a "
        f"foot, a large one max_step of free ground on both sides); use a longer --distance or "
        f"fewer obstacles"
    )


def _verify(data: dict[str, Any], robot: Robot, counts: Mapping[str, int], distance: float) -> bool:
    """Classify the candidate with the real method; True when it is exactly what was asked for."""
    terrain = load_terrain(data, name="<generated>")
    measured = survey(terrain, robot)
    result = measured.classify(distance)
    got = result.counts
    if any(got[key] != counts[key] for key in COUNT_KEYS):
        return False
    if got["impassable_left"] or got["impassable_right"] or not result.passable:
        return False
    if result.violations:
        return False
    return not measured.start_conflicts


def generate_terrains(
    count: int,
    robot: Robot | None = None,
    *,
    counts: Mapping[str, int | tuple[int, int]] | None = None,
    distance: float = 140.0,
    seed: int | np.random.SeedSequence | None = None,
    shapes: Shape = "any",
) -> Iterator[dict[str, Any]]:
    """``count`` terrains, each from its own child seed of ``seed`` (reproducible one by one).

    A count given as ``(lo, hi)`` is drawn uniformly from ``lo..hi`` (inclusive) per terrain, for
    datasets that span many complexities.

    Examples
    --------
    >>> terrains = list(generate_terrains(3, counts={"small_left": (0, 2)}, distance=40, seed=3))
    >>> len(terrains)
    3
    """
    owner = "generate_terrains"
    _validation.check(owner, "count", count, _validation.Integral(1))
    _validation.check(owner, "robot", robot, _ROBOT)
    _validation.check(owner, "counts", counts, _COUNTS)
    _validation.check(owner, "seed", seed, _SEEDS)
    _validation.check(owner, "shapes", shapes, _SHAPES)
    robot = default_robot() if robot is None else robot
    wanted: dict[str, int | tuple[int, int]] = dict.fromkeys(COUNT_KEYS, 0)
    for key, value in (counts or {}).items():
        _validation.check(owner, key, value, _COUNT_OR_RANGE)
        wanted[key] = value
    # Refuse up front when even the largest draw cannot fit, instead of failing half-way.
    largest = {k: v[1] if isinstance(v, tuple) else v for k, v in wanted.items()}
    _refuse_impossible(largest, _limits(robot, _check_counts(owner, largest, distance)))
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    for _ in range(count):
        # One child at a time: the same children as root.spawn(count), without allocating
        # them all before the first terrain (count may be 10**8).
        (child,) = root.spawn(1)
        rng = np.random.default_rng(child)
        drawn = {
            key: int(rng.integers(value[0], value[1] + 1)) if isinstance(value, tuple) else value
            for key, value in wanted.items()
        }
        yield generate_terrain(robot, distance=distance, seed=rng, shapes=shapes, **drawn)
