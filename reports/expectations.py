"""The paper's expectations about complexity, each decided on a complexity study's numbers.

:func:`verdicts` says whether each holds, does not hold or cannot be told, with the margin; the
numbers come from :func:`reports.complexity.correlations` (the ρ intervals per m) and
:func:`small_versus_large` (the cost of one more small and one more large obstacle, with a
bootstrap over whole terrains, :func:`reports._stats.bootstrap_least_squares`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from reports._stats import COSTS, RESAMPLES, bootstrap_least_squares, generator, percentile_tails

__all__ = ["COMPLEXITY_MEASURE", "NEGLIGIBLE_RHO", "small_versus_large", "verdicts"]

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
