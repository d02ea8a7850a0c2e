"""How the conclusions depend on the model's reading: the paper's tables and claims per variant.

A study may run several variants of one learner (``[evaluators.qlearning-mm]`` with
``evaluator = "qlearning"`` and its parameters). Per learner variant this module computes, from the
study's runs and the paper's reference tables (:func:`reports.data.load_reference`):

- **Table 3's error**: Σ |best run − paper| over the (terrain, m) cells the paper has;
- **runs at the exact optimum**: how many of the variant's runs walked the optimum;
- **Table 4's ratio**: the geometric mean over cells of median cycles to the maximum / the
  paper's median (1 is the paper's scale; cells where either median is not positive are left out);
- **the claims**: :func:`reports.claims.check_claims` on the variant's best walks, as the report
  decides them for the evaluator under study (claim 7 from replayed footholds), without the
  bootstrap;

and names the variant **closest to the paper** (:func:`closest`): the lowest sum of its rank by
Table 3's error and its rank by |log Table 4's ratio| (ties: the smaller Table 3 error, then the
study's order).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from planner.study.records import StudyMeta
from reports._stats import rankdata
from reports.analysis import best_runs, cycle_stats
from reports.claims import check_claims
from reports.claims.replicates import replicate_index
from reports.feet import RecordedWalks
from terrainkit._io import plain_json

__all__ = [
    "CLOSENESS",
    "LITERAL_READING",
    "closest",
    "is_literal",
    "optimum_runs",
    "paper_parameters",
    "sensitivity",
    "table3_error",
    "table4_ratio",
    "variant_claims",
]

#: The stated measure of closeness to the paper.
CLOSENESS = (
    "the lowest sum of a variant's rank by Table 3's error (Σ |best − paper| in mm) and its rank "
    "by |log| of Table 4's ratio (geometric mean of median / the paper's median); ties: the "
    "smaller Table 3 error, then the study's order"
)


#: The literal reading of the two choices the paper leaves open: eq. (3)'s n is "the number of
#: iteration cycles", and the reward c = l is in mm, the unit of every length the paper gives.
LITERAL_READING = {"temperature_schedule": "cycle", "reward_unit": "mm"}


def paper_parameters() -> dict[str, float]:
    """The learner's parameters the paper states (:func:`reports.data.load_paper_parameters`,
    ``data/reference/table1.csv``)."""
    from reports.data import load_paper_parameters

    return load_paper_parameters()


def is_literal(params: Mapping[str, Any], paper: Mapping[str, float]) -> bool:
    """Whether a variant's parameters (``params``: every value it runs with) are the literal
    reading: :data:`LITERAL_READING` and every parameter the paper states at its value.

    >>> is_literal({"temperature_schedule": "cycle", "reward_unit": "mm", "beta": 0.9},
    ...            {"beta": 0.9})
    True
    >>> is_literal({"temperature_schedule": "state", "reward_unit": "mm", "beta": 0.9},
    ...            {"beta": 0.9})
    False
    """
    if any(params.get(k) != v for k, v in LITERAL_READING.items()):
        return False
    return bool(paper) and all(
        k in params and params[k] is not None and math.isclose(float(params[k]), v)
        for k, v in paper.items()
    )


def _runs(results: pd.DataFrame, evaluator: str) -> pd.DataFrame:
    return results[results["evaluator"] == evaluator]


def table3_error(results: pd.DataFrame, table3: pd.DataFrame, evaluator: str) -> dict[str, Any]:
    """Σ |best run − paper| over the cells of ``table3`` (``terrain, m, distance``) that the
    evaluator ran: ``{"error": mm or None, "cells": how many}``."""
    runs = _runs(results, evaluator)
    if runs.empty or table3 is None or table3.empty:
        return {"error": None, "cells": 0}
    best = runs.groupby(["terrain", "m"])["distance"].max().rename("best").reset_index()
    paper = table3.assign(m=table3["m"].astype(int))[["terrain", "m", "distance"]]
    cells = best.assign(m=best["m"].astype(int)).merge(paper, on=["terrain", "m"])
    if cells.empty:
        return {"error": None, "cells": 0}
    error = float((cells["best"].astype(float) - cells["distance"].astype(float)).abs().sum())
    return {"error": error, "cells": len(cells)}


def optimum_runs(results: pd.DataFrame, evaluator: str) -> dict[str, Any]:
    """How many of the evaluator's runs walked the exact optimum (``optimal_distance``), of the
    runs whose optimum is known."""
    runs = _runs(results, evaluator)
    optimum = pd.to_numeric(runs["optimal_distance"], errors="coerce").astype(float)
    known = optimum.notna()
    reached = runs["distance"].astype(float)[known] >= optimum[known] - 1e-9
    total = int(known.sum())
    return {
        "reached": int(reached.sum()),
        "runs": total,
        "share": float(reached.mean()) if total else None,
    }


def table4_ratio(results: pd.DataFrame, table4: pd.DataFrame, evaluator: str) -> dict[str, Any]:
    """Geometric mean over cells of the median cycles to the maximum / the paper's median
    (``table4``: ``terrain, m, median``): ``{"ratio", "cells"}``; None without cells."""
    runs = _runs(results, evaluator)
    cycles = pd.to_numeric(runs["cycles_to_max"], errors="coerce").astype(float)
    runs = runs.assign(_c=cycles).dropna(subset=["_c"])
    if runs.empty or table4 is None or table4.empty:
        return {"ratio": None, "cells": 0}
    medians = runs.groupby(["terrain", "m"])["_c"].median().rename("ours").reset_index()
    paper = table4.assign(m=table4["m"].astype(int))[["terrain", "m", "median"]]
    cells = medians.assign(m=medians["m"].astype(int)).merge(paper, on=["terrain", "m"])
    cells = cells[(cells["ours"] > 0) & (cells["median"].astype(float) > 0)]
    if cells.empty:
        return {"ratio": None, "cells": 0}
    logs = np.log(cells["ours"].to_numpy(float) / cells["median"].to_numpy(float))
    return {"ratio": float(np.exp(logs.mean())), "cells": len(cells)}


def variant_claims(
    data: Any,
    evaluator: str,
    kinds: Mapping[str, str],
    replay: bool = True,
    *,
    recorded: RecordedWalks | None = None,
    results: pd.DataFrame | None = None,
) -> list[dict[str, Any]]:
    """The report's claims decided on ``evaluator``'s runs (its best walks, cycles and
    Jarque–Bera cells), as ``key, statement, verdict, reason``; with ``replay`` claim 7 reads the
    best walks' footholds recorded in the study folder, as the report does (``recorded``: the
    run records shared with the rest of the report, :class:`reports.feet.RecordedWalks`;
    ``results``: the study's runs, or any part of them that holds the evaluator's).
    """
    results = data.results if results is None else results
    runs = _runs(results, evaluator)
    best = best_runs(runs, evaluator)
    if replay and not best.empty:
        recorded = RecordedWalks.of(data) if recorded is None else recorded
        found, _ = recorded.crossings(best)
        best = best.assign(crossings=[found.get(i) for i in best.index])
    cycles = runs[pd.to_numeric(runs["cycles_to_max"], errors="coerce").notna()][
        ["terrain", "m", "run", "cycles_to_max"]
    ]
    jb = [
        {"terrain": t, "m": int(m), "jb_h": cycle_stats(part["cycles_to_max"].astype(float)).jb_h}
        for (t, m), part in cycles.groupby(["terrain", "m"], sort=False)
    ]
    jb_frame = pd.DataFrame(jb, columns=["terrain", "m", "jb_h"])
    claims = check_claims(best, cycles, jb_frame, kinds)
    return [
        {"key": c.key, "statement": c.statement, "verdict": c.verdict, "reason": c.reason}
        for c in claims
    ]


def closest(rows: Sequence[Mapping[str, Any]]) -> str | None:
    """The variant closest to the paper by :data:`CLOSENESS` (``rows``: ``variant``,
    ``table3_error``, ``table4_ratio``, in the study's order); None when no variant has a
    Table 3 error. Without Table 4 ratios the rank by Table 3 alone decides."""
    scored = [r for r in rows if r.get("table3_error") is not None]
    if not scored:
        return None
    t3 = rankdata([r["table3_error"] for r in scored])
    ratios = [r.get("table4_ratio") for r in scored]
    if all(x is not None and x > 0 for x in ratios):
        t4 = rankdata([abs(math.log(x)) for x in ratios])
    else:
        t4 = np.zeros(len(scored))
    order = sorted(range(len(scored)), key=lambda i: (t3[i] + t4[i], scored[i]["table3_error"], i))
    return str(scored[order[0]]["variant"])


def _base(meta: StudyMeta, name: str) -> str:
    """The evaluator a variant is built on, as study.json records it (else its own name)."""
    for record in (meta.variants.get(name), meta.specs.get(name)):
        if isinstance(record, str):
            return record
        if isinstance(record, Mapping):
            for key in ("evaluator", "base"):
                if isinstance(record.get(key), str):
                    return str(record[key])
    return name


def _variant_rows(
    data: Any,
    learners: Sequence[str],
    results: pd.DataFrame,
    kinds: Mapping[str, str],
    replay: bool,
    recorded: RecordedWalks,
    paper: Mapping[str, float],
) -> list[dict[str, Any]]:
    """Per learner variant, its numbers on ``results`` (a block of the study's runs)."""
    table3 = data.reference.get("table3")
    table4 = data.reference.get("table4")
    rows = []
    by_variant = dict(tuple(results.groupby("evaluator", sort=False)))  # split once
    for name in learners:
        own = by_variant.get(name, results.iloc[:0])
        t3, t4 = table3_error(own, table3, name), table4_ratio(own, table4, name)
        claims = variant_claims(data, name, kinds, replay=replay, recorded=recorded, results=own)
        effective = dict(data.meta.effective_params.get(name, {}) or {})
        rows.append(
            {
                "variant": name,
                "evaluator": _base(data.meta, name),
                "params": dict(data.meta.params.get(name, {})),
                "literal": is_literal(effective, paper),
                "table3_error": t3["error"],
                "table3_cells": t3["cells"],
                "at_optimum": optimum_runs(own, name),
                "table4_ratio": t4["ratio"],
                "table4_cells": t4["cells"],
                "claims": claims,
                "holding": sum(c["verdict"] == "holds" for c in claims),
                "testable": sum(c["verdict"] != "not testable" for c in claims),
            }
        )
    return rows


def _held_out(blocks: Sequence[list[dict[str, Any]]]) -> list[dict[str, Any]]:
    """Each variant over the held-out seed blocks: mean Table 3 error, geometric mean of the
    Table 4 ratios, runs at the optimum summed, and per claim in how many blocks it holds."""
    out = []
    for i, first in enumerate(blocks[0]):
        rows = [block[i] for block in blocks]
        errors = [r["table3_error"] for r in rows if r["table3_error"] is not None]
        ratios = [r["table4_ratio"] for r in rows if r["table4_ratio"]]
        claims = {}
        for c in first["claims"]:
            verdicts = [
                next(x for x in r["claims"] if x["key"] == c["key"])["verdict"] for r in rows
            ]
            claims[c["key"]] = {"studies": len(rows), "holds": verdicts.count("holds")}
        reached = sum(r["at_optimum"]["reached"] for r in rows)
        total = sum(r["at_optimum"]["runs"] for r in rows)
        out.append(
            {
                "variant": first["variant"],
                "literal": first["literal"],
                "table3_error": float(np.mean(errors)) if errors else None,
                "table4_ratio": float(np.exp(np.mean(np.log(ratios)))) if ratios else None,
                "at_optimum": {"reached": reached, "runs": total},
                "claims": claims,
                "holding_by_seed": [r["holding"] for r in rows],
                "testable_by_seed": [r["testable"] for r in rows],
            }
        )
    return out


def sensitivity(
    data: Any,
    kinds: Mapping[str, str],
    replay: bool = True,
    *,
    recorded: RecordedWalks | None = None,
) -> dict[str, Any] | None:
    """Every number of the section "How the conclusions depend on the model's reading", or None
    when the study has fewer than two learner variants.

    The variant closest to the paper is chosen on the **calibration** seeds and reported on the
    **held-out** seeds: with ``study.replicates = k > 1`` seed block 0 (runs ``0 ... r - 1`` of
    each cell, ``r = runs / k``) calibrates and blocks ``1 ... k - 1`` are held out
    (``calibration.seeds``, ``heldout.seeds``: block numbers; each run's seed is derived from the
    study seed, the terrain, m and the run). With one block both are the same runs, and
    ``disjoint`` says so. The variant that reads the paper literally is flagged ``literal``
    (:func:`is_literal`).

    ``data``: a :class:`reports.data.StudyData`; ``kinds``: terrain name -> kind, as the report
    classifies them; ``recorded``: the run records shared with the rest of the
    report (by default made here, once for every variant).
    """
    learners = [e for e in data.evaluators if data.is_learner(e)]
    if len(learners) < 2:
        return None
    recorded = RecordedWalks.of(data) if recorded is None else recorded
    paper = paper_parameters()
    replicates = int(data.meta.config.get("replicates") or 1)
    per = max(1, int(data.meta.runs or 1) // replicates)
    results = data.results
    block = replicate_index(results["run"], per) if replicates > 1 else np.zeros(len(results))
    calibration = results[block == 0]
    rows = _variant_rows(data, learners, calibration, kinds, replay, recorded, paper)
    chosen = closest(rows)
    held_seeds = list(range(1, replicates))
    held_blocks = [
        _variant_rows(data, learners, results[block == k], kinds, replay, recorded, paper)
        for k in held_seeds
    ]
    heldout = _held_out(held_blocks) if held_blocks else []
    keys = [c["key"] for c in rows[0]["claims"]]
    literal = [r["variant"] for r in rows if r["literal"]]
    return plain_json(
        {
            "variants": rows,
            "claim_keys": keys,
            "claim_statements": {c["key"]: c["statement"] for c in rows[0]["claims"]},
            "closest": chosen,
            "closeness": CLOSENESS,
            "most_claims": max(rows, key=lambda r: r["holding"])["variant"],
            "literal": literal[0] if literal else None,
            "paper_parameters": paper,
            "literal_reading": "eq. (3)'s n counts iteration cycles and the reward c = l is in "
            "mm (the unit of every length in the paper), every parameter the paper states at its "
            "value (data/reference/table1.csv)",
            "disjoint": bool(held_seeds),
            "calibration": {"seeds": [0], "runs_per_cell": per, "closest": chosen},
            "heldout": {
                "seeds": held_seeds,
                "runs_per_cell": per,
                "variants": heldout,
                "closest_by_seed": {
                    str(k): closest(b) for k, b in zip(held_seeds, held_blocks, strict=True)
                },
            },
            "seed_blocks": "seed block k: runs k*r ... (k+1)*r - 1 of each cell (r runs per cell "
            "per block, study.replicates blocks), every run's seed derived from the study seed, "
            "the terrain, m and the run: blocks are independent seeds of the same design",
        }
    )
