"""Claims 5-6, on the learner's cycles to its maximum: their median grows with m, not normal."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from reports.analysis import spearman
from reports.claims.claim import Claim, Verdict, by_kind

__all__ = ["MEDIAN_TREND_RHO", "cycles_not_normal", "median_cycles_grow"]

#: Median cycles "grow with m" when Spearman's rho between m and the median is at least this.
MEDIAN_TREND_RHO = 0.7


def median_cycles_grow(cycles: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """In each obstacle terrain, Spearman's rho of (m, median cycles) >= MEDIAN_TREND_RHO."""
    statement = (
        "The median number of cycles to reach the maximum grows with m in the obstacle terrains."
    )
    others = by_kind(kinds, "small", "large")
    if cycles.empty or not others:
        why = "the evaluator does not learn" if cycles.empty else "no terrain with obstacles"
        return Claim("median_cycles_grow", statement, "not testable", why)
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    rows = cycles.dropna(subset=["cycles_to_max"])
    values = rows["cycles_to_max"].astype(float).to_numpy()
    cells: dict[str, dict[int, np.ndarray]] = {}
    for (name, m), at in rows.groupby(["terrain", "m"], sort=True).indices.items():
        cells.setdefault(name, {})[int(m)] = at  # one pass: the terrains are many
    for name in others:
        medians = {m: float(np.median(values[at])) for m, at in cells.get(name, {}).items()}
        trend = spearman(list(medians), list(medians.values()))
        numbers[name] = {
            "median_by_m": medians,
            "spearman_rho": trend["rho"],
            "note": trend["note"],
        }
        if trend["rho"] is None:
            return Claim(
                "median_cycles_grow", statement, "not testable", f"{name}: {trend['note']}", numbers
            )
        if trend["rho"] < MEDIAN_TREND_RHO:
            failures.append(f"{name}: rho = {trend['rho']:.2f} < {MEDIAN_TREND_RHO}")
    if failures:
        return Claim("median_cycles_grow", statement, "does not hold", "; ".join(failures), numbers)
    parts = [
        f"{n}: rho = {v['spearman_rho']:.2f} (threshold {MEDIAN_TREND_RHO})"
        for n, v in numbers.items()
    ]
    return Claim("median_cycles_grow", statement, "holds", "; ".join(parts), numbers)


def cycles_not_normal(jb: pd.DataFrame) -> Claim:
    """The Jarque-Bera test rejects normality (h = 1) in every cell where it is defined."""
    statement = "The cycles to reach the maximum are not normally distributed (Jarque–Bera h = 1)."
    if jb.empty:
        return Claim("cycles_not_normal", statement, "not testable", "the evaluator does not learn")
    h = jb["jb_h"]
    defined = jb[h.notna()]
    rejected = int((defined["jb_h"] == 1).sum())
    numbers = {
        "cells": len(jb),
        "defined": len(defined),
        "rejected_normality": rejected,
        "undefined_cells": [f"{r.terrain} m={int(r.m)}" for r in jb[h.isna()].itertuples()],
        "not_rejected_cells": [
            f"{r.terrain} m={int(r.m)}" for r in defined[defined["jb_h"] == 0].itertuples()
        ],
    }
    if len(defined) == 0:
        return Claim(
            "cycles_not_normal",
            statement,
            "not testable",
            "the test is undefined in every cell",
            numbers,
        )
    if "jb_h_small" in jb.columns:
        small = jb["jb_h_small"].dropna()
        numbers["small_sample_defined"] = len(small)
        numbers["small_sample_rejected_normality"] = int((small == 1).sum())
    reason = (
        f"h = 1 in {rejected} of {len(defined)} cells where the test is defined (cycles to each "
        "run's own maximum, the paper's quantity)"
    )
    if numbers["undefined_cells"]:
        reason += f" ({len(numbers['undefined_cells'])} undefined)"
    if numbers.get("small_sample_defined"):
        reason += (
            f"; with small-sample critical values (as MATLAB's jbtest) h = 1 in "
            f"{numbers['small_sample_rejected_normality']} of {numbers['small_sample_defined']}"
        )
    verdict: Verdict = "holds" if rejected == len(defined) else "does not hold"
    return Claim("cycles_not_normal", statement, verdict, reason, numbers)
