"""The paper's claims, each checked on a study's data: holds, does not hold, or not testable.

Each check is a pure function of small tables, so that both outcomes are tested on constructed
data. The inputs:

``best``
    One row per (terrain, m): the farthest run of the evaluator under study, with ``terrain, m,
    distance, actions`` and the counts ``small_left ... large_right, impassable_left,
    impassable_right, violations`` at its walked distance.
``cycles``
    One row per run of the learner: ``terrain, m, cycles_to_max`` (empty if it is no learner).
``jb``
    One row per (terrain, m) cell with ``terrain, m, jb_h`` (None where the test is undefined).
``kinds``
    Terrain name -> ``flat``, ``small``, ``large`` or ``impassable``
    (:func:`reports.analysis.terrain_kind`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np
import pandas as pd

from reports.analysis import gait, spearman

__all__ = [
    "LINEARITY_R2",
    "MEDIAN_TREND_RHO",
    "Claim",
    "all_obstacles_overcome",
    "check_claims",
    "cycles_not_normal",
    "flat_linear_and_cyclic",
    "large_terrain_acyclic",
    "median_cycles_grow",
    "obstacles_reduce_distance",
    "small_reduce_more_than_large",
]

Verdict = Literal["holds", "does not hold", "not testable"]

#: A flat terrain's distance "grows linearly" with m when a least-squares line explains at least
#: this share of its variance (R²).
LINEARITY_R2 = 0.99
#: Median cycles "grow with m" when Spearman's rho between m and the median is at least this.
MEDIAN_TREND_RHO = 0.7


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and what this study's data say about it."""

    key: str
    statement: str
    verdict: Verdict
    reason: str
    numbers: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self) | {"numbers": _plain(self.numbers)}


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def _by_kind(kinds: Mapping[str, str], *wanted: str) -> list[str]:
    return [name for name, kind in kinds.items() if kind in wanted]


def _distances(best: pd.DataFrame, terrain: str) -> dict[int, float]:
    rows = best[best["terrain"] == terrain].sort_values("m")
    return {int(m): float(d) for m, d in zip(rows["m"], rows["distance"], strict=True)}


def flat_linear_and_cyclic(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """The flat terrain's distance grows linearly with m, and its gait is cyclic."""
    statement = (
        "On the flat terrain the walked distance grows linearly with m and the gait is cyclic."
    )
    flats = _by_kind(kinds, "flat")
    if not flats:
        return Claim(
            "flat_linear_cyclic", statement, "not testable", "no flat terrain in the study"
        )
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    for name in flats:
        distances = _distances(best, name)
        if len(distances) < 3:
            return Claim(
                "flat_linear_cyclic",
                statement,
                "not testable",
                f"{name}: a line needs at least 3 values of m, got {len(distances)}",
            )
        m = np.array(list(distances), dtype=float)
        d = np.array(list(distances.values()), dtype=float)
        slope, intercept = np.polyfit(m, d, 1)
        residuals = d - (slope * m + intercept)
        total = float(np.sum((d - d.mean()) ** 2))
        r2 = 1.0 - float(np.sum(residuals**2)) / total if total > 0 else float("nan")
        rows = best[best["terrain"] == name].sort_values("m")
        verdicts = {int(r.m): gait(r.actions).verdict for r in rows.itertuples()}
        numbers[name] = {
            "distance_by_m": distances,
            "slope_mm_per_action": float(slope),
            "intercept_mm": float(intercept),
            "r2": r2,
            "max_abs_residual_mm": float(np.max(np.abs(residuals))),
            "gait_by_m": verdicts,
        }
        if not (r2 >= LINEARITY_R2):
            failures.append(f"{name}: R² = {r2:.4f} < {LINEARITY_R2}")
        acyclic = [m_ for m_, v in verdicts.items() if v == "acyclic"]
        if acyclic:
            failures.append(f"{name}: acyclic gait at m = {', '.join(map(str, acyclic))}")
    if failures:
        return Claim("flat_linear_cyclic", statement, "does not hold", "; ".join(failures), numbers)
    parts = [
        f"{n}: {v['slope_mm_per_action']:.2f} mm per action, R² = {v['r2']:.4f}, all gaits cyclic"
        for n, v in numbers.items()
    ]
    return Claim("flat_linear_cyclic", statement, "holds", "; ".join(parts), numbers)


def obstacles_reduce_distance(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """Obstacle terrains walk no farther than the flat one at any m, and less at some m."""
    statement = "Obstacles reduce the maximum walked distance (compared with the flat terrain)."
    flats = _by_kind(kinds, "flat")
    others = _by_kind(kinds, "small", "large")
    if not flats or not others:
        missing = "no flat terrain" if not flats else "no terrain with obstacles"
        return Claim("obstacles_reduce", statement, "not testable", f"{missing} in the study")
    flat = _distances(best, flats[0])
    numbers: dict[str, Any] = {"baseline": flats[0]}
    failures: list[str] = []
    for name in others:
        own = _distances(best, name)
        shared = sorted(set(own) & set(flat))
        deficit = {m: flat[m] - own[m] for m in shared}
        numbers[name] = {"distance_by_m": own, "deficit_by_m": deficit}
        if not shared:
            failures.append(f"{name}: no m in common with {flats[0]}")
        elif any(v < 0 for v in deficit.values()):
            worse = [m for m, v in deficit.items() if v < 0]
            failures.append(f"{name} walks farther than {flats[0]} at m = {worse}")
        elif not any(v > 0 for v in deficit.values()):
            failures.append(f"{name} walks as far as {flats[0]} at every m")
    if failures:
        return Claim("obstacles_reduce", statement, "does not hold", "; ".join(failures), numbers)
    parts = [
        f"{n}: {max(v['deficit_by_m'].values()):g} mm less than {flats[0]} at most"
        for n, v in numbers.items()
        if n != "baseline"
    ]
    return Claim("obstacles_reduce", statement, "holds", "; ".join(parts), numbers)


def small_reduce_more_than_large(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """A terrain of many small obstacles walks no farther than one with fewer, large ones."""
    statement = (
        "Many small obstacles reduce the distance more than a smaller number of large obstacles."
    )
    smalls, larges = _by_kind(kinds, "small"), _by_kind(kinds, "large")
    if not smalls or not larges:
        return Claim(
            "small_more_than_large",
            statement,
            "not testable",
            "needs a terrain with small obstacles only and one with large obstacles",
        )
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    for s in smalls:
        for big in larges:
            a, b = _distances(best, s), _distances(best, big)
            shared = sorted(set(a) & set(b))
            totals = {}
            for name in (s, big):
                rows = best[(best["terrain"] == name) & best["m"].isin(shared)]
                small_n = int((rows["small_left"] + rows["small_right"]).sum())
                large_n = int((rows["large_left"] + rows["large_right"]).sum())
                totals[name] = {"small": small_n, "large": large_n}
            gap = {m: b[m] - a[m] for m in shared}
            numbers[f"{s} vs {big}"] = {
                f"{s}_distance_by_m": {m: a[m] for m in shared},
                f"{big}_distance_by_m": {m: b[m] for m in shared},
                "gap_by_m": gap,
                "obstacles_overcome_summed_over_m": totals,
            }
            if not shared:
                failures.append(f"{s} and {big} share no m")
            elif any(v < 0 for v in gap.values()):
                failures.append(
                    f"{s} walks farther than {big} at m = {[m for m in gap if gap[m] < 0]}"
                )
            elif not any(v > 0 for v in gap.values()):
                failures.append(f"{s} and {big} walk equally far at every m")
    if failures:
        return Claim(
            "small_more_than_large", statement, "does not hold", "; ".join(failures), numbers
        )
    parts = [f"{k}: up to {max(v['gap_by_m'].values()):g} mm shorter" for k, v in numbers.items()]
    return Claim("small_more_than_large", statement, "holds", "; ".join(parts), numbers)


def large_terrain_acyclic(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """Wherever a best walk crossed a large obstacle, its gait is acyclic."""
    statement = "Gaits in the terrain with large obstacles are acyclic."
    larges = _by_kind(kinds, "large")
    if not larges:
        return Claim("large_acyclic", statement, "not testable", "no terrain with large obstacles")
    numbers: dict[str, Any] = {}
    cyclic: list[str] = []
    for name in larges:
        rows = best[best["terrain"] == name].sort_values("m")
        crossing = rows[(rows["large_left"] + rows["large_right"]) > 0]
        numbers[name] = {
            "gait_by_m": {int(r.m): gait(r.actions).verdict for r in rows.itertuples()},
            "m_with_large_obstacles_overcome": [int(m) for m in crossing["m"]],
        }
        cyclic += [f"{name} m={int(r.m)}" for r in crossing.itertuples() if gait(r.actions).cyclic]
    tested = sum(len(v["m_with_large_obstacles_overcome"]) for v in numbers.values())
    if tested == 0:
        return Claim(
            "large_acyclic",
            statement,
            "not testable",
            "no best walk overcame a large obstacle",
            numbers,
        )
    if cyclic:
        return Claim(
            "large_acyclic",
            statement,
            "does not hold",
            f"cyclic gaits: {', '.join(cyclic)}",
            numbers,
        )
    return Claim(
        "large_acyclic",
        statement,
        "holds",
        f"all {tested} best walks that overcame a large obstacle are acyclic",
        numbers,
    )


def median_cycles_grow(cycles: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """In each obstacle terrain, Spearman's rho of (m, median cycles) >= MEDIAN_TREND_RHO."""
    statement = (
        "The median number of cycles to reach the maximum grows with m in the obstacle terrains."
    )
    others = _by_kind(kinds, "small", "large")
    if cycles.empty or not others:
        why = "the evaluator does not learn" if cycles.empty else "no terrain with obstacles"
        return Claim("median_cycles_grow", statement, "not testable", why)
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    for name in others:
        rows = cycles[cycles["terrain"] == name].dropna(subset=["cycles_to_max"])
        medians = {
            int(m): float(np.median(part["cycles_to_max"].astype(float)))
            for m, part in rows.groupby("m", sort=True)
        }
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
    parts = [f"{n}: rho = {v['spearman_rho']:.2f}" for n, v in numbers.items()]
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
    reason = f"h = 1 in {rejected} of {len(defined)} cells where the test is defined"
    if numbers["undefined_cells"]:
        reason += f" ({len(numbers['undefined_cells'])} undefined)"
    if numbers.get("small_sample_defined"):
        reason += (
            f"; with small-sample critical values (as MATLAB's jbtest) h = 1 in "
            f"{numbers['small_sample_rejected_normality']} of {numbers['small_sample_defined']}"
        )
    verdict: Verdict = "holds" if rejected == len(defined) else "does not hold"
    return Claim("cycles_not_normal", statement, verdict, reason, numbers)


def all_obstacles_overcome(best: pd.DataFrame) -> Claim:
    """Every best walk advanced, with no impassable obstacle or opposite-workspace violation."""
    statement = "All obstacles (small and large) were overcome."
    if best.empty:
        return Claim("all_overcome", statement, "not testable", "no runs")
    blocked = best[
        (best["impassable_left"] + best["impassable_right"] > 0)
        | (best["violations"] > 0)
        | (best["distance"] <= 0)
    ]
    overcome = int((best[["small_left", "large_left", "small_right", "large_right"]].sum()).sum())
    numbers = {
        "cells": len(best),
        "obstacles_overcome_summed": overcome,
        "blocked_cells": [
            {
                "terrain": r.terrain,
                "m": int(r.m),
                "distance": float(r.distance),
                "impassable": int(r.impassable_left + r.impassable_right),
                "violations": int(r.violations),
            }
            for r in blocked.itertuples()
        ],
    }
    if len(blocked):
        where = ", ".join(f"{b['terrain']} m={b['m']}" for b in numbers["blocked_cells"])
        return Claim("all_overcome", statement, "does not hold", f"blocked at {where}", numbers)
    return Claim(
        "all_overcome",
        statement,
        "holds",
        f"all {len(best)} best walks advanced (distance > 0) through sections with no impassable "
        "obstacle and no opposite-workspace violation",
        numbers,
    )


def check_claims(
    best: pd.DataFrame, cycles: pd.DataFrame, jb: pd.DataFrame, kinds: Mapping[str, str]
) -> list[Claim]:
    """Every claim, in the order of the paper's abstract and discussion."""
    return [
        flat_linear_and_cyclic(best, kinds),
        obstacles_reduce_distance(best, kinds),
        small_reduce_more_than_large(best, kinds),
        large_terrain_acyclic(best, kinds),
        median_cycles_grow(cycles, kinds),
        cycles_not_normal(jb),
        all_obstacles_overcome(best),
    ]
