"""Claim 7, on the feet: every obstacle counted for a best walk was overcome."""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

import numpy as np
import pandas as pd

from reports.claims.claim import Claim

__all__ = ["SHOWN_REACHED", "all_obstacles_overcome"]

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
    """Every obstacle counted for a best walk was crossed: a foot of its side landed beyond its
    far end (:mod:`reports.feet`); and no section holds an impassable obstacle.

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

    obstacles = []
    for r in rows:
        for c in r.crossings:
            obstacles.append((r, c))
    crossed = sum(c.crossed for _, c in obstacles)
    reached = [(r, c) for r, c in obstacles if not c.crossed]
    numbers |= {
        "obstacles_crossed": crossed,
        "obstacles_only_reached": len(reached),
        "walks": [_walk_entry(r, listed is None or r.terrain in listed) for r in rows],
    }
    partly = sorted({r.terrain for r in rows if listed is not None and r.terrain not in listed})
    if partly:
        full = [t for t in dict.fromkeys(r.terrain for r in rows) if t in listed]
        numbers["walks_listed_in_full"] = (
            f"Every counted obstacle is listed for the best walks on {len(full)} terrains "
            f"({', '.join(full)}); on the other {len(partly)} terrains each best walk gives "
            "its counts (obstacles_counted, obstacles_crossed) and lists only the obstacles "
            "that were only reached."
        )
    reading = "reading: an obstacle is overcome when a foot of its side landed beyond its far end"
    counted = f"{crossed} of {len(obstacles)} obstacles counted for the {len(rows)} best walks"
    failures = []
    if reached:
        # walks that stopped short of the optimum first: there the obstacle may be what stopped it
        reached.sort(key=lambda item: _short_of_optimum(item[0]) is None)

        def shown_one(r: Any, c: Any) -> str:
            gap = _short_of_optimum(r)
            short = f" (the walk stopped {gap:g} mm short of the optimum)" if gap else ""
            return f"{_where(r)}{_stuck(r)}{short}: {c.describe()}"

        shown = "; ".join(shown_one(r, c) for r, c in reached[:SHOWN_REACHED])
        more = len(reached) - SHOWN_REACHED
        failures.append(
            f"{len(reached)} only reached — {shown}" + (f"; and {more} more" if more > 0 else "")
        )
    failures += [f"impassable obstacle on the section at {section_note(r)}" for r in impassable]
    failures += [f"{_where(r)} did not advance" for r in stuck]
    tail = "".join(f"; {n}" for n in notes)
    if failures:
        reason = f"{reading}; {counted} crossed; " + "; ".join(failures) + tail
        return Claim("all_overcome", statement, "does not hold", reason, numbers)
    every = f"all {len(obstacles)} obstacles counted for the {len(rows)} best walks were crossed"
    return Claim("all_overcome", statement, "holds", f"{reading}; {every}{tail}", numbers)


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
        return entry | {"obstacles": [c.to_dict() for c in r.crossings]}
    return entry | {
        "listed": "only reached",
        "obstacles_counted": len(r.crossings),
        "obstacles_crossed": sum(c.crossed for c in r.crossings),
        "obstacles": [c.to_dict() for c in r.crossings if not c.crossed],
    }
