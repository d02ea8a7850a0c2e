"""The paper's open question answered from a complexity study: which measures predict what.

The inputs are the study's ``results.csv`` (one row per run) and ``complexity.csv`` (one row per
terrain × m: ``terrain, m, section, flat_distance`` and one column per measure of
:data:`terrainkit.complexity.MEASURES`). Everything below is computed from them:

- :func:`outcomes`: per terrain × m, the optimum's deficit against flat ground, the learner's gap
  to the optimum (median and best run), runs at the optimum, cycles to the maximum and cycles to
  the optimum (Kaplan–Meier median, runs that never reach it censored at their ``cycles``);
- :func:`correlations`: Spearman's ρ of every measure with every outcome **per m**, with
  percentile bootstrap intervals over terrains (seeded);
- :func:`~reports.heldout.held_out_models`: per outcome, a ridge model on the standardized
  measures and m fitted on part of the terrains and scored on the rest
  (:func:`reports._stats.split_terrains`: no terrain in both), and its held-out R² over
  repeated splits (:func:`~reports.heldout.heldout_r2`);
- :func:`binned`: outcome means over quantile bins of a measure, per m, with bootstrap intervals;
- :func:`reports.expectations.verdicts`: the paper's expectations in words whose wording follows
  the numbers.

The statistics themselves (ranks, the batched bootstraps, the ridge and its folds, the
Kaplan–Meier median, the random streams) are in :mod:`reports._stats`; this module is the
analysis that puts them together. scipy and numpy only: a ridge with a grouped cross-validated
penalty is a dozen lines of linear algebra, and batching the bootstraps keeps the numbers of the
complexity study's 211 terrains × 4 m at about 1 s (``benchmarks/complexity.py``) — a modelling
library would not earn its place. The section's figure is drawn by
:func:`reports.figures.complexity_study_figure`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from reports._stats import (
    BINS,
    COMPLEXITY_SEED,
    CONFIDENCE,
    CORRELATIONS,
    PENALTIES,
    RESAMPLES,
    TEST_SHARE,
    bootstrap_mean_interval,
    bootstrap_spearman,
    draw_counts,
    draws,
    generator,
    kaplan_meier_median,
    nan_percentiles,
    percentile_tails,
    spearman_matrix,
)
from reports.expectations import COMPLEXITY_MEASURE, NEGLIGIBLE_RHO, verdicts
from reports.heldout import REPEATED_SPLITS, held_out_models, heldout_r2
from terrainkit._io import plain_json

__all__ = [
    "ADJUSTMENT",
    "MIN_TERRAINS",
    "OUTCOMES",
    "REPEATED_SPLITS",
    "Outcome",
    "answer",
    "available_actions",
    "binned",
    "chosen_on_training",
    "correlations",
    "generator_dependence",
    "held_out_models",
    "heldout_r2",
    "load_complexity",
    "outcomes",
    "with_p_values",
]

#: Fewer terrains than this answer nothing (the paper's three, say): no section.
MIN_TERRAINS = 10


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


def available_actions(data: Any, learner: str | None) -> pd.DataFrame:
    """Per (terrain, m), the mean number of actions the walking model offered in each state of
    the learner's best walk (the farthest run, ties: the lowest run), the start and the state
    after every action included, as its run file records it (``available``); NaN where the run
    file holds none (written before it was recorded) or does not read. Indexed by
    ``terrain, m``."""
    from reports.feet import RecordedWalks

    index = pd.MultiIndex.from_tuples([], names=["terrain", "m"])
    empty = pd.DataFrame({"available_actions": pd.Series(dtype=float)}, index=index)
    results = data.results
    if learner is None or results.empty:
        return empty
    rows = results[results["evaluator"] == learner]
    if rows.empty:
        return empty
    best = rows.sort_values(
        ["terrain", "m", "distance", "run"], ascending=[True, True, False, True]
    )
    best = best.drop_duplicates(["terrain", "m"])
    recorded = RecordedWalks.of(data)  # the run records the check read
    values = []
    for terrain, m, run in zip(best["terrain"], best["m"], best["run"], strict=True):
        found = recorded.record(terrain, learner, int(m), int(run))
        counts = None if isinstance(found, str) else getattr(found, "available", None)
        values.append(float(np.mean(counts)) if counts else np.nan)
    keys = pd.MultiIndex.from_arrays(
        [best["terrain"].to_numpy(), best["m"].astype(int).to_numpy()], names=["terrain", "m"]
    )
    return pd.DataFrame({"available_actions": values}, index=keys)


def _advancing(text: Any) -> float:
    if not isinstance(text, str) or not text.strip():
        return np.nan
    return float(sum(float(v) > 0 for v in text.split(",")))


# --------------------------------------------------------------------------------------------
# Rank correlations per m, with bootstrap intervals over terrains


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
    low_q, high_q = percentile_tails(confidence)
    split = len(measures)
    for m, part in frame.groupby("m", sort=True):
        values = part[[*measures, *outcome_names]].astype(float).dropna().to_numpy()
        n, k = values.shape
        point = spearman_matrix(values) if n >= 3 else np.full((k, k), np.nan)
        low, high = np.full((k, k), np.nan), np.full((k, k), np.nan)
        if n >= 3 and resamples > 0:
            weights = draw_counts(draws(generator(CORRELATIONS, int(m)), n, resamples), n)
            boot = bootstrap_spearman(values[:, :split], values[:, split:], weights)
            low[:split, split:], high[:split, split:] = nan_percentiles(boot, (low_q, high_q))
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
    table = pd.DataFrame(rows, columns=["outcome", "measure", "m", "rho", "low", "high", "n"])
    return with_p_values(table)


#: How every correlation cell's p is adjusted for the number of cells tested together.
ADJUSTMENT = (
    "Benjamini–Hochberg false-discovery-rate adjustment (scipy.stats.false_discovery_control, "
    "method 'bh') over every defined cell of the table (all outcomes, measures and m together); "
    "p: two-sided, from Spearman's ρ with the t distribution on n − 2 degrees of freedom (as "
    "scipy.stats.spearmanr)"
)


def with_p_values(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` (``rho, n`` per row) with ``p`` (two-sided, t approximation: the p-value of
    :func:`scipy.stats.spearmanr`) and ``p_adjusted`` (Benjamini–Hochberg over every row whose
    p is defined, :data:`ADJUSTMENT`); NaN where ρ is undefined.

    >>> t = with_p_values(pd.DataFrame({"rho": [0.9, 0.1, float("nan")], "n": [20, 20, 20]}))
    >>> [round(v, 4) for v in t["p_adjusted"][:2]], bool(t["p_adjusted"].isna()[2])
    ([0.0, 0.6749], True)
    """
    from scipy import stats

    rho = table["rho"].to_numpy(float)
    n = table["n"].to_numpy(float)
    dof = n - 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t = rho * np.sqrt(dof / ((1.0 - rho) * (1.0 + rho)))
    p = np.where(np.isfinite(rho) & (dof > 0), 2 * stats.t.sf(np.abs(t), dof), np.nan)
    p = np.where(np.abs(rho) >= 1.0, 0.0, p)
    adjusted = np.full(len(p), np.nan)
    defined = np.isfinite(p)
    if defined.any():
        adjusted[defined] = stats.false_discovery_control(p[defined], method="bh")
    return table.assign(p=p, p_adjusted=adjusted)


def chosen_on_training(
    frame: pd.DataFrame, measures: Sequence[str], outcome_names: Sequence[str], train: Any
) -> dict[str, dict[str, Any]]:
    """Per outcome, the measure with the largest mean |ρ| over m **on the training terrains
    only** (``train``: their names), and its mean ρ over m on the training and on the test
    terrains: ``{measure, rho_train, rho_test}``. Choosing on every terrain would let the test
    terrains pick the measure they are then scored on."""
    names = frame["terrain"].astype(str)
    inside = names.isin(set(map(str, train)))
    fit = correlations(frame[inside], measures, outcome_names, resamples=0)
    held = correlations(frame[~inside], measures, outcome_names, resamples=0)
    chosen = {}
    for outcome in outcome_names:
        part = fit[fit["outcome"] == outcome]
        strength = part.assign(a=part["rho"].abs()).groupby("measure", sort=False)["a"].mean()
        if not strength.notna().any():
            continue
        measure = str(strength.idxmax())

        def mean_rho(table: pd.DataFrame, measure: str = measure, outcome: str = outcome) -> Any:
            rows = table[(table["outcome"] == outcome) & (table["measure"] == measure)]["rho"]
            return float(rows.mean()) if rows.notna().any() else None

        chosen[outcome] = {
            "measure": measure,
            "rho_train": mean_rho(fit),
            "rho_test": mean_rho(held),
        }
    return chosen


def generator_dependence(frame: pd.DataFrame) -> dict[str, Any]:
    """How the study's generated sets tie the obstacle classes together: Spearman's ρ of the
    small and the large counts over its (terrain, m) cells, and per set (the name before the
    terrain's number) its terrains and count ranges."""
    cells = frame[["terrain", "m", "small", "large"]].dropna()
    rho = cells[["small", "large"]].astype(float).corr(method="spearman").iloc[0, 1]
    sets: dict[str, dict[str, Any]] = {}
    for name, part in cells.groupby(
        cells["terrain"].astype(str).str.replace(r"-\d+$", "", regex=True)
    ):
        sets[str(name)] = {
            "terrains": int(part["terrain"].nunique()),
            "small": [int(part["small"].min()), int(part["small"].max())],
            "large": [int(part["large"].min()), int(part["large"].max())],
        }
    return {
        "rho_small_large": None if pd.isna(rho) else float(rho),
        "sets": sets,
        "statement": "the terrains come from generated sets whose count ranges are chosen per "
        "set (data/studies/complexity.toml): which classes vary together is the design's, not "
        "the terrain's, so a measure's correlation with an outcome may be another measure's",
    }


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
            low, high = bootstrap_mean_interval(y, generator(BINS, int(m), int(b)), resamples)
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
    frame = frame.join(available_actions(data, learner), on=["terrain", "m"])
    names = [o.name for o in OUTCOMES if frame[o.name].notna().any()]
    extra = ("best_distance", "advancing_actions", "available_actions")
    extra = [c for c in extra if frame[c].notna().any()]
    corr = correlations(frame, measures, [*names, *extra], resamples)
    models = held_out_models(frame, measures, names)
    shown = corr[corr["outcome"].isin(names)]
    # the best measure of each outcome chosen on the training terrains only, scored on the test
    chosen = chosen_on_training(frame, measures, names, models["train"])
    best = {o: c["measure"] for o, c in chosen.items()}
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
        spread = f"ρ {rho.min():+.2f} to {rho.max():+.2f} over m on every terrain"
        test = chosen[o]["rho_test"]
        held = "" if test is None else f"; mean ρ {test:+.2f} on the test terrains"
        sentence = (
            f"{o} [{units[o]}]: best ranked by {best[o]}, chosen on the training terrains "
            f"({spread}{held})"
        )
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
                        int(r.m): {
                            "rho": r.rho,
                            "low": r.low,
                            "high": r.high,
                            "n": r.n,
                            "p": r.p,
                            "p_adjusted": r.p_adjusted,
                        }
                        for r in part.itertuples()
                    },
                }
                for (o, x), part in shown.groupby(["outcome", "measure"], sort=False)
            ],
            "best_measure": best,
            "best_measure_chosen": {
                "on": "training terrains only",
                "train_terrains": len(models["train"]),
                "by_outcome": chosen,
            },
            "models": models,
            "heldout_r2": heldout_r2(frame, measures, names),
            "generator": generator_dependence(frame) if {"small", "large"} <= set(frame) else None,
            "curves": [c | {"points": c["points"].to_dict("records")} for c in curves],
            "summary": summary,
            "verdicts": verdicts(frame, corr, resamples),
            "method": {
                "resamples": resamples,
                "seed": COMPLEXITY_SEED,
                "confidence": CONFIDENCE,
                "test_share": TEST_SHARE,
                "penalties": list(PENALTIES),
                "complexity_measure": COMPLEXITY_MEASURE,
                "negligible_rho": NEGLIGIBLE_RHO,
                "p_adjusted": ADJUSTMENT,
                "repeated_splits": REPEATED_SPLITS,
            },
        }
    )
