"""Every claim on a study's data, each with its bootstrap support (how sure its verdict is).

The resampling itself is in :mod:`reports.support`; here each claim is reduced to what of a run
can change its verdict, so that it is decided once per distinct combination.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import replace
from typing import Any

import pandas as pd

from reports._stats import RESAMPLES
from reports.analysis import ALPHA, gait
from reports.claims.claim import Claim, by_kind
from reports.claims.cycles import MEDIAN_TREND_RHO, cycles_not_normal, median_cycles_grow
from reports.claims.overcome import all_obstacles_overcome, position
from reports.claims.walks import (
    flat_linear_and_cyclic,
    large_terrain_acyclic,
    obstacles_reduce_distance,
    small_reduce_more_than_large,
)
from reports.support import (
    best_support,
    every_cell_support,
    median_trend_support,
    no_farther_support,
    rejection_support,
)

__all__ = ["check_claims"]


def _not_blocked(crossings: Any, distance: float, optimum: Any) -> bool:
    """Claim 7 on one walk: no obstacle behind the front feet left uncrossed, and not stopped
    short of the optimum with an obstacle ahead (:func:`reports.claims.overcome.position`)."""
    where = [position(c) for c in crossings]
    if "behind" in where:
        return False
    short = optimum is not None and not pd.isna(optimum) and float(optimum) - distance > 1e-9
    return not (short and "ahead" in where)


def _supported(claim: Claim, support: float | None, resamples: int) -> Claim:
    if support is None:
        return claim
    return replace(claim, support=support, resamples=resamples)


def check_claims(
    best: pd.DataFrame,
    cycles: pd.DataFrame,
    jb: pd.DataFrame,
    kinds: Mapping[str, str],
    runs: pd.DataFrame | None = None,
    resamples: int = RESAMPLES,
    listed: Collection[str] | None = None,
) -> list[Claim]:
    """Every claim, in the order of the paper's abstract and discussion.

    With ``runs`` (every run of the evaluator under study, the columns of ``best``) each claim
    also carries its support over ``resamples`` bootstrap resamples of the runs of each cell.
    ``listed``: the terrains whose pairs (claim 3) and obstacles (claim 7) the numbers list in
    full (default: all; :func:`small_reduce_more_than_large`, :func:`all_obstacles_overcome`).
    """
    claims = [
        flat_linear_and_cyclic(best, kinds),
        obstacles_reduce_distance(best, kinds),
        small_reduce_more_than_large(best, kinds, listed),
        large_terrain_acyclic(best, kinds),
        median_cycles_grow(cycles, kinds),
        cycles_not_normal(jb),
        all_obstacles_overcome(best, listed),
    ]
    if runs is None or runs.empty or resamples <= 0:
        return claims
    read = ("terrain", "m", "run", "distance", "actions", "advances", "optimal_distance")
    read += ("crossings",)
    counts = ["small_left", "small_right", "large_left", "large_right"]
    counts += ["impassable_left", "impassable_right", "violations"]
    keep = [c for c in (*read, *counts) if c in runs.columns]
    runs = runs[keep]
    # what each decision reads of a run, reduced to what can change the verdict, so that a claim
    # is decided once per distinct combination over the cells (reports.support)
    advances = runs["advances"] if "advances" in runs.columns else [None] * len(runs)
    gaits = [
        gait(a, None if isinstance(v, float) else v)
        for a, v in zip(runs["actions"], advances, strict=True)
    ]
    large_on_section = (runs["large_left"] + runs["large_right"] > 0).to_numpy()
    runs = runs.assign(
        _gait=["short" if not g.judged else "cyclic" if g.cyclic else "acyclic" for g in gaits],
        _large_gait=[
            "-" if not (on_section and g.judged) else "cyclic" if g.cyclic else "acyclic"
            for g, on_section in zip(gaits, large_on_section, strict=True)
        ],
    )
    if "crossings" in runs.columns:
        blocked = (runs["impassable_left"] + runs["impassable_right"] > 0) | (runs["distance"] <= 0)
        runs = runs.assign(
            _overcome=[
                None if c is None else bool(not b and _not_blocked(c, d, o))
                for c, b, d, o in zip(
                    runs["crossings"],
                    blocked,
                    runs["distance"],
                    runs.get("optimal_distance", pd.Series([None] * len(runs), index=runs.index)),
                    strict=True,
                )
            ]
        )
    large = ["large_left", "large_right", "impassable_left", "impassable_right", "violations"]
    complete_feet = "_overcome" in runs.columns and runs["_overcome"].notna().all()

    def on(*wanted: str) -> pd.DataFrame:
        return runs[runs["terrain"].isin(by_kind(kinds, *wanted))]

    def holds(check: Any) -> Any:
        return lambda frame: check(frame).verdict == "holds"

    by_best = [
        (0, on("flat"), holds(lambda b: flat_linear_and_cyclic(b, kinds)), ["distance", "_gait"]),
        (3, on("large"), holds(lambda b: large_terrain_acyclic(b, kinds)), ["_large_gait"]),
        (
            6,
            runs,
            holds(all_obstacles_overcome),
            ["_overcome"] if complete_feet else ["distance", *large],
        ),
    ]
    out = list(claims)
    for index, frame, decide, reads in by_best:
        if claims[index].verdict == "not testable" or frame.empty:
            continue
        if index == 0:
            support = best_support(frame, decide, reads, resamples, index)
        elif index == 3:  # no judged gait on a large section is cyclic, and one is judged
            frame = frame.reset_index(drop=True)
            support = every_cell_support(
                frame,
                lambda row: row["_large_gait"].iloc[0] != "cyclic",
                reads,
                resamples,
                index,
                needs=(frame["_large_gait"] != "-").to_numpy(),
            )
        else:  # claim 7 holds when every best walk overcame all its obstacles
            support = every_cell_support(frame, decide, reads, resamples, index)
        out[index] = _supported(claims[index], support, resamples)
    flats, smalls = by_kind(kinds, "flat"), by_kind(kinds, "small")
    others, larges = by_kind(kinds, "small", "large"), by_kind(kinds, "large")
    pairs = {
        1: [(flats[0], name) for name in others] if flats else [],
        2: [(big, name) for name in smalls for big in larges],
    }
    for index, wanted in pairs.items():
        if claims[index].verdict != "not testable" and wanted:
            frame = runs[runs["terrain"].isin({t for pair in wanted for t in pair})]
            support = no_farther_support(frame, wanted, resamples, index)
            out[index] = _supported(claims[index], support, resamples)
    if claims[4].verdict != "not testable":
        out[4] = _supported(
            claims[4],
            median_trend_support(
                cycles, by_kind(kinds, "small", "large"), MEDIAN_TREND_RHO, resamples, 4
            ),
            resamples,
        )
    if claims[5].verdict != "not testable":
        out[5] = _supported(claims[5], rejection_support(cycles, ALPHA, resamples, 5), resamples)
    return out
