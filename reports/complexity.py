"""The paper's open question answered from a complexity study: which measures predict what.

The inputs are the study's ``results.csv`` (one row per run) and ``complexity.csv`` (one row per
terrain × m: ``terrain, m, section, flat_distance`` and one column per measure of
:data:`terrainkit.complexity.MEASURES`). Everything below is computed from them:

- :func:`outcomes`: per terrain × m, the optimum's deficit against flat ground, the learner's gap
  to the optimum (median and best run), runs at the optimum, cycles to the maximum and cycles to
  the optimum (Kaplan–Meier median, runs that never reach it censored at their ``cycles``);
- :func:`correlations`: Spearman's ρ of every measure with every outcome **per m**, with
  percentile bootstrap intervals over terrains (seeded);
- :func:`held_out_models`: per outcome, a ridge model on the standardized measures and m fitted
  on part of the terrains and scored on the rest (:func:`split_terrains`: no terrain in both);
- :func:`binned`: outcome means over quantile bins of a measure, per m, with bootstrap intervals;
- :func:`verdicts`: the paper's expectations in words whose wording follows the numbers.

Longer than 500 lines for a reason: the outcomes, correlations, models, bins and verdicts are
one analysis whose steps share their seeds, intervals and frame; split, each would import the rest.

scipy and numpy only: a ridge with a grouped cross-validated penalty is a dozen lines of linear
algebra here, and batching the bootstraps (ranks from draw counts, sums of per-terrain normal
equations, percentiles of all cells at once) keeps the numbers of the complexity study's 211
terrains × 4 m at about 1 s (``benchmarks/complexity.py``) — a modelling library would not earn
its place. The section's figure is drawn by :func:`reports.figures.complexity_study_figure`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from terrainkit._io import plain_json

__all__ = [
    "COMPLEXITY_MEASURE",
    "CONFIDENCE",
    "MIN_TERRAINS",
    "NEGLIGIBLE_RHO",
    "OUTCOMES",
    "RESAMPLES",
    "SEED",
    "TEST_SHARE",
    "Outcome",
    "answer",
    "binned",
    "correlations",
    "held_out_models",
    "kaplan_meier_median",
    "load_complexity",
    "outcomes",
    "small_versus_large",
    "split_terrains",
    "verdicts",
]

#: Bootstrap resamples of the terrains (correlation intervals, verdicts, bins).
RESAMPLES = 1000
#: Base seed of every random choice here (the split, the resamples); the purpose is mixed in.
SEED = 20241
#: Two-sided coverage of every interval.
CONFIDENCE = 0.95
#: Share of the terrains held out to score the models.
TEST_SHARE = 0.3
#: "More complex" in the paper's first expectation: more obstacles on the section.
COMPLEXITY_MEASURE = "obstacles"
#: A rank correlation whose whole interval lies above −this rules out even a weak decrease.
NEGLIGIBLE_RHO = 0.1
#: Fewer terrains than this answer nothing (the paper's three, say): no section.
MIN_TERRAINS = 10
#: Ridge penalties tried (times the training rows), chosen by grouped 5-fold cross-validation.
PENALTIES = (1e-4, 1e-3, 1e-2, 1e-1, 1.0)


@dataclass(frozen=True)
class Outcome:
    """One outcome of a (terrain, m) cell: its column, unit and definition."""

    name: str
    unit: str
    summary: str


#: Every outcome :func:`outcomes` can compute, in its order.
OUTCOMES: tuple[Outcome, ...] = (
    Outcome("deficit", "mm", "flat-ground optimum − the terrain's exact optimum"),
    Outcome("gap_median", "mm", "exact optimum − the learner's median distance"),
    Outcome("gap_best", "mm", "exact optimum − the learner's best distance"),
    Outcome("share_at_optimum", "share", "learner runs that walked the exact optimum"),
    Outcome("cycles_to_max", "cycles", "median cycle at which a run first reached its maximum"),
    Outcome(
        "cycles_to_optimum",
        "cycles",
        "Kaplan–Meier median of the cycles to the exact optimum (runs that never reach it "
        "censored at their cycles); where under half the runs reach it: the cycles budget, a "
        "lower bound",
    ),
)


def _rng(*stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([SEED, *stream]))


def _tail(confidence: float = CONFIDENCE) -> tuple[float, float]:
    return 100 * (1 - confidence) / 2, 100 * (1 + confidence) / 2


# --------------------------------------------------------------------------------------------
# Data and outcomes


def load_complexity(data: Any) -> pd.DataFrame:
    """The study's ``complexity.csv`` (``data.complexity``, else read from ``data.folder``);
    an empty frame when the study has none."""
    frame = getattr(data, "complexity", None)
    if frame is None:
        from planner.study.results import read_complexity

        frame = read_complexity(Path(data.folder))
    return frame


def kaplan_meier_median(times: Sequence[float], censored: Sequence[bool]) -> float | None:
    """The Kaplan–Meier median: the first time at which the estimated share of runs still short
    of the event falls to one half or below; None when it never does (too many censored runs).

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
    survival = 1.0
    for value in np.unique(t[~c]):
        at_risk = int(np.sum(t >= value))
        events = int(np.sum((t == value) & ~c))
        survival *= 1 - events / at_risk
        if survival <= 0.5 + 1e-12:
            return float(value)
    return None


def outcomes(results: pd.DataFrame, complexity: pd.DataFrame, learner: str | None) -> pd.DataFrame:
    """Per (terrain, m) of ``complexity``: its measures and the outcomes of :data:`OUTCOMES`.

    ``results``: the study's runs; the optimum is their ``optimal_distance`` (else the distance of
    the ``optimal`` evaluator); ``learner`` names the evaluator whose runs give the gaps and
    cycles (None: only the deficit). Also ``optimum``, ``best_distance``, ``runs``,
    ``runs_at_optimum``, ``cycles_to_optimum_censored`` and ``advancing_actions`` (actions of the
    learner's best run that moved the trunk forward). Outcomes that cannot be computed are NaN.
    """
    base = complexity.copy()
    base["m"] = base["m"].astype(int)
    keys = ["terrain", "m"]
    optimum = pd.to_numeric(results["optimal_distance"], errors="coerce")
    from_rows = results.assign(_o=optimum).dropna(subset=["_o"]).groupby(keys)["_o"].first()
    optimal_rows = results[results["evaluator"] == "optimal"].groupby(keys)["distance"].max()
    best_optimum = from_rows.combine_first(optimal_rows).rename("optimum")
    out = base.join(best_optimum, on=keys)
    out["deficit"] = out["flat_distance"].astype(float) - out["optimum"].astype(float)
    columns = ["gap_median", "gap_best", "share_at_optimum", "cycles_to_max", "cycles_to_optimum"]
    rows = results[results["evaluator"] == learner] if learner else results.iloc[:0]
    if rows.empty:
        for name in (*columns, "best_distance", "runs", "runs_at_optimum", "advancing_actions"):
            out[name] = np.nan
        out["cycles_to_optimum_censored"] = False
        return out
    rows = rows.join(best_optimum, on=keys)
    distance = rows["distance"].astype(float)
    reached = distance >= rows["optimum"].astype(float) - 1e-9
    cycles_to_max = pd.to_numeric(rows["cycles_to_max"], errors="coerce").astype(float)
    budget = pd.to_numeric(rows["cycles"], errors="coerce").astype(float)
    rows = rows.assign(
        _distance=distance,
        _reached=reached,
        _time=cycles_to_max.where(reached, budget),
        _cycles=cycles_to_max,
    ).sort_values([*keys, "_distance", "run"], ascending=[True, True, False, True])
    grouped = rows.groupby(keys, sort=True)
    cells = grouped.agg(
        median_distance=("_distance", "median"),
        runs=("_distance", "size"),
        runs_at_optimum=("_reached", "sum"),
        cycles_to_max=("_cycles", "median"),
        budget=("_time", "max"),
    )
    best = rows.drop_duplicates(keys).set_index(keys)  # the farthest run, ties: the lowest run
    cells["best_distance"] = best["_distance"]
    cells["advancing_actions"] = (
        [_advancing(a) for a in best["advances"]] if "advances" in best else np.nan
    )
    times = rows["_time"].to_numpy(float)
    censored = ~rows["_reached"].to_numpy(bool)
    bounds = np.r_[0, np.cumsum(grouped.size().to_numpy())]
    km = [kaplan_meier_median(times[a:b], censored[a:b]) for a, b in itertools.pairwise(bounds)]
    cells["cycles_to_optimum_censored"] = [k is None for k in km]
    cells["cycles_to_optimum"] = [
        b if k is None else k for k, b in zip(km, cells.pop("budget"), strict=True)
    ]
    out = out.join(cells, on=keys)
    out["gap_median"] = out["optimum"] - out.pop("median_distance")
    out["gap_best"] = out["optimum"] - out["best_distance"]
    out["share_at_optimum"] = out["runs_at_optimum"] / out["runs"]
    out["cycles_to_optimum_censored"] = out["cycles_to_optimum_censored"].fillna(False).astype(bool)
    return out


def _advancing(text: Any) -> float:
    if not isinstance(text, str) or not text.strip():
        return np.nan
    return float(sum(float(v) > 0 for v in text.split(",")))


# --------------------------------------------------------------------------------------------
# Rank correlations per m, with bootstrap intervals over terrains


def _ranks_corr(values: np.ndarray) -> np.ndarray:
    """Spearman's ρ between every pair of columns of ``values`` (n, k): (k, k)."""
    from scipy import stats  # here: a report without a complexity study never loads scipy.stats

    ranks = stats.rankdata(values, axis=0)
    centred = ranks - ranks.mean(axis=0)
    spread = np.sqrt((centred**2).sum(axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        z = centred / spread
        return z.T @ z


def _resampled_ranks(column: np.ndarray, weights: np.ndarray) -> np.ndarray:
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


def _draw_counts(draws: np.ndarray, n: int) -> np.ndarray:
    """How often each resample (a row of ``draws``, indices into ``n`` values) drew each value:
    (B, n) floats, one bincount over all rows at once."""
    offsets = (draws + n * np.arange(len(draws))[:, None]).ravel()
    return np.bincount(offsets, minlength=n * len(draws)).reshape(len(draws), n).astype(float)


def _nan_percentiles(values: np.ndarray, qs: Sequence[float]) -> list[np.ndarray]:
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


def _bootstrap_corr(x: np.ndarray, y: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Spearman's ρ of every column of ``x`` with every column of ``y`` in each resample, the
    resamples given as draw counts ``weights`` (B, n): (B, kx, ky)."""

    total = weights.sum(axis=1, keepdims=True)

    def standardized(values: np.ndarray) -> np.ndarray:
        out = np.empty((weights.shape[0], values.shape[1], weights.shape[1]))
        for j, column in enumerate(values.T):
            ranks = _resampled_ranks(column, weights)
            ranks -= (weights * ranks).sum(axis=1, keepdims=True) / total
            spread = np.sqrt((weights * ranks**2).sum(axis=1, keepdims=True))
            with np.errstate(invalid="ignore", divide="ignore"):
                out[:, j] = ranks / spread
        return out

    with np.errstate(invalid="ignore"):  # NaN where a resample holds one value only
        zx = standardized(x) * weights[:, None, :]
        return np.matmul(zx, standardized(y).transpose(0, 2, 1))


def correlations(
    frame: pd.DataFrame,
    measures: Sequence[str],
    outcome_names: Sequence[str],
    resamples: int = RESAMPLES,
    confidence: float = CONFIDENCE,
) -> pd.DataFrame:
    """Spearman's ρ of each measure with each outcome at each m, with a percentile bootstrap
    interval over the terrains of that m (seeded by m; deterministic).

    Returns one row per (outcome, measure, m): ``rho, low, high, n`` (NaN where a variable is
    constant at that m or fewer than 3 terrains have both values).
    """
    rows = []
    low_q, high_q = _tail(confidence)
    split = len(measures)
    for m, part in frame.groupby("m", sort=True):
        values = part[[*measures, *outcome_names]].astype(float).dropna().to_numpy()
        n, k = values.shape
        point = _ranks_corr(values) if n >= 3 else np.full((k, k), np.nan)
        low, high = np.full((k, k), np.nan), np.full((k, k), np.nan)
        if n >= 3 and resamples > 0:
            weights = _draw_counts(_rng(1, int(m)).integers(0, n, (resamples, n)), n)
            boot = _bootstrap_corr(values[:, :split], values[:, split:], weights)
            low[:split, split:], high[:split, split:] = _nan_percentiles(boot, (low_q, high_q))
        for j, outcome in enumerate(outcome_names, start=split):
            for i, measure in enumerate(measures):
                defined = bool(np.isfinite(point[i, j]))
                rows.append(
                    {
                        "outcome": outcome,
                        "measure": measure,
                        "m": int(m),
                        "rho": float(point[i, j]) if defined else np.nan,
                        "low": float(low[i, j]) if defined else np.nan,
                        "high": float(high[i, j]) if defined else np.nan,
                        "n": n,
                    }
                )
    return pd.DataFrame(rows, columns=["outcome", "measure", "m", "rho", "low", "high", "n"])


# --------------------------------------------------------------------------------------------
# Held-out models


def split_terrains(
    terrains: Sequence[str], test_share: float = TEST_SHARE, seed: int = SEED
) -> tuple[list[str], list[str]]:
    """A seeded split of the terrain names into training and test terrains (disjoint, both
    non-empty for two or more terrains; the order of ``terrains`` does not matter)."""
    names = sorted(set(map(str, terrains)))
    order = np.random.default_rng(np.random.SeedSequence([seed, 2])).permutation(len(names))
    n_test = min(max(1, round(test_share * len(names))), len(names) - 1) if len(names) > 1 else 0
    test = sorted(names[i] for i in order[:n_test])
    return [n for n in names if n not in set(test)], test


def _r2(y: np.ndarray, fitted: np.ndarray) -> float:
    total = float(np.sum((y - y.mean()) ** 2))
    return 1 - float(np.sum((y - fitted) ** 2)) / total if total > 0 else float("nan")


def _ridge(x: np.ndarray, y: np.ndarray, penalty: float) -> tuple[np.ndarray, np.ndarray]:
    """Ridge on columns standardized by the training rows: (coefficients on the standardized
    columns, the standardization) -> use :func:`_predict`."""
    mean, scale = x.mean(axis=0), x.std(axis=0)
    scale = np.where(scale > 0, scale, np.inf)  # a constant column gets no weight
    z = (x - mean) / scale
    gram = z.T @ z + penalty * len(y) * np.eye(z.shape[1])
    coef = np.linalg.lstsq(gram, z.T @ (y - y.mean()), rcond=None)[0]  # singular: min-norm
    return np.concatenate([[y.mean()], coef]), np.stack([mean, scale])


def _predict(model: tuple[np.ndarray, np.ndarray], x: np.ndarray) -> np.ndarray:
    coef, (mean, scale) = model
    return coef[0] + ((x - mean) / scale) @ coef[1:]


def _fit(x: np.ndarray, y: np.ndarray, groups: np.ndarray) -> tuple[Any, float]:
    """Ridge with its penalty chosen by 5-fold cross-validation over whole terrains."""
    unique = np.unique(groups)
    folds = np.arange(len(unique)) % 5
    fold_of = dict(zip(unique, _rng(3).permutation(folds), strict=True))
    fold = np.array([fold_of[g] for g in groups])
    best, best_error = PENALTIES[0], np.inf
    for penalty in PENALTIES if len(unique) >= 5 else ():
        error = 0.0
        for f in range(5):
            train, test = fold != f, fold == f
            model = _ridge(x[train], y[train], penalty)
            error += float(np.sum((y[test] - _predict(model, x[test])) ** 2))
        if error < best_error - 1e-12:
            best, best_error = penalty, error
    return _ridge(x, y, best), best


def held_out_models(
    frame: pd.DataFrame,
    measures: Sequence[str],
    outcome_names: Sequence[str],
    test_share: float = TEST_SHARE,
    seed: int = SEED,
) -> dict[str, Any]:
    """Per outcome: ridge on m and the measures, fitted on the training terrains of
    :func:`split_terrains` and scored on the test terrains.

    Each outcome gets its held-out R² (``r2``), Spearman ρ of predictions and values pooled
    (``rho``) and per m (``rho_by_m``); the same with m alone (``r2_m_only``), and per measure the
    held-out R² of m and that measure alone (``single``), so one sees what each measure adds.
    """
    train_names, test_names = split_terrains(frame["terrain"], test_share, seed)
    train = frame["terrain"].astype(str).isin(train_names).to_numpy()
    test = frame["terrain"].astype(str).isin(test_names).to_numpy()
    groups = frame["terrain"].astype(str).to_numpy()
    m = frame["m"].to_numpy(float)
    models = []
    for outcome in outcome_names:
        y = frame[outcome].to_numpy(float)
        x_all = np.column_stack([m, frame[list(measures)].to_numpy(float)])
        ok = np.isfinite(y) & np.isfinite(x_all).all(axis=1)
        tr, te = train & ok, test & ok
        if tr.sum() < 3 or te.sum() < 3:
            continue
        model, penalty = _fit(x_all[tr], y[tr], groups[tr])
        predicted = _predict(model, x_all[te])
        baseline = _predict(_ridge(x_all[tr][:, :1], y[tr], 0.0), x_all[te][:, :1])
        by_m = {}
        for value in np.unique(m[te]):
            at = m[te] == value
            by_m[int(value)] = _rho(predicted[at], y[te][at])
        single = []
        for i, measure in enumerate(measures, start=1):
            columns = [0, i]
            fitted = _predict(_ridge(x_all[tr][:, columns], y[tr], 0.0), x_all[te][:, columns])
            single.append({"measure": measure, "r2": _r2(y[te], fitted)})
        single.sort(key=lambda s: -np.nan_to_num(s["r2"], nan=-np.inf))
        models.append(
            {
                "outcome": outcome,
                "penalty": penalty,
                "train_rows": int(tr.sum()),
                "test_rows": int(te.sum()),
                "r2": _r2(y[te], predicted),
                "r2_m_only": _r2(y[te], baseline),
                "rho": _rho(predicted, y[te]),
                "rho_by_m": by_m,
                "single": single,
            }
        )
    return {"train": train_names, "test": test_names, "models": models}


def _rho(a: np.ndarray, b: np.ndarray) -> float:
    if len(a) < 3 or np.all(a == a[0]) or np.all(b == b[0]):
        return float("nan")
    return float(_ranks_corr(np.column_stack([a, b]))[0, 1])


# --------------------------------------------------------------------------------------------
# Binned outcome by measure (partial-dependence style)


def binned(
    frame: pd.DataFrame, measure: str, outcome: str, bins: int = 5, resamples: int = RESAMPLES
) -> pd.DataFrame:
    """Per m, the outcome's mean over quantile bins of ``measure`` (a bin per value when the
    measure takes at most ``bins`` values), with a bootstrap interval of each mean.

    Returns ``m, x`` (the bin's median measure), ``mean, low, high, n``.
    """
    rows = []
    low_q, high_q = _tail()
    for m, part in frame.groupby("m", sort=True):
        part = part[[measure, outcome]].astype(float).dropna()
        if part.empty:
            continue
        x = part[measure].to_numpy()
        if len(np.unique(x)) <= bins:
            label = np.unique(x, return_inverse=True)[1]
        else:
            edges = np.unique(np.quantile(x, np.linspace(0, 1, bins + 1)))
            label = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
        for b in np.unique(label):
            y = part[outcome].to_numpy()[label == b]
            draws = y[_rng(4, int(m), int(b)).integers(0, len(y), (resamples, len(y)))]
            low, high = np.percentile(draws.mean(axis=1), [low_q, high_q])
            rows.append(
                {
                    "m": int(m),
                    "x": float(np.median(x[label == b])),
                    "mean": float(y.mean()),
                    "low": float(low),
                    "high": float(high),
                    "n": len(y),
                }
            )
    return pd.DataFrame(rows, columns=["m", "x", "mean", "low", "high", "n"])


# --------------------------------------------------------------------------------------------
# Verdicts


def small_versus_large(
    frame: pd.DataFrame, outcome: str = "deficit", resamples: int = RESAMPLES
) -> dict[str, Any]:
    """The cost of one more small and one more large obstacle on ``outcome``: least squares of
    ``outcome ~ one intercept per m + b_small · small + b_large · large``, with percentile
    bootstrap intervals over whole terrains (all their m together).

    Returns ``small, large, difference`` (b_small − b_large), each with ``low, high``, and ``n``.
    The bootstrap is batched: the normal equations of a resample are the sums of those of the
    terrains it drew, weighted by how often it drew each.
    """
    part = frame[["terrain", "m", "small", "large", outcome]].dropna()
    names, terrain = np.unique(part["terrain"].astype(str), return_inverse=True)
    ms, m_index = np.unique(part["m"].to_numpy(int), return_inverse=True)
    x = np.column_stack(
        [np.eye(len(ms))[m_index], part["small"].to_numpy(float), part["large"].to_numpy(float)]
    )
    y = part[outcome].to_numpy(float)
    result: dict[str, Any] = {"n_terrains": len(names), "n_rows": len(y)}
    if len(names) < 3 or np.ptp(x[:, -2]) == 0 or np.ptp(x[:, -1]) == 0:
        return result | {"note": "small or large obstacles do not vary"}
    gram = np.einsum("ni,nj->nij", x, x)
    cross = x * y[:, None]
    per_terrain_gram = np.zeros((len(names), x.shape[1], x.shape[1]))
    per_terrain_cross = np.zeros((len(names), x.shape[1]))
    np.add.at(per_terrain_gram, terrain, gram)
    np.add.at(per_terrain_cross, terrain, cross)
    point = np.linalg.lstsq(x, y, rcond=None)[0]
    weights = _draw_counts(_rng(5).integers(0, len(names), (resamples, len(names))), len(names))
    coef = np.einsum(
        "bij,bj->bi",
        np.linalg.pinv(np.einsum("bt,tij->bij", weights, per_terrain_gram)),
        weights @ per_terrain_cross,
    )
    low_q, high_q = _tail()
    boot = {"small": coef[:, -2], "large": coef[:, -1], "difference": coef[:, -2] - coef[:, -1]}
    estimate = {"small": point[-2], "large": point[-1], "difference": point[-2] - point[-1]}
    for key, values in boot.items():
        result[key] = {
            "estimate": float(estimate[key]),
            "low": float(np.percentile(values, low_q)),
            "high": float(np.percentile(values, high_q)),
        }
    return result


def _fmt(value: float) -> str:
    return f"{value:+.2f}"


def _decrease_verdict(
    table: pd.DataFrame, outcome: str, label: str, measure: str = COMPLEXITY_MEASURE
) -> dict[str, Any]:
    """``label`` decreases with ``measure`` at every m (each ρ interval below 0)?"""
    rows = table[(table["outcome"] == outcome) & (table["measure"] == measure)].sort_values("m")
    cells = {int(r.m): {"rho": r.rho, "low": r.low, "high": r.high} for r in rows.itertuples()}
    text = "; ".join(
        f"m = {m}: ρ = {_fmt(c['rho'])} [{_fmt(c['low'])}, {_fmt(c['high'])}]"
        if np.isfinite(c["rho"])
        else f"m = {m}: undefined (a variable is constant)"
        for m, c in cells.items()
    )
    if not cells or any(not np.isfinite(c["rho"]) for c in cells.values()):
        return {"verdict": "cannot tell", "reason": f"{label}: {text or 'no data'}", "cells": cells}
    if all(c["high"] < 0 for c in cells.values()):
        verdict = "holds"
        weakest = _fmt(max(c["high"] for c in cells.values()))
        why = f"every interval lies below 0 (the weakest upper end {weakest})"
    elif any(c["low"] > -NEGLIGIBLE_RHO for c in cells.values()):
        worst = [m for m, c in cells.items() if c["low"] > -NEGLIGIBLE_RHO]
        verdict = "does not hold"
        why = (
            f"at m = {', '.join(map(str, worst))} the interval rules out even a weak decrease "
            f"(ρ ≤ −{NEGLIGIBLE_RHO})"
        )
    else:
        verdict = "cannot tell"
        why = "some interval includes 0 but does not rule out a weak decrease"
    return {"verdict": verdict, "reason": f"{label}: {why}; {text}", "cells": cells}


def verdicts(
    frame: pd.DataFrame, table: pd.DataFrame, resamples: int = RESAMPLES
) -> list[dict[str, Any]]:
    """The paper's expectations, each ``holds``, ``does not hold`` or ``cannot tell``.

    1. "The total walked distance as well as the m number of actions decrease in a more complex
       terrain": per m, Spearman ρ of :data:`COMPLEXITY_MEASURE` with the learner's best distance
       and with its advancing actions (m is fixed by the study; the actions that moved the trunk
       are what can decrease). Holds when every interval lies below 0, does not hold when some
       interval lies above −:data:`NEGLIGIBLE_RHO`.
    2. "Small obstacles cost more than large ones": b_small − b_large of
       :func:`small_versus_large` on the deficit. Holds when its interval lies above 0, does not
       hold when it lies at or below 0, cannot tell otherwise.
    """
    out = []
    parts = [
        _decrease_verdict(table, "best_distance", "the learner's best distance"),
        _decrease_verdict(table, "advancing_actions", "the actions that advanced the trunk"),
    ]
    order = {"does not hold": 0, "cannot tell": 1, "holds": 2}
    verdict = min((p["verdict"] for p in parts), key=order.__getitem__)
    out.append(
        {
            "key": "complexity_decreases",
            "statement": "The walked distance and the number of actions decrease in a more "
            f"complex terrain (more complex: a larger {COMPLEXITY_MEASURE} count on the section).",
            "verdict": verdict,
            "reason": " — ".join(p["reason"] for p in parts),
            "numbers": {"distance": parts[0]["cells"], "advancing_actions": parts[1]["cells"]},
        }
    )
    cost = small_versus_large(frame, "deficit", resamples)
    statement = "Small obstacles cost more walked distance than large ones (per obstacle)."
    if "difference" not in cost:
        out.append(
            {
                "key": "small_cost_more",
                "statement": statement,
                "verdict": "cannot tell",
                "reason": cost.get("note", "no deficit to compare"),
                "numbers": cost,
            }
        )
        return out
    d, s, b = cost["difference"], cost["small"], cost["large"]
    numbers = (
        f"one more small obstacle: {s['estimate']:.2f} mm [{s['low']:.2f}, {s['high']:.2f}], "
        f"one more large: {b['estimate']:.2f} mm [{b['low']:.2f}, {b['high']:.2f}] of the "
        f"optimum's deficit; difference {d['estimate']:+.2f} mm [{d['low']:+.2f}, {d['high']:+.2f}]"
    )
    if d["low"] > 0:
        verdict, why = "holds", f"the difference's interval lies above 0 by {d['low']:.2f} mm"
    elif d["high"] <= 0:
        verdict, why = "does not hold", "a small obstacle costs no more than a large one"
    else:
        verdict, why = "cannot tell", "the difference's interval includes 0"
    out.append(
        {
            "key": "small_cost_more",
            "statement": statement,
            "verdict": verdict,
            "reason": f"{why}: {numbers} ({cost['n_terrains']} terrains, intercept per m)",
            "numbers": cost,
        }
    )
    return out


# --------------------------------------------------------------------------------------------
# Everything, for the report


def answer(data: Any, learner: str | None, resamples: int = RESAMPLES) -> dict[str, Any] | None:
    """Every number of the report's section "What predicts difficulty", or None when the study
    has no ``complexity.csv`` or fewer than :data:`MIN_TERRAINS` terrains in it."""
    from terrainkit.complexity import MEASURES

    table = load_complexity(data)
    if table.empty or table["terrain"].nunique() < MIN_TERRAINS:
        return None
    measures = [x.name for x in MEASURES if x.name in table.columns]
    frame = outcomes(data.results, table, learner)
    names = [o.name for o in OUTCOMES if frame[o.name].notna().any()]
    extra = [c for c in ("best_distance", "advancing_actions") if frame[c].notna().any()]
    corr = correlations(frame, measures, [*names, *extra], resamples)
    models = held_out_models(frame, measures, names)
    shown = corr[corr["outcome"].isin(names)]
    strength = shown.assign(a=shown["rho"].abs()).groupby(["outcome", "measure"])["a"].mean()
    best = {
        o: str(strength[o].idxmax()) for o in names if o in strength and strength[o].notna().any()
    }
    curves = [
        {"outcome": o, "measure": x, "points": binned(frame, x, o, resamples=resamples)}
        for o, x in best.items()
    ]
    units = {o.name: o.unit for o in OUTCOMES}
    by_outcome = {model["outcome"]: model for model in models["models"]}
    summary = []
    for o in names:
        if o not in best:
            continue
        rho = shown[(shown["outcome"] == o) & (shown["measure"] == best[o])]["rho"]
        model = by_outcome.get(o)
        spread = f"ρ {rho.min():+.2f} to {rho.max():+.2f} over m"
        sentence = f"{o} [{units[o]}]: best ranked by {best[o]} ({spread})"
        if model:
            top = model["single"][0]
            sentence += (
                f"; held out, m and every measure explain R² = {model['r2']:.2f} "
                f"(m alone {model['r2_m_only']:.2f}; m and {top['measure']} alone {top['r2']:.2f})"
            )
        summary.append(sentence)
    return plain_json(
        {
            "learner": learner,
            "terrains": int(frame["terrain"].nunique()),
            "actions": sorted(int(m) for m in frame["m"].unique()),
            "measures": [
                {"name": x.name, "unit": x.unit, "summary": x.summary}
                for x in MEASURES
                if x.name in measures
            ],
            "outcomes": [
                {"name": o.name, "unit": o.unit, "summary": o.summary}
                for o in OUTCOMES
                if o.name in names
            ],
            "censored_cells": int(frame["cycles_to_optimum_censored"].sum()),
            "correlations": [
                {
                    "outcome": o,
                    "measure": x,
                    "cells": {
                        int(r.m): {"rho": r.rho, "low": r.low, "high": r.high, "n": r.n}
                        for r in part.itertuples()
                    },
                }
                for (o, x), part in shown.groupby(["outcome", "measure"], sort=False)
            ],
            "best_measure": best,
            "models": models,
            "curves": [c | {"points": c["points"].to_dict("records")} for c in curves],
            "summary": summary,
            "verdicts": verdicts(frame, corr, resamples),
            "method": {
                "resamples": resamples,
                "seed": SEED,
                "confidence": CONFIDENCE,
                "test_share": TEST_SHARE,
                "penalties": list(PENALTIES),
                "complexity_measure": COMPLEXITY_MEASURE,
                "negligible_rho": NEGLIGIBLE_RHO,
            },
        }
    )
