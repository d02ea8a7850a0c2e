"""Every claim on a study's data; those on all runs' cycles (5, 6) with their bootstrap support.

The resampling itself is in :mod:`reports.support`. The claims on best walks carry no bootstrap
(a resampled maximum measures the loss of the lucky run, not seed uncertainty): how they depend
on the seeds is what replicate studies measure (:mod:`reports.claims.replicates`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import replace

import pandas as pd

from reports._stats import RESAMPLES
from reports.analysis import ALPHA
from reports.claims.claim import Claim, by_kind
from reports.claims.cycles import MEDIAN_TREND_RHO, cycles_not_normal, median_cycles_grow
from reports.claims.overcome import all_obstacles_overcome
from reports.claims.walks import (
    flat_linear_and_cyclic,
    large_terrain_acyclic,
    obstacles_reduce_distance,
    small_reduce_more_than_large,
)
from reports.support import median_trend_support, rejection_support

__all__ = ["check_claims"]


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

    With ``runs`` (every run of the evaluator under study, the columns of ``best``) claims 5 and
    6 (on every run's cycles) also carry their support over ``resamples`` bootstrap resamples of
    the runs of each cell.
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
    # Only the claims on every run's cycles (5: medians, 6: Jarque-Bera) are resampled: there a
    # bootstrap of each cell's runs measures the sampling uncertainty of the statistic. The claims
    # on best walks (1-4, 7) are not: a best of r resampled keeps the lucky run in about 63 % of
    # resamples, which measures surviving its loss, not seed uncertainty; replicate studies
    # (reports.claims.replicates) say how they depend on the seeds.
    out = list(claims)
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
