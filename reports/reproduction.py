"""The held-out reproduction of the paper's Table 3: where the paper's distances fall in an
ensemble of terrains drawn like its own but not fitted to it (issue 19, item 1).

The bundled paper-2 and paper-3 were fitted to Table 3 (``tools/fit_paper_terrains.py``); the
terrains of ``data/studies/reproduction.toml`` keep the fit's constraints without its selection
(``tools/sample_paper_terrains.py``), named ``paper-2-NN`` and ``paper-3-NN``. Per paper terrain
and m this module sets beside Table 3's distance, over the ensemble's terrains,

* the exact optimum of each terrain (the ``optimal`` evaluator's distance), and
* the learner's best of its runs on each terrain (the paper reports the maximum distance reached
  after learning, of ten runs),

each as its median and 90 % interval: the 5th and 95th percentiles (:data:`TAILS`) by numpy's
default linear interpolation between order statistics (:func:`reports._stats.nan_percentiles`),
with n, the number of terrains. Where the paper's value falls: ``"below"`` the interval's low
end, ``"above"`` its high end, else ``"inside"``; and its percentile rank in the ensemble,
:func:`scipy.stats.percentileofscore` with ``kind="mean"`` (the share of terrains below it plus
half the share equal to it, in %). ``stuck`` counts the terrains whose walk stopped before m
actions (``stopped_at`` set): the sampler does not exclude them. When the study also ran the
fitted terrain itself (``paper-2``, ``paper-3``), its optimum is placed in the ensemble the same
way (``fitted``): whether the fit chose a typical terrain or an outlier.

Pure functions over the results table of :func:`planner.study.results.read_results`; the page
that shows them is elsewhere.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pandas as pd

from reports._stats import nan_percentiles

__all__ = ["ENSEMBLE", "TAILS", "ensemble_of", "paper_position", "reproduction", "summarise"]

#: An ensemble terrain's name: the paper terrain it is drawn like, then its number.
ENSEMBLE = re.compile(r"^(paper-\d+)-(\d+)$")
#: The percentiles bounding the 90 % interval.
TAILS = (5.0, 95.0)


def ensemble_of(name: str) -> str | None:
    """The paper terrain an ensemble terrain is drawn like (``"paper-3-07"`` -> ``"paper-3"``),
    ``None`` for any other terrain (the bundled ``paper-3`` itself among them)."""
    match = ENSEMBLE.match(name)
    return match.group(1) if match else None


def summarise(values: np.ndarray) -> dict[str, Any]:
    """Median, 5th and 95th percentile (linear interpolation) and n of the finite ``values``;
    the three are ``None`` when there is none."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        return {"median": None, "low": None, "high": None, "n": 0}
    qs = nan_percentiles(values[:, None], (50.0, *TAILS))
    median, low, high = (round(float(q[0]), 9) for q in qs)  # without the last bit's noise
    return {"median": median, "low": low, "high": high, "n": len(values)}


def paper_position(values: np.ndarray, paper: float) -> tuple[str | None, float | None]:
    """Where ``paper`` falls against the 90 % interval of ``values`` (``"below"``,
    ``"inside"``, ``"above"``) and its percentile rank among them (``kind="mean"``, in %);
    ``(None, None)`` without values."""
    from scipy import stats

    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        return None, None
    summary = summarise(values)
    if paper < summary["low"]:
        position = "below"
    elif paper > summary["high"]:
        position = "above"
    else:
        position = "inside"
    return position, float(stats.percentileofscore(values, paper, kind="mean"))


def _per_terrain(rows: pd.DataFrame, best: bool) -> tuple[np.ndarray, int]:
    """One distance per terrain (the largest of its runs when ``best``, else its one run) and
    how many terrains stopped before m actions in that run."""
    if rows.empty:
        return np.array([]), 0
    rows = rows.sort_values(["terrain", "distance", "run"], ascending=[True, not best, True])
    chosen = rows.groupby("terrain", sort=True).head(1)
    if not best and rows["terrain"].duplicated().any():
        raise ValueError("the optimum has more than one run on a terrain")
    stuck = int(chosen["stopped_at"].notna().sum()) if "stopped_at" in chosen else 0
    return chosen["distance"].to_numpy(dtype=float), stuck


def _fitted(
    results: pd.DataFrame, name: str, m: int, optimum: str, ensemble: pd.DataFrame
) -> dict[str, Any] | None:
    """The fitted terrain ``name``'s optimum at ``m`` if the results hold it, with where it
    falls among the ensemble's optima (``position``, ``rank`` as for the paper's value)."""
    rows = results[
        (results["terrain"] == name) & (results["m"] == m) & (results["evaluator"] == optimum)
    ]
    if rows.empty:
        return None
    distance = float(rows["distance"].iloc[0])
    distances, _ = _per_terrain(ensemble[ensemble["evaluator"] == optimum], False)
    position, rank = paper_position(distances, distance)
    return {"optimum": distance, "position": position, "rank": rank}


def reproduction(
    results: pd.DataFrame,
    table3: pd.DataFrame,
    *,
    optimum: str = "optimal",
    learner: str = "qlearning",
) -> dict[str, Any]:
    """The reproduction's cells, as report.json holds them.

    Parameters
    ----------
    results
        A study's results (one row per run: ``terrain``, ``evaluator``, ``m``, ``run``,
        ``distance``, optionally ``stopped_at``); rows of terrains outside the ensembles are
        ignored.
    table3
        The paper's Table 3 (``terrain``, ``m``, ``distance``), e.g.
        ``reports.data.load_reference()["table3"]``.
    optimum, learner
        The evaluators of the exact optimum and of the learner.

    Returns
    -------
    dict
        ``{"interval": ..., "rank": ..., "cells": [...]}``, one cell per paper terrain and m the
        results hold, in that order: ``terrain``, ``m``, ``paper`` (Table 3, ``None`` if it has
        no such cell), ``optimum`` and ``learner`` (``median``, ``low``, ``high``, ``n``,
        ``stuck``, ``position``, ``paper_rank``), ``paper_rank`` (the optimum's), and
        ``fitted``: the bundled fitted terrain's own optimum (a terrain named as the paper's,
        ``paper-2``) and where it falls among the ensemble's optima, ``None`` if the results
        do not hold it.
    """
    paper = {
        (t, int(m)): float(d)
        for t, m, d in table3[["terrain", "m", "distance"]].itertuples(index=False)
    }
    frame = results.assign(ensemble=results["terrain"].map(ensemble_of))
    frame = frame[frame["ensemble"].notna()]
    cells = []
    for (name, m), rows in frame.groupby(["ensemble", "m"], sort=True):
        value = paper.get((name, int(m)))
        cell: dict[str, Any] = {"terrain": name, "m": int(m), "paper": value}
        for key, evaluator, best in (("optimum", optimum, False), ("learner", learner, True)):
            distances, stuck = _per_terrain(rows[rows["evaluator"] == evaluator], best)
            entry = summarise(distances) | {"stuck": stuck}
            position, rank = (None, None) if value is None else paper_position(distances, value)
            cell[key] = entry | {"position": position, "paper_rank": rank}
        cell["paper_rank"] = cell["optimum"]["paper_rank"]
        cell["fitted"] = _fitted(results, name, int(m), optimum, rows)
        cells.append(cell)
    return {
        "interval": {
            "coverage": 0.9,
            "percentiles": list(TAILS),
            "method": "linear interpolation between order statistics (numpy's default)",
        },
        "rank": "scipy.stats.percentileofscore, kind='mean', in %",
        "learner_value": "best of the runs per terrain",
        "cells": cells,
    }
