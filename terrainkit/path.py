"""A curved walking path and its curvilinear frame: ``s`` along the path, ``n`` to its left.

A map may hold one LineString feature of kind ``path`` (or ``--path FILE``): the walk starts at
its first vertex, heading along its first segment, and follows it. :class:`PathFrame` maps
world millimetres to ``(s, n)`` and back, so the method (:mod:`terrainkit.lanes`), the walking
model and the planner run in ``(s, n)`` exactly as they run in ``(u, v)`` on a straight walk.

Corners. Each segment ``k`` of the polyline owns a trapezoid bounded by the *bisector lines* of
its two vertices: at vertex ``j`` the miter vector ``M_j = (N_{j-1} + N_j) / (1 + N_{j-1}.N_j)``
(``N`` the segments' left normals; ``M_j.N = 1`` for both neighbours). A point of segment ``k``'s
trapezoid has ``n`` = its signed distance from the segment's line (exact: the offset lines are
parallel to the segment) and ``s = S_k + t L_k``, ``t`` its fraction along the offset segment at
that ``n``, which runs from ``Q_k + n M_k`` to ``Q_{k+1} + n M_{k+1}``. The offset segment has
length ``L_k + n c_k`` (``c_k = (M_{k+1} - M_k).T_k``): the frame folds where that is 0, so it is
valid out to ``|n| < min L_k / |c_k|`` (:attr:`PathFrame.max_offset`), the *implied radius* of
the polyline. An arc of radius ``r`` drawn as short chords has implied radius ``r``; a sharp
corner between segments longer than ``w tan(turn / 2)`` is valid out to ``w``. Refused: a path
whose implied radius does not exceed the workspaces' outer edge, or whose band of that width
comes back over itself (:meth:`PathFrame.check`).

The path is extended by :data:`EXTENSION` mm straight behind its first vertex and beyond its
last, for the workspaces behind the start and ahead of the end. Straight segments map affinely;
within a bent segment's trapezoid a straight world edge maps to a curve of curvature at most
about ``1 / (radius - |n|)``, so mapped geometries are first densified to :func:`step_for`,
which keeps every length within :data:`DENSIFY_ERROR` mm (a tenth of the method's tolerance).
See ``docs/terrain-format.md`` (Paths).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import shapely

__all__ = ["DENSIFY_ERROR", "EXTENSION", "PathFrame", "path_problem"]

#: How far (mm) the frame runs straight on behind the path's first vertex and past its last.
EXTENSION = 10_000.0
#: The largest half-width (mm) of the band the frame maps; nothing farther from the path is in
#: any lane (a robot's outer workspace edge must be closer).
MAX_HALF_WIDTH = 1_000.0
#: The largest error (mm) densifying allows a mapped edge (a tenth of the method's tolerance).
DENSIFY_ERROR = 1e-4
#: The method's tolerance (terrainkit.lanes.TOLERANCE, which imports this module's users).
_TOLERANCE = 1e-3
#: A point this close (mm, along the path) to a vertex's bisector is on it.
_SEAM = 1e-9
#: Rings of less area (mm^2) left by the union of an obstacle's pieces are seams, not holes.
_SLIVER = 1e-6
#: Two consecutive vertices closer than this (mm) are one vertex.
_SAME_POINT = 1e-9


def path_problem(coordinates: Any) -> str | None:
    """What is wrong with ``coordinates`` as a path (a LineString's positions), or ``None``."""
    try:
        xy = np.asarray(coordinates, dtype=float)
    except (TypeError, ValueError):
        return "a path must be a list of positions"
    if xy.ndim != 2 or xy.shape[1] not in (2, 3) or not len(xy):
        return "a path must be a list of positions"
    if not np.isfinite(xy).all():
        return "a path's coordinates must be finite"
    points = _distinct(xy[:, :2])
    if len(points) < 2:
        return f"a path needs at least 2 distinct points; it has {len(points)}"
    tangents = np.diff(points, axis=0)
    tangents /= np.hypot(tangents[:, 0], tangents[:, 1])[:, None]
    turns = np.einsum("ij,ij->i", tangents[:-1], tangents[1:])
    back = np.flatnonzero(turns <= -1 + 1e-12)
    if len(back):
        return f"the path turns back on itself at vertex {int(back[0]) + 1}"
    return None


def _distinct(xy: np.ndarray) -> np.ndarray:
    keep = np.ones(len(xy), dtype=bool)
    keep[1:] = np.hypot(*np.diff(xy, axis=0).T) > _SAME_POINT
    return xy[keep]


@dataclass(frozen=True, eq=False)
class PathFrame:
    """The curvilinear frame of a path given as its vertices in world millimetres.

    ``s`` is the arc length along the path from its first vertex (negative behind it), ``n``
    the signed distance to its left. Build it with :meth:`of`, which refuses a bad path.

    Examples
    --------
    >>> frame = PathFrame.of([(0, 0), (100, 0), (100, 100)])
    >>> frame.length, frame.start_heading
    (200.0, 0.0)
    >>> frame.to_frame([[50.0, 20.0], [100.0, 30.0]]).round(9).tolist()
    [[62.5, 20.0], [130.0, 0.0]]
    >>> frame.to_world([[62.5, 20.0]]).round(9).tolist()
    [[50.0, 20.0]]
    """

    vertices: np.ndarray
    _q: np.ndarray = field(init=False, repr=False)
    #: The path's feature in its map (index and id), for messages; ``None`` for ``--path``.
    feature: int | None = None
    feature_id: Any = None

    @classmethod
    def of(cls, coordinates: Any) -> PathFrame:
        problem = path_problem(coordinates)
        if problem is not None:
            from terrainkit.errors import ParameterError

            raise ParameterError(problem, parameter="path")
        return cls(_distinct(np.asarray(coordinates, dtype=float)[:, :2]))

    def __post_init__(self) -> None:
        p = np.asarray(self.vertices, dtype=float)
        first = (p[1] - p[0]) / math.hypot(*(p[1] - p[0]))
        last = (p[-1] - p[-2]) / math.hypot(*(p[-1] - p[-2]))
        q = np.vstack([p[0] - EXTENSION * first, p, p[-1] + EXTENSION * last])
        object.__setattr__(self, "vertices", p)
        object.__setattr__(self, "_q", q)

    # The frame's arrays, over the extended polyline _q (segment 0 and the last are extensions)

    @cached_property
    def _segments(self) -> tuple[np.ndarray, ...]:
        q = self._q
        d = np.diff(q, axis=0)
        lengths = np.hypot(d[:, 0], d[:, 1])
        t = d / lengths[:, None]
        normal = np.column_stack([-t[:, 1], t[:, 0]])
        miter = np.empty_like(q)
        miter[0], miter[-1] = normal[0], normal[-1]
        dots = np.einsum("ij,ij->i", normal[:-1], normal[1:])
        miter[1:-1] = (normal[:-1] + normal[1:]) / (1.0 + dots)[:, None]
        a = np.einsum("ij,ij->i", miter[:-1], t)  # M_k . T_k
        c = np.einsum("ij,ij->i", miter[1:], t) - a  # (M_{k+1} - M_k) . T_k
        s = np.concatenate([[0.0], np.cumsum(lengths)]) - lengths[0]
        s[1] = 0.0  # the path's first vertex is s = 0 exactly
        return q, t, normal, miter, lengths, a, c, s

    @property
    def length(self) -> float:
        """The path's length (mm), its extensions left out."""
        s = self._segments[7]
        return float(s[-2])

    @property
    def start_heading(self) -> float:
        """The heading of the first segment, degrees counter-clockwise from +x."""
        t = self._segments[1][1]
        return math.degrees(math.atan2(t[1], t[0]))

    @cached_property
    def max_offset(self) -> float:
        """The half-width (mm) out to which the frame is valid: the polyline's tightest implied
        radius ``min L_k / |c_k|`` (infinite for a straight path)."""
        _, _, _, _, lengths, _, c, _ = self._segments
        bent = np.abs(c) > 0
        return float((lengths[bent] / np.abs(c[bent])).min()) if bent.any() else math.inf

    @cached_property
    def half_width(self) -> float:
        """The half-width of the band :meth:`to_local` maps: a hair inside :attr:`max_offset`,
        at most :data:`MAX_HALF_WIDTH`."""
        return min(MAX_HALF_WIDTH, self.max_offset * (1 - 1e-9))

    def check(self, outer: float, rear: float = 0.0, front: float = 0.0) -> str | None:
        """Why the frame cannot carry a walk whose lanes reach ``outer`` from the path and whose
        workspaces reach ``rear`` (< 0) behind the start and ``front`` past the end (each by
        the method's tolerance more), or ``None`` when it can."""
        _, _, _, _, lengths, _, c, s = self._segments
        half_width, rear, front = outer + _TOLERANCE, rear - _TOLERANCE, front + _TOLERANCE
        if half_width >= self.max_offset * (1 - 1e-6):
            with np.errstate(divide="ignore"):
                radius = np.where(np.abs(c) > 0, lengths / np.abs(c), np.inf)
            k = int(np.argmin(radius))
            return (
                f"the path bends tighter than the workspaces' outer edge: between its vertices "
                f"{k - 1} and {k} (s {s[k]:g} to {s[k + 1]:g} mm) its radius is "
                f"{radius[k]:.6g} mm, the outer edge {outer:g} mm from it (the frame would fold)"
            )
        if max(-rear, front) > EXTENSION or half_width > MAX_HALF_WIDTH:
            return f"the workspaces reach beyond the path frame's {EXTENSION:g} mm"
        traps = self._trapezoids(half_width, rear, self.length + front)
        tree = shapely.STRtree(traps)
        a, b = tree.query(traps, predicate="intersects")
        far = np.abs(a - b) > 1
        if far.any():
            overlap = shapely.area(shapely.intersection(traps[a[far]], traps[b[far]]))
            hit = np.flatnonzero(overlap > 0)
            if len(hit):
                i, j = sorted((int(a[far][hit[0]]), int(b[far][hit[0]])))
                return (
                    f"the path comes back within twice the workspaces' outer edge "
                    f"({outer:g} mm) of itself: near s {max(s[i], 0):g} and s {s[j]:g} mm "
                    "(the frame would overlap)"
                )
        return None

    def _trapezoids(self, w: float, s_lo: float = -math.inf, s_hi: float = math.inf) -> Any:
        """Segment k's trapezoid of half-width ``w``, the extensions cut to ``[s_lo, s_hi]``."""
        q, t, _, miter, _, _, _, s = self._segments
        lo, hi = q[:-1].copy(), q[1:].copy()
        if math.isfinite(s_lo):
            lo[0] = q[1] + (s_lo - 1.0) * t[0]
        if math.isfinite(s_hi):
            hi[-1] = q[-2] + (s_hi - s[-2] + 1.0) * t[-1]
        ring = np.stack([lo - w * miter[:-1], hi - w * miter[1:], hi + w * miter[1:]], axis=1)
        ring = np.concatenate([ring, (lo + w * miter[:-1])[:, None]], axis=1)
        return shapely.polygons(ring)

    @property
    def _tree(self) -> tuple[Any, Any]:
        return self._tree_for(self.half_width)

    def _tree_for(self, width: float) -> tuple[Any, Any]:
        """The trapezoids of half-width ``width`` and their tree (kept per width)."""
        trees = self.__dict__.setdefault("_trees", {})
        if width not in trees:
            traps = self._trapezoids(width)
            trees[width] = (traps, shapely.STRtree(traps))
        return trees[width]

    def _steps(
        self, coords: np.ndarray, counts: np.ndarray, cell: np.ndarray, local: bool
    ) -> np.ndarray:
        """Per piece (in segment ``cell``'s trapezoid, ``coords`` its points), the densifying
        step (mm) that keeps its mapped edges within :data:`DENSIFY_ERROR` (huge: the segment
        maps affinely)."""
        q, _, normal, _, lengths, _, c, _ = self._segments
        if local:
            reach = np.abs(coords[:, 1])
        else:
            k = np.repeat(cell, counts)
            reach = np.abs(np.einsum("ij,ij->i", coords - q[k], normal[k]))
        if len(counts):  # how far across the path each piece reaches
            reach = np.maximum.reduceat(reach, np.cumsum(counts) - counts)
        with np.errstate(divide="ignore", invalid="ignore"):
            # a straight edge's image bends at most ~ 2 / (L / |c| - |n|) per mm; a chord h
            # long then strays h^2 / 8 times that
            room = np.maximum(lengths[cell] / np.abs(c[cell]) - reach, 0.0)
            steps = np.sqrt(8 * DENSIFY_ERROR * room / 2)
        return np.where(np.abs(c[cell]) > 0, np.clip(steps, 0.01, 1e15), 1e15)

    # Points

    def to_frame(self, xy: Any, segment: np.ndarray | None = None) -> np.ndarray:
        """World points ``(n, 2)`` to ``(s, n)``; exact (to rounding) within :attr:`half_width`
        of the path, where each point has one trapezoid (elsewhere the nearest one is used)."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        q, t, normal, _, lengths, a, c, s = self._segments
        if segment is None:
            _, tree = self._tree
            segment = tree.query_nearest(shapely.points(xy), all_matches=False)[1]
        k = segment
        d = xy - q[k]
        n = np.einsum("ij,ij->i", d, normal[k])
        along = np.einsum("ij,ij->i", d, t[k])
        frac = (along - n * a[k]) / (lengths[k] + n * c[k])
        out = s[k] + frac * lengths[k]
        # a point on a bisector (a seam between two trapezoids) gets that vertex's s exactly,
        # from either side, so that pieces of one polygon meet again in (s, n)
        gap = frac * lengths[k]
        out = np.where(np.abs(gap) < _SEAM, s[k], out)
        out = np.where(np.abs(gap - lengths[k]) < _SEAM, s[k + 1], out)
        return np.column_stack([out, n])

    def to_world(self, sn: Any, segment: np.ndarray | None = None) -> np.ndarray:
        """``(s, n)`` points to world points; the inverse of :meth:`to_frame`."""
        sn = np.asarray(sn, dtype=float).reshape(-1, 2)
        q, t, _, miter, lengths, _, c, s = self._segments
        if segment is None:
            segment = np.clip(np.searchsorted(s, sn[:, 0], side="right") - 1, 0, len(t) - 1)
        k = segment
        n = sn[:, 1]
        frac = (sn[:, 0] - s[k]) / lengths[k]
        return q[k] + n[:, None] * miter[k] + (frac * (lengths[k] + n * c[k]))[:, None] * t[k]

    # Geometries (polygonal)

    def to_local(self, geometries: np.ndarray, half_width: float | None = None) -> np.ndarray:
        """World polygons in ``(s, n)``: each one's part within ``half_width`` (at most, and by
        default, :attr:`half_width`) of the path, empty when none is. A narrow band is quick:
        the lanes need no more than the outer edge."""
        width = self.half_width if half_width is None else min(half_width, self.half_width)
        traps, tree = self._tree_for(width)
        return self._map(geometries, traps, tree, self.to_frame, local=False)

    def to_world_geometries(self, geometries: np.ndarray) -> np.ndarray:
        """``(s, n)`` polygons in world millimetres (the inverse of :meth:`to_local`)."""
        _, _, _, _, _, _, _, s = self._segments
        big = 2 * MAX_HALF_WIDTH + 1.0
        lo = np.concatenate([[-1e18], s[1:-1]])
        hi = np.concatenate([s[1:-1], [1e18]])
        strips = shapely.box(lo, -big, hi, big)
        # each point by its own s (not its strip): a seam point maps the same from both sides
        to_world = lambda sn, cell: self.to_world(sn)  # noqa: E731
        return self._map(geometries, strips, shapely.STRtree(strips), to_world, local=True)

    def _map(
        self, geometries: np.ndarray, cells: Any, tree: Any, point_map: Any, local: bool
    ) -> np.ndarray:
        geometries = np.asarray(geometries, dtype=object)
        out = np.full(len(geometries), shapely.Polygon(), dtype=object)
        if not len(geometries):
            return out
        owner, cell = tree.query(geometries, predicate="intersects")
        if not len(owner):
            return out
        whole = shapely.covered_by(geometries[owner], cells[cell])
        pieces = geometries[owner].copy()
        cut = ~whole
        if cut.any():
            pieces[cut] = shapely.intersection(pieces[cut], cells[cell[cut]])
        keep = shapely.area(pieces) > 0
        owner, cell, pieces = owner[keep], cell[keep], pieces[keep]
        counts = shapely.get_num_coordinates(pieces)
        coords = shapely.get_coordinates(pieces)
        steps = self._steps(coords, counts, cell, local)
        if local:  # edges along s or n map to straight lines: densify only the others
            steps[~_oblique(coords, counts)] = 1e15
        pieces = shapely.segmentize(pieces, steps)
        counts = shapely.get_num_coordinates(pieces)
        coords = shapely.get_coordinates(pieces)
        mapped = point_map(coords, np.repeat(cell, counts))
        pieces = shapely.set_coordinates(pieces.copy(), mapped)
        order = np.argsort(owner, kind="stable")
        owner, pieces = owner[order], pieces[order]
        first = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
        ends = np.r_[first[1:], len(owner)]
        for a, b in zip(first.tolist(), ends.tolist(), strict=True):
            out[owner[a]] = pieces[a] if b - a == 1 else _union(pieces[a:b])
        return out


def _oblique(coords: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Per geometry (``counts`` of ``coords`` each), whether it has an edge along neither axis."""
    if not len(counts):
        return np.zeros(0, dtype=bool)
    step = np.diff(coords, axis=0)
    skew = np.r_[(step[:, 0] != 0) & (step[:, 1] != 0), False]
    skew[np.cumsum(counts) - 1] = False  # no edge from one geometry's last point to the next
    return np.logical_or.reduceat(skew, np.cumsum(counts) - counts)


def _union(pieces: np.ndarray) -> Any:
    """One obstacle's mapped pieces as one polygonal geometry (the seams between trapezoids
    meet to rounding; slivers and lines of the union are dropped)."""
    try:
        merged = shapely.union_all(pieces)
    except shapely.errors.GEOSException:  # pragma: no cover - near-coincident seams
        merged = shapely.make_valid(shapely.multipolygons(shapely.get_parts(pieces)))
    parts = shapely.get_parts(merged)
    parts = parts[(shapely.get_type_id(parts) == 3) & (shapely.area(parts) > _SLIVER)]
    parts = [_without_slivers(p) for p in parts]
    return parts[0] if len(parts) == 1 else shapely.multipolygons(parts)


def _without_slivers(polygon: Any) -> Any:
    holes = [r for r in polygon.interiors if shapely.Polygon(r).area > _SLIVER]
    if len(holes) == len(polygon.interiors):
        return polygon
    return shapely.Polygon(polygon.exterior, holes)
