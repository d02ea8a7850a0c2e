"""How complex a path section is: measures of one classification, for studies of difficulty.

Every measure is a plain number computed from a :class:`~terrainkit.classify.Classification`
(the obstacles on both lanes of the path section a walk of ``distance`` mm sweeps) and its robot,
so that a study can ask which of them predicts the walked distance and the learning cycles
(``docs/complexity.md`` defines each with its formula).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from terrainkit.classify import Classification

__all__ = ["MEASURES", "NEAR_VIOLATION_STEPS", "Measure", "complexity"]

#: A near violation: large obstacles on opposite sides less than this many d_kSmax apart.
NEAR_VIOLATION_STEPS = 2.0


@dataclass(frozen=True)
class Measure:
    """One complexity measure: its column name, unit and one-line definition."""

    name: str
    unit: str
    summary: str


#: Every measure :func:`complexity` returns, in its order.
MEASURES: tuple[Measure, ...] = (
    Measure("small_left", "count", "small obstacles on the left lane (the paper's d_sl)"),
    Measure("large_left", "count", "large obstacles on the left lane (d_ll)"),
    Measure("small_right", "count", "small obstacles on the right lane (d_sr)"),
    Measure("large_right", "count", "large obstacles on the right lane (d_lr)"),
    Measure("small", "count", "small obstacles on both lanes"),
    Measure("large", "count", "large obstacles on both lanes"),
    Measure("obstacles", "count", "obstacles on both lanes, impassable ones included"),
    Measure("large_share", "fraction", "large / (small + large); 0 without obstacles"),
    Measure("length_per_mm", "mm/mm", "obstacle length along both lanes / (2 × section length)"),
    Measure(
        "imbalance",
        "fraction",
        "|left − right| / (left + right) of the obstacle counts; 0 without obstacles",
    ),
    Measure(
        "near_violations",
        "count",
        "pairs of a left and a right large obstacle less than one workspace length (d_kSmax) "
        "farther apart along the path than an opposite-workspace violation (gap < 2 d_kSmax)",
    ),
    Measure(
        "step_shortfall",
        "mm",
        "Σ min(l, d_kSmax)² / (2 d_kSmax) + max(0, l − d_kSmax) over the obstacles: the advance "
        "a foot is expected to lose at each one",
    ),
)


def complexity(result: Classification) -> dict[str, float]:
    """The complexity measures (:data:`MEASURES`) of a classified path section.

    Examples
    --------
    >>> import terrainkit
    >>> from terrainkit._data import data_path
    >>> terrain = terrainkit.load_terrain(data_path("terrains", "paper-1.geojson"))
    >>> complexity(terrainkit.classify(terrain, terrainkit.load_robot(), 60))["obstacles"]
    0.0
    """
    robot = result.robot
    counts = result.counts
    records = result.records
    step = robot.max_step
    rear, front = robot.reach
    section = front + result.distance - rear
    lengths = records["length"].to_numpy(dtype=float)
    sides = records["side"].to_numpy(dtype=object)
    small = counts["small_left"] + counts["small_right"]
    large = counts["large_left"] + counts["large_right"]
    n_left = int(np.count_nonzero(sides == "left"))
    n_right = len(sides) - n_left
    total = n_left + n_right
    return {
        "small_left": float(counts["small_left"]),
        "large_left": float(counts["large_left"]),
        "small_right": float(counts["small_right"]),
        "large_right": float(counts["large_right"]),
        "small": float(small),
        "large": float(large),
        "obstacles": float(total),
        "large_share": large / (small + large) if small + large else 0.0,
        "length_per_mm": float(lengths.sum()) / (2.0 * section),
        "imbalance": abs(n_left - n_right) / total if total else 0.0,
        "near_violations": float(_near_violations(result)),
        "step_shortfall": float(
            np.sum(np.minimum(lengths, step) ** 2 / (2.0 * step) + np.maximum(lengths - step, 0.0))
        ),
    }


def _near_violations(result: Classification) -> int:
    """Pairs of a left and a right obstacle longer than d_kSmax whose along-path intervals come
    less than 2 d_kSmax apart (overlapping ones included).

    A gap of at most d_kSmax puts both in the workspaces of one leg pair at some trunk position:
    that is the opposite-workspace violation itself, which no passable terrain has (and the
    generator never places). A near violation misses it by less than one workspace length.
    """
    records = result.records
    big = records[records["length"] > result.robot.max_step]
    left = big[big["side"] == "left"]
    right = big[big["side"] == "right"]
    if left.empty or right.empty:
        return 0
    l_start = left["u_start"].to_numpy(dtype=float)[:, None]
    l_end = left["u_end"].to_numpy(dtype=float)[:, None]
    r_start = right["u_start"].to_numpy(dtype=float)[None, :]
    r_end = right["u_end"].to_numpy(dtype=float)[None, :]
    gap = np.maximum(l_start, r_start) - np.minimum(l_end, r_end)
    return int(np.count_nonzero(gap < NEAR_VIOLATION_STEPS * result.robot.max_step))
