"""The reports' statistics, in one place: ranks, correlations, the bootstrap, the model fits, the
Kaplan–Meier median, the Jarque–Bera test, and the one policy for random numbers.

:mod:`reports.analysis` (the paper's tables), :mod:`reports.support` (the claims' bootstrap),
:mod:`reports.complexity` (the complexity study) and :mod:`reports.figures` (jittered dots) take
their statistics from here. ``scipy.stats`` does the work where it has the statistic: ranks
(``rankdata``), Spearman's ρ and its matrix (``spearmanr``), ρ of many rows of ranks at once
(``pearsonr`` along an axis), Jarque–Bera of one sample or of every row (``jarque_bera``), the
Kaplan–Meier median (``ecdf`` of right-censored data) and the percentile bootstrap of a mean
(``bootstrap``, drawing from the purpose's generator). It is imported inside the functions, so
that building a report imports it only when a statistic is computed. What ``scipy.stats`` has no
batched form for — Spearman's ρ in 1000 resamples at once, from how often each resample drew each
value; least squares over resampled groups; a ridge with a grouped cross-validated penalty — is a
few lines of numpy here.

**Random numbers.** Every random choice of a report comes from :func:`generator`:
``numpy.random.default_rng(SeedSequence([seed, *words, *keys]))``, where a :class:`Purpose`
names the choice and fixes its seed and words, and the keys say which cell it is for (a claim's
position, an m, a bin). The purposes keep the streams the reports drew before they shared this
module, so every number is the same; :data:`RESAMPLES` is the one resample count.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "ALPHA",
    "BINS",
    "CLAIMS_SEED",
    "COMPLEXITY_SEED",
    "CONFIDENCE",
    "CORRELATIONS",
    "COSTS",
    "FOLDS",
    "JB_TABLE",
    "JITTER_CENSORED",
    "JITTER_OBSTACLES",
    "MC_DRAWS",
    "MC_MAX_N",
    "PENALTIES",
    "QUANTILE_METHOD",
    "REGRESSION_BANDS",
    "RESAMPLES",
    "SPLIT",
    "SUPPORT",
    "TEST_SHARE",
    "Purpose",
    "bootstrap_least_squares",
    "bootstrap_mean_interval",
    "bootstrap_spearman",
    "draw_counts",
    "draws",
    "fit_ridge",
    "generator",
    "jarque_bera",
    "jarque_bera_rows",
    "jb_small_sample_p",
    "jb_statistics",
    "kaplan_meier_median",
    "nan_percentiles",
    "percentile_tails",
    "predict",
    "r2",
    "rank_correlation",
    "rank_correlation_rows",
    "rankdata",
    "resampled_ranks",
    "ridge",
    "spearman",
    "spearman_matrix",
    "split_terrains",
]

# --------------------------------------------------------------------------------------------
# The one policy for random numbers

#: Bootstrap resamples, everywhere (the claims' support, the complexity study's intervals).
RESAMPLES = 1000
#: Seed of the claims' bootstrap (:mod:`reports.support`), recorded in report.json.
CLAIMS_SEED = 20240
#: Seed of the complexity study's random choices (split, folds, resamples), in report.json.
COMPLEXITY_SEED = 20241
#: Two-sided coverage of every interval.
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Purpose:
    """One random choice of the reports: its seed and the words that follow it in the
    :class:`numpy.random.SeedSequence` (:func:`generator` appends the cell's keys)."""

    name: str
    seed: int
    words: tuple[int, ...] = ()


#: A claim's bootstrap over the runs of each cell; key: the claim's position.
SUPPORT = Purpose("claim support", CLAIMS_SEED)
#: Resamples of the terrains for the complexity study's ρ intervals; key: m.
CORRELATIONS = Purpose("rank correlation intervals", COMPLEXITY_SEED, (1,))
#: The split of the terrains into training and test terrains.
SPLIT = Purpose("held-out split", COMPLEXITY_SEED, (2,))
#: The cross-validation folds of the ridge penalty.
FOLDS = Purpose("cross-validation folds", COMPLEXITY_SEED, (3,))
#: Resamples of a bin's outcomes; keys: m, the bin.
BINS = Purpose("binned means", COMPLEXITY_SEED, (4,))
#: Resamples of whole terrains for the cost of a small and a large obstacle.
COSTS = Purpose("obstacle costs", COMPLEXITY_SEED, (5,))
#: The Monte-Carlo table of the Jarque–Bera statistic under normality; key: n.
JB_TABLE = Purpose("Jarque-Bera table", 0x4A42)
#: Sideways jitter of the runs' dots over Fig. 5's boxes (a stable SVG).
JITTER_CENSORED = Purpose("jitter of cycles to the optimum", 1)
#: Sideways jitter of the runs' dots over the obstacle counts (a stable SVG).
JITTER_OBSTACLES = Purpose("jitter of obstacle counts", 0)
#: The bootstrap of the complexity figure's regression bands (seaborn's ``regplot``); keys: the
#: panel, m.
REGRESSION_BANDS = Purpose("regression bands of outcomes on obstacles", 2)


def generator(purpose: Purpose, *keys: int, seed: int | None = None) -> np.random.Generator:
    """The random numbers of ``purpose`` for the cell ``keys``: the same every time.

    ``seed`` replaces the purpose's seed (a caller asking for another split, say).

    Examples
    --------
    >>> a, b = generator(SUPPORT, 3).integers(0, 100, 3), generator(SUPPORT, 3).integers(0, 100, 3)
    >>> bool((a == b).all()), bool((a == generator(SUPPORT, 4).integers(0, 100, 3)).all())
    (True, False)
    """
    words = [purpose.seed if seed is None else seed, *purpose.words, *map(int, keys)]
    return np.random.default_rng(np.random.SeedSequence(words))


def draws(rng: np.random.Generator, n: int, resamples: int = RESAMPLES) -> np.ndarray:
    """Indices of ``resamples`` draws with replacement of ``n`` values: (resamples, n)."""
    return rng.integers(0, n, (resamples, n))


def draw_counts(drawn: np.ndarray, n: int) -> np.ndarray:
    """How often each resample (a row of ``drawn``, indices into ``n`` values) drew each value:
    (B, n) floats, one bincount over all rows at once."""
    offsets = (drawn + n * np.arange(len(drawn))[:, None]).ravel()
    return np.bincount(offsets, minlength=n * len(drawn)).reshape(len(drawn), n).astype(float)


def percentile_tails(confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The percentiles bounding a two-sided interval of ``confidence``: (2.5, 97.5) for 0.95."""
    return 100 * (1 - confidence) / 2, 100 * (1 + confidence) / 2


def nan_percentiles(values: np.ndarray, qs: Sequence[float]) -> list[np.ndarray]:
    """``np.nanpercentile(values, q, axis=0)`` for each q (linear interpolation), over all
    columns at once; NaN where a column holds no finite value. nanpercentile itself walks the
    columns one by one in Python once any value is NaN."""
    ordered = np.sort(values, axis=0)  # NaN last
    finite = np.sum(~np.isnan(values), axis=0)
    out = []
    for q in qs:
        position = (np.maximum(finite, 1) - 1) * (q / 100)
        below = np.floor(position).astype(np.intp)
        above = np.minimum(below + 1, np.maximum(finite, 1) - 1)
        low = np.take_along_axis(ordered, below[None], axis=0)[0]
        high = np.take_along_axis(ordered, above[None], axis=0)[0]
        t = position - below
        step = high - low  # numpy's lerp, for the same last bit
        value = np.where(t >= 0.5, high - step * (1 - t), low + step * t)
        out.append(np.where(finite > 0, value, np.nan))
    return out


def bootstrap_mean_interval(
    y: np.ndarray,
    rng: np.random.Generator,
    resamples: int = RESAMPLES,
    confidence: float = CONFIDENCE,
) -> tuple[float, float]:
    """The percentile bootstrap interval of the mean of ``y``: :func:`scipy.stats.bootstrap`
    (``method="percentile"``, drawing from ``rng``); one value: that value twice (every resample
    draws it; scipy wants two).

    Examples
    --------
    >>> low, high = bootstrap_mean_interval(np.array([1.0, 2.0, 3.0, 10.0]), generator(BINS, 0))
    >>> 1.0 <= low < 4.0 < high <= 10.0
    True
    """
    y = np.asarray(y, dtype=float)
    if len(y) < 2:
        return float(y[0]), float(y[0])
    from scipy import stats

    result = stats.bootstrap(
        (y,),
        np.mean,
        n_resamples=resamples,
        confidence_level=confidence,
        method="percentile",
        vectorized=True,
        rng=rng,
    )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


# --------------------------------------------------------------------------------------------
# Ranks and rank correlations


def rankdata(values: Any, axis: int | None = None) -> np.ndarray:
    """Average ranks from 1 (tied values share the mean of their ranks) along ``axis`` (None:
    of the flattened values): :func:`scipy.stats.rankdata`.

    Examples
    --------
    >>> rankdata([10, 30, 20, 20]).tolist()
    [1.0, 4.0, 2.5, 2.5]
    """
    from scipy import stats

    return stats.rankdata(np.asarray(values, dtype=float), axis=axis)


def spearman(x: Sequence[float], y: Sequence[float]) -> dict[str, Any]:
    """Spearman's rank correlation and its two-sided p-value (:func:`scipy.stats.spearmanr`),
    or an honest "undefined" (fewer than 3 finite pairs, or a constant variable).

    Examples
    --------
    >>> round(spearman([1, 2, 3, 4], [1, 3, 2, 4])["rho"], 12)
    0.8
    >>> spearman([1, 2, 3], [5, 5, 5])["note"]
    'undefined: a variable is constant'
    """
    a = np.asarray(x, dtype=float)
    b = np.asarray(y, dtype=float)
    keep = np.isfinite(a) & np.isfinite(b)
    a, b = a[keep], b[keep]
    n = len(a)
    if n < 3:
        return {"rho": None, "p": None, "n": n, "note": f"undefined: only {n} pair(s)"}
    if np.all(a == a[0]) or np.all(b == b[0]):
        return {"rho": None, "p": None, "n": n, "note": "undefined: a variable is constant"}
    from scipy import stats

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = stats.spearmanr(a, b)
    return {"rho": float(result.statistic), "p": float(result.pvalue), "n": n, "note": ""}


def spearman_matrix(values: np.ndarray) -> np.ndarray:
    """Spearman's ρ between every pair of columns of ``values`` (n, k):
    :func:`scipy.stats.spearmanr`'s (k, k) matrix; NaN where a column is constant."""
    from scipy import stats

    values = np.asarray(values, dtype=float)
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore")  # a constant column: NaN, as documented
        rho = stats.spearmanr(values).statistic
    if values.shape[1] == 2:  # scipy gives the one coefficient of two columns
        return np.array([[1.0, rho], [rho, 1.0]])
    return np.asarray(rho, dtype=float)


def rank_correlation_rows(y: np.ndarray, x: Sequence[float]) -> np.ndarray:
    """Spearman's ρ of each row of ``y`` (B, n) with ``x`` (n,): Pearson's r of their average
    ranks, row by row (:func:`scipy.stats.pearsonr` along ``axis=1``, which
    :func:`scipy.stats.spearmanr` has no row-wise form of); NaN for a constant row."""
    from scipy import stats

    ranks = rankdata(y, axis=1)
    x_ranks = np.broadcast_to(rankdata(x), ranks.shape)
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore")  # a constant row: NaN
        return np.asarray(stats.pearsonr(ranks, x_ranks, axis=1).statistic, dtype=float)


def rank_correlation(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman's ρ of two columns; NaN for fewer than 3 values or a constant column."""
    if len(a) < 3 or np.all(a == a[0]) or np.all(b == b[0]):
        return float("nan")
    return float(spearman_matrix(np.column_stack([a, b]))[0, 1])


def resampled_ranks(column: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """The rank of each value of ``column`` (n,) among the values drawn by each resample, given
    as how often it drew each value (``weights``, (B, n)); ties get their mean rank, as
    :func:`scipy.stats.rankdata`. Equal to ranking each drawn sample, without sorting it."""
    order = np.argsort(column, kind="stable")
    sorted_values = column[order]
    starts = np.flatnonzero(np.r_[True, sorted_values[1:] != sorted_values[:-1]])
    group = np.empty(len(column), dtype=np.int64)
    group[order] = np.cumsum(np.r_[True, sorted_values[1:] != sorted_values[:-1]]) - 1
    drawn = np.add.reduceat(weights[:, order], starts, axis=1)
    below = np.cumsum(drawn, axis=1) - drawn
    return (below + (drawn + 1) / 2)[:, group]


def bootstrap_spearman(x: np.ndarray, y: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Spearman's ρ of every column of ``x`` with every column of ``y`` in each resample, the
    resamples given as draw counts ``weights`` (B, n): (B, kx, ky); NaN where a resample holds
    one value only."""

    total = weights.sum(axis=1, keepdims=True)

    def standardized(values: np.ndarray) -> np.ndarray:
        out = np.empty((weights.shape[0], values.shape[1], weights.shape[1]))
        for j, column in enumerate(values.T):
            ranks = resampled_ranks(column, weights)
            ranks -= (weights * ranks).sum(axis=1, keepdims=True) / total
            spread = np.sqrt((weights * ranks**2).sum(axis=1, keepdims=True))
            with np.errstate(invalid="ignore", divide="ignore"):
                out[:, j] = ranks / spread
        return out

    with np.errstate(invalid="ignore"):
        zx = standardized(x) * weights[:, None, :]
        return np.matmul(zx, standardized(y).transpose(0, 2, 1))


# --------------------------------------------------------------------------------------------
# Model fits: least squares over resampled groups, ridge with held-out folds

#: Share of the terrains held out to score the models.
TEST_SHARE = 0.3
#: Ridge penalties tried (times the training rows), chosen by grouped 5-fold cross-validation.
PENALTIES = (1e-4, 1e-3, 1e-2, 1e-1, 1.0)


def bootstrap_least_squares(
    x: np.ndarray, y: np.ndarray, groups: np.ndarray, rng: np.random.Generator, resamples: int
) -> tuple[np.ndarray, np.ndarray]:
    """Least squares of ``y`` on ``x`` and its percentile-bootstrap replicates over whole groups
    (``groups``: each row's group index, 0 ... G − 1): (the fit's coefficients, (resamples, k)).

    Batched: the normal equations of a resample are the sums of those of the groups it drew,
    weighted by how often it drew each.
    """
    n_groups = int(groups.max()) + 1
    gram = np.einsum("ni,nj->nij", x, x)
    cross = x * y[:, None]
    per_group_gram = np.zeros((n_groups, x.shape[1], x.shape[1]))
    per_group_cross = np.zeros((n_groups, x.shape[1]))
    np.add.at(per_group_gram, groups, gram)
    np.add.at(per_group_cross, groups, cross)
    point = np.linalg.lstsq(x, y, rcond=None)[0]
    weights = draw_counts(draws(rng, n_groups, resamples), n_groups)
    coef = np.einsum(
        "bij,bj->bi",
        np.linalg.pinv(np.einsum("bt,tij->bij", weights, per_group_gram)),
        weights @ per_group_cross,
    )
    return point, coef


def split_terrains(
    terrains: Sequence[str], test_share: float = TEST_SHARE, seed: int = COMPLEXITY_SEED
) -> tuple[list[str], list[str]]:
    """A seeded split of the terrain names into training and test terrains (disjoint, both
    non-empty for two or more terrains; the order of ``terrains`` does not matter)."""
    names = sorted(set(map(str, terrains)))
    order = generator(SPLIT, seed=seed).permutation(len(names))
    n_test = min(max(1, round(test_share * len(names))), len(names) - 1) if len(names) > 1 else 0
    test = sorted(names[i] for i in order[:n_test])
    return [n for n in names if n not in set(test)], test


def r2(y: np.ndarray, fitted: np.ndarray) -> float:
    """The coefficient of determination of ``fitted`` on ``y``; NaN when ``y`` is constant."""
    total = float(np.sum((y - y.mean()) ** 2))
    return 1 - float(np.sum((y - fitted) ** 2)) / total if total > 0 else float("nan")


def ridge(x: np.ndarray, y: np.ndarray, penalty: float) -> tuple[np.ndarray, np.ndarray]:
    """Ridge on columns standardized by the training rows: (coefficients on the standardized
    columns, the standardization) -> use :func:`predict`."""
    mean, scale = x.mean(axis=0), x.std(axis=0)
    scale = np.where(scale > 0, scale, np.inf)  # a constant column gets no weight
    z = (x - mean) / scale
    gram = z.T @ z + penalty * len(y) * np.eye(z.shape[1])
    coef = np.linalg.lstsq(gram, z.T @ (y - y.mean()), rcond=None)[0]  # singular: min-norm
    return np.concatenate([[y.mean()], coef]), np.stack([mean, scale])


def predict(model: tuple[np.ndarray, np.ndarray], x: np.ndarray) -> np.ndarray:
    """A :func:`ridge` model's predictions for the rows of ``x``."""
    coef, (mean, scale) = model
    return coef[0] + ((x - mean) / scale) @ coef[1:]


def fit_ridge(
    x: np.ndarray, y: np.ndarray, groups: np.ndarray, penalties: Sequence[float] = PENALTIES
) -> tuple[tuple[np.ndarray, np.ndarray], float]:
    """Ridge with its penalty chosen by 5-fold cross-validation over whole groups (terrains):
    (the model fitted on every row, the penalty). Fewer than 5 groups: the first penalty."""
    unique = np.unique(groups)
    folds = np.arange(len(unique)) % 5
    fold_of = dict(zip(unique, generator(FOLDS).permutation(folds), strict=True))
    fold = np.array([fold_of[g] for g in groups])
    best, best_error = penalties[0], np.inf
    for penalty in penalties if len(unique) >= 5 else ():
        error = 0.0
        for f in range(5):
            train, test = fold != f, fold == f
            model = ridge(x[train], y[train], penalty)
            error += float(np.sum((y[test] - predict(model, x[test])) ** 2))
        if error < best_error - 1e-12:
            best, best_error = penalty, error
    return ridge(x, y, best), best


# --------------------------------------------------------------------------------------------
# Time to an event: the Kaplan–Meier median


def kaplan_meier_median(times: Sequence[float], censored: Sequence[bool]) -> float | None:
    """The Kaplan–Meier median (:func:`scipy.stats.ecdf` of right-censored data): the first time
    at which the estimated share of runs still short of the event falls to one half or below;
    None when it never does (too many censored runs).

    Examples
    --------
    Three of five runs reached the optimum (at 10, 30, 50 cycles), two ran 100 cycles without:

    >>> kaplan_meier_median([10, 30, 50, 100, 100], [False, False, False, True, True])
    50.0
    >>> kaplan_meier_median([10, 100, 100], [False, True, True]) is None
    True
    """
    t = np.asarray(times, dtype=float)
    c = np.asarray(censored, dtype=bool)
    if c.all():
        return None
    from scipy import stats

    survival = stats.ecdf(stats.CensoredData(uncensored=t[~c], right=t[c])).sf
    below = np.flatnonzero(survival.probabilities <= 0.5 + 1e-12)
    return float(survival.quantiles[below[0]]) if len(below) else None


# --------------------------------------------------------------------------------------------
# Normality: the Jarque–Bera test, with the small-sample table the paper's MATLAB used

#: Significance level of the Jarque–Bera test (the paper's h at 5 %).
ALPHA = 0.05
#: Quartiles as MATLAB's ``quantile``/``prctile`` compute them (the paper used MATLAB): the
#: piecewise-linear interpolation with p_i = (i - 0.5) / n, numpy's "hazen" method.
QUANTILE_METHOD = "hazen"
#: The small-sample Jarque–Bera p-value: Monte-Carlo draws of the statistic under normality (as
#: MATLAB's ``jbtest`` tabulates it, which the paper used), for samples of at most MC_MAX_N values.
MC_DRAWS = 20_000
MC_MAX_N = 200


def jarque_bera(x: np.ndarray) -> tuple[float, float]:
    """:func:`scipy.stats.jarque_bera`'s statistic and asymptotic chi-square(2) p-value of 1-d
    ``x`` (NaN for a constant sample)."""
    from scipy import stats

    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        result = stats.jarque_bera(np.asarray(x, dtype=float))
    return float(result.statistic), float(result.pvalue)


def jarque_bera_rows(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`scipy.stats.jarque_bera` of each row of ``x`` (``axis=1``): the statistics and
    their asymptotic chi-square(2) p-values; NaN for a constant row."""
    from scipy import stats

    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        result = stats.jarque_bera(np.asarray(x, dtype=float), axis=1)
    return np.asarray(result.statistic, dtype=float), np.asarray(result.pvalue, dtype=float)


def jb_statistics(x: np.ndarray) -> np.ndarray:
    """The Jarque–Bera statistic of each row of ``x`` (:func:`jarque_bera_rows`)."""
    return jarque_bera_rows(x)[0]


@functools.lru_cache(maxsize=32)
def _jb_null(n: int) -> np.ndarray:
    return np.sort(jb_statistics(generator(JB_TABLE, n).standard_normal((MC_DRAWS, n))))


def jb_small_sample_p(statistic: float, n: int) -> float | None:
    """P(JB >= statistic) for n normal values, by Monte Carlo (MC_DRAWS draws, fixed seed).

    The asymptotic chi-square(2) p-value is far too large for small samples (at n = 10 the 5 %
    critical value is about 2.5, not 5.99), so scipy's test rarely rejects there; MATLAB's
    ``jbtest`` uses a Monte-Carlo table instead. None for n < 3 or n > MC_MAX_N.

    Examples
    --------
    >>> 0.04 < jb_small_sample_p(2.46, 10) < 0.06
    True
    """
    if n < 3 or n > MC_MAX_N or not math.isfinite(statistic):
        return None
    null = _jb_null(n)
    exceed = len(null) - np.searchsorted(null, statistic, side="left")
    return float((exceed + 1) / (len(null) + 1))
