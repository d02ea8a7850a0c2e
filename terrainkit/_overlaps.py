"""The overlap check of ``terrainkit validate``: obstacles whose interiors share area, found in
time and memory that do not grow with the square of the obstacles (issue 22 item 4).

1. Obstacles with exactly the same geometry (the same coordinates, compared as WKB) form one
   group, measured once: ``g`` copies of a polygon with area make ``g (g - 1) / 2`` overlapping
   pairs, counted, not enumerated.
2. The groups' geometries go into one :class:`shapely.STRtree`; ``STRtree.query(...,
   predicate="intersects")`` finds, in bulk and in C, the pairs whose outlines or interiors
   meet, a block of query geometries at a time (memory bounded by the block).
3. The area of each candidate pair's intersection decides (the numerical-noise rule below),
   in file order, for at most :data:`MEASURED` candidate pairs; past that, candidates are
   counted as pairs that meet but were not measured, and past :data:`COUNTED` no longer
   counted ("at least").

At most :data:`LISTED` pairs become warnings of their own (the later feature's, naming the
earlier); one more warning without a feature says how many more there are.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from terrainkit.problems import Problem
from terrainkit.terrain import Terrain

__all__ = ["COUNTED", "LISTED", "MEASURED", "overlap_problems"]

#: Overlapping pairs listed as warnings of their own, per file.
LISTED = 100
#: Candidate pairs (outlines that meet) whose intersection area is measured, per file.
MEASURED = 20_000
#: Candidate pairs counted at all, per file; beyond, the count says "at least".
COUNTED = 10_000_000
#: Overlaps smaller than this fraction of the smaller obstacle's area are numerical noise.
NOISE = 1e-9
#: Geometries queried against the tree at once (bounds the candidate arrays held).
_BLOCK = 256


@dataclass
class _Groups:
    """Obstacles grouped by identical geometry: ``of[k]`` is obstacle k's group, ``members[g]``
    the obstacles of group g (file order), ``first[g]`` its first obstacle."""

    of: np.ndarray
    members: list[list[int]]
    geometries: np.ndarray
    areas: np.ndarray


def _groups(geometries: np.ndarray) -> _Groups:
    keys = shapely.to_wkb(geometries)
    index: dict[bytes, int] = {}
    of = np.empty(len(keys), dtype=np.int64)
    members: list[list[int]] = []
    for k, key in enumerate(keys.tolist()):
        g = index.setdefault(key, len(members))
        if g == len(members):
            members.append([])
        members[g].append(k)
        of[k] = g
    reps = geometries[[m[0] for m in members]]
    return _Groups(of, members, reps, shapely.area(reps))


@dataclass
class _Pairs:
    """The overlapping pairs of groups measured, and what was left unmeasured."""

    overlapping: dict[int, list[tuple[int, float]]]  # group b -> [(group a < b, area)]
    unmeasured: int  # candidate pairs of groups that meet, not measured (weighted by sizes)
    counted_all: bool


def _pairs(groups: _Groups) -> _Pairs:
    """Measure candidate pairs of groups (a < b) in order of b, then a."""
    reps, areas = groups.geometries, groups.areas
    sizes = np.array([len(m) for m in groups.members], dtype=np.int64)
    overlapping: dict[int, list[tuple[int, float]]] = {}
    budget, unmeasured, counted = MEASURED, 0, 0
    if len(reps) < 2:
        return _Pairs(overlapping, 0, True)
    tree = shapely.STRtree(reps)
    for low in range(0, len(reps), _BLOCK):
        block = np.arange(low, min(low + _BLOCK, len(reps)))
        query, found = tree.query(reps[block], predicate="intersects")
        b, a = block[query], found
        keep = a < b
        b, a = b[keep], a[keep]
        if not len(b):
            continue
        order = np.lexsort((a, b))
        b, a = b[order], a[order]
        counted += len(b)
        take = min(budget, len(b))
        if take:
            mb, ma = b[:take], a[:take]
            area = shapely.area(shapely.intersection(reps[ma], reps[mb]))
            hit = area > np.minimum(areas[ma], areas[mb]) * NOISE
            found_b, found_a, found_area = mb[hit].tolist(), ma[hit].tolist(), area[hit].tolist()
            for bb, aa, value in zip(found_b, found_a, found_area, strict=True):
                overlapping.setdefault(bb, []).append((aa, value))
            budget -= take
        rest_b, rest_a = b[take:], a[take:]
        unmeasured += int((sizes[rest_b] * sizes[rest_a]).sum())
        if counted >= COUNTED:
            return _Pairs(overlapping, unmeasured, low + _BLOCK >= len(reps))
    return _Pairs(overlapping, unmeasured, True)


def _listed(groups: _Groups, pairs: _Pairs) -> Iterator[tuple[int, int, float]]:
    """Overlapping pairs ``(i, j, area)`` of obstacles (positions, i < j), in order of j, then
    i: each obstacle's copies before it, and the members of the groups it was found to overlap.
    """
    neighbours: dict[int, list[tuple[int, float]]] = {}
    for b, found in pairs.overlapping.items():
        for a, area in found:
            neighbours.setdefault(b, []).append((a, area))
            neighbours.setdefault(a, []).append((b, area))
    for j in range(len(groups.of)):
        g = int(groups.of[j])
        partners: list[tuple[int, float]] = []
        if groups.areas[g] > 0:
            partners += [(i, float(groups.areas[g])) for i in groups.members[g] if i < j]
        for other, area in neighbours.get(g, ()):
            for i in groups.members[other]:
                if i >= j:
                    break
                partners.append((i, area))
        for i, area in sorted(partners):
            yield i, j, area


def _total(groups: _Groups, pairs: _Pairs) -> int:
    """Overlapping pairs of obstacles measured, copies included."""
    sizes = [len(m) for m in groups.members]
    total = sum(
        n * (n - 1) // 2 for n, area in zip(sizes, groups.areas.tolist(), strict=True) if area > 0
    )
    for b, found in pairs.overlapping.items():
        total += sum(sizes[b] * sizes[a] for a, _ in found)
    return total


def overlap_problems(terrain: Terrain) -> list[Problem]:
    """``obstacle-overlap`` warnings: the first :data:`LISTED` overlapping pairs in file order
    (on the later obstacle, naming the earlier and the shared area), then one warning without a
    feature counting the rest.

    Examples
    --------
    >>> from terrainkit.io import load_terrain
    >>> square = {"type": "Polygon", "coordinates": [[[0, 30], [5, 30], [5, 35], [0, 30]]]}
    >>> rock = {"type": "Feature", "properties": {}, "geometry": square}
    >>> terrain = load_terrain({"type": "FeatureCollection", "features": [rock] * 3})
    >>> [(p.feature, p.message.split(" by ")[0][-9:]) for p in overlap_problems(terrain)]
    [(1, 'feature 0'), (2, 'feature 0'), (2, 'feature 1')]
    """
    geometries = terrain.geometries
    if len(geometries) < 2:
        return []
    if len(geometries) <= _BLOCK and not _boxes_meet(shapely.bounds(geometries)):
        return []  # no two outlines can meet (nor be copies): nothing to group or measure
    groups = _groups(geometries)
    pairs = _pairs(groups)
    problems: list[Problem] = []
    total = _total(groups, pairs)
    for i, j, area in _listed(groups, pairs) if total else ():
        if len(problems) == LISTED:
            break
        problems.append(
            Problem.of(
                "obstacle-overlap",
                f"overlaps obstacle {_name(terrain.ids[i], terrain.indices[i])} by "
                f"{area:.4g} mm²; the classification merges them, but a dataset usually "
                "means one of them",
                terrain.indices[j],
                terrain.ids[j],
            )
        )
    more = total - len(problems)
    tail = _tail(more, pairs)
    return problems + ([Problem.of("obstacle-overlap", tail)] if tail else [])


def _boxes_meet(bounds: np.ndarray) -> bool:
    """Whether any two of a few bounding boxes meet (touching counts), or a box is unknown
    (NaN): the tree's candidates are pairs whose boxes meet, so none means no overlap."""
    if np.isnan(bounds).any():
        return True
    x0, y0, x1, y1 = (bounds[:, k] for k in range(4))
    meet = (x0[:, None] <= x1) & (x0 <= x1[:, None]) & (y0[:, None] <= y1) & (y0 <= y1[:, None])
    np.fill_diagonal(meet, False)
    return bool(meet.any())


def _tail(more: int, pairs: _Pairs) -> str | None:
    """The closing warning's text, or None when every overlapping pair is listed."""
    unmeasured = pairs.unmeasured
    if more <= 0 and unmeasured == 0:
        return None
    text = f"... and {more:,} more overlapping pairs of obstacles (only the first {LISTED} are "
    text += "listed"
    if unmeasured:
        at_least = "" if pairs.counted_all else "at least "
        text += (
            f"; {at_least}{unmeasured:,} more pairs meet at least at their outlines and were not "
            f"measured: the overlap check measures at most {MEASURED:,} pairs of a file"
        )
    return text + ")"


def _name(fid: Any, index: int) -> str:
    return f"feature {index}" if fid == index else f"{json.dumps(fid)} (feature {index})"
