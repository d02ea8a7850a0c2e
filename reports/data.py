"""Reading a study's output folder as data (never through the planner)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from terrainkit._data import data_path
from terrainkit.errors import StudyConfigError

__all__ = ["StudyData", "load_reference", "load_study_output"]

_INT_COLUMNS = (
    "m",
    "run",
    "seed",
    "small_left",
    "large_left",
    "small_right",
    "large_right",
    "impassable_left",
    "impassable_right",
    "violations",
)
_REQUIRED = ("terrain", "evaluator", "m", "run", "distance", "cycles_to_max", "actions")


@dataclass(frozen=True, eq=False)
class StudyData:
    """What a report is built from.

    Parameters
    ----------
    folder
        The study's output folder.
    meta
        ``study.json``: config (robot, evaluators, parameters, seed), specs, versions, date.
    results
        ``results.csv``, one row per run.
    terrains
        Terrain name -> the classified GeoJSON the study wrote (``terrains/<name>.geojson``).
    reference
        The paper's Tables 2-4 (``table2``, ``table3``, ``table4``), from ``data/reference``.
    """

    folder: Path
    meta: Mapping[str, Any]
    results: pd.DataFrame = field(repr=False)
    terrains: Mapping[str, Mapping[str, Any]] = field(repr=False)
    reference: Mapping[str, pd.DataFrame] = field(repr=False)

    @property
    def terrain_names(self) -> list[str]:
        """Terrains in the study's order."""
        names = [t["name"] for t in self.meta.get("config", {}).get("terrains", [])]
        seen = list(dict.fromkeys(self.results["terrain"]))
        return [n for n in names if n in seen] + [n for n in seen if n not in names]

    @property
    def evaluators(self) -> list[str]:
        """Evaluators in the study's order."""
        names = list(self.meta.get("config", {}).get("evaluators", []))
        seen = list(dict.fromkeys(self.results["evaluator"]))
        return [n for n in names if n in seen] + [n for n in seen if n not in names]

    def is_learner(self, evaluator: str) -> bool:
        """Whether the study recorded ``evaluator`` as a learner (it has cycles to the maximum)."""
        spec = self.meta.get("specs", {}).get(evaluator)
        if spec is not None:
            return bool(spec.get("learner"))
        rows = self.results[self.results["evaluator"] == evaluator]
        return bool(rows["cycles_to_max"].notna().any())

    def is_deterministic(self, evaluator: str) -> bool:
        """Whether the study ran ``evaluator`` once per (terrain, m) as deterministic."""
        spec = self.meta.get("specs", {}).get(evaluator, {})
        return bool(spec.get("deterministic"))


def load_study_output(folder: str | Path) -> StudyData:
    """Read ``study.json``, ``results.csv`` and ``terrains/*.geojson`` from a study folder.

    Raises
    ------
    StudyConfigError
        The folder is not a finished study's output.
    """
    folder = Path(folder)
    csv = folder / "results.csv"
    if not csv.is_file():
        hint = (
            "the study has not finished: rerun `terrainkit study` to complete it"
            if (folder / "study.json").is_file()
            else "run `terrainkit study STUDY.toml -o FOLDER` first"
        )
        raise StudyConfigError(f"{folder}: no results.csv ({hint})")
    try:
        meta = json.loads((folder / "study.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        meta = {}
    except ValueError as exc:
        raise StudyConfigError(f"{folder / 'study.json'}: not JSON ({exc})") from None
    results = read_results_csv(csv)
    terrains: dict[str, Mapping[str, Any]] = {}
    for path in sorted((folder / "terrains").glob("*.geojson")):
        try:
            terrains[path.stem] = json.loads(path.read_text(encoding="utf-8"))
        except ValueError as exc:
            raise StudyConfigError(f"{path}: not JSON ({exc})") from None
    return StudyData(folder, meta, results, terrains, load_reference())


def read_results_csv(path: Path) -> pd.DataFrame:
    """``results.csv`` with integer columns as integers and missing cycles as <NA>."""
    try:
        frame = pd.read_csv(path, dtype={"actions": str, "advances": str, "terrain": str})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise StudyConfigError(f"{path}: not a results table ({exc})") from None
    missing = [c for c in _REQUIRED if c not in frame.columns]
    if missing:
        raise StudyConfigError(f"{path}: missing columns {', '.join(missing)}")
    for column in _INT_COLUMNS:
        if column in frame.columns:
            frame[column] = frame[column].astype("int64")
    for column in ("cycles", "cycles_to_max"):
        if column in frame.columns:
            frame[column] = frame[column].astype("Int64")
    frame["actions"] = frame["actions"].fillna("")
    frame["evaluator"] = frame["evaluator"].astype(str)
    return frame


def load_reference() -> dict[str, pd.DataFrame]:
    """The paper's Tables 2, 3 and 4 from ``data/reference/table{2,3,4}.csv``."""
    tables: dict[str, pd.DataFrame] = {}
    for name in ("table2", "table3", "table4"):
        path = data_path("reference", f"{name}.csv")
        tables[name] = (
            pd.read_csv(path, dtype={"terrain": str}) if path.is_file() else pd.DataFrame()
        )
    return tables
