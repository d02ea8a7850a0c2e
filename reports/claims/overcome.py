"""Claim 7, on the feet: every obstacle counted for a best walk was overcome."""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

import numpy as np
import pandas as pd

from reports.claims.claim import Claim

__all__ = ["SHOWN_REACHED", "all_obstacles_overcome", "position"]

#: How many obstacles that were only reached claim 7's reason names (all are in its numbers).
SHOWN_REACHED = 4


def _where(row: Any) -> str:
    return f"{row.terrain} at m = {int(row.m)}"


def _stuck(row: Any) -> str:
    """`` (stuck after k of m: <why>)`` for a walk that stopped early, else ``""`` (a results
    table from before stuck walks were results has no ``stopped_at``)."""
    at = getattr(row, "stopped_at", None)
    if at is None or pd.isna(at):
        return ""
    reason = getattr(row, "stop_reason", "") or "no action available"
    return f" (stuck after {int(at)} of {int(row.m)}: {reason})"


def _short_of_optimum(row: Any) -> float | None:
    optimum = getattr(row, "optimal_distance", None)
    if optimum is None or pd.isna(optimum):
        return None
    gap = float(optimum) - float(row.distance)
    return gap if gap > 1e-9 else None


def all_obstacles_overcome(best: pd.DataFrame, listed: Collection[str] | None = None) -> Claim:
    """Every obstacle was overcome in the paper's sense, "not blocked": every obstacle counted
    for a best walk that lies wholly behind the final front foothold of its side was crossed (a
    foot of its side landed beyond its far end, :mod:`reports.feet`), the others are ``ahead``
    in the final workspaces (:func:`position`), no walk was blocked (stopped short of the exact
    optimum with an obstacle ahead), and no section holds an impassable obstacle. The numbers
    carry ``crossed``, ``ahead`` and ``blocked``.

    ``numbers["walks"]`` has one entry per best walk. On the terrains ``listed`` (default: all)
    it names every obstacle counted for the walk, crossed or only reached; on the others (a
    study of hundreds of terrains lists those whose figures the page draws) it names the
    obstacles that were only reached, with the walk's counts (``obstacles_counted``,
    ``obstacles_crossed``) and ``"listed": "only reached"``.

    Without footholds (no ``crossings`` column, or a walk that could not be replayed) the claim
    falls back to the weaker reading "every best walk advanced through a section with no
    impassable obstacle and no opposite-workspace violation", and says so.
    """
    statement = "All obstacles (small and large) were overcome."
    if best.empty:
        return Claim("all_overcome", statement, "not testable", "no runs")
    rows = list(best.itertuples())
    feet = "crossings" in best.columns and all(r.crossings is not None for r in rows)
    stuck = [r for r in rows if r.distance <= 0]
    impassable = [r for r in rows if r.impassable_left + r.impassable_right > 0]
    violations = [r for r in rows if r.violations > 0]

    def section_note(r: Any) -> str:
        gap = _short_of_optimum(r)
        return (
            _where(r)
            + _stuck(r)
            + (
                f" (the walk stopped {gap:g} mm short of the optimum)"
                if gap
                else " (the walk reached the optimum)"
                if gap is None and not pd.isna(getattr(r, "optimal_distance", np.nan))
                else ""
            )
        )

    numbers: dict[str, Any] = {
        "reading": "crossed: a foot of the obstacle's side landed beyond its far end"
        if feet
        else "advanced: distance > 0 through a section with no impassable obstacle and no "
        "opposite-workspace violation",
        "cells": len(best),
        "obstacles_counted": int(
            best[["small_left", "large_left", "small_right", "large_right"]].sum().sum()
        ),
        "sections_with_impassable_obstacles": [section_note(r) for r in impassable],
        "sections_with_opposite_workspace_violations": [section_note(r) for r in violations],
        "walks_that_did_not_advance": [_where(r) for r in stuck],
        "walks_short_of_the_optimum": {
            _where(r): _short_of_optimum(r) for r in rows if _short_of_optimum(r)
        },
    }
    notes = []
    if violations:
        notes.append(
            "opposite-workspace violation (the counts do not describe the path there) at "
            + ", ".join(numbers["sections_with_opposite_workspace_violations"])
        )
    if not feet:
        blocked = [
            r
            for r in {id(r): r for r in stuck + impassable + violations}.values()
            if r.distance <= 0 or _short_of_optimum(r)
        ]
        failures = [f"impassable obstacle at {section_note(r)}" for r in impassable]
        failures += [f"{_where(r)} did not advance" for r in stuck]
        failures += [f"violation at {section_note(r)}" for r in violations]
        why = "the walks could not be replayed, so it says nothing of the feet"
        reading = f"reading: every best walk advanced ({why})"
        if failures:
            reason = f"{reading}; " + "; ".join(failures)
            if blocked:
                reason += "; blocked at " + ", ".join(_where(r) for r in blocked)
            return Claim("all_overcome", statement, "does not hold", reason, numbers)
        return Claim(
            "all_overcome",
            statement,
            "holds",
            f"{reading}; all {len(best)} best walks advanced (distance > 0) through sections "
            "with no impassable obstacle and no opposite-workspace violation",
            numbers,
        )

    obstacles = [(r, c) for r in rows for c in r.crossings]
    crossed = sum(c.crossed for _, c in obstacles)
    ahead = [(r, c) for r, c in obstacles if position(c) == "ahead"]
    missed = [(r, c) for r, c in obstacles if position(c) == "behind"]
    with_ahead = {id(r) for r, _ in ahead}
    blocked = [r for r in rows if id(r) in with_ahead and _short_of_optimum(r)]
    numbers |= {
        "crossed": crossed,
        "ahead": len(ahead),
        "behind_not_crossed": len(missed),
        "blocked": len(blocked),
        "blocked_walks": [_where(r) for r in blocked],
        "obstacles_crossed": crossed,
        "obstacles_only_reached": len(obstacles) - crossed,
        "walks": [_walk_entry(r, listed is None or r.terrain in listed) for r in rows],
        "rule": "crossed: a foot of the obstacle's side landed beyond its far end; ahead: not "
        "crossed and not wholly behind the final front foothold of its side (it lies in the final "
        "workspaces, where Table 2 counts it up to the front of the front workspace); blocked: a "
        "walk that stopped short of the exact optimum with an obstacle ahead. Overcome (the "
        "paper's word, 'not blocked'): every obstacle wholly behind the final front footholds "
        "crossed, and no walk blocked",
    }
    partly = sorted({r.terrain for r in rows if listed is not None and r.terrain not in listed})
    if partly:
        full = [t for t in dict.fromkeys(r.terrain for r in rows) if t in listed]
        numbers["walks_listed_in_full"] = (
            f"Every counted obstacle is listed for the best walks on {len(full)} terrains "
            f"({', '.join(full)}); on the other {len(partly)} terrains each best walk gives "
            "its counts (obstacles_counted, obstacles_crossed) and lists only the obstacles "
            "that were not crossed."
        )
    reading = (
        "reading: overcome = not blocked (every obstacle wholly behind the final front footholds "
        "crossed, the others ahead, no walk stopped short of the optimum with one ahead)"
    )
    counted = (
        f"of {len(obstacles)} obstacles counted for the {len(rows)} best walks {crossed} crossed, "
        f"{len(ahead)} ahead in the final workspaces, {len(missed)} behind the front feet but not "
        f"crossed; {len(blocked)} walks blocked"
    )
    failures = []
    if missed:
        shown = "; ".join(f"{_where(r)}: {c.describe()}" for r, c in missed[:SHOWN_REACHED])
        more = len(missed) - SHOWN_REACHED
        failures.append(
            f"{len(missed)} behind the front feet and not crossed — {shown}"
            + (f"; and {more} more" if more > 0 else "")
        )
    for r in blocked[:SHOWN_REACHED]:
        gap = _short_of_optimum(r)
        first = next(c for w, c in ahead if w is r)
        failures.append(
            f"{_where(r)}{_stuck(r)} blocked: {gap:g} mm short of the optimum with "
            f"{first.describe()} ahead"
        )
    if len(blocked) > SHOWN_REACHED:
        failures.append(f"and {len(blocked) - SHOWN_REACHED} more blocked walks")
    failures += [f"impassable obstacle on the section at {section_note(r)}" for r in impassable]
    failures += [f"{_where(r)} did not advance" for r in stuck]
    tail = "".join(f"; {n}" for n in notes)
    if failures:
        reason = f"{reading}; {counted}; " + "; ".join(failures) + tail
        return Claim("all_overcome", statement, "does not hold", reason, numbers)
    return Claim("all_overcome", statement, "holds", f"{reading}; {counted}{tail}", numbers)


def position(crossing: Any) -> str:
    """Where an obstacle counted for a walk lies at its end: ``crossed`` (a foot of its side
    landed beyond its far end), ``ahead`` (not crossed, and its far end not behind the foremost
    final foothold of its side, ``foot_u``: it lies in the final workspaces) or ``behind`` (not
    crossed, yet wholly behind that foothold).

    >>> from planner.study.records import Crossing
    >>> position(Crossing("left", "small", ("a",), 98.5, 108.5, False, "L1", 98.0, None))
    'ahead'
    """
    if crossing.crossed:
        return "crossed"
    return "ahead" if float(crossing.u_end) >= float(crossing.foot_u) else "behind"


def _walk_entry(r: Any, every_obstacle: bool) -> dict[str, Any]:
    """Claim 7's entry for one best walk: every obstacle counted for it, or (not
    ``every_obstacle``) the counts and the obstacles that were only reached."""
    entry = {
        "terrain": r.terrain,
        "m": int(r.m),
        "distance": float(r.distance),
        "short_of_optimum_mm": _short_of_optimum(r),
    }
    at = getattr(r, "stopped_at", None)
    if at is not None and not pd.isna(at):
        entry |= {"stopped_at": int(at), "stop_reason": getattr(r, "stop_reason", "") or None}
    if every_obstacle:
        return entry | {"obstacles": [c.to_dict() | {"position": position(c)} for c in r.crossings]}
    return entry | {
        "listed": "only reached",
        "obstacles_counted": len(r.crossings),
        "obstacles_crossed": sum(c.crossed for c in r.crossings),
        "obstacles": [
            c.to_dict() | {"position": position(c)} for c in r.crossings if not c.crossed
        ],
    }
