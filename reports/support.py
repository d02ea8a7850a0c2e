"""How sure a claim's verdict is: a bootstrap over the runs of each cell.

Each resample draws, within every (terrain, m) cell, as many runs as the cell has, with
replacement, and decides the claim again on what it drew: the best walk of each cell for the claims
about distances, gaits and obstacles; every drawn run's cycles for the claims about cycles. The
*support* is the share of resamples in which the claim holds. A verdict resting on one lucky run
shows it: the resamples that miss that run decide otherwise.

Seeded (:data:`reports._stats.SUPPORT` and the claim's position, the reports' one policy for
random numbers) and deterministic; fast because a claim is decided
once per distinct combination of what it reads, not once per resample.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd

from reports._stats import SUPPORT, draws, generator, jarque_bera_rows, rank_correlation_rows

__all__ = [
    "best_rows",
    "best_support",
    "every_cell_support",
    "median_trend_support",
    "no_farther_support",
    "rejection_support",
    "resample_cells",
]


def resample_cells(
    runs: pd.DataFrame, resamples: int, stream: int
) -> tuple[list[tuple[str, int]], list[np.ndarray]]:
    """Per (terrain, m) cell of ``runs``: positions into ``runs`` of the drawn runs.

    Returns the cells (in order of first appearance of the terrain, then m) and per cell an array
    ``(resamples, n)`` of row positions, each row a draw with replacement of the cell's n runs.
    """
    rng = generator(SUPPORT, stream)
    order = {name: i for i, name in enumerate(dict.fromkeys(runs["terrain"]))}
    keys = sorted(
        {(str(t), int(m)) for t, m in zip(runs["terrain"], runs["m"], strict=True)},
        key=lambda key: (order[key[0]], key[1]),
    )
    # each cell's positions, ascending (one grouping, not one scan of the runs per cell)
    cells = pd.DataFrame(
        {"terrain": runs["terrain"].astype(str).to_numpy(), "m": runs["m"].astype(int).to_numpy()}
    )
    found = {(str(t), int(m)): at for (t, m), at in cells.groupby(["terrain", "m"]).indices.items()}
    drawn = []
    for key in keys:
        positions = np.sort(found[key])
        drawn.append(positions[draws(rng, len(positions), resamples)])
    return keys, drawn


def best_rows(
    runs: pd.DataFrame, resamples: int, stream: int
) -> tuple[list[tuple[str, int]], np.ndarray]:
    """Per resample and cell, the position in ``runs`` of the best drawn run.

    The best walk of a drawn cell is its farthest drawn run (ties: the lowest run), as
    :func:`reports.analysis.best_runs` picks it. Returns the cells (as :func:`resample_cells`)
    and an array ``(resamples, cells)`` of positions.
    """
    ranked = np.lexsort((runs["run"].to_numpy(), -runs["distance"].astype(float).to_numpy()))
    rank = np.empty(len(runs), dtype=np.int64)
    rank[ranked] = np.arange(len(runs))
    keys, picked = resample_cells(runs, resamples, stream)
    best = np.empty((resamples, len(picked)), dtype=np.int64)
    by_size: dict[int, list[int]] = {}
    for j, d in enumerate(picked):
        by_size.setdefault(d.shape[1], []).append(j)
    for cells in by_size.values():  # the cells of one size at once: cells × resamples × runs
        best[:, cells] = ranked[rank[np.stack([picked[j] for j in cells])].min(axis=2)].T
    return keys, best


def best_support(
    runs: pd.DataFrame,
    decide: Callable[[pd.DataFrame], bool],
    reads: Sequence[str],
    resamples: int,
    stream: int,
) -> float | None:
    """Share of resamples in which ``decide(best walks)`` is True.

    ``runs``: every run of the evaluator (``terrain, m, run, distance`` and what ``decide`` reads);
    the best walks of a resample are picked by :func:`best_rows`. ``reads``: columns that
    determine the decision (it is made once per distinct combination of them over the cells).
    """
    if runs.empty or resamples <= 0:
        return None
    runs = runs.reset_index(drop=True)
    _, best = best_rows(runs, resamples, stream)
    codes = pd.MultiIndex.from_frame(runs[list(reads)].astype(str)).factorize()[0]
    combos, first, counts = np.unique(codes[best], axis=0, return_index=True, return_counts=True)
    holds = 0
    for k in range(len(combos)):
        if decide(runs.iloc[best[first[k]]].reset_index(drop=True)):
            holds += int(counts[k])
    return holds / resamples


def every_cell_support(
    runs: pd.DataFrame,
    decide: Callable[[pd.DataFrame], bool],
    reads: Sequence[str],
    resamples: int,
    stream: int,
    *,
    needs: np.ndarray | None = None,
) -> float | None:
    """:func:`best_support` for a claim that holds when it holds of every cell's best walk
    alone (and, with ``needs``, when at least one best walk has ``needs`` True).

    Each run is decided once, as a one-row frame (per distinct combination of ``reads``), and
    the resamples are counted with array operations: the cost no longer grows with the number
    of distinct combinations over the cells, which for a study of hundreds of terrains is one
    per resample.
    """
    if runs.empty or resamples <= 0:
        return None
    runs = runs.reset_index(drop=True)
    _, best = best_rows(runs, resamples, stream)
    codes, first = pd.MultiIndex.from_frame(runs[list(reads)].astype(str)).factorize()[0], {}
    for position, code in enumerate(codes.tolist()):
        first.setdefault(code, position)
    verdicts = {code: decide(runs.iloc[[at]].reset_index(drop=True)) for code, at in first.items()}
    ok = np.array([verdicts[code] for code in codes.tolist()], dtype=bool)
    holds = ok[best].all(axis=1)
    if needs is not None:
        holds &= np.asarray(needs, dtype=bool)[best].any(axis=1)
    return float(holds.mean())


def no_farther_support(
    runs: pd.DataFrame, pairs: Sequence[tuple[str, str]], resamples: int, stream: int
) -> float | None:
    """Share of resamples in which, for every ``(near, far)`` pair of terrains, the best walk on
    ``near`` is no shorter than on ``far`` at every shared m and longer at some m (claims 2, 3).

    Every pair's shared cells are compared at once, in blocks of :data:`PAIR_BLOCK` pairs: the
    gaps ``near - far`` of a block form one array (resamples × cells of the block's pairs), and
    each pair's least and greatest gap come from one ``reduceat`` over its cells. The same
    comparisons as one pair at a time (the tests keep that reference), in one pass.
    """
    if runs.empty or resamples <= 0:
        return None
    runs = runs.reset_index(drop=True)
    keys, best = best_rows(runs, resamples, stream)
    distance = runs["distance"].astype(float).to_numpy()[best]
    column = {key: j for j, key in enumerate(keys)}
    ms_of: dict[str, set[int]] = {}
    for t, m in keys:
        ms_of.setdefault(t, set()).add(m)
    near_cols: list[int] = []
    far_cols: list[int] = []
    starts: list[int] = []
    for near, far in pairs:
        shared = sorted(ms_of.get(near, set()) & ms_of.get(far, set()))
        if not shared:
            return 0.0
        starts.append(len(near_cols))
        near_cols += [column[near, m] for m in shared]
        far_cols += [column[far, m] for m in shared]
    holds = np.ones(resamples, dtype=bool)
    by_cell = np.ascontiguousarray(distance.T)  # cells × resamples: a cell's draws in one row
    near_at, far_at = np.asarray(near_cols), np.asarray(far_cols)
    bounds = np.asarray([*starts, len(near_cols)])
    for first in range(0, len(starts), PAIR_BLOCK):
        last = min(first + PAIR_BLOCK, len(starts))
        lo, hi = bounds[first], bounds[last]
        gap = by_cell[near_at[lo:hi]] - by_cell[far_at[lo:hi]]
        offsets = bounds[first:last] - lo
        least = np.minimum.reduceat(gap, offsets, axis=0)
        greatest = np.maximum.reduceat(gap, offsets, axis=0)
        holds &= ((least >= 0) & (greatest > 0)).all(axis=0)
        if not holds.any():  # fails in every resample already: the rest cannot change that
            break
    return float(holds.mean())


#: Pairs of terrains compared at once by :func:`no_farther_support` (bounds its memory: a
#: block's gaps are resamples × its pairs' shared cells).
PAIR_BLOCK = 128


def median_trend_support(
    cycles: pd.DataFrame, terrains: Sequence[str], threshold: float, resamples: int, stream: int
) -> float | None:
    """Share of resamples of ``cycles`` (``terrain, m, cycles_to_max``) in which, on every one of
    ``terrains``, Spearman's rho between m and the median cycles is at least ``threshold``
    (claim 5); undefined correlations count as not holding."""
    rows = cycles[cycles["terrain"].isin(set(terrains))].dropna(subset=["cycles_to_max"])
    if rows.empty:
        return None
    rows = rows.reset_index(drop=True)
    values = rows["cycles_to_max"].astype(float).to_numpy()
    keys, picked = resample_cells(rows, resamples, stream)
    drawn = dict(zip(keys, picked, strict=True))
    holds = np.ones(resamples, dtype=bool)
    for name in dict.fromkeys(t for t, _ in keys):
        ms = [m for t, m in keys if t == name]
        if len(ms) < 3:
            return 0.0
        medians = [np.median(values[drawn[name, m]], axis=1) for m in ms]
        rho = rank_correlation_rows(np.column_stack(medians), ms)
        holds &= np.nan_to_num(rho, nan=-np.inf) >= threshold
        if not holds.any():  # fails in every resample already: the rest cannot change that
            break
    return float(holds.mean())


def rejection_support(
    cycles: pd.DataFrame, alpha: float, resamples: int, stream: int
) -> float | None:
    """Share of resamples of ``cycles`` in which the Jarque-Bera test (scipy's asymptotic
    chi-square(2) p-value) rejects normality at ``alpha`` in every cell where it is defined, and
    is defined somewhere (claim 6)."""
    rows = cycles.dropna(subset=["cycles_to_max"]).reset_index(drop=True)
    if rows.empty:
        return None
    values = rows["cycles_to_max"].astype(float).to_numpy()
    _, picked = resample_cells(rows, resamples, stream)
    rejected = np.ones(resamples, dtype=bool)
    defined = np.zeros(resamples, dtype=bool)
    for d in picked:
        if d.shape[1] < 3:
            continue
        x = values[d]
        ok = ((x - x.mean(axis=1, keepdims=True)) ** 2).mean(axis=1) > 0
        _, p = jarque_bera_rows(x)  # scipy's test, every resample at once
        rejected &= ~ok | (p < alpha)
        defined |= ok
        if not rejected.any():  # fails in every resample already: the rest cannot change that
            break
    return float((rejected & defined).mean())
