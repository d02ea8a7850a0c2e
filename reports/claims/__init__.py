"""The paper's claims, each checked on a study's data: holds, does not hold, or not testable.

One module per family of claims, gathered here: :mod:`~reports.claims.walks` (1-4: distances
and gaits of the best walks), :mod:`~reports.claims.cycles` (5-6: the learner's cycles),
:mod:`~reports.claims.overcome` (7: the feet), :mod:`~reports.claims.check`, which runs them
all (with a bootstrap of the runs where it is sound), and :mod:`~reports.claims.replicates`, which
decides them once per replicate study. :class:`~reports.claims.claim.Claim` is what each returns.

Each check is a pure function of small tables, so that both outcomes are tested on constructed
data. The inputs:

``best``
    One row per (terrain, m): the farthest run of the evaluator under study, with ``terrain, m,
    distance, actions`` and the counts ``small_left ... large_right, impassable_left,
    impassable_right, violations`` at its walked distance; optionally ``optimal_distance`` and
    ``crossings`` (the run's :class:`reports.feet.Crossing` tuple as its run file recorded it,
    None where it has none).
``cycles``
    One row per run of the learner: ``terrain, m, cycles_to_max`` (empty if it is no learner).
``jb``
    One row per (terrain, m) cell with ``terrain, m, jb_h`` (None where the test is undefined).
``kinds``
    Terrain name -> ``flat``, ``small``, ``large`` or ``impassable``
    (:func:`reports.analysis.terrain_kind`).
``runs``
    Optional, every run of the evaluator under study (the columns of ``best``): with it, each
    verdict also states its support, the share of bootstrap resamples of the runs in which the
    claim holds (:mod:`reports.support`).
"""

from __future__ import annotations

from reports.claims.check import check_claims
from reports.claims.claim import Claim
from reports.claims.cycles import MEDIAN_TREND_RHO, cycles_not_normal, median_cycles_grow
from reports.claims.overcome import all_obstacles_overcome
from reports.claims.replicates import INCONCLUSIVE, replicate_counts, with_replicates
from reports.claims.walks import (
    LINEARITY_R2,
    flat_linear_and_cyclic,
    large_terrain_acyclic,
    obstacles_reduce_distance,
    small_reduce_more_than_large,
)

__all__ = [
    "INCONCLUSIVE",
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
    "replicate_counts",
    "small_reduce_more_than_large",
    "with_replicates",
]
