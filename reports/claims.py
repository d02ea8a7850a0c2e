"""The paper's claims, each checked on a study's data: holds, does not hold, or not testable.

Longer than 500 lines for a reason: the seven claims stay together, each a small pure function
whose text states its reading and margin, with :func:`check_claims` wiring their bootstrap support
(the resampling itself is in :mod:`reports.support`).

Each check is a pure function of small tables, so that both outcomes are tested on constructed
data. The inputs:

``best``
    One row per (terrain, m): the farthest run of the evaluator under study, with ``terrain, m,
    distance, actions`` and the counts ``small_left ... large_right, impassable_left,
    impassable_right, violations`` at its walked distance; optionally ``optimal_distance`` and
    ``crossings`` (the run's :class:`reports.feet.Crossing` tuple, None where it could not be
    replayed).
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

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Literal

import numpy as np
import pandas as pd

from reports.analysis import ALPHA, gait, spearman
from reports.support import (
    RESAMPLES,
    best_support,
    median_trend_support,
    no_farther_support,
    rejection_support,
)
from terrainkit._io import plain_json

__all__ = [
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
    "small_reduce_more_than_large",
]

Verdict = Literal["holds", "does not hold", "not testable"]

#: A flat terrain's distance "grows linearly" with m when a least-squares line explains at least
#: this share of its variance (R²).
LINEARITY_R2 = 0.99
#: Median cycles "grow with m" when Spearman's rho between m and the median is at least this.
MEDIAN_TREND_RHO = 0.7


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and what this study's data say about it."""

    key: str
    statement: str
    verdict: Verdict
    reason: str
    numbers: Mapping[str, Any] = field(default_factory=dict)
    #: Share of bootstrap resamples of the runs in which the claim holds (None: not resampled).
    support: float | None = None
    resamples: int = 0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self) | {"numbers": plain_json(self.numbers), "how_sure": self.how_sure}

    @property
    def how_sure(self) -> str:
        """The support in words: ``holds in 93% of 1000 resamples of the runs``."""
        if self.support is None:
            return ""
        return f"holds in {_percent(self.support)} of {self.resamples} resamples of the runs"


def _percent(share: float) -> str:
    value = 100 * share
    if 0 < value < 1:
        return "<1%"
    if 99 < value < 100:
        return ">99%"
    return f"{value:.0f}%"


def _join(values: Any) -> str:
    return ", ".join(str(v) for v in values)


def _by_kind(kinds: Mapping[str, str], *wanted: str) -> list[str]:
    return [name for name, kind in kinds.items() if kind in wanted]


def _distances(best: pd.DataFrame, terrain: str) -> dict[int, float]:
    rows = best[best["terrain"] == terrain].sort_values("m")
    return {int(m): float(d) for m, d in zip(rows["m"], rows["distance"], strict=True)}


def flat_linear_and_cyclic(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """The flat terrain's distance grows linearly with m, and its gait is cyclic."""
    statement = (
        "On the flat terrain the walked distance grows linearly with m and the gait is cyclic."
    )
    flats = _by_kind(kinds, "flat")
    if not flats:
        return Claim(
            "flat_linear_cyclic", statement, "not testable", "no flat terrain in the study"
        )
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    for name in flats:
        distances = _distances(best, name)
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
        gaits = {int(r.m): gait(r.actions) for r in rows.itertuples()}
        verdicts = {m_: g.verdict for m_, g in gaits.items()}
        numbers[name] = {
            "distance_by_m": distances,
            "slope_mm_per_action": float(slope),
            "intercept_mm": float(intercept),
            "r2": r2,
            "r2_margin": r2 - LINEARITY_R2,
            "max_abs_residual_mm": float(np.max(np.abs(residuals))),
            "gait_by_m": verdicts,
        }
        if not (r2 >= LINEARITY_R2):
            failures.append(f"{name}: R² = {r2:.4f} < {LINEARITY_R2}")
        acyclic = [m_ for m_, g in gaits.items() if g.judged and not g.cyclic]
        if acyclic:
            failures.append(f"{name}: acyclic gait at m = {_join(acyclic)}")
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
            f" (at m = {_join(short)} too short to tell)" if short else ""
        )
        parts.append(
            f"{n}: {v['slope_mm_per_action']:.2f} mm per action, R² = {v['r2']:.4f} "
            f"(threshold {LINEARITY_R2}), {judged}"
        )
    return Claim("flat_linear_cyclic", statement, "holds", "; ".join(parts), numbers)


def obstacles_reduce_distance(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """Obstacle terrains walk no farther than the flat one at any m, and less at some m."""
    statement = "Obstacles reduce the maximum walked distance (compared with the flat terrain)."
    flats = _by_kind(kinds, "flat")
    others = _by_kind(kinds, "small", "large")
    if not flats or not others:
        missing = "no flat terrain" if not flats else "no terrain with obstacles"
        return Claim("obstacles_reduce", statement, "not testable", f"{missing} in the study")
    flat = _distances(best, flats[0])
    numbers: dict[str, Any] = {"baseline": flats[0]}
    failures: list[str] = []
    for name in others:
        own = _distances(best, name)
        shared = sorted(set(own) & set(flat))
        deficit = {m: flat[m] - own[m] for m in shared}
        numbers[name] = {"distance_by_m": own, "deficit_by_m": deficit}
        if not shared:
            failures.append(f"{name}: no m in common with {flats[0]}")
        elif any(v < 0 for v in deficit.values()):
            worse = [m for m, v in deficit.items() if v < 0]
            failures.append(f"{name} walks farther than {flats[0]} at m = {_join(worse)}")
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


def small_reduce_more_than_large(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """A terrain of many small obstacles walks no farther than one with fewer, large ones."""
    statement = (
        "Many small obstacles reduce the distance more than a smaller number of large obstacles."
    )
    smalls, larges = _by_kind(kinds, "small"), _by_kind(kinds, "large")
    if not smalls or not larges:
        return Claim(
            "small_more_than_large",
            statement,
            "not testable",
            "needs a terrain with small obstacles only and one with large obstacles",
        )
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    for s in smalls:
        for big in larges:
            a, b = _distances(best, s), _distances(best, big)
            shared = sorted(set(a) & set(b))
            totals = {}
            for name in (s, big):
                rows = best[(best["terrain"] == name) & best["m"].isin(shared)]
                small_n = int((rows["small_left"] + rows["small_right"]).sum())
                large_n = int((rows["large_left"] + rows["large_right"]).sum())
                totals[name] = {"small": small_n, "large": large_n}
            gap = {m: b[m] - a[m] for m in shared}
            numbers[f"{s} vs {big}"] = {
                f"{s}_distance_by_m": {m: a[m] for m in shared},
                f"{big}_distance_by_m": {m: b[m] for m in shared},
                "gap_by_m": gap,
                "obstacles_overcome_summed_over_m": totals,
            }
            if not shared:
                failures.append(f"{s} and {big} share no m")
            elif any(v < 0 for v in gap.values()):
                worse = [m for m in gap if gap[m] < 0]
                by = ", ".join(f"{-gap[m]:g} mm at m = {m}" for m in worse)
                failures.append(f"{s} walks farther than {big}: {by}")
            elif not any(v > 0 for v in gap.values()):
                failures.append(f"{s} and {big} walk equally far at every m")
    if failures:
        return Claim(
            "small_more_than_large", statement, "does not hold", "; ".join(failures), numbers
        )
    parts = [
        f"{k.split(' vs ')[0]} walks up to {max(v['gap_by_m'].values()):g} mm less than "
        f"{k.split(' vs ')[1]}, never farther"
        for k, v in numbers.items()
    ]
    return Claim("small_more_than_large", statement, "holds", "; ".join(parts), numbers)


def large_terrain_acyclic(best: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """Every best walk whose section holds a large obstacle has an acyclic gait (gaits too
    short to tell count neither way)."""
    statement = "Gaits in the terrain with large obstacles are acyclic."
    larges = _by_kind(kinds, "large")
    if not larges:
        return Claim("large_acyclic", statement, "not testable", "no terrain with large obstacles")
    numbers: dict[str, Any] = {}
    cyclic: list[str] = []
    tested = 0
    for name in larges:
        rows = best[best["terrain"] == name].sort_values("m")
        crossing = rows[(rows["large_left"] + rows["large_right"]) > 0]
        gaits = {int(r.m): gait(r.actions) for r in crossing.itertuples()}
        numbers[name] = {
            "gait_by_m": {int(r.m): gait(r.actions).verdict for r in rows.itertuples()},
            "m_with_large_obstacles_overcome": [int(m) for m in crossing["m"]],
        }
        tested += sum(g.judged for g in gaits.values())
        cyclic += [f"{name} at m = {m} ({g.verdict})" for m, g in gaits.items() if g.cyclic]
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
            f"cyclic gaits: {', '.join(cyclic)}",
            numbers,
        )
    return Claim(
        "large_acyclic",
        statement,
        "holds",
        f"all {tested} best walks with a large obstacle on their section are acyclic",
        numbers,
    )


def median_cycles_grow(cycles: pd.DataFrame, kinds: Mapping[str, str]) -> Claim:
    """In each obstacle terrain, Spearman's rho of (m, median cycles) >= MEDIAN_TREND_RHO."""
    statement = (
        "The median number of cycles to reach the maximum grows with m in the obstacle terrains."
    )
    others = _by_kind(kinds, "small", "large")
    if cycles.empty or not others:
        why = "the evaluator does not learn" if cycles.empty else "no terrain with obstacles"
        return Claim("median_cycles_grow", statement, "not testable", why)
    numbers: dict[str, Any] = {}
    failures: list[str] = []
    for name in others:
        rows = cycles[cycles["terrain"] == name].dropna(subset=["cycles_to_max"])
        medians = {
            int(m): float(np.median(part["cycles_to_max"].astype(float)))
            for m, part in rows.groupby("m", sort=True)
        }
        trend = spearman(list(medians), list(medians.values()))
        numbers[name] = {
            "median_by_m": medians,
            "spearman_rho": trend["rho"],
            "note": trend["note"],
        }
        if trend["rho"] is None:
            return Claim(
                "median_cycles_grow", statement, "not testable", f"{name}: {trend['note']}", numbers
            )
        if trend["rho"] < MEDIAN_TREND_RHO:
            failures.append(f"{name}: rho = {trend['rho']:.2f} < {MEDIAN_TREND_RHO}")
    if failures:
        return Claim("median_cycles_grow", statement, "does not hold", "; ".join(failures), numbers)
    parts = [
        f"{n}: rho = {v['spearman_rho']:.2f} (threshold {MEDIAN_TREND_RHO})"
        for n, v in numbers.items()
    ]
    return Claim("median_cycles_grow", statement, "holds", "; ".join(parts), numbers)


def cycles_not_normal(jb: pd.DataFrame) -> Claim:
    """The Jarque-Bera test rejects normality (h = 1) in every cell where it is defined."""
    statement = "The cycles to reach the maximum are not normally distributed (Jarque–Bera h = 1)."
    if jb.empty:
        return Claim("cycles_not_normal", statement, "not testable", "the evaluator does not learn")
    h = jb["jb_h"]
    defined = jb[h.notna()]
    rejected = int((defined["jb_h"] == 1).sum())
    numbers = {
        "cells": len(jb),
        "defined": len(defined),
        "rejected_normality": rejected,
        "undefined_cells": [f"{r.terrain} m={int(r.m)}" for r in jb[h.isna()].itertuples()],
        "not_rejected_cells": [
            f"{r.terrain} m={int(r.m)}" for r in defined[defined["jb_h"] == 0].itertuples()
        ],
    }
    if len(defined) == 0:
        return Claim(
            "cycles_not_normal",
            statement,
            "not testable",
            "the test is undefined in every cell",
            numbers,
        )
    if "jb_h_small" in jb.columns:
        small = jb["jb_h_small"].dropna()
        numbers["small_sample_defined"] = len(small)
        numbers["small_sample_rejected_normality"] = int((small == 1).sum())
    reason = (
        f"h = 1 in {rejected} of {len(defined)} cells where the test is defined (cycles to each "
        "run's own maximum, the paper's quantity)"
    )
    if numbers["undefined_cells"]:
        reason += f" ({len(numbers['undefined_cells'])} undefined)"
    if numbers.get("small_sample_defined"):
        reason += (
            f"; with small-sample critical values (as MATLAB's jbtest) h = 1 in "
            f"{numbers['small_sample_rejected_normality']} of {numbers['small_sample_defined']}"
        )
    verdict: Verdict = "holds" if rejected == len(defined) else "does not hold"
    return Claim("cycles_not_normal", statement, verdict, reason, numbers)


#: How many obstacles that were only reached claim 7's reason names (all are in its numbers).
SHOWN_REACHED = 4


def _where(row: Any) -> str:
    return f"{row.terrain} at m = {int(row.m)}"


def _short_of_optimum(row: Any) -> float | None:
    optimum = getattr(row, "optimal_distance", None)
    if optimum is None or pd.isna(optimum):
        return None
    gap = float(optimum) - float(row.distance)
    return gap if gap > 1e-9 else None


def all_obstacles_overcome(best: pd.DataFrame) -> Claim:
    """Every obstacle counted for a best walk was crossed: a foot of its side landed beyond its
    far end (:mod:`reports.feet`); and no section holds an impassable obstacle.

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
        return _where(r) + (
            f" (the walk stopped {gap:g} mm short of the optimum)"
            if gap
            else " (the walk reached the optimum)"
            if gap is None and not pd.isna(getattr(r, "optimal_distance", np.nan))
            else ""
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
        "walks": [
            {
                "terrain": r.terrain,
                "m": int(r.m),
                "distance": float(r.distance),
                "short_of_optimum_mm": _short_of_optimum(r),
                "obstacles": [c.to_dict() for c in r.crossings],
            }
            for r in rows
        ],
    }
    reading = "reading: an obstacle is overcome when a foot of its side landed beyond its far end"
    counted = f"{crossed} of {len(obstacles)} obstacles counted for the {len(rows)} best walks"
    failures = []
    if reached:
        # walks that stopped short of the optimum first: there the obstacle may be what stopped it
        reached.sort(key=lambda item: _short_of_optimum(item[0]) is None)

        def shown_one(r: Any, c: Any) -> str:
            gap = _short_of_optimum(r)
            short = f" (the walk stopped {gap:g} mm short of the optimum)" if gap else ""
            return f"{_where(r)}{short}: {c.describe()}"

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
) -> list[Claim]:
    """Every claim, in the order of the paper's abstract and discussion.

    With ``runs`` (every run of the evaluator under study, the columns of ``best``) each claim
    also carries its support over ``resamples`` bootstrap resamples of the runs of each cell.
    """
    claims = [
        flat_linear_and_cyclic(best, kinds),
        obstacles_reduce_distance(best, kinds),
        small_reduce_more_than_large(best, kinds),
        large_terrain_acyclic(best, kinds),
        median_cycles_grow(cycles, kinds),
        cycles_not_normal(jb),
        all_obstacles_overcome(best),
    ]
    if runs is None or runs.empty or resamples <= 0:
        return claims
    read = ("terrain", "m", "run", "distance", "actions", "optimal_distance", "crossings")
    counts = ["small_left", "small_right", "large_left", "large_right"]
    counts += ["impassable_left", "impassable_right", "violations"]
    keep = [c for c in (*read, *counts) if c in runs.columns]
    runs = runs[keep]
    # what each decision reads of a run, reduced to what can change the verdict, so that a claim
    # is decided once per distinct combination over the cells (reports.support)
    gaits = [gait(a) for a in runs["actions"]]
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
                None if c is None else bool(not b and all(x.crossed for x in c))
                for c, b in zip(runs["crossings"], blocked, strict=True)
            ]
        )
    large = ["large_left", "large_right", "impassable_left", "impassable_right", "violations"]
    complete_feet = "_overcome" in runs.columns and runs["_overcome"].notna().all()

    def on(*wanted: str) -> pd.DataFrame:
        return runs[runs["terrain"].isin(_by_kind(kinds, *wanted))]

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
        support = best_support(frame, decide, reads, resamples, index)
        out[index] = _supported(claims[index], support, resamples)
    flats, smalls = _by_kind(kinds, "flat"), _by_kind(kinds, "small")
    others, larges = _by_kind(kinds, "small", "large"), _by_kind(kinds, "large")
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
                cycles, _by_kind(kinds, "small", "large"), MEDIAN_TREND_RHO, resamples, 4
            ),
            resamples,
        )
    if claims[5].verdict != "not testable":
        out[5] = _supported(claims[5], rejection_support(cycles, ALPHA, resamples, 5), resamples)
    return out
