"""The numbers of a report: the paper's tables, statistics and gait verdicts, from results.

The statistics they use (quartiles, Jarque–Bera, Spearman) are in :mod:`reports._stats`.
Everything here is a pure function of DataFrames, so that each can be checked on constructed data.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pandas as pd

from reports._stats import (
    ALPHA,
    QUANTILE_METHOD,
    jarque_bera,
    jb_small_sample_p,
    spearman,
)

__all__ = [
    "ADVANCE_TOLERANCE",
    "COUNTS",
    "CycleStats",
    "Gait",
    "OptimumCycles",
    "advance_list",
    "best_runs",
    "cycle_stats",
    "cycles_to_optimum",
    "gait",
    "obstacle_correlations",
    "optimum_cycle_stats",
    "primary_evaluator",
    "swing_sets",
    "terrain_kind",
]

#: The four numbers of the paper's terrain description (Table 2).
COUNTS: tuple[str, ...] = ("small_left", "large_left", "small_right", "large_right")


def primary_evaluator(evaluators: Sequence[str], learners: Iterable[str]) -> str:
    """The evaluator the paper's Tables 2 and 4 and the gaits are about: the first learner, else
    the first evaluator that is not the exact optimum, else the first."""
    learners = set(learners)
    for name in evaluators:
        if name in learners:
            return name
    for name in evaluators:
        if name != "optimal":
            return name
    return evaluators[0]


def best_runs(results: pd.DataFrame, evaluator: str) -> pd.DataFrame:
    """Per (terrain, m), the run of ``evaluator`` that walked farthest (ties: the lowest run).

    Keeps the row's own columns; terrains keep their order of first appearance.
    """
    rows = results[results["evaluator"] == evaluator]
    if rows.empty:
        return rows.copy()
    order = {name: i for i, name in enumerate(dict.fromkeys(rows["terrain"]))}
    ranked = rows.assign(_t=rows["terrain"].map(order)).sort_values(
        ["_t", "m", "distance", "run"], ascending=[True, True, False, True], kind="stable"
    )
    best = ranked.groupby(["_t", "m"], sort=True).head(1)
    return best.drop(columns="_t").reset_index(drop=True)


def terrain_kind(counts: Mapping[str, Any]) -> str:
    """``flat`` (no obstacle on the path), ``small`` (small ones only), ``large`` (some large),
    or ``impassable``, from a terrain's counts."""
    if int(counts.get("impassable_left", 0)) + int(counts.get("impassable_right", 0)) > 0:
        return "impassable"
    if int(counts.get("large_left", 0)) + int(counts.get("large_right", 0)) > 0:
        return "large"
    if int(counts.get("small_left", 0)) + int(counts.get("small_right", 0)) > 0:
        return "small"
    return "flat"


# --------------------------------------------------------------------------------------------
# Cycles to the maximum: Table 4 and the Jarque-Bera test


@dataclass(frozen=True)
class CycleStats:
    """Table 4 of one cell: the learning cycles needed to reach the maximum, over its runs.

    ``jb_statistic``, ``jb_p`` and ``jb_h`` (scipy's asymptotic chi-square(2) test) are None
    when the test is undefined for the sample (fewer than 3 values, or all values equal: skewness
    and kurtosis are 0/0); ``jb_note`` says why. ``jb_p_small`` and ``jb_h_small`` are the same
    test with the small-sample distribution of the statistic
    (:func:`reports._stats.jb_small_sample_p`).
    """

    n: int
    min: float | None
    max: float | None
    median: float | None
    q1: float | None
    q3: float | None
    jb_statistic: float | None
    jb_p: float | None
    jb_h: int | None
    jb_note: str
    jb_p_small: float | None = None
    jb_h_small: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def cycle_stats(values: Iterable[float], alpha: float = ALPHA) -> CycleStats:
    """Min, max, median, Q1, Q3 and the Jarque-Bera test (scipy) of one cell's cycle counts.

    Examples
    --------
    >>> s = cycle_stats([1, 2, 3, 4])
    >>> (s.median, s.q1, s.q3)
    (2.5, 1.5, 3.5)
    >>> cycle_stats([7] * 10).jb_note
    'undefined: all 10 values are equal'
    """
    x = np.asarray([float(v) for v in values if v is not None and not pd.isna(v)], dtype=float)
    n = len(x)
    if n == 0:
        return CycleStats(0, None, None, None, None, None, None, None, None, "no values")
    q1, median, q3 = np.quantile(x, [0.25, 0.5, 0.75], method=QUANTILE_METHOD)
    summary = (n, float(x.min()), float(x.max()), float(median), float(q1), float(q3))
    if n < 3:
        return CycleStats(*summary, None, None, None, f"undefined: only {n} value(s)")
    if np.all(x == x[0]):
        return CycleStats(*summary, None, None, None, f"undefined: all {n} values are equal")
    statistic, p = jarque_bera(x)
    if not (math.isfinite(statistic) and math.isfinite(p)):
        return CycleStats(*summary, None, None, None, "undefined: degenerate sample")
    p_small = jb_small_sample_p(statistic, n)
    h_small = None if p_small is None else int(p_small < alpha)
    return CycleStats(*summary, statistic, p, int(p < alpha), "", p_small, h_small)


@dataclass(frozen=True)
class OptimumCycles:
    """The cycles each run of one cell needed to reach the exact optimum, with censoring.

    A run whose distance equals the optimum reached it at its ``cycles_to_max``; a run that never
    reached it is *censored*: all that is known is that it needed more than the cycles it ran.
    The statistics treat censored runs as larger than every run that reached the optimum; a
    statistic that depends on a censored run is a lower bound, listed in ``lower_bounds`` (shown
    as ``> value``), its value computed with each censored run at the cycles it ran.
    """

    n: int
    reached: int
    censored: int
    min: float | None
    max: float | None
    median: float | None
    q1: float | None
    q3: float | None
    lower_bounds: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return asdict(self) | {"lower_bounds": list(self.lower_bounds)}


def cycles_to_optimum(runs: pd.DataFrame) -> pd.DataFrame:
    """Each learner run's cycles to the exact optimum (``optimal_distance``), or censored.

    Adds ``reached_optimum`` (None where the optimum is unknown), ``cycles_to_optimum`` (the
    run's ``cycles_to_max`` where its distance equals the optimum, else None) and ``censored_at``
    (the cycles a run that never reached the optimum ran, else None).

    Examples
    --------
    >>> runs = pd.DataFrame({"distance": [24.0, 20.0], "optimal_distance": [24.0, 24.0],
    ...                      "cycles_to_max": [54, 7], "cycles": [2500, 2500]})
    >>> cycles_to_optimum(runs)[["reached_optimum", "cycles_to_optimum", "censored_at"]].values
    array([[True, 54.0, None],
           [False, None, 2500.0]], dtype=object)
    """
    optimum = pd.to_numeric(runs["optimal_distance"], errors="coerce").astype(float)
    distance = runs["distance"].astype(float)
    known = optimum.notna().to_numpy()
    reached = (distance >= optimum - 1e-9).to_numpy()
    cycles = pd.to_numeric(runs["cycles_to_max"], errors="coerce").astype(float).to_numpy()
    ran = pd.to_numeric(runs["cycles"], errors="coerce").astype(float).to_numpy()
    out = runs.copy()
    out["reached_optimum"] = pd.Series(
        [bool(r) if k else None for r, k in zip(reached, known, strict=True)],
        index=runs.index,
        dtype=object,
    )
    out["cycles_to_optimum"] = pd.Series(
        [float(c) if k and r else None for c, r, k in zip(cycles, reached, known, strict=True)],
        index=runs.index,
        dtype=object,
    )
    out["censored_at"] = pd.Series(
        [float(c) if k and not r else None for c, r, k in zip(ran, reached, known, strict=True)],
        index=runs.index,
        dtype=object,
    )
    return out


def optimum_cycle_stats(
    cycles: Iterable[float | None], censored_at: Iterable[float | None]
) -> OptimumCycles:
    """Min, max, median, Q1 and Q3 of cycles to the optimum, with censored runs as lower bounds.

    ``cycles`` and ``censored_at`` are parallel (one of each per run; None where it does not
    apply, as :func:`cycles_to_optimum` gives them).

    Examples
    --------
    Four runs reached the optimum, one never did in its 2500 cycles; Q3 (MATLAB's, between the
    4th and 5th values) and the maximum depend on the censored run, so they are lower bounds:

    >>> s = optimum_cycle_stats([10, 20, 30, 40, None], [None] * 4 + [2500])
    >>> (s.reached, s.censored, s.median, s.q3, s.lower_bounds)
    (4, 1, 30.0, 655.0, ('q3', 'max'))
    """
    values, limits = [], []
    for c, limit in zip(cycles, censored_at, strict=True):
        if c is not None and not pd.isna(c):
            values.append(float(c))
        elif limit is not None and not pd.isna(limit):
            limits.append(float(limit))
    n, reached, censored = len(values) + len(limits), len(values), len(limits)
    if n == 0:
        return OptimumCycles(0, 0, 0, None, None, None, None, None)
    at_limit = np.array(values + limits)
    beyond = np.array(values + [1e18] * censored)  # any censored run could have needed more
    keys = ("min", "q1", "median", "q3", "max")
    probabilities = (0.0, 0.25, 0.5, 0.75, 1.0)
    low = np.quantile(at_limit, probabilities, method=QUANTILE_METHOD)
    high = np.quantile(beyond, probabilities, method=QUANTILE_METHOD)
    bounds = tuple(k for k, a, b in zip(keys, low, high, strict=True) if b != a)
    got = dict(zip(keys, (float(v) for v in low), strict=True))
    return OptimumCycles(
        n, reached, censored, got["min"], got["max"], got["median"], got["q1"], got["q3"], bounds
    )


# --------------------------------------------------------------------------------------------
# Gaits


#: At most this many start-up actions may precede a gait's repeated pattern.
MAX_START_UP = 1
#: A pattern must repeat for at least this many full periods for its gait to be cyclic.
MIN_PERIODS = 2
#: Fewer actions than this cannot show two full periods of any pattern of two or more actions:
#: such a gait is "too short to tell" unless it repeats one action (see :func:`gait`).
SHORTEST_TO_TELL = 2 * MIN_PERIODS
#: Two advances (mm) are "the same walked distance after the action" (the paper's Fig. 4 test of a
#: cyclic gait) when they differ by at most this much.
ADVANCE_TOLERANCE = 0.01


@dataclass(frozen=True)
class Gait:
    """A gait's actions and whether they repeat (the rule: :func:`gait`).

    ``period`` and ``start_up`` say how a cyclic gait repeats (None for the others); ``judged``
    is False for a gait too short to show two full periods of any pattern of two or more
    actions (fewer than :data:`SHORTEST_TO_TELL` actions) that is not cyclic: it is neither
    called cyclic nor acyclic. ``advances`` (mm, one per action) are None when the gait was
    judged on its actions alone (``reading`` ``"labels"``); with them it was judged on
    (action, advance) pairs (``reading`` ``"pairs"``, the paper's criterion).
    """

    actions: tuple[frozenset[str], ...]
    cyclic: bool
    period: int | None
    start_up: int | None
    advances: tuple[float, ...] | None = None

    @property
    def reading(self) -> str:
        return "labels" if self.advances is None else "pairs"

    @property
    def judged(self) -> bool:
        return self.cyclic or len(self.actions) >= SHORTEST_TO_TELL

    @property
    def transient(self) -> int | None:
        """The old name of :attr:`start_up`."""
        return self.start_up

    @property
    def verdict(self) -> str:
        if self.cyclic:
            start = " after 1 start-up action" if self.start_up else ""
            return f"cyclic (period {self.period}{start})"
        if not self.judged:
            return f"too short to tell ({len(self.actions)} actions)"
        return "acyclic"


def swing_sets(text: str) -> tuple[frozenset[str], ...]:
    """``"R1+L2+R3,L1+R2+L3"`` -> the swing sets (what :class:`Gait` compares); ``-`` is an
    action that swings no leg.

    Read by the one codec, :func:`planner.actions.parse_actions`; an empty cell is no action.
    """
    from planner.actions import parse_actions as parse

    if not isinstance(text, str) or not text.strip():
        return ()
    return tuple(frozenset(action) for action in parse(text))


def advance_list(text: Any) -> tuple[float, ...] | None:
    """``"0.0,12.0,12.0"`` (results.csv's ``advances``) -> the trunk's advance after each action
    (mm); None for a missing cell (NaN, None, or not text).

    >>> advance_list("0.0,12.0,2.5")
    (0.0, 12.0, 2.5)
    >>> advance_list(float("nan")) is None
    True
    """
    if isinstance(text, tuple | list):
        return tuple(float(v) for v in text)
    if not isinstance(text, str):
        return None
    return tuple(float(v) for v in text.split(",")) if text.strip() else ()


def gait(
    actions: str | Sequence[frozenset[str]],
    advances: str | Sequence[float] | None = None,
) -> Gait:
    """Whether a gait is cyclic, and with which period.

    The rule: a gait of m actions is **cyclic** when, after at most one start-up action
    (:data:`MAX_START_UP`), it repeats one pattern of p steps for at least two full periods
    (:data:`MIN_PERIODS`): step i equals step i + p for every i after the start-up, and at least
    2p steps follow the start-up (the tail after the last full period may be a prefix of the
    pattern). A step is the action, or with ``advances`` (the paper's criterion: "the walked
    distance after the individual actions remains the same", Fig. 4) the (action, advance) pair,
    advances equal within :data:`ADVANCE_TOLERANCE` mm. The shortest such p is reported, without
    start-up if possible. Otherwise the gait is **acyclic** -- or **too short to tell** when it
    has fewer than :data:`SHORTEST_TO_TELL` actions (no pattern of two or more steps can repeat
    twice in it).

    Examples
    --------
    With A = R1+L2+R3 and B = L1+R2+L3, the two tripods:

    >>> A, B = "R1+L2+R3", "L1+R2+L3"
    >>> gait(f"{A},{B},{A},{B}").verdict
    'cyclic (period 2)'
    >>> gait(f"R1,{A},{B},{A},{B}").verdict
    'cyclic (period 2 after 1 start-up action)'
    >>> gait(f"{A},{B},{A},{B},{A}").verdict  # the tail is a prefix of the pattern
    'cyclic (period 2)'
    >>> gait(f"{A},{B},{A}").verdict  # 1.5 periods only
    'too short to tell (3 actions)'
    >>> gait(f"{A},{B},{A},{B},R1+L2,L1+R3,{A},{B},{A}").verdict
    'acyclic'

    Tripods in their labels, but the last one advances 2 mm where its pattern advanced 12:

    >>> gait(f"{A},{B},{A},{B},{A},{B}", "0,12,12,12,12,2").verdict
    'acyclic'
    >>> gait(f"{A},{B},{A},{B},{A},{B}", "0,12,12,12,12,12").verdict
    'cyclic (period 2 after 1 start-up action)'
    """
    steps = advance_list(advances) if advances is not None else None
    if isinstance(actions, str):
        texts = None if steps is None else ",".join(repr(v) for v in steps)
        return _gait_of_text(actions, texts)
    return _gait_of(tuple(actions), steps)


@functools.lru_cache(maxsize=1 << 16)
def _gait_of_text(actions: str, advances: str | None) -> Gait:
    # a study's runs repeat their walks, and a report asks for each several times
    steps = None if advances is None else advance_list(advances)
    return _gait_of(swing_sets(actions), steps)


def _gait_of(seq: tuple[Any, ...], advances: tuple[float, ...] | None = None) -> Gait:
    m = len(seq)
    if advances is not None and len(advances) != m:
        raise ValueError(f"{m} actions but {len(advances)} advances")

    def same(i: int, j: int) -> bool:
        if seq[i] != seq[j]:
            return False
        return advances is None or abs(advances[i] - advances[j]) <= ADVANCE_TOLERANCE + 1e-12

    for period in range(1, m // MIN_PERIODS + 1):
        for start_up in range(0, MAX_START_UP + 1):
            if m - start_up < MIN_PERIODS * period:
                continue
            if all(same(i, i + period) for i in range(start_up, m - period)):
                return Gait(seq, True, period, start_up, advances)
    return Gait(seq, False, None, None, advances)


# --------------------------------------------------------------------------------------------
# Correlations with the obstacles overcome


def obstacle_correlations(runs: pd.DataFrame) -> list[dict[str, Any]]:
    """Rank correlations of walked distance and cycles to the maximum with the obstacles each run
    overcame (small, large, all), per m and pooled over every m."""
    runs = runs.assign(
        small=runs["small_left"] + runs["small_right"],
        large=runs["large_left"] + runs["large_right"],
    )
    runs = runs.assign(obstacles=runs["small"] + runs["large"])
    rows: list[dict[str, Any]] = []
    groups: list[tuple[str, pd.DataFrame]] = [("all", runs)]
    groups += [(str(m), part) for m, part in runs.groupby("m", sort=True)]
    for label, part in groups:
        for outcome in ("distance", "cycles_to_max"):
            y = pd.to_numeric(part[outcome], errors="coerce").astype(float)
            if y.isna().all():
                continue
            for measure in ("small", "large", "obstacles"):
                rows.append(
                    {"m": label, "outcome": outcome, "measure": measure}
                    | spearman(part[measure].to_numpy(float), y.to_numpy(float))
                )
    return rows
