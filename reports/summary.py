"""The summary a user's study opens with: its own results on its own terrains, before the paper.

A study whose terrains are not all the paper's (:func:`paper_terrains`: those of the paper's
Table 3, matched by name) gets, per terrain and m, the evaluators compared — best and median
distance, the share of runs at the exact optimum (the study's ``optimal``, in ``optimal_distance``)
and how many runs got stuck (``stopped_at``, ``stop_reason`` in ``results.csv`` when the folder
records them) — and a few sentences computed from those numbers. The page shows it first and
``report.json`` holds it under ``summary``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import pandas as pd

from planner.study.records import FAILED_RUN

__all__ = ["OPTIMUM", "SHOWN_STOPS", "failed_runs", "paper_terrains", "study_summary"]

#: The evaluator whose distance is the reference (it fills ``optimal_distance``).
OPTIMUM = "optimal"
#: At most this many (terrain, m, reason) groups of stuck runs are told in sentences; the others
#: are counted (every one is in ``summary.cells``).
SHOWN_STOPS = 10
#: Distances closer than this to the optimum are at the optimum (as Table 3's "at optimum").
_EPS = 1e-9


def paper_terrains(reference: Mapping[str, pd.DataFrame]) -> list[str]:
    """The paper's terrains: those of its Table 3 (``data/reference/table3.csv``), in its order.

    A study's terrain is the paper's when it has one of these names; the report compares only
    those with the paper's published values.

    Examples
    --------
    >>> paper_terrains({"table3": pd.DataFrame({"terrain": ["p-1", "p-1", "p-2"], "m": [3, 6, 3]})})
    ['p-1', 'p-2']
    """
    table3 = reference.get("table3")
    if table3 is None or table3.empty or "terrain" not in table3:
        return []
    return list(dict.fromkeys(str(t) for t in table3["terrain"]))


def _actions_done(text: Any) -> int:
    """How many actions a results.csv ``actions`` cell holds (``R1+L2+R3,L1+R2+L3`` -> 2)."""
    if not isinstance(text, str) or not text.strip():
        return 0
    return len(text.split(","))


def _stuck_mask(rows: pd.DataFrame) -> pd.Series:
    if "stopped_at" not in rows.columns:
        return pd.Series(False, index=rows.index)
    return rows["stopped_at"].notna()


def _stops(rows: pd.DataFrame) -> list[dict[str, Any]]:
    """The stuck runs of ``rows`` grouped by their reason: how many, where they stopped."""
    stuck = rows[_stuck_mask(rows)]
    if stuck.empty:
        return []
    reasons = (
        stuck["stop_reason"].fillna("").astype(str)
        if "stop_reason" in stuck.columns
        else pd.Series("", index=stuck.index)
    )
    groups = []
    for reason in dict.fromkeys(reasons):
        part = stuck[reasons == reason]
        groups.append(
            {
                "reason": reason or None,
                "runs": len(part),
                "stopped_at": sorted({int(v) for v in part["stopped_at"]}),
                "actions_done": sorted({_actions_done(a) for a in part["actions"]}),
                "distance": sorted({float(d) for d in part["distance"]}),
            }
        )
    return groups


def _entries(rows: pd.DataFrame, has_reference: bool) -> dict[tuple[str, int, str], dict]:
    """Per (terrain, m, evaluator): runs, best, median, at the optimum, stuck (one grouping)."""
    distance = rows["distance"].astype(float)
    frame = pd.DataFrame(
        {
            "terrain": rows["terrain"],
            "m": rows["m"].astype(int),
            "evaluator": rows["evaluator"],
            "distance": distance,
            "at": distance >= rows["optimal_distance"].astype(float) - _EPS,
            "stuck": _stuck_mask(rows),
        }
    )
    table = frame.groupby(["terrain", "m", "evaluator"], sort=False).agg(
        runs=("distance", "size"),
        best=("distance", "max"),
        median=("distance", "median"),
        at=("at", "sum"),
        stuck=("stuck", "sum"),
    )
    stuck = rows[_stuck_mask(rows)]
    stops = {
        (t, int(m), e): _stops(part)
        for (t, m, e), part in stuck.groupby(["terrain", "m", "evaluator"], sort=False)
    }
    entries = {}
    for (terrain, m, evaluator), row in zip(table.index, table.itertuples(), strict=True):
        key = (terrain, int(m), evaluator)
        entry: dict[str, Any] = {
            "runs": int(row.runs),
            "best": float(row.best),
            "median": float(row.median),
        }
        if has_reference:
            entry["runs_at_optimum"] = int(row.at)
            entry["share_at_optimum"] = int(row.at) / int(row.runs)
        entry["stuck"] = int(row.stuck)
        entry["stops"] = stops.get(key, [])
        entries[key] = entry
    return entries


def _mm(value: float) -> str:
    """A distance as the page's tables show it: whole mm as integers, others to 0.1 mm."""
    value = round(float(value), 1)
    return f"{int(value)} mm" if value.is_integer() else f"{value:.1f} mm"


def _names(items: Sequence[str]) -> str:
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _distance(entry: Mapping[str, Any], *, inner: bool = False) -> str:
    """An evaluator's best distance, with its median when it has several runs (``inner``: for
    inside parentheses)."""
    if entry["runs"] > 1:
        runs = f"best of {entry['runs']} runs, median {_mm(entry['median'])}"
        return f"{_mm(entry['best'])}; {runs}" if inner else f"{_mm(entry['best'])} ({runs})"
    return _mm(entry["best"])


def _cell_finding(cell: Mapping[str, Any], compared: Sequence[str]) -> str | None:
    """One sentence: who walked farthest in one (terrain, m), by how much, against the optimum."""
    entries = {e["evaluator"]: e for e in cell["evaluators"] if e["evaluator"] in compared}
    if not entries:
        return None
    where = f"On {cell['terrain']} at m = {cell['m']}"
    ranked = sorted(entries.values(), key=lambda e: -e["best"])
    top = ranked[0]["best"]
    leaders = [e for e in ranked if e["best"] == top]
    others = [e for e in ranked if e["best"] != top]
    optimum = cell["optimum"]
    if optimum is None:
        reference = ""
    elif top >= optimum - _EPS:
        reference = ", the exact optimum"
    else:
        reference = f", {_mm(optimum - top)} short of the exact optimum ({_mm(optimum)})"
    if len(entries) == 1:
        head = f"{where}, {leaders[0]['evaluator']} walked {_distance(leaders[0])}{reference}"
    elif len(leaders) > 1:
        names = _names([e["evaluator"] for e in leaders])
        head = f"{where}, {names} walked equally far: {_mm(top)}{reference}"
    else:
        head = f"{where}, {leaders[0]['evaluator']} walked farthest: {_distance(leaders[0])}"
        head += reference
    behind = ", ".join(
        f"{_mm(top - e['best'])} more than {e['evaluator']} ({_distance(e, inner=True)})"
        for e in others
    )
    return f"{head}{'; ' + behind if behind else ''}."


def _m_finding(m: int, cells: Sequence[Mapping[str, Any]], compared: Sequence[str]) -> str | None:
    """One sentence for one m over many terrains: on how many each evaluator walked farthest."""
    wins: dict[str, int] = dict.fromkeys(compared, 0)
    ties = at_optimum = counted = 0
    for cell in cells:
        entries = [e for e in cell["evaluators"] if e["evaluator"] in compared]
        if not entries:
            continue
        counted += 1
        top = max(e["best"] for e in entries)
        leaders = [e["evaluator"] for e in entries if e["best"] == top]
        if len(leaders) == 1 and len(entries) > 1:
            wins[leaders[0]] += 1
        elif len(entries) > 1:
            ties += 1
        if cell["optimum"] is not None and top >= cell["optimum"] - _EPS:
            at_optimum += 1
    if not counted:
        return None
    parts = []
    if len(compared) > 1:
        parts.append(
            ", ".join(f"{e} walked farthest on {n}" for e, n in wins.items()) + f", {ties} tied"
        )
    if any(c["optimum"] is not None for c in cells):
        who = f"{compared[0]}'s best run" if len(compared) == 1 else "the farthest best run"
        parts.append(f"{who} reached the exact optimum on {at_optimum}")
    return f"At m = {m}, of {counted} terrains: " + "; ".join(parts) + "." if parts else None


def _stop_sentence(cell: Mapping[str, Any], group: Mapping[str, Any], who: str) -> str:
    done, at = group["actions_done"], group["distance"]
    done = f"{done[0]}" if len(done) == 1 else f"{done[0]} to {done[-1]}"
    at = _mm(at[0]) if len(at) == 1 else f"{_mm(at[0])} to {_mm(at[-1])}"
    reason = f": {group['reason']}" if group["reason"] else " (no reason recorded)"
    return (
        f"On {cell['terrain']} at m = {cell['m']}, {who} stopped after {done} of {cell['m']} "
        f"actions, at {at}{reason}."
    )


def _stop_findings(cells: Sequence[Mapping[str, Any]]) -> list[str]:
    sentences: list[str] = []
    more = 0
    for cell in cells:
        groups: dict[str | None, list[tuple[str, Mapping[str, Any]]]] = {}
        for entry in cell["evaluators"]:
            for group in entry["stops"]:
                groups.setdefault(group["reason"], []).append((entry["evaluator"], group, entry))
        for reason, items in groups.items():
            if len(sentences) >= SHOWN_STOPS:
                more += 1
                continue
            who = _names(
                [
                    "the exact optimum"
                    if name == OPTIMUM
                    else (f"{g['runs']} of {e['runs']} {name} runs" if e["runs"] > 1 else name)
                    for name, g, e in items
                ]
            )
            merged = {
                "reason": reason,
                "actions_done": sorted({a for _, g, _ in items for a in g["actions_done"]}),
                "distance": sorted({d for _, g, _ in items for d in g["distance"]}),
            }
            sentences.append(_stop_sentence(cell, merged, who))
    if more:
        sentences.append(
            f"{more} more groups of stuck runs (terrain, m and reason) are in report.json "
            "(summary.cells)."
        )
    return sentences


def failed_runs(results: pd.DataFrame) -> list[dict[str, Any]]:
    """The runs whose evaluator failed (a plugin that raised, returned junk or ran past the
    study's ``run_timeout``), grouped by evaluator and reason: they stand in the tables as 0 mm
    walks, so every report says which they are, on the paper's terrains as on the user's.

    >>> rows = pd.DataFrame({"terrain": ["a", "a", "b"], "m": [3, 6, 3],
    ...     "evaluator": ["p", "p", "q"], "stop_reason": [FAILED_RUN + "raised KeyError", None,
    ...     FAILED_RUN + "raised KeyError"]})
    >>> [(f["evaluator"], f["runs"], f["terrains"], f["actions"]) for f in failed_runs(rows)]
    [('p', 1, ['a'], [3]), ('q', 1, ['b'], [3])]
    >>> failed_runs(rows)[0]["reason"]
    'raised KeyError'
    """
    if "stop_reason" not in results.columns or results.empty:
        return []
    reasons = results["stop_reason"].fillna("").astype(str)
    failed = results[reasons.str.startswith(FAILED_RUN)]
    groups = []
    for (evaluator, reason), part in failed.groupby(
        [failed["evaluator"], reasons[failed.index].str.slice(len(FAILED_RUN))], sort=False
    ):
        groups.append(
            {
                "evaluator": str(evaluator),
                "reason": str(reason),
                "runs": len(part),
                "terrains": list(dict.fromkeys(str(t) for t in part["terrain"])),
                "actions": sorted({int(m) for m in part["m"]}),
            }
        )
    return groups


def study_summary(
    results: pd.DataFrame,
    terrains: Sequence[str],
    evaluators: Sequence[str],
    paper: Iterable[str],
    *,
    listed: Iterable[str] | None = None,
) -> dict[str, Any] | None:
    """The summary of a study's own results on the terrains that are not the paper's, or None
    when every terrain is the paper's (the paper's study keeps its page as it was).

    Parameters
    ----------
    results
        ``results.csv`` as :func:`planner.study.results.read_results` reads it; ``stopped_at``
        and ``stop_reason`` are read when present (a folder without them records no stuck run).
    terrains, evaluators
        The study's, in its order.
    paper
        The paper's terrains (:func:`paper_terrains`).
    listed
        The user's terrains to tell one by one (table rows and sentences); by default all. With
        fewer listed than there are, the sentences say per m on how many terrains each evaluator
        walked farthest. ``cells`` holds every terrain whatever is listed.

    Examples
    --------
    >>> results = pd.DataFrame({
    ...     "terrain": ["mine"] * 3, "evaluator": ["tripod", "qlearning", "optimal"],
    ...     "m": [6] * 3, "distance": [45.0, 39.0, 50.0], "optimal_distance": [50.0] * 3,
    ...     "actions": ["A,B,A,B,A,B"] * 3})
    >>> s = study_summary(results, ["mine"], ["qlearning", "tripod", "optimal"], ["paper-1"])
    >>> print(s["findings"][0])  # doctest: +NORMALIZE_WHITESPACE
    On mine at m = 6, tripod walked farthest: 45 mm, 5 mm short of the exact optimum (50 mm);
    6 mm more than qlearning (39 mm).
    """
    paper = set(paper)
    mine = [t for t in terrains if t not in paper]
    if not mine:
        return None
    rows = results[results["terrain"].isin(set(mine))]
    has_reference = bool(rows["optimal_distance"].notna().any())
    compared = [e for e in evaluators if e != OPTIMUM]
    order = [*compared, *([OPTIMUM] if OPTIMUM in evaluators else [])]
    entries = _entries(rows, has_reference)
    optima = (
        rows[rows["optimal_distance"].notna()]
        .groupby(["terrain", "m"], sort=False)["optimal_distance"]
        .first()
        .to_dict()
    )
    ms = sorted(int(v) for v in rows["m"].unique())
    cells = []
    for name in mine:
        for m in ms:
            found = [
                {"evaluator": e, **entries[name, m, e]} for e in order if (name, m, e) in entries
            ]
            if found:
                optimum = optima.get((name, m))
                cells.append(
                    {
                        "terrain": name,
                        "m": m,
                        "optimum": None if optimum is None else float(optimum),
                        "evaluators": found,
                    }
                )
    listed_names = mine if listed is None else [t for t in mine if t in set(listed)]
    shown = [c for c in cells if c["terrain"] in set(listed_names)]
    if len(listed_names) == len(mine):
        findings = [f for c in shown if (f := _cell_finding(c, compared)) is not None]
    else:
        ms = sorted({c["m"] for c in cells})
        findings = [
            f
            for m in ms
            if (f := _m_finding(m, [c for c in cells if c["m"] == m], compared)) is not None
        ]
    stops_recorded = "stopped_at" in results.columns
    stuck = sum(e["stuck"] for c in cells for e in c["evaluators"])
    notes = []
    if not has_reference:
        notes.append(
            "The study has no exact optimum (no optimal evaluator ran on these terrains), so no "
            "run is compared with it: the share of runs at the optimum is left out."
        )
    if not stops_recorded:
        notes.append(
            "results.csv has no stopped_at column (a folder written before stuck walks were "
            "recorded): no stuck runs recorded."
        )
    elif not stuck:
        notes.append("No run got stuck: every walk took all its m actions.")
    in_study_paper = [t for t in terrains if t in paper]
    if in_study_paper:
        verb = "is the paper's terrain" if len(in_study_paper) == 1 else "are the paper's terrains"
        notes.append(
            f"{_names(in_study_paper)} {verb}, compared with the paper's published values in "
            "the sections below, not here."
        )
    return {
        "terrains": mine,
        "listed": listed_names,
        "paper_terrains": in_study_paper,
        "evaluators": [e for e in compared if (rows["evaluator"] == e).any()],
        "reference": OPTIMUM if has_reference else None,
        "stops_recorded": stops_recorded,
        "stuck_runs": stuck,
        "cells": cells,
        "findings": findings,
        "stops": _stop_findings(cells),
        "notes": notes,
    }
