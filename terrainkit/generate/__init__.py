"""Terrains of a chosen complexity: exactly the requested counts, walkable, random under a seed.

A generated terrain starts at the origin with heading 0 and carries its distance D in the start
feature. It is made in three steps, each in its own place:

1. **Layout** (:mod:`terrainkit.generate.layout`): the obstacles of each side as intervals along
   the path, inside the path section and their lanes, apart enough that the start is free, a foot
   fits between them, no leg pair meets large obstacles in both workspaces, no two legs deadlock
   and every obstacle stays crossable on a walking model's grid.
2. **Drawing** (:mod:`terrainkit.generate.shapes`): a polygon for each (``--shapes``), written as
   GeoJSON with :func:`dumps_terrain` (same terrain, same bytes).
3. **Verification** (here): every candidate is classified with :func:`terrainkit.classify.classify`
   exactly as it will be written (after the JSON round trip); a candidate that does not classify
   to the requested counts, passable, with a free start, is discarded and another layout is drawn
   under the same random stream.

Examples
--------
>>> from terrainkit.generate import generate_terrain
>>> data = generate_terrain(small_left=2, large_right=1, distance=60, seed=1)
>>> data["type"], len(data["features"])
('FeatureCollection', 4)
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from terrainkit import _validation
from terrainkit.classify import survey
from terrainkit.context import MapContext
from terrainkit.errors import ParameterError
from terrainkit.generate.layout import (
    COUNT_KEYS,
    Layout,
    Placed,
    limits,
    plan_layout,
    refuse_impossible,
)
from terrainkit.generate.shapes import SHAPES, Shape, draw_terrain, dumps_terrain
from terrainkit.limits import check_at_most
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

_MAX_ATTEMPTS = 200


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
    """The counts and the distance checked by the library's rules and under their limits
    (``generate-obstacles``, ``generate-distance``: :mod:`terrainkit.limits`)."""
    for key in COUNT_KEYS:
        _validation.check(owner, key, counts[key], _COUNT)
    _validation.check(owner, "distance", distance, _validation.SHARED["distance"])
    check_at_most("generate-distance", distance, f"distance {distance:g}", parameter="distance")  # type: ignore[arg-type]
    total = sum(counts[key] for key in COUNT_KEYS)
    check_at_most("generate-obstacles", total, f"{total} obstacles ({_listed(counts)})")
    return float(distance)  # type: ignore[arg-type]


def _listed(counts: Mapping[str, int]) -> str:
    return ", ".join(f"{key} {counts[key]}" for key in COUNT_KEYS)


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
    return _generate(robot, counts, distance, _as_rng(seed), shapes)[0]


def _generate(
    robot: Robot, counts: Mapping[str, int], distance: float, rng: np.random.Generator, shapes: str
) -> tuple[dict[str, Any], str]:
    """The terrain of checked parameters, as data and as the text :func:`dumps_terrain` writes
    (the text is what was verified)."""
    lim = limits(robot, distance)
    refuse_impossible(counts, lim)
    for attempt in range(_MAX_ATTEMPTS):
        layout = plan_layout(counts, robot, distance, rng, pack=attempt / _MAX_ATTEMPTS)
        if layout is None:
            continue
        text = dumps_terrain(draw_terrain(layout, robot, shapes, rng, lim))
        data = json.loads(text)
        if _verify(data, robot, counts, distance):
            return data, text
    n = sum(counts.values())
    raise ParameterError(
        f"could not place {n} obstacles ({', '.join(f'{k} {v}' for k, v in counts.items())}) "
        f"within distance {distance:g} in {_MAX_ATTEMPTS} attempts: the request is close to the "
        f"limit of the along-track room (each obstacle needs its length plus a free gap for a "
        f"foot, a large one max_step of free ground on both sides); use a longer --distance or "
        f"fewer obstacles"
    )


def _verify(data: dict[str, Any], robot: Robot, counts: Mapping[str, int], distance: float) -> bool:
    """Classify the candidate with the real method, in the context of the robot it is drawn
    for (its own start); True when it is exactly what was asked for and the one verdict
    (:attr:`~terrainkit.classify.Classification.findings`) finds nothing wrong with its path:
    a free start pose, no impassable obstacle, no opposite-workspace violation."""
    context = MapContext(robot)
    result = survey(context.load(data, name="<generated>"), context.robot).classify(distance)
    got = result.counts
    if any(got[key] != counts[key] for key in COUNT_KEYS):
        return False
    return result.passable is True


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
    robot, wanted, root = _prepare(count, robot, counts, distance, seed, shapes)
    for _ in range(count):
        # One child at a time: the same children as root.spawn(count), without allocating
        # them all before the first terrain (count may be 10**8).
        (child,) = root.spawn(1)
        rng = np.random.default_rng(child)
        drawn = _drawn(wanted, rng)
        yield generate_terrain(robot, distance=distance, seed=rng, shapes=shapes, **drawn)


def _prepare(
    count: int,
    robot: Robot | None,
    counts: Mapping[str, int | tuple[int, int]] | None,
    distance: float,
    seed: int | np.random.SeedSequence | None,
    shapes: str,
    owner: str = "generate_terrains",
) -> tuple[Robot, dict[str, int | tuple[int, int]], np.random.SeedSequence]:
    """The checked parameters of :func:`generate_terrains`: the robot, the requested counts
    (every key) and the root seed."""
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
    refuse_impossible(largest, limits(robot, _check_counts(owner, largest, distance)))
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    return robot, wanted, root


def _drawn(wanted: Mapping[str, int | tuple[int, int]], rng: np.random.Generator) -> dict[str, int]:
    """The counts of one terrain: a range ``(lo, hi)`` drawn from ``rng``, in key order."""
    return {
        key: int(rng.integers(value[0], value[1] + 1)) if isinstance(value, tuple) else value
        for key, value in wanted.items()
    }
