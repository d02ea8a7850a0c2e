"""Table 4 as the paper measures it: learning cycles until a run first walks Table 3's distance.

The paper's Table 4 gives, per terrain and m, the cycles its learner needed to reach the maximum
walked distance (Table 3's). The report's ``table4[*].ours`` counts each run's cycles to its *own*
maximum (``cycles_to_max``): a run that settles early on a shorter walk counts few cycles. Here
every run's recorded learning curve (the walked distance of each learning cycle, in its run
file) gives the first cycle that walked at least Table 3's distance (within
:data:`REACHED_TOLERANCE`); a run that never did is *censored* at the cycles it ran
(:func:`reports.analysis.optimum_cycle_stats`: statistics that depend on it are lower bounds).

A learning cycle ends when its walk reaches ``l_required`` (Table 1, step 8; the learner's
parameter, else the terrain's distance). Where Table 3's distance lies beyond that cut (paper-1 at
m = 15: 168 mm, cut at 140 mm), no learning cycle can walk it: the cell is marked
``measurable: false`` and counts in no statistic; its ``cycles_to_max`` are cycles to the cut.

:func:`table4_gap` says in numbers why the medians differ from the paper's: how many runs never
reach Table 3's distance, and how early those settled.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from reports.analysis import optimum_cycle_stats

__all__ = [
    "REACHED_TOLERANCE",
    "RULE",
    "cycles_to_reach",
    "learning_curves",
    "table4_gap",
    "table4_paper",
    "table4_section",
]

#: A learning cycle "walked" a distance when it came within this much of it (mm).
REACHED_TOLERANCE = 1e-9


def cycles_to_reach(curve: Sequence[float] | None, target: float) -> int | None:
    """The first learning cycle (1-based) whose walk reached ``target`` mm, or None.

    >>> cycles_to_reach([0.0, 12.0, 24.0, 12.0, 24.0], 24.0)
    3
    >>> cycles_to_reach([0.0, 12.0], 24.0) is None
    True
    """
    if curve is None:
        return None
    values = np.asarray(curve, dtype=float)
    hits = np.flatnonzero(values >= target - REACHED_TOLERANCE)
    return int(hits[0]) + 1 if len(hits) else None


def learning_curves(recorded: Any, runs: pd.DataFrame) -> dict[Any, tuple[float, ...] | None]:
    """Row label -> the run's recorded learning curve (None where its run file gives none);
    ``recorded``: the report's :class:`reports.feet.RecordedWalks` (each file read once)."""
    out: dict[Any, tuple[float, ...] | None] = {}
    columns = (runs[c].tolist() for c in ("terrain", "evaluator", "m", "run"))
    for label, terrain, evaluator, m, run in zip(runs.index, *columns, strict=True):
        found = recorded.record(terrain, evaluator, m, run)
        out[label] = None if isinstance(found, str) else found.learning_curve
    return out


def table4_paper(
    runs: pd.DataFrame,
    curves: Mapping[Any, Sequence[float] | None],
    table3: pd.DataFrame | None,
    cuts: Mapping[str, float],
) -> list[dict[str, Any]]:
    """Per (terrain, m) cell of Table 3 that the learner ran: its runs' cycles to Table 3's
    distance (``to_table3``, censored runs as lower bounds), the ``target`` and the learning
    walks' ``cut`` (mm; ``cuts``: terrain -> ``l_required``, inf for none), ``measurable``
    (target <= cut), ``above_optimum`` (the target lies beyond the cell's exact optimum, where
    ``runs`` has ``optimal_distance``) and ``runs_without_curve``.
    """
    if table3 is None or table3.empty or runs.empty:
        return []
    paper = {(str(t), int(m)): float(d) for t, m, d in table3[["terrain", "m", "distance"]].values}
    out = []
    for (terrain, m), part in runs.groupby(["terrain", "m"], sort=False):
        target = paper.get((str(terrain), int(m)))
        if target is None:
            continue
        cut = float(cuts.get(str(terrain), math.inf))
        measurable = target <= cut + REACHED_TOLERANCE
        optima = pd.to_numeric(part["optimal_distance"], errors="coerce").dropna()
        optimum = float(optima.iloc[0]) if len(optima) else None
        values, censored, missing = [], [], 0
        for label, ran in zip(part.index, part["cycles"], strict=True):
            curve = curves.get(label)
            if curve is None:
                missing += 1
                continue
            hit = cycles_to_reach(curve, target)
            values.append(None if hit is None else float(hit))
            censored.append(float(ran) if hit is None else None)
        entry: dict[str, Any] = {
            "terrain": str(terrain),
            "m": int(m),
            "target_mm": target,
            "cut_mm": cut if math.isfinite(cut) else None,
            "measurable": bool(measurable),
            "optimum_mm": optimum,
            # no walk of this terrain reaches the paper's distance: every run censored by it
            "above_optimum": optimum is not None and target > optimum + REACHED_TOLERANCE,
            "runs_without_curve": missing,
            "to_table3": optimum_cycle_stats(values, censored).to_dict()
            if measurable and values
            else None,
        }
        if not measurable:
            entry["note"] = (
                f"learning walks end at the {cut:g} mm cut (l_required), before Table 3's "
                f"{target:g} mm: no learning cycle can walk it, and cycles_to_max counts cycles "
                "to the cut"
            )
        elif entry["above_optimum"]:
            entry["note"] = (
                f"Table 3's {target:g} mm lies beyond this terrain's exact optimum "
                f"({optimum:g} mm): no walk reaches it"
            )
        out.append(entry)
    return out


def table4_gap(
    table4: Sequence[Mapping[str, Any]], to_paper: Sequence[Mapping[str, Any]], runs: pd.DataFrame
) -> dict[str, Any]:
    """The gap between this study's Table 4 and the paper's, in numbers.

    Over the measurable cells with both medians: the geometric mean of median cycles to each
    run's own maximum / the paper's median (``ratio``), how many medians lie below the paper's
    median and below its minimum; the runs that never walk Table 3's distance (``never_reach``
    of ``runs``) and the median cycles at which those settled on their own, shorter maximum
    (``settled_at_median``: early settling); and the same ratio on cycles to Table 3's distance
    (``ratio_to_table3``, a lower bound where a median is censored).
    """
    measurable = {(c["terrain"], c["m"]): c for c in to_paper if c["measurable"]}
    beyond = [f"{c['terrain']} m={c['m']}" for c in to_paper if c.get("above_optimum")]
    ratios, ratios_t3, below_median, below_min, lower = [], [], 0, 0, 0
    cells = []
    for row in table4:
        key = (row["terrain"], int(row["m"]))
        paper, ours = row.get("paper") or {}, row.get("ours") or {}
        if key not in measurable or not paper.get("median") or not ours.get("median"):
            continue
        cells.append(key)
        ratios.append(math.log(float(ours["median"]) / float(paper["median"])))
        below_median += float(ours["median"]) < float(paper["median"])
        below_min += paper.get("min") is not None and float(ours["median"]) < float(paper["min"])
        t3 = measurable[key]["to_table3"] or {}
        if t3.get("median"):
            ratios_t3.append(math.log(float(t3["median"]) / float(paper["median"])))
            lower += "median" in (t3.get("lower_bounds") or ())
    keys = set(cells)
    own = runs[[(t, int(m)) in keys for t, m in zip(runs["terrain"], runs["m"], strict=True)]]
    censored = [
        c["to_table3"]["censored"] for c in measurable.values() if (c["terrain"], c["m"]) in keys
    ]
    total = [c["to_table3"]["n"] for c in measurable.values() if (c["terrain"], c["m"]) in keys]
    target = {k: measurable[k]["target_mm"] for k in keys}
    short = own[
        [
            float(d) < target[(t, int(m))] - REACHED_TOLERANCE
            for t, m, d in zip(own["terrain"], own["m"], own["distance"], strict=True)
        ]
    ]
    settled = pd.to_numeric(short["cycles_to_max"], errors="coerce").dropna()
    unmeasurable = [f"{c['terrain']} m={c['m']}" for c in to_paper if not c["measurable"]]
    return {
        "cells": len(cells),
        "ratio": float(np.exp(np.mean(ratios))) if ratios else None,
        "below_paper_median": int(below_median),
        "below_paper_min": int(below_min),
        "runs": int(sum(total)),
        "never_reach": int(sum(censored)),
        "evaluation_short_of_table3": len(short),
        "settled_at_median": float(settled.median()) if len(settled) else None,
        "ratio_to_table3": float(np.exp(np.mean(ratios_t3))) if ratios_t3 else None,
        "ratio_to_table3_lower_bound_cells": int(lower),
        "not_measurable": unmeasurable,
        "target_above_optimum": beyond,
        "reason": _gap_reason(
            len(cells),
            ratios,
            below_median,
            below_min,
            sum(censored),
            sum(total),
            len(short),
            settled,
            beyond,
            unmeasurable,
        ),
    }


def _gap_reason(
    cells: int,
    ratios: list[float],
    below_median: int,
    below_min: int,
    never: int,
    runs: int,
    short: int,
    settled: pd.Series,
    beyond: list[str],
    unmeasurable: list[str],
) -> str:
    """The gap in one paragraph."""
    if not cells:
        return "no cell with both medians to compare"
    ratio = float(np.exp(np.mean(ratios)))
    parts = [
        f"over {cells} cells the median cycles to each run's own maximum are {ratio:.2f} times "
        f"the paper's (geometric mean); {below_median} medians lie below the paper's median, "
        f"{below_min} below its minimum",
        f"{never} of {runs} runs never walk Table 3's distance in their learning cycles"
        + (
            f" ({len(beyond)} cells ask more than the exact optimum: {', '.join(beyond)})"
            if beyond
            else ""
        ),
    ]
    if len(settled):
        parts.append(
            f"{short} runs end their evaluation short of it: they reached their own, shorter "
            f"maximum after a median of {float(settled.median()):g} cycles and never improved on "
            "it (their cycles_to_max count cycles to a lower maximum, not to the paper's)"
        )
    if unmeasurable:
        parts.append(
            f"not measurable (Table 3's distance beyond the learning walks' cut): "
            f"{', '.join(unmeasurable)}"
        )
    return "; ".join(parts)


#: What ``report.json``'s ``table4_paper`` holds, in words.
RULE = (
    "cycles to Table 3's distance: per run the first learning cycle whose walk reached the "
    "paper's distance of its cell (from the run file's learning curve); a run that never did is "
    "censored at the cycles it ran (statistics depending on it are lower bounds). A cell whose "
    "Table 3 distance lies beyond the learning walks' cut (l_required: the learner's parameter, "
    "else the terrain's distance) is not measurable"
)


def table4_section(
    data: Any, primary: str, table4: Sequence[Mapping[str, Any]], recorded: Any
) -> dict[str, Any] | None:
    """``report.json``'s ``table4_paper``: :func:`table4_paper` and :func:`table4_gap` of the
    learner under study (``data``: :class:`reports.data.StudyData`), or None when it does not
    learn or the paper has no Table 3."""
    if not data.is_learner(primary):
        return None
    runs = data.results[data.results["evaluator"] == primary]
    cut = (data.meta.effective_params.get(primary) or {}).get("l_required")
    cuts = {}
    for name in data.terrain_names:
        described = (data.terrains.get(name) or {}).get("terrainkit", {}).get("distance")
        chosen = cut if cut is not None else described
        cuts[name] = float(chosen) if chosen else math.inf
    table3 = data.reference.get("table3")
    if table3 is None or table3.empty:
        return None
    # only the runs of cells the paper has: expanding every learning curve of a large study
    # (thousands of runs of 2,500 cycles) would cost seconds for nothing
    wanted = set(zip(table3["terrain"].astype(str), table3["m"].astype(int), strict=True))
    keep = [(str(t), int(m)) in wanted for t, m in zip(runs["terrain"], runs["m"], strict=True)]
    runs = runs[keep]
    cells = table4_paper(runs, learning_curves(recorded, runs), table3, cuts)
    if not cells:
        return None
    return {"rule": RULE, "cells": cells, "gap": table4_gap(table4, cells, runs)}
