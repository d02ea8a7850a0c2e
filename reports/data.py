"""What a report is built from: a study folder (read by :mod:`planner.study.results`) and the
paper's reference tables."""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from planner.study import results as study_folder
from planner.study.records import RunRecord, StudyMeta
from terrainkit._data import data_path
from terrainkit._io import plain_json

__all__ = ["StudyData", "load_paper_parameters", "load_reference", "load_study_output"]


@dataclass(frozen=True, eq=False)
class StudyData:
    """What a report is built from.

    Parameters
    ----------
    folder
        The study's output folder.
    meta
        ``study.json`` (:class:`planner.study.records.StudyMeta`): config (robot, evaluators,
        parameters, seed), specs, versions, date.
    results
        ``results.csv``, one row per run.
    terrains
        Terrain name -> the classified GeoJSON the study wrote (``terrains/<name>.geojson``).
    reference
        The paper's Tables 2-4 (``table2``, ``table3``, ``table4``), from ``data/reference``.
    complexity
        ``complexity.csv``: one row per terrain × m (``terrain, m, section, flat_distance`` and
        the measures of ``terrainkit.complexity.MEASURES``); empty when the folder has none.
    runs
        The run files the check of ``results.csv`` read, each as its record
        (:class:`planner.study.records.RunRecord`) by ``(terrain, evaluator, m, run)``; empty
        when the data were not read by :func:`load_study_output`.
        :class:`reports.feet.RecordedWalks` takes them from here instead of reading them again.
    """

    folder: Path
    meta: StudyMeta
    results: pd.DataFrame = field(repr=False)
    terrains: Mapping[str, Mapping[str, Any]] = field(repr=False)
    reference: Mapping[str, pd.DataFrame] = field(repr=False)
    complexity: pd.DataFrame = field(default_factory=pd.DataFrame, repr=False)
    runs: Mapping[tuple[str, str, int, int], RunRecord] = field(default_factory=dict, repr=False)

    @property
    def terrain_names(self) -> list[str]:
        """Terrains in the study's order."""
        names = list(self.meta.terrains)
        seen = list(dict.fromkeys(self.results["terrain"]))
        return [n for n in names if n in seen] + [n for n in seen if n not in names]

    @property
    def evaluators(self) -> list[str]:
        """Evaluators in the study's order."""
        names = list(self.meta.evaluators)
        seen = list(dict.fromkeys(self.results["evaluator"]))
        return [n for n in names if n in seen] + [n for n in seen if n not in names]

    @functools.cached_property
    def reference_cells(self) -> dict[str, dict[tuple[Any, Any], dict[str, Any]]]:
        """Each of the paper's tables by (terrain, m): the first row of each cell, without those
        two keys, as JSON-able values (read once)."""
        tables: dict[str, dict[tuple[Any, Any], dict[str, Any]]] = {}
        for table, frame in self.reference.items():
            rows: dict[tuple[Any, Any], dict[str, Any]] = {}
            if frame is not None and not frame.empty:
                for record in frame.to_dict("records"):
                    rows.setdefault(
                        (record["terrain"], record["m"]),
                        {k: plain_json(v) for k, v in record.items() if k not in ("terrain", "m")},
                    )
            tables[table] = rows
        return tables

    def is_learner(self, evaluator: str) -> bool:
        """Whether the study recorded ``evaluator`` as a learner (it has cycles to the maximum)."""
        spec = self.meta.specs.get(evaluator)
        if spec is not None:
            return bool(spec.get("learner"))
        rows = self.results[self.results["evaluator"] == evaluator]
        return bool(rows["cycles_to_max"].notna().any())

    def is_deterministic(self, evaluator: str) -> bool:
        """Whether the study ran ``evaluator`` once per (terrain, m) as deterministic."""
        spec = self.meta.specs.get(evaluator, {})
        return bool(spec.get("deterministic"))


def load_study_output(folder: str | Path) -> StudyData:
    """Read a study folder (``study.json``, ``results.csv``, ``terrains/*.geojson``).

    The folder is read through :mod:`planner.study.results`, the one module that knows its
    layout, as data from a stranger: without following links, bounded, and ``results.csv``
    checked against ``study.json`` and the run files before anything is built of it
    (:func:`planner.study.results.verify_results`, whose run records are kept as ``runs``); the
    paper's reference tables are added.

    Raises
    ------
    StudyConfigError
        The folder is not a finished study's output, or holds what no study writes.
    """
    folder = Path(folder)
    results = study_folder.read_results(folder)
    meta = study_folder.read_study_meta(folder)
    runs = study_folder.verify_results(folder, results, meta)
    terrains = study_folder.read_terrains(folder)
    complexity = study_folder.read_complexity(folder)
    return StudyData(folder, meta, results, terrains, load_reference(), complexity, runs)


def load_reference() -> dict[str, pd.DataFrame]:
    """The paper's Tables 2, 3 and 4 from ``data/reference/table{2,3,4}.csv``, and ``fitted``:
    the cells of Table 3 the bundled paper terrains were fitted to (``fitted.csv``)."""
    tables: dict[str, pd.DataFrame] = {}
    for name in ("table2", "table3", "table4", "fitted"):
        path = data_path("reference", f"{name}.csv")
        tables[name] = (
            pd.read_csv(path, dtype={"terrain": str}) if path.is_file() else pd.DataFrame()
        )
    return tables


def load_paper_parameters() -> dict[str, float]:
    """The learner's parameters the paper states beside its Table 1 and eqs. 1-3
    (``data/reference/table1.csv``: ``parameter, value``); empty when the file is absent."""
    path = data_path("reference", "table1.csv")
    if not path.is_file():
        return {}
    table = pd.read_csv(path)
    return {str(k): float(v) for k, v in zip(table["parameter"], table["value"], strict=True)}
