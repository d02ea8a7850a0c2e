"""Verdicts across seeds: each claim decided once per replicate study, and in how many it holds.

A study with ``study.replicates = k`` (``planner.study.config``) splits each cell's runs into
``k`` replicate studies of ``r = runs / k`` runs: runs ``j*r ... (j+1)*r - 1`` are replicate
``j``, each run with its own derived seed. Every replicate is the same design with independent
seeds, so a claim decided on each of them says how much its verdict depends on the seeds -- which
a bootstrap of one study's runs cannot (a best-of-r claim resampled keeps the lucky run in about
63 % of resamples: it measures surviving the loss of that run, not seed uncertainty).

A claim that holds in every replicate **holds**, one that holds in none **does not hold**, and
one whose verdict differs between replicates is **inconclusive** (replicates where it is not
testable count neither way).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from reports.analysis import best_runs, cycle_stats
from reports.claims.check import check_claims
from reports.claims.claim import Claim

__all__ = [
    "INCONCLUSIVE",
    "replicate_claims",
    "replicate_counts",
    "replicate_index",
    "with_replicates",
]

#: The verdict of a claim that holds in some replicates and not in others.
INCONCLUSIVE = "inconclusive"


def replicate_index(runs: Sequence[int] | pd.Series, per: int) -> np.ndarray:
    """The replicate of each run index: ``run // per`` (``per`` runs per cell in a replicate).

    >>> replicate_index([0, 9, 10, 19, 25], 10).tolist()
    [0, 0, 1, 1, 2]
    """
    if per < 1:
        raise ValueError(f"runs per replicate must be >= 1; got {per}")
    return np.asarray(runs, dtype=int) // int(per)


def replicate_claims(
    runs: pd.DataFrame,
    evaluator: str,
    kinds: Mapping[str, str],
    replicates: int,
    per: int,
) -> list[list[Claim]]:
    """Every claim decided on each replicate's runs alone, as the report decides them on one
    study's runs (its best walks, its cycles, its Jarque–Bera cells; no bootstrap).

    ``runs``: the evaluator's runs (``results.csv``'s columns, with ``crossings`` where the run
    records were read); ``per``: runs per cell in one replicate.
    """
    own = runs[runs["evaluator"] == evaluator]
    which = replicate_index(own["run"], per)
    out = []
    for j in range(replicates):
        part = own[which == j]
        best = best_runs(part, evaluator)
        cycles = part[pd.to_numeric(part["cycles_to_max"], errors="coerce").notna()][
            ["terrain", "m", "run", "cycles_to_max"]
        ]
        jb = pd.DataFrame(
            [
                {
                    "terrain": t,
                    "m": int(m),
                    "jb_h": (s := cycle_stats(c["cycles_to_max"].astype(float))).jb_h,
                    "jb_h_small": s.jb_h_small,
                }
                for (t, m), c in cycles.groupby(["terrain", "m"], sort=False)
            ],
            columns=["terrain", "m", "jb_h", "jb_h_small"],
        )
        out.append(check_claims(best, cycles, jb, kinds))
    return out


def replicate_counts(decided: Sequence[Sequence[Claim]], per: int) -> dict[str, dict[str, Any]]:
    """Claim key -> in how many replicates it holds: ``{studies, holds, does_not_hold,
    not_testable, runs_per_replicate, verdict}`` (``verdict``: :data:`INCONCLUSIVE` when it
    both holds and fails in some replicates, ``not testable`` when testable in none).

    >>> a = Claim("k", "s", "holds", "r")
    >>> b = Claim("k", "s", "does not hold", "r")
    >>> replicate_counts([[a], [b], [a]], 10)["k"]["verdict"]
    'inconclusive'
    >>> replicate_counts([[a], [a]], 10)["k"] == {"studies": 2, "holds": 2, "does_not_hold": 0,
    ...     "not_testable": 0, "runs_per_replicate": 10, "verdict": "holds"}
    True
    """
    counts: dict[str, dict[str, Any]] = {}
    for claims in decided:
        for c in claims:
            entry = counts.setdefault(
                c.key,
                {"studies": 0, "holds": 0, "does_not_hold": 0, "not_testable": 0},
            )
            entry["studies"] += 1
            entry[
                {"holds": "holds", "does not hold": "does_not_hold"}.get(c.verdict, "not_testable")
            ] += 1
    for entry in counts.values():
        entry["runs_per_replicate"] = int(per)
        if entry["holds"] and entry["does_not_hold"]:
            entry["verdict"] = INCONCLUSIVE
        elif entry["holds"]:
            entry["verdict"] = "holds"
        elif entry["does_not_hold"]:
            entry["verdict"] = "does not hold"
        else:
            entry["verdict"] = "not testable"
    return counts


def with_replicates(
    claims: Sequence[Claim],
    runs: pd.DataFrame,
    evaluator: str,
    kinds: Mapping[str, str],
    replicates: int,
    per: int,
) -> list[Claim]:
    """``claims`` (decided on the study's runs) with ``replicates`` set on each.

    With one replicate (the usual study) each claim states ``{studies: 1, holds: 0 or 1}`` from
    its own verdict. With more, each is decided on every replicate (:func:`replicate_claims`),
    and a claim decided on the runs pooled over replicates takes the replicates' verdict
    (:func:`replicate_counts`): its reason says in how many it holds, then what the pooled runs
    give. ``per``: runs per cell in one replicate (``study.runs / study.replicates``).
    """
    if replicates <= 1:
        counts = replicate_counts([claims], per)
        return [replace(c, replicates=counts[c.key]) for c in claims]
    counts = replicate_counts(replicate_claims(runs, evaluator, kinds, replicates, per), per)
    out = []
    for c in claims:
        n = counts.get(c.key)
        if n is None:
            out.append(c)
            continue
        share = (
            f"holds in {n['holds']} of {n['studies']} replicate studies of {per} runs per cell"
            + (f" (not testable in {n['not_testable']})" if n["not_testable"] else "")
        )
        pooled = f"on the {replicates * per} runs per cell pooled it {c.verdict}: {c.reason}"
        verdict = n["verdict"] if n["verdict"] != "not testable" else c.verdict
        out.append(replace(c, verdict=verdict, reason=f"{share}; {pooled}", replicates=n))
    return out
