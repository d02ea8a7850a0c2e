"""The paper's expectations about complexity, each decided on a complexity study's numbers.

:func:`verdicts` says whether each holds, does not hold or cannot be told, with the margin; the
numbers come from :func:`reports.complexity.correlations` (the ρ intervals per m) and
:func:`small_versus_large_pairs` (count-conditioned pairs of terrains, the paper's contrast),
beside :func:`small_versus_large` (the cost of one more small and one more large obstacle, with
a bootstrap over whole terrains, :func:`reports._stats.bootstrap_least_squares`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from reports._stats import COSTS, RESAMPLES, bootstrap_least_squares, generator, percentile_tails

__all__ = [
    "COMPLEXITY_MEASURE",
    "NEGLIGIBLE_RHO",
    "small_versus_large",
    "small_versus_large_pairs",
    "verdicts",
]

#: "More complex" in the paper's first expectation: more obstacles on the section.
COMPLEXITY_MEASURE = "obstacles"
#: A rank correlation whose whole interval lies above −this rules out even a weak decrease.
NEGLIGIBLE_RHO = 0.1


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
    point, coef = bootstrap_least_squares(x, y, terrain, generator(COSTS), resamples)
    low_q, high_q = percentile_tails()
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


def small_versus_large_pairs(
    frame: pd.DataFrame, outcome: str = "deficit", resamples: int = RESAMPLES
) -> dict[str, Any]:
    """The paper's contrast on count-conditioned pairs: at each m, every terrain with small
    obstacles only on its section against every terrain with large obstacles only and *fewer*
    obstacles; the share of pairs in which the small-only terrain's ``outcome`` is the larger
    (ties count half), with a percentile bootstrap interval over terrains (the small-only and
    the large-only terrains resampled independently; every pair of a resample weighted by how
    often both were drawn).

    Returns ``pairs`` (how many), ``share``, ``low``, ``high``, ``by_m`` (pairs and share per
    m) and ``n_small``, ``n_large`` (terrains); without a pair, ``pairs`` 0 and a ``note``.
    """
    part = frame[["terrain", "m", "small", "large", outcome]].dropna()
    part = part.assign(obstacles=part["small"] + part["large"])
    small = part[(part["small"] > 0) & (part["large"] == 0)]
    large = part[(part["large"] > 0) & (part["small"] == 0)]
    s_names = np.unique(small["terrain"].astype(str))
    l_names = np.unique(large["terrain"].astype(str))
    s_index = {n: i for i, n in enumerate(s_names)}
    l_index = {n: i for i, n in enumerate(l_names)}
    # per pair: the small terrain's index, the large one's, and its score (1, 1/2 or 0)
    si, li, score, by_m = [], [], [], {}
    for m, s_part in small.groupby("m", sort=True):
        l_part = large[large["m"] == m]
        if l_part.empty:
            continue
        sv, lv = s_part[outcome].to_numpy(float), l_part[outcome].to_numpy(float)
        more = s_part["obstacles"].to_numpy(float)[:, None] > l_part["obstacles"].to_numpy(float)
        cmp = np.where(sv[:, None] > lv, 1.0, np.where(sv[:, None] == lv, 0.5, 0.0))
        rows, cols = np.nonzero(more)
        if not len(rows):
            continue
        by_m[int(m)] = {"pairs": len(rows), "share": float(cmp[rows, cols].mean())}
        si += [s_index[str(t)] for t in s_part["terrain"].to_numpy()[rows]]
        li += [l_index[str(t)] for t in l_part["terrain"].to_numpy()[cols]]
        score += list(cmp[rows, cols])
    result: dict[str, Any] = {
        "outcome": outcome,
        "n_small": len(s_names),
        "n_large": len(l_names),
        "pairs": len(score),
        "by_m": by_m,
        "rule": "at each m, a terrain with small obstacles only against one with large "
        "obstacles only and fewer obstacles on its section",
    }
    if not score:
        return result | {"note": "no small-only terrain has more obstacles than a large-only one"}
    si_, li_, v = np.asarray(si), np.asarray(li), np.asarray(score)
    rng = generator(COSTS, 1)
    ws = rng.multinomial(len(s_names), np.full(len(s_names), 1 / len(s_names)), size=resamples)
    wl = rng.multinomial(len(l_names), np.full(len(l_names), 1 / len(l_names)), size=resamples)
    # the pairs' scores and counts by (small terrain, large terrain): a resample's weighted sums
    # are then ws V wl' and ws C wl', without a weight per pair and resample
    scores = np.zeros((len(s_names), len(l_names)))
    counts = np.zeros_like(scores)
    np.add.at(scores, (si_, li_), v)
    np.add.at(counts, (si_, li_), 1.0)
    total = ((ws @ counts) * wl).sum(axis=1)
    shares = ((ws @ scores) * wl).sum(axis=1)[total > 0] / total[total > 0]
    low_q, high_q = percentile_tails()
    return result | {
        "share": float(v.mean()),
        "low": float(np.percentile(shares, low_q)),
        "high": float(np.percentile(shares, high_q)),
    }


def verdicts(
    frame: pd.DataFrame, table: pd.DataFrame, resamples: int = RESAMPLES
) -> list[dict[str, Any]]:
    """The paper's expectations, each ``holds``, ``does not hold`` or ``cannot tell``.

    1. ``distance_decreases`` -- "the total walked distance ... decrease[s] in a more complex
       terrain": per m, Spearman ρ of :data:`COMPLEXITY_MEASURE` with the learner's best
       distance. Holds when every interval lies below 0, does not hold when some interval lies
       above −:data:`NEGLIGIBLE_RHO`.
    2. ``available_actions_decrease`` -- "... as well as the m number of actions": m is fixed by
       the study, so the actions that can decrease are those *available*: per m, ρ of
       :data:`COMPLEXITY_MEASURE` with the mean number of actions available per state along the
       learner's best walk (``available_actions``), decided as 1. Where the study records no
       available actions it cannot tell, and says so; the actions of the best walk that moved
       the trunk (``advancing_actions``) are shown beside it, not in its place.
    3. ``small_cost_more`` -- "a greater number of small obstacles" against "a smaller number of
       large obstacles": :func:`small_versus_large_pairs` on the deficit. Holds when the share
       of pairs in which the small-only terrain costs more has its interval above 1/2, does not
       hold when its interval lies below 1/2. The per-obstacle costs of
       :func:`small_versus_large` are shown beside it (another question: one more obstacle of
       each class).
    """
    out = []
    distance = _decrease_verdict(table, "best_distance", "the learner's best distance")
    out.append(
        {
            "key": "distance_decreases",
            "statement": "The walked distance decreases in a more complex terrain (more complex: "
            f"a larger {COMPLEXITY_MEASURE} count on the section).",
            "verdict": distance["verdict"],
            "reason": distance["reason"],
            "numbers": {"distance": distance["cells"]},
        }
    )
    statement = (
        "The number of actions available decreases in a more complex terrain (actions "
        "available per state along the learner's best walk; m itself is fixed)."
    )
    advancing = _decrease_verdict(table, "advancing_actions", "the actions that advanced the trunk")
    if (table["outcome"] == "available_actions").any():
        available = _decrease_verdict(
            table, "available_actions", "the actions available per state along the walk"
        )
        out.append(
            {
                "key": "available_actions_decrease",
                "statement": statement,
                "verdict": available["verdict"],
                "reason": available["reason"],
                "numbers": {
                    "available_actions": available["cells"],
                    "advancing_actions": advancing["cells"],
                },
            }
        )
    else:
        out.append(
            {
                "key": "available_actions_decrease",
                "statement": statement,
                "verdict": "cannot tell",
                "reason": "the study's run records hold no count of the actions available in "
                "each state of the walk, so this is not measured; shown instead (not the "
                f"paper's quantity): {advancing['reason']}",
                "numbers": {"advancing_actions": advancing["cells"]},
            }
        )
    pairs = small_versus_large_pairs(frame, "deficit", resamples)
    cost = small_versus_large(frame, "deficit", resamples)
    statement = (
        "A greater number of small obstacles reduces the walked distance more than a smaller "
        "number of large ones (count-conditioned pairs of terrains)."
    )
    numbers = {"pairs": pairs["pairs"], "pairwise": pairs, "per_obstacle": cost}
    if not pairs["pairs"]:
        verdict, why = "cannot tell", pairs["note"]
    else:
        text = (
            f"in {100 * pairs['share']:.0f} % of {pairs['pairs']} pairs [{100 * pairs['low']:.0f}, "
            f"{100 * pairs['high']:.0f}] the small-only terrain's optimum falls shorter of flat "
            f"ground than the large-only terrain's with fewer obstacles ({pairs['n_small']} "
            f"small-only and {pairs['n_large']} large-only terrains, pairs at equal m)"
        )
        if pairs["low"] > 0.5:
            verdict, why = "holds", f"the share's interval lies above 1/2: {text}"
        elif pairs["high"] < 0.5:
            verdict, why = "does not hold", f"the share's interval lies below 1/2: {text}"
        else:
            verdict, why = "cannot tell", f"the share's interval includes 1/2: {text}"
    if "difference" in cost:
        d = cost["difference"]
        why += (
            f"; per obstacle (another question), one more small costs {d['estimate']:+.2f} mm "
            f"[{d['low']:+.2f}, {d['high']:+.2f}] more than one more large"
        )
    out.append(
        {
            "key": "small_cost_more",
            "statement": statement,
            "verdict": verdict,
            "reason": why,
            "numbers": numbers,
        }
    )
    return out
