"""Claims 1-4, on the best walks' distances and gaits: flat ground, obstacles, small vs large."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any

import numpy as np
import pandas as pd

from reports.analysis import gait
from reports.claims.claim import Claim, by_kind, cells_by_terrain, distances_by_m, join_values

__all__ = [
    "LINEARITY_R2",
    "SHOWN_FAILURES",
    "flat_linear_and_cyclic",
    "large_terrain_acyclic",
    "obstacles_reduce_distance",
    "small_reduce_more_than_large",
]

#: How many pairs of terrains (claim 3) or cyclic gaits (claim 4) a reason names; the numbers
#: hold or count them all.
SHOWN_FAILURES = 10

#: A flat terrain's distance "grows linearly" with m when a least-squares line explains at least
#: this share of its variance (R²).
LINEARITY_R2 = 0.99


def flat_linear_and_cyclic(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """The flat terrain's distance grows linearly with m, and its gait is cyclic."""
    statement = (
        "On the flat terrain the walked distance grows linearly with m and the gait is cyclic."
    )
    flats = by_kind(kinds, "flat")
    if not flats:
        return Claim(
            "flat_linear_cyclic", statement, "not testable", "no flat terrain in the study"
        )
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    for name in flats:
        distances = distances_by_m(best, name)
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
        gaits = {int(r.m): gait(r.actions, _advances(r)) for r in rows.itertuples()}
        verdicts = {m_: g.verdict for m_, g in gaits.items()}
        numbers[name] = {
            "distance_by_m": distances,
            "slope_mm_per_action": float(slope),
            "intercept_mm": float(intercept),
            "r2": r2,
            "r2_margin": r2 - LINEARITY_R2,
            "max_abs_residual_mm": float(np.max(np.abs(residuals))),
            "gait_by_m": verdicts,
            "gait_reading": _reading(gaits.values()),
        }
        if not (r2 >= LINEARITY_R2):
            failures.append(f"{name}: R² = {r2:.4f} < {LINEARITY_R2}")
        acyclic = [m_ for m_, g in gaits.items() if g.judged and not g.cyclic]
        if acyclic:
            failures.append(f"{name}: acyclic gait at m = {join_values(acyclic)}")
        if not any(g.judged for g in gaits.values()):
            return Claim(
                "flat_linear_cyclic",
                statement,
                "not testable",
                f"{name}: every gait is too short to tell whether it repeats",
                numbers,
            )
    if failures:
        return Claim("flat_linear_cyclic", statement, "does not hold", "; ".join(failures), numbers)
    parts = []
    for n, v in numbers.items():
        short = [m_ for m_, text in v["gait_by_m"].items() if text.startswith("too short")]
        judged = "all gaits cyclic" + (
            f" (at m = {join_values(short)} too short to tell)" if short else ""
        )
        parts.append(
            f"{n}: {v['slope_mm_per_action']:.2f} mm per action, R² = {v['r2']:.4f} "
            f"(threshold {LINEARITY_R2}), {judged}"
        )
    return Claim("flat_linear_cyclic", statement, "holds", "; ".join(parts), numbers)


def obstacles_reduce_distance(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """Obstacle terrains walk no farther than the flat one at any m, and less at some m."""
    statement = "Obstacles reduce the maximum walked distance (compared with the flat terrain)."
    flats = by_kind(kinds, "flat")
    others = by_kind(kinds, "small", "large")
    if not flats or not others:
        missing = "no flat terrain" if not flats else "no terrain with obstacles"
        return Claim("obstacles_reduce", statement, "not testable", f"{missing} in the study")
    cells = cells_by_terrain(best, "distance")  # one pass: the terrains are many
    by_m = {name: {m: float(c[0]) for m, c in cells.get(name, {}).items()} for name in cells}
    flat = by_m.get(flats[0], {})
    numbers: dict[str, Any] = {"baseline": flats[0]}
    failures: list[str] = []
    for name in others:
        own = by_m.get(name, {})
        shared = sorted(set(own) & set(flat))
        deficit = {m: flat[m] - own[m] for m in shared}
        numbers[name] = {"distance_by_m": own, "deficit_by_m": deficit}
        if not shared:
            failures.append(f"{name}: no m in common with {flats[0]}")
        elif any(v < 0 for v in deficit.values()):
            worse = [m for m, v in deficit.items() if v < 0]
            failures.append(f"{name} walks farther than {flats[0]} at m = {join_values(worse)}")
        elif not any(v > 0 for v in deficit.values()):
            failures.append(f"{name} walks as far as {flats[0]} at every m")
    if failures:
        return Claim("obstacles_reduce", statement, "does not hold", "; ".join(failures), numbers)
    parts = [
        f"{n}: up to {max(v['deficit_by_m'].values()):g} mm less than {flats[0]}, never farther"
        for n, v in numbers.items()
        if n != "baseline"
    ]
    return Claim("obstacles_reduce", statement, "holds", "; ".join(parts), numbers)


def small_reduce_more_than_large(
    best: pd.DataFrame, kinds: Mapping[str, str], listed: Collection[str] | None = None
) -> Claim:
    """A terrain of many small obstacles walks no farther than one with fewer, large ones.

    Every (small, large) pair of terrains is compared. ``numbers`` holds each pair's distances
    and gaps when both its terrains are ``listed`` (default: all); when some pair is left out
    (a study of hundreds of terrains has thousands of pairs), ``numbers["all_pairs"]`` counts
    every pair by outcome and names the :data:`SHOWN_FAILURES` largest reversals. The reason
    names at most :data:`SHOWN_FAILURES` pairs, and says how many more.
    """
    statement = (
        "Many small obstacles reduce the distance more than a smaller number of large obstacles."
    )
    smalls, larges = by_kind(kinds, "small"), by_kind(kinds, "large")
    if not smalls or not larges:
        return Claim(
            "small_more_than_large",
            statement,
            "not testable",
            "needs a terrain with small obstacles only and one with large obstacles",
        )
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    parts: list[str] = []
    outcome = {"small_walks_farther": 0, "equal_at_every_m": 0, "no_shared_m": 0, "holds": 0}
    reversals: list[tuple[float, str, str]] = []
    counts = ("small_left", "small_right", "large_left", "large_right")
    cells = cells_by_terrain(best, "distance", *counts)  # one pass: the pairs are many
    for s in smalls:
        for big in larges:
            a = {m: float(c[0]) for m, c in cells.get(s, {}).items()}
            b = {m: float(c[0]) for m, c in cells.get(big, {}).items()}
            shared = sorted(set(a) & set(b))
            gap = {m: b[m] - a[m] for m in shared}
            if listed is None or (s in listed and big in listed):
                totals = {}
                for name in (s, big):
                    own = [cells[name][m] for m in shared]
                    small_n = int(sum(c[1] + c[2] for c in own))
                    large_n = int(sum(c[3] + c[4] for c in own))
                    totals[name] = {"small": small_n, "large": large_n}
                numbers[f"{s} vs {big}"] = {
                    f"{s}_distance_by_m": {m: a[m] for m in shared},
                    f"{big}_distance_by_m": {m: b[m] for m in shared},
                    "gap_by_m": gap,
                    "obstacles_overcome_summed_over_m": totals,
                }
            if not shared:
                outcome["no_shared_m"] += 1
                failures.append(f"{s} and {big} share no m")
            elif any(v < 0 for v in gap.values()):
                worse = [m for m in gap if gap[m] < 0]
                by = ", ".join(f"{-gap[m]:g} mm at m = {m}" for m in worse)
                outcome["small_walks_farther"] += 1
                reversals.append((-min(gap.values()), f"{s} vs {big}", by))
                failures.append(f"{s} walks farther than {big}: {by}")
            elif not any(v > 0 for v in gap.values()):
                outcome["equal_at_every_m"] += 1
                failures.append(f"{s} and {big} walk equally far at every m")
            else:
                outcome["holds"] += 1
                most = max(gap.values())
                parts.append(f"{s} walks up to {most:g} mm less than {big}, never farther")
    pairs = len(smalls) * len(larges)
    if len(numbers) < pairs:
        reversals.sort(key=lambda item: -item[0])  # stable: ties in the order of the pairs
        numbers["all_pairs"] = {
            "pairs": pairs,
            "pairs_listed": len(numbers),
            "pairs_by_outcome": outcome,
            "largest_reversals": {pair: by for _, pair, by in reversals[:SHOWN_FAILURES]},
            "rule": "each pair's distances and gaps are listed when both its terrains have "
            "figures on the page; every pair is counted here",
        }
    if failures:
        reason = _bounded(failures, "pairs")
        return Claim("small_more_than_large", statement, "does not hold", reason, numbers)
    return Claim("small_more_than_large", statement, "holds", _bounded(parts, "pairs"), numbers)


def _bounded(items: list[str], what: str) -> str:
    """``items`` joined with "; ", at most :data:`SHOWN_FAILURES` of them and how many more."""
    more = len(items) - SHOWN_FAILURES
    shown = "; ".join(items[:SHOWN_FAILURES])
    return shown + (f"; and {more} more {what}" if more > 0 else "")


def _advances(row: Any) -> Any:
    """A best walk's advances (results.csv's ``advances``), or None where the table has none."""
    return _advances_of(getattr(row, "advances", None))


def _reading(gaits: Any) -> str:
    """How the gaits were judged: on (action, advance) pairs, the paper's criterion, or -- where
    a table has no advances -- on the action labels alone."""
    readings = {g.reading for g in gaits}
    return "pairs" if readings <= {"pairs"} else "labels" if readings == {"labels"} else "mixed"


def large_terrain_acyclic(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """Every best walk whose section holds a large obstacle has an acyclic gait (gaits too
    short to tell count neither way).

    Judged on (action, advance) pairs, the paper's criterion (:func:`reports.analysis.gait`),
    where ``best`` has ``advances``. The label-only reading (the actions alone) is reported
    beside it as its own finding, ``numbers["labels_only"]``: a gait that keeps its tripod
    coordination while the walked distance after its actions changes is acyclic on the paper's
    criterion but cyclic in its labels.
    """
    statement = "Gaits in the terrain with large obstacles are acyclic."
    larges = by_kind(kinds, "large")
    if not larges:
        return Claim("large_acyclic", statement, "not testable", "no terrain with large obstacles")
    numbers: dict[str, Any] = {}
    cyclic: list[str] = []
    label_cyclic: list[str] = []
    tested = label_tested = 0
    readings = []
    has_advances = "advances" in best.columns
    columns = ("actions", "advances") if has_advances else ("actions",)
    cells = cells_by_terrain(best, *columns, "large_left", "large_right")  # one pass
    for name in larges:
        rows = cells.get(name, {})
        by_m = {m: (c[0], c[1] if has_advances else None) for m, c in rows.items()}
        crossing = [m for m, c in rows.items() if c[-2] + c[-1] > 0]
        gaits = {m: gait(by_m[m][0], _advances_of(by_m[m][1])) for m in crossing}
        labels = {m: gait(by_m[m][0]) for m in crossing}
        readings += list(gaits.values())
        numbers[name] = {
            "gait_by_m": {m: gait(a, _advances_of(v)).verdict for m, (a, v) in by_m.items()},
            "label_gait_by_m": {m: gait(a).verdict for m, (a, _) in by_m.items()},
            "m_with_large_obstacles_overcome": crossing,
        }
        tested += sum(g.judged for g in gaits.values())
        cyclic += [f"{name} at m = {m} ({g.verdict})" for m, g in gaits.items() if g.cyclic]
        label_tested += sum(g.judged for g in labels.values())
        label_cyclic += [f"{name} at m = {m}" for m, g in labels.items() if g.cyclic]
    reading = _reading(readings)
    numbers["gait_reading"] = reading
    numbers["labels_only"] = {
        "judged": label_tested,
        "cyclic": len(label_cyclic),
        "cyclic_walks": label_cyclic,
        "finding": f"on the action labels alone, {len(label_cyclic)} of {label_tested} best "
        "walks with a large obstacle on their section repeat one pattern: the coordination of "
        "the legs does not change where the walked distance after the actions does"
        if label_cyclic
        else f"on the action labels alone, none of {label_tested} such walks repeats a pattern",
    }
    criterion = (
        "judged on (action, advance) pairs, the paper's criterion"
        if reading == "pairs"
        else "judged on the action labels only (the table has no advances)"
    )
    finding = (
        f"; a finding apart: {numbers['labels_only']['finding']}" if reading != "labels" else ""
    )
    if tested == 0:
        return Claim(
            "large_acyclic",
            statement,
            "not testable",
            "no best walk long enough to tell had a large obstacle on its section",
            numbers,
        )
    if cyclic:
        return Claim(
            "large_acyclic",
            statement,
            "does not hold",
            f"{criterion}: cyclic gaits: "
            + ", ".join(cyclic[:SHOWN_FAILURES])
            + (
                f", and {len(cyclic) - SHOWN_FAILURES} more (numbers: gait_by_m)"
                if len(cyclic) > SHOWN_FAILURES
                else ""
            )
            + finding,
            numbers,
        )
    return Claim(
        "large_acyclic",
        statement,
        "holds",
        f"{criterion}: all {tested} best walks with a large obstacle on their section are "
        f"acyclic{finding}",
        numbers,
    )


def _advances_of(value: Any) -> Any:
    return None if value is None or (isinstance(value, float) and np.isnan(value)) else value
