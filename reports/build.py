"""Build the report of a study folder: the numbers (JSON), the figures (SVG), the page (HTML).

:func:`compute_numbers` lays out all of ``report.json`` in one place, where its keys can be read
together; the parts it assembles live in :mod:`~reports.analysis`, :mod:`~reports.claims`,
:mod:`~reports.complexity`, :mod:`~reports.sensitivity`, :mod:`~reports.summary` and
:mod:`~reports.feet`, their statistics in :mod:`~reports._stats`. The page is put together by
:func:`reports.page.render_html` from :mod:`~reports.figures`, :mod:`~reports.maps` and
:mod:`~reports.render`.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from planner.study.results import is_study_file, versions
from reports._stats import (
    ALPHA,
    CLAIMS_SEED,
    MC_DRAWS,
    MC_MAX_N,
    QUANTILE_METHOD,
    REGRESSION_BANDS,
    RESAMPLES,
)
from reports.analysis import (
    COUNTS,
    advance_list,
    best_runs,
    cycle_stats,
    cycles_to_optimum,
    gait,
    obstacle_correlations,
    optimum_cycle_stats,
    primary_evaluator,
    terrain_kind,
)
from reports.claims import LINEARITY_R2, MEDIAN_TREND_RHO, check_claims, with_replicates
from reports.complexity import answer as complexity_answer
from reports.data import StudyData, load_study_output
from reports.feet import RecordedWalks
from reports.page import render_html, report_json_text
from reports.reproduction import ensemble_of, reproduction
from reports.sensitivity import sensitivity
from reports.summary import OPTIMUM, failed_runs, paper_terrains, study_summary
from reports.table4 import table4_section
from terrainkit._io import plain_json, write_atomic
from terrainkit.errors import OutputError

__all__ = [
    "FIGURE_TERRAINS",
    "Report",
    "build_report",
    "compute_numbers",
    "figure_terrains",
    "render_html",
]

#: The per-terrain figures (terrain maps, best walks, Fig. 4's curves, Fig. 5's panels, gait
#: diagrams) are drawn for at most this many terrains (:func:`figure_terrains`): a study of
#: hundreds of terrains keeps a fast, light page; every terrain's numbers stay in the tables and
#: in ``report.json``.
FIGURE_TERRAINS = 6

#: Packages whose versions the report records beside the study's (the page's makers).
REPORT_PACKAGES = ("terrainkit", "numpy", "scipy", "pandas", "matplotlib", "jinja2")

_COUNT_LABELS = {
    "small_left": "small, left side",
    "large_left": "large, left side",
    "small_right": "small, right side",
    "large_right": "large, right side",
}


@dataclass(frozen=True)
class Report:
    """Where :func:`build_report` wrote the page and its numbers."""

    html: Path
    json: Path
    numbers: Mapping[str, Any]


def build_report(folder: str | Path, output: str | Path | None = None) -> Report:
    """Write the HTML report of a study folder and, beside it, a JSON copy of its numbers.

    Parameters
    ----------
    folder
        A folder written by ``terrainkit study`` (``results.csv``, ``study.json``,
        ``terrains/``).
    output
        The HTML file; default ``folder/report.html``. The JSON goes to the same path with the
        suffix ``.json``.

    Examples
    --------
    >>> report = build_report("out")  # doctest: +SKIP
    >>> report.html.name, report.json.name  # doctest: +SKIP
    ('report.html', 'report.json')
    """
    target, json_path = report_paths(folder, output)
    data = load_study_output(folder)
    recorded = RecordedWalks.of(data)  # the run files read once for every section
    numbers = compute_numbers(data, recorded=recorded)
    html = render_html(data, numbers, json_name=json_path.name, recorded=recorded)
    write_atomic(target, html)
    write_atomic(json_path, report_json_text(numbers))
    return Report(target, json_path, numbers)


def report_paths(folder: str | Path, output: str | Path | None = None) -> tuple[Path, Path]:
    """The HTML file and its JSON copy: ``output`` (default ``folder/report.html``) and the same
    path with the suffix ``.json``.

    Raises
    ------
    OutputError
        Either would be written over a file of the study folder (``study.json``,
        ``results.csv``, ``runs/``, ...), or the HTML would be its own JSON copy
        (``-o report.json``).
    """
    target = Path(folder) / "report.html" if output is None else Path(output)
    json_path = target.with_suffix(".json")
    for path in (target, json_path):
        if is_study_file(folder, path):
            raise OutputError(
                f"{path}: is a file of the study folder {folder}; the report never writes over "
                "the study (choose another -o)"
            )
    if target.suffix.lower() == ".json" or json_path.resolve() == target.resolve():
        raise OutputError(
            f"{target}: the report's JSON copy goes beside the HTML as {json_path.name}, the "
            "same file; give the HTML a name ending in .html"
        )
    return target, json_path


# --------------------------------------------------------------------------------------------
# Numbers


def _kinds(data: StudyData) -> dict[str, str]:
    kinds: dict[str, str] = {}
    for name in data.terrain_names:
        document = data.terrains.get(name)
        counts = (document or {}).get("terrainkit", {}).get("counts")
        if counts is None:  # no classified terrain: the most any run of it met
            rows = data.results[data.results["terrain"] == name]
            counts = {
                c: int(rows[c].max()) for c in (*COUNTS, "impassable_left", "impassable_right")
            }
        kinds[name] = terrain_kind(counts)
    return kinds


def _reference(data: StudyData, table: str, terrain: str, m: int) -> dict[str, Any] | None:
    return data.reference_cells.get(table, {}).get((terrain, m))


def figure_terrains(
    names: Sequence[str],
    kinds: Mapping[str, str],
    paper: Iterable[str] = (),
    limit: int = FIGURE_TERRAINS,
) -> list[str]:
    """The terrains whose figures the page draws, in the study's order: all of them when there
    are at most ``limit``; otherwise first those the paper has (``paper``: its Table 3's
    terrains), then in turn the first not yet chosen of each kind (flat, small, large,
    impassable, as :func:`reports.analysis.terrain_kind`), until ``limit``.

    Examples
    --------
    >>> kinds = {"f1": "flat", "s1": "small", "s2": "small", "l1": "large", "l2": "large"}
    >>> figure_terrains(list(kinds), kinds, limit=3)
    ['f1', 's1', 'l1']
    >>> figure_terrains(list(kinds), kinds, paper=["l2"], limit=3)
    ['f1', 's1', 'l2']
    """
    names = list(names)
    if len(names) <= limit:
        return names
    chosen = [n for n in names if n in set(paper)][:limit]
    queues = {
        kind: [n for n in names if kinds.get(n) == kind and n not in chosen]
        for kind in dict.fromkeys(("flat", "small", "large", "impassable", *kinds.values()))
    }
    while len(chosen) < limit and any(queues.values()):
        for queue in queues.values():
            if queue and len(chosen) < limit:
                chosen.append(queue.pop(0))
    return [n for n in names if n in set(chosen)]


def compute_numbers(data: StudyData, *, recorded: RecordedWalks | None = None) -> dict[str, Any]:
    """Every number the report shows, as JSON-able data (the content of ``report.json``).

    ``recorded``: the study folder's run records to share (:class:`reports.feet.RecordedWalks`;
    by default read here).
    """
    recorded = RecordedWalks.of(data) if recorded is None else recorded
    results = data.results
    evaluators = data.evaluators
    learners = [e for e in evaluators if data.is_learner(e)]
    primary = primary_evaluator(evaluators, learners)
    # where the feet of each run landed: claim 7 reads obstacles as crossed or only reached
    crossings, crossing_problems = recorded.crossings(results[results["evaluator"] == primary])
    results = results.assign(crossings=[crossings.get(i) for i in results.index])
    best = best_runs(results, primary)
    terrains = data.terrain_names
    ms = sorted(int(m) for m in results["m"].unique())
    kinds = _kinds(data)
    has_optimum = "optimal" in evaluators or results["optimal_distance"].notna().any()

    table2 = []
    # the best walk's counts by (terrain, m), read in one pass (a study has hundreds of terrains)
    best_counts = {
        (t, int(m)): dict(zip(COUNTS, c, strict=True))
        for t, m, *c in zip(best["terrain"], best["m"], *(best[k] for k in COUNTS), strict=True)
    }
    for name in terrains:
        for key in COUNTS:
            cells = {}
            for m in ms:
                paper = _reference(data, "table2", name, m)
                found = best_counts.get((name, m))
                cells[m] = {
                    "ours": int(found[key]) if found is not None else None,
                    "paper": None if paper is None else paper.get(key),
                }
            table2.append(
                {"terrain": name, "count": key, "label": _COUNT_LABELS[key], "cells": cells}
            )

    table3 = []
    # per cell: each evaluator's farthest run, the first known optimum, the primary's distances
    keys = ["terrain", "m", "evaluator"]
    farthest = results.groupby(keys, sort=False)["distance"].max().to_dict()
    optima = results["optimal_distance"].notna()
    first_optimum = (
        results[optima].groupby(["terrain", "m"], sort=False)["optimal_distance"].first().to_dict()
    )
    own = results[results["evaluator"] == primary]
    own_distances = {
        key: part.to_numpy(float)
        for key, part in own.groupby(["terrain", "m"], sort=False)["distance"]
    }
    fitted_to = data.reference.get("fitted")
    fitted = (
        set()
        if fitted_to is None or fitted_to.empty
        else {(t, int(m)) for t, m in fitted_to[["terrain", "m"]].itertuples(index=False)}
    )
    for name in terrains:
        cells = {}
        for m in ms:
            paper = _reference(data, "table3", name, m)
            by_evaluator = {
                e: float(farthest[name, m, e]) for e in evaluators if (name, m, e) in farthest
            }
            optimum = first_optimum.get((name, m))
            optimal = None if optimum is None else float(optimum)
            learner = own_distances.get((name, m), np.empty(0))
            reached = int((learner >= optimal - 1e-9).sum()) if optimal is not None else None
            cells[m] = {
                "max": by_evaluator,
                "optimum": optimal,
                "paper": None if paper is None else paper.get("distance"),
                "runs": len(learner),
                "runs_at_optimum": reached,
                # the bundled terrain was placed to match this cell: calibration, not a test
                "fitted": paper is not None and (name, int(m)) in fitted,
            }
        table3.append({"terrain": name, "kind": kinds[name], "cells": cells})

    table4 = []
    jb_rows = []
    cycles = results[(results["evaluator"] == primary) & results["cycles_to_max"].notna()][
        ["terrain", "m", "run", "cycles_to_max"]
    ]
    to_optimum = cycles_to_optimum(results[results["evaluator"] == primary])
    if primary in learners:
        by_cell = dict(list(cycles.groupby(["terrain", "m"], sort=False)["cycles_to_max"]))
        no_values = cycles["cycles_to_max"].iloc[:0]
        optimum_cells = dict(list(to_optimum.groupby(["terrain", "m"], sort=False)))
        no_runs = to_optimum.iloc[:0]
        for name in terrains:
            for m in ms:
                values = by_cell.get((name, m), no_values)
                cell = cycle_stats(values.to_numpy(dtype=float))
                part = optimum_cells.get((name, m), no_runs)
                table4.append(
                    {
                        "terrain": name,
                        "m": m,
                        "ours": cell.to_dict(),
                        "to_optimum": optimum_cycle_stats(
                            part["cycles_to_optimum"], part["censored_at"]
                        ).to_dict()
                        if has_optimum
                        else None,
                        "paper": _reference(data, "table4", name, m),
                    }
                )
                jb_rows.append(
                    {"terrain": name, "m": m, "jb_h": cell.jb_h, "jb_h_small": cell.jb_h_small}
                )
    jb = pd.DataFrame(jb_rows, columns=["terrain", "m", "jb_h", "jb_h_small"])

    gaits = []
    best_by_terrain = {name: [] for name in terrains}
    for row in best.sort_values("m", kind="stable").itertuples():
        best_by_terrain.setdefault(row.terrain, []).append(row)
    for name in terrains:
        entries = []
        for row in best_by_terrain[name]:
            advances = advance_list(getattr(row, "advances", None))
            g = gait(row.actions, advances)  # on (action, advance) pairs, the paper's criterion
            entries.append(
                {
                    "m": int(row.m),
                    "run": int(row.run),
                    "seed": int(row.seed),
                    "distance": float(row.distance),
                    "actions": row.actions,
                    "advances": None if advances is None else list(advances),
                    "label_verdict": gait(row.actions).verdict,
                    "cyclic": g.cyclic,
                    "period": g.period,
                    "transient": g.transient,
                    "verdict": g.verdict,
                }
            )
        gaits.append({"terrain": name, "gaits": entries})

    runs = results[results["evaluator"] == primary]
    figures_record = _figures_record(data, terrains, kinds)
    # a study of hundreds of terrains: claims 3 and 7 list in full only what the figures draw
    claims = check_claims(best, cycles, jb, kinds, runs=runs, listed=figures_record["terrains"])
    # in how many replicate studies each holds (study.replicates; one: the study itself)
    replicates = int(data.meta.config.get("replicates") or 1)
    per = int(data.meta.runs or 1) // replicates
    claims = with_replicates(claims, results, primary, kinds, replicates, per)

    meta = data.meta
    numbers = {
        "study": {
            "name": meta.name,
            "study_file": meta.study_file,
            "config_hash": meta.config_hash,
            "created": meta.created,
            "robot": meta.robot,
            "evaluators": evaluators,
            "learners": learners,
            "primary_evaluator": primary,
            "specs": dict(meta.specs),
            "params": dict(meta.params),
            "effective_params": dict(meta.effective_params),
            "actions": ms,
            "runs_per_cell": meta.runs,
            "cycles": meta.cycles,
            "seed": meta.seed,
            "seed_derivation": meta.seeds.get("derivation"),
            "terrains": [
                {
                    "name": n,
                    "kind": kinds[n],
                    "sha256": meta.digests.get(n),
                    "described_distance": (data.terrains.get(n) or {})
                    .get("terrainkit", {})
                    .get("distance"),
                    "counts": (data.terrains.get(n) or {}).get("terrainkit", {}).get("counts"),
                }
                for n in terrains
            ],
            "total_runs": len(results),
            "versions_at_study": dict(meta.versions),
            "versions_at_report": versions(REPORT_PACKAGES),
            "report_created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "has_optimum": bool(has_optimum),
        },
        "method": {
            "quantiles": f"numpy.quantile(method={QUANTILE_METHOD!r}) (MATLAB's prctile)",
            "jarque_bera": "scipy.stats.jarque_bera, asymptotic chi-square(2) p-value; "
            f"h = 1 if p < {ALPHA}",
            "jarque_bera_small": f"{MC_DRAWS} draws per n, for n <= {MC_MAX_N}",
            "best_run": "per (terrain, m) the run of the primary evaluator that walked farthest "
            "(ties: lowest run)",
            "cyclic": "after at most one start-up action, the (action, advance) pairs repeat one "
            "pattern of period p for at least two full periods to the end (advances equal within "
            "0.01 mm; the tail may be a prefix of the pattern); gaits of fewer than 4 actions "
            "that do not repeat one step are too short to tell. label_verdict: the same rule on "
            "the actions alone",
            "crossed": "an obstacle counted in Table 2 is crossed when a foot of its side landed "
            "beyond its far end (footholds recorded in each run file from the run's walk on the "
            "walking model), else only reached",
            "crossing_problems": crossing_problems,
            "cycles_to_optimum": "a run that walked the exact optimum reached it at its "
            "cycles_to_max; a run that never did is censored (> the cycles it ran); statistics "
            "that depend on a censored run are lower bounds",
            "regression_bands": f"least squares per m; the band as seaborn's regplot draws it: "
            f"{RESAMPLES} bootstrap resamples of the runs of each m (seed "
            f"{REGRESSION_BANDS.seed}), between the 2.5th and 97.5th percentiles of the "
            "resampled lines",
            "bootstrap": f"{RESAMPLES} resamples (seed {CLAIMS_SEED}) of the runs of each cell, "
            "with replacement, for the claims on every run's cycles (5, 6) only: the share of "
            "resamples in which the claim holds measures the sampling uncertainty of the medians "
            "and the test; the claims on best walks are not resampled (a resampled maximum "
            "measures the loss of the lucky run, not seed uncertainty)",
            "replicates": "claims[*].replicates: each claim decided once per replicate study "
            "(study.replicates; runs k*r..(k+1)*r-1 of each cell are replicate k, independent "
            "seeds, the same design): studies, holds, does_not_hold, not_testable; a claim whose "
            "verdict differs between replicates is inconclusive",
            "linearity_r2": LINEARITY_R2,
            "median_trend_rho": MEDIAN_TREND_RHO,
        },
        "table2": table2,
        "table3": table3,
        "table4": table4,
        # Table 4 as the paper measures it: cycles to Table 3's distance (reports.table4)
        "table4_paper": table4_section(data, primary, table4, recorded),
        "complexity": obstacle_correlations(runs) if len(runs) else [],
        "gaits": gaits,
        "claims": [c.to_dict() for c in claims],
        "complexity_study": complexity_answer(data, primary if primary in learners else None),
        "sensitivity": sensitivity(data, kinds, recorded=recorded),
        "figures": figures_record,
        # held-out terrains drawn like the paper's (data/studies/reproduction.toml); else None
        "reproduction": _reproduction(data, primary),
        # runs whose evaluator failed, shown whatever the terrains (they count as 0 mm walks)
        "failed_runs": failed_runs(results),
        # a study of the user's own terrains opens with its results on them (None: the paper's)
        "summary": study_summary(
            results,
            terrains,
            evaluators,
            paper_terrains(data.reference),
            listed=figures_record["terrains"],
        ),
    }
    return plain_json(numbers)


def _reproduction(data: StudyData, learner: str) -> dict[str, Any] | None:
    """:func:`reports.reproduction.reproduction` of a study that holds ensemble terrains
    (``paper-3-07``, ...), with its exact optimum; ``None`` for any other study."""
    results = data.results
    if OPTIMUM not in set(results["evaluator"]):
        return None
    if not results["terrain"].map(ensemble_of).notna().any():
        return None
    table3 = data.reference.get("table3")
    if table3 is None or table3.empty:
        return None
    return reproduction(results, table3, optimum=OPTIMUM, learner=learner)


def _figures_record(data: StudyData, terrains: list[str], kinds: Mapping[str, str]) -> dict:
    drawn = figure_terrains(terrains, kinds, paper_terrains(data.reference), limit=FIGURE_TERRAINS)
    return {
        "limit": FIGURE_TERRAINS,
        "terrains": drawn,
        "not_drawn": [n for n in terrains if n not in set(drawn)],
        "rule": f"at most {FIGURE_TERRAINS} terrains have figures (maps, best walks, Fig. 4's "
        "curves, Fig. 5's panels, gait diagrams): all when the study has no more; else the "
        "paper's terrains, then in turn the first not yet drawn of each kind (flat, small, "
        "large, impassable) in the study's order. Every terrain's numbers are in the tables and "
        "in report.json (table2, table3, table4, gaits, claims)",
    }
