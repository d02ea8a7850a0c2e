"""Held-out scores of a complexity study's measures (the report's section "What predicts
difficulty"): a ridge model of each outcome on m and the measures, fitted on some terrains and
scored on the others (:func:`reports._stats.split_terrains`: no terrain on both sides), once
(:func:`held_out_models`) and over repeated splits (:func:`heldout_r2`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from reports._stats import (
    COMPLEXITY_SEED,
    CONFIDENCE,
    TEST_SHARE,
    fit_ridge,
    percentile_tails,
    predict,
    r2,
    rank_correlation,
    ridge,
    split_terrains,
)

__all__ = ["REPEATED_SPLITS", "held_out_models", "heldout_r2"]

#: How many seeded splits by terrain the held-out R²'s interval is taken over.
REPEATED_SPLITS = 20


def _inputs(frame: pd.DataFrame, measures: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """The model's inputs (m, then every measure) and each row's terrain (its group)."""
    x_all = np.column_stack([frame["m"].to_numpy(float), frame[list(measures)].to_numpy(float)])
    return x_all, frame["terrain"].astype(str).to_numpy()


def _fitted(
    x_all: np.ndarray, y: np.ndarray, groups: np.ndarray, train: np.ndarray, test: np.ndarray
) -> tuple[np.ndarray, np.ndarray, Any, float] | None:
    """The training and test rows where every value is finite and the ridge fitted on the
    training ones (its penalty chosen by :func:`reports._stats.fit_ridge`); None when either
    side has fewer than 3 rows."""
    ok = np.isfinite(y) & np.isfinite(x_all).all(axis=1)
    tr, te = train & ok, test & ok
    if tr.sum() < 3 or te.sum() < 3:
        return None
    model, penalty = fit_ridge(x_all[tr], y[tr], groups[tr])
    return tr, te, model, penalty


def held_out_models(
    frame: pd.DataFrame,
    measures: Sequence[str],
    outcome_names: Sequence[str],
    test_share: float = TEST_SHARE,
    seed: int = COMPLEXITY_SEED,
) -> dict[str, Any]:
    """Per outcome: ridge on m and the measures, fitted on the training terrains of
    :func:`split_terrains` and scored on the test terrains.

    Each outcome gets its held-out R² (``r2``), Spearman ρ of predictions and values pooled
    (``rho``) and per m (``rho_by_m``); the same with m alone (``r2_m_only``), and per measure the
    held-out R² of m and that measure alone (``single``), so one sees what each measure adds.
    """
    train_names, test_names = split_terrains(frame["terrain"], test_share, seed)
    names = frame["terrain"].astype(str)
    train, test = names.isin(train_names).to_numpy(), names.isin(test_names).to_numpy()
    x_all, groups = _inputs(frame, measures)
    m = x_all[:, 0]
    models = []
    for outcome in outcome_names:
        y = frame[outcome].to_numpy(float)
        fitted = _fitted(x_all, y, groups, train, test)
        if fitted is None:
            continue
        tr, te, model, penalty = fitted
        predicted = predict(model, x_all[te])
        baseline = predict(ridge(x_all[tr][:, :1], y[tr], 0.0), x_all[te][:, :1])
        by_m = {}
        for value in np.unique(m[te]):
            at = m[te] == value
            by_m[int(value)] = rank_correlation(predicted[at], y[te][at])
        single = []
        for i, measure in enumerate(measures, start=1):
            columns = [0, i]
            alone = predict(ridge(x_all[tr][:, columns], y[tr], 0.0), x_all[te][:, columns])
            single.append({"measure": measure, "r2": r2(y[te], alone)})
        single.sort(key=lambda s: -np.nan_to_num(s["r2"], nan=-np.inf))
        models.append(
            {
                "outcome": outcome,
                "penalty": penalty,
                "train_rows": int(tr.sum()),
                "test_rows": int(te.sum()),
                "r2": r2(y[te], predicted),
                "r2_m_only": r2(y[te], baseline),
                "rho": rank_correlation(predicted, y[te]),
                "rho_by_m": by_m,
                "single": single,
            }
        )
    return {"train": train_names, "test": test_names, "models": models}


def heldout_r2(
    frame: pd.DataFrame,
    measures: Sequence[str],
    outcome_names: Sequence[str],
    splits: int = REPEATED_SPLITS,
    test_share: float = TEST_SHARE,
    seed: int = COMPLEXITY_SEED,
    confidence: float = CONFIDENCE,
) -> list[dict[str, Any]]:
    """Per outcome, the held-out R² of the ridge on m and every measure over ``splits`` seeded
    splits by terrain (:func:`reports._stats.split_terrains` with seeds ``seed ... seed +
    splits - 1``; no terrain in both halves of a split): ``outcome, r2`` (the median over the
    splits), ``low, high`` (the ``confidence`` percentile interval over them), ``splits`` (how
    many scored) -- how much the score depends on which terrains were held out.
    """
    x_all, groups = _inputs(frame, measures)
    names = frame["terrain"].astype(str)
    cuts = [split_terrains(frame["terrain"], test_share, seed + k) for k in range(splits)]
    halves = [(names.isin(a).to_numpy(), names.isin(b).to_numpy()) for a, b in cuts]
    low_q, high_q = percentile_tails(confidence)
    out = []
    for outcome in outcome_names:
        y = frame[outcome].to_numpy(float)
        scores = []
        for train, test in halves:
            fitted = _fitted(x_all, y, groups, train, test)
            if fitted is not None:
                _, te, model, _ = fitted
                scores.append(r2(y[te], predict(model, x_all[te])))
        values = np.asarray([v for v in scores if np.isfinite(v)])
        if not len(values):
            continue
        out.append(
            {
                "outcome": outcome,
                "r2": float(np.median(values)),
                "low": float(np.percentile(values, low_q)),
                "high": float(np.percentile(values, high_q)),
                "splits": len(values),
            }
        )
    return out
