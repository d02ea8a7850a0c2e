"""THE study folder: the one module that writes and reads what a study leaves on disk.

A study's output folder holds:

- ``study.json``: the normalised study, its config hash, the evaluators' specs, seeds, versions,
  date (:func:`read_study_meta`, a :class:`~planner.study.records.StudyMeta`);
- ``terrains/<name>.geojson``: each terrain classified at its default distance (class and side of
  every obstacle, both lanes, the start), so that a report can draw it without the terrain files
  (:func:`read_terrains`);
- ``terrains/generated/<name>.geojson``: the bytes of each generated terrain, as the study read
  them (what ``terrainkit generate`` writes for the set's definition);
- ``runs/<key>.json``: each finished run on its own with its walk (footholds and crossings),
  written atomically when it arrives (:func:`read_run`, a
  :class:`~planner.study.records.RunRecord`);
- ``results.csv``: one tidy row per run, assembled from the run files at the end
  (:func:`read_results`);
- ``complexity.csv``: one row per terrain × m, the complexity measures of the section a walk of
  m actions sweeps on flat ground (:func:`write_complexity`, :func:`read_complexity`);
- ``actions.csv`` (on demand, ``terrainkit study --actions``): one row per action of every run,
  the long format of ``results.csv``'s ``actions`` and ``advances`` (:func:`write_actions`).

Actions are written in the syntax of ``plan --actions`` (:func:`planner.actions.format_actions`).

The folder is input like any other: what is read is checked cell by cell and member by member
(:mod:`planner.study._records`), and one error names the file, row or member and what is wrong.
A folder has one writer at a time (:func:`lock`); ``--force`` removes only what the folder's
``study.json`` records as written by its study. CSV text cells are neutralised against formula
injection when written and restored when read; every JSON file is RFC 8259 (non-finite -> null)
and read through the core's bounded JSON layer (:mod:`planner.study._files`). This module is
the folder's door and assembles ``results.csv``; behind it :mod:`~planner.study.meta`
(``study.json``, the terrain copies, what a study owns), :mod:`~planner.study.records` (run
files), :mod:`~planner.study._lock` (one writer).

:mod:`planner.study.run` writes through :func:`lock`, :func:`prepare`, :func:`store_run` and
:func:`write_results`; ``reports`` reads through :func:`read_study_meta`, :func:`read_results`,
:func:`read_run`, :func:`read_terrains` (as GeoJSON), :func:`classified_terrain` (as a
terrain, by the core's reader), :func:`read_complexity` and :func:`read_robot`. Nothing else
opens these files.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from planner.actions import format_actions
from planner.study._files import entry_kind, json_or_none, read_bytes, write_file
from planner.study._lock import LOCK_NAME, lock
from planner.study._records import (
    _OPTIONAL_INT_COLUMNS,
    _REQUIRED_COLUMNS,
    COMPLEXITY_COLUMNS,
    COUNT_COLUMNS,
    RESULT_COLUMNS,
    STOP_COLUMNS,
    TIMING_COLUMNS,
    check_rows,
    check_run,
    parse_cells,
    parse_column,
    parse_count,
    read_cells,
    refuse_cells,
)
from planner.study._verify import check_rows_against_meta, check_rows_against_runs
from planner.study.config import OPTIMUM
from planner.study.meta import (
    ACTIONS_FILE,
    STUDY_PACKAGES,
    classified_geojson,
    classified_terrain,
    is_study_file,
    prepare,
    read_meta,
    read_robot,
    read_study_meta,
    read_terrains,
    record_written,
    robot_from_record,
    study_format,
    versions,
)
from planner.study.records import RunRecord, StudyMeta, store_run, stored_keys
from planner.study.tasks import FORMAT_VERSION, StudyPlan, run_filename
from terrainkit._csv_cells import neutralise_frame, restore
from terrainkit._io import encode_text
from terrainkit.errors import StudyConfigError

__all__ = [
    "ACTIONS_FILE",
    "ACTION_COLUMNS",
    "COMPLEXITY_COLUMNS",
    "COUNT_COLUMNS",
    "LOCK_NAME",
    "RESULT_COLUMNS",
    "STUDY_PACKAGES",
    "TIMING_COLUMNS",
    "classified_geojson",
    "classified_terrain",
    "is_study_file",
    "lock",
    "prepare",
    "read_complexity",
    "read_meta",
    "read_results",
    "read_robot",
    "read_run",
    "read_study_meta",
    "read_terrains",
    "robot_from_record",
    "store_run",
    "stored_keys",
    "verify_results",
    "versions",
    "write_actions",
    "write_complexity",
    "write_results",
]


def write_results(
    out: Path, plan: StudyPlan, stored: Mapping[str, Mapping[str, Any]] | None = None
) -> int:
    """Assemble ``out/results.csv`` from the stored runs, in the plan's order of tasks.

    Text cells a spreadsheet would run as formulas are neutralised
    (:func:`terrainkit._csv_cells.neutralise_frame`; :func:`read_results` restores them).
    ``stored`` holds records (by key) this process has just stored and for which
    :func:`store_run` returned True (their learning curves may be left out): each is taken as
    it is, unless it fails the check, and the others are read back from their files.

    Returns the number of stuck runs (those with a ``stopped_at``).

    Raises
    ------
    StudyConfigError
        A run file is no longer a whole record of its run.
    """
    import pandas as pd

    stored = {} if stored is None else stored
    rows: list[dict[str, Any]] = []
    optimum: dict[tuple[str, int], float] = {}
    for task in plan.tasks:
        path = out / "runs" / task.filename
        record = stored.get(task.key)
        if record is None or check_run(record, {"key": task.key}) is not None:
            record = json_or_none(out, f"runs/{task.filename}")
        wrong = "missing or not JSON" if record is None else check_run(record, {"key": task.key})
        if wrong is not None:
            raise StudyConfigError(f"{path}: not a whole run ({wrong}); run the study again")
        result = record["result"]
        row = {column: result.get(column) for column in RESULT_COLUMNS}
        row["actions"] = format_actions(result["actions"])
        row["advances"] = ",".join(repr(float(a)) for a in result["advances"])
        row["stop_reason"] = result.get("stop_reason") or ""
        row["wall_s"] = record["timing"]["wall_s"]
        rows.append(row)
        if task.evaluator == OPTIMUM:
            optimum[(task.terrain.name, task.m)] = float(result["distance"])
    for row in rows:
        row["optimal_distance"] = optimum.get((row["terrain"], row["m"]), math.nan)
    frame = pd.DataFrame(rows, columns=[*RESULT_COLUMNS, *TIMING_COLUMNS])
    for column in _OPTIONAL_INT_COLUMNS:
        frame[column] = frame[column].astype("Int64")
    frame = neutralise_frame(frame)
    _write_own(out, "results.csv", frame.to_csv(index=False, lineterminator="\n"))
    return sum(row["stopped_at"] is not None for row in rows)


def _write_own(out: Path, relative: str, text: str) -> None:
    """Write a file of the study (never through a link) and record its hash in study.json."""
    data = encode_text(text)
    write_file(out, relative, data)
    record_written(out, {relative: data})


#: The columns of ``actions.csv``: one row per action of every run (:func:`write_actions`).
ACTION_COLUMNS: tuple[str, ...] = (
    "terrain",
    "evaluator",
    "m",
    "run",
    "step",
    "action",
    "advance",
    "distance",
)


def write_actions(out: str | Path) -> int:
    """Write ``OUT/actions.csv`` from the study's ``results.csv``: the long format of its
    ``actions`` and ``advances`` cells, one row per action of every run (``terrain, evaluator,
    m, run``; ``step`` 1 to the walk's length, ``action`` as ``plan --actions`` writes it,
    ``advance`` and ``distance`` — the advance so far — in mm), in the table's order. A stuck
    walk has as many rows as actions it took (none when it could not start). Written
    atomically, never through a link, under the folder's lock, and recorded in ``study.json``
    as the study's own (``--force`` removes it). Returns the number of rows.

    Raises
    ------
    StudyConfigError
        The folder holds no results table a study could have written (:func:`read_results`),
        or another study is writing into it.
    """
    import pandas as pd

    from planner.actions import parse_actions

    folder = Path(out)
    frame = read_results(folder)
    rows: list[tuple[Any, ...]] = []
    columns = ("terrain", "evaluator", "m", "run", "actions", "advances")
    for terrain, evaluator, m, run, actions, advances in zip(
        *(frame[c].tolist() for c in columns), strict=True
    ):
        steps = parse_actions(actions) if actions else ()
        walked = 0.0
        for step, (action, advance) in enumerate(
            zip(steps, (advances.split(",") if advances else []), strict=True), start=1
        ):
            walked += float(advance)
            rows.append(
                (terrain, evaluator, m, run, step, format_actions([action]), float(advance), walked)
            )
    table = neutralise_frame(pd.DataFrame(rows, columns=list(ACTION_COLUMNS)))
    with lock(folder):
        _write_own(folder, ACTIONS_FILE, table.to_csv(index=False, lineterminator="\n"))
    return len(rows)


def write_complexity(out: Path, rows: Iterable[Mapping[str, Any]]) -> None:
    """Write ``out/complexity.csv``: one row per terrain × m (``COMPLEXITY_COLUMNS`` and the
    measures of :data:`terrainkit.complexity.MEASURES`, in that order); text cells neutralised
    as in ``results.csv``."""
    import pandas as pd

    from terrainkit.complexity import MEASURES

    columns = [*COMPLEXITY_COLUMNS, *(measure.name for measure in MEASURES)]
    frame = pd.DataFrame(list(rows), columns=columns)
    for measure in MEASURES:  # counts are written as whole numbers ("3", not "3.0")
        values = pd.to_numeric(frame[measure.name], errors="coerce")
        whole = values.dropna()
        if measure.unit == "count" and (whole == whole.round()).all():
            frame[measure.name] = values.round().astype("Int64")
    frame = neutralise_frame(frame)
    _write_own(out, "complexity.csv", frame.to_csv(index=False, lineterminator="\n"))


def read_results(out: str | Path) -> Any:
    """``OUT/results.csv`` as a pandas DataFrame, with the dtypes :func:`write_results` wrote.

    Integer columns are integers, missing cycles ``<NA>`` (``Int64``), names and actions text
    (``actions`` in the syntax of :func:`planner.actions.parse_actions`), neutralised cells
    restored (:func:`terrainkit._csv_cells.restore`). Every cell is checked: the table must be
    one a study could have written (whole numbers where they belong, finite distances, one
    action and one advance per m, ``cycles_to_max`` within ``cycles``, each run once).

    Raises
    ------
    StudyConfigError
        There is no ``results.csv`` (the study has not finished, or never ran there), or it is
        not a results table; the message names the file, the row and the column.
    """
    import pandas as pd

    folder = Path(out)
    path = folder / "results.csv"
    if entry_kind(folder, "results.csv") is None:
        hint = (
            "the study has not finished: rerun `terrainkit study` to complete it"
            if entry_kind(folder, "study.json") is not None
            else "run `terrainkit study STUDY.toml -o FOLDER` first"
        )
        raise StudyConfigError(f"{folder}: no results.csv ({hint})")
    found = study_format(json_or_none(folder, "study.json"))
    if found is not None and found < FORMAT_VERSION:
        raise StudyConfigError(
            f"{folder}: a study folder of format {found}, from an older terrainkit (its runs "
            f"record no walks; this one reads format {FORMAT_VERSION}); run the study again "
            "there with --force, or into a new folder with -o"
        )
    cells = read_cells(path, "a results table", _table_bytes(folder, "results.csv"))
    missing = [c for c in _REQUIRED_COLUMNS if c not in cells.columns]
    if missing:
        raise StudyConfigError(f"{path}: missing columns {', '.join(missing)}")
    if all(c not in cells.columns for c in STOP_COLUMNS) and all(
        c in cells.columns for c in RESULT_COLUMNS if c not in STOP_COLUMNS
    ):
        raise StudyConfigError(
            f"{path}: a results table of study folder format 1 (no columns "
            f"{', '.join(STOP_COLUMNS)}); run the study again with --force, or into a new "
            "folder with -o, to bring it to format "
            f"{FORMAT_VERSION}"
        )
    if cells.empty:
        raise StudyConfigError(f"{path}: holds no runs (a header without rows)")
    frame = pd.DataFrame(index=cells.index)
    for column in cells.columns:
        frame[column] = parse_column(path, cells, column)
    missing = [c for c in RESULT_COLUMNS if c not in cells.columns]
    if missing:
        raise StudyConfigError(f"{path}: missing columns {', '.join(missing)}")
    check_rows(path, frame)
    return frame


def verify_results(
    out: str | Path, frame: Any, meta: StudyMeta
) -> Mapping[tuple[str, str, int, int], RunRecord]:
    """Check ``results.csv`` (``frame``, as :func:`read_results` read it) against the folder's
    ``study.json`` (``meta``) and run files before anything is built of it: every row a run of
    the study and every run a row, legal actions of the study's robot, distances the sum of
    their advances and never beyond the optimum of their cell, and each row what its run file
    records (:mod:`planner.study._verify`).

    Returns the run files it read, each as its record (:class:`RunRecord`) by ``(terrain,
    evaluator, m, run)``: what is built of the folder need not read them again.

    Raises
    ------
    StudyConfigError
        One line naming the file, the row and what is wrong.
    """
    folder = Path(out)
    path = folder / "results.csv"
    check_rows_against_meta(path, frame, meta)
    return check_rows_against_runs(folder, path, frame)


def read_complexity(out: str | Path) -> Any:
    """``OUT/complexity.csv`` as a pandas DataFrame (``m`` integers, the rest floats); an empty
    frame when the folder has none (a study run before it was written).

    Raises
    ------
    StudyConfigError
        ``complexity.csv`` is not a complexity table (the message names the row and column).
    """
    import pandas as pd

    path = Path(out) / "complexity.csv"
    if entry_kind(out, "complexity.csv") is None:
        return pd.DataFrame()
    cells = read_cells(path, "a complexity table", _table_bytes(Path(out), "complexity.csv"))
    missing = [c for c in COMPLEXITY_COLUMNS if c not in cells.columns]
    if missing:
        raise StudyConfigError(f"{path}: missing columns {', '.join(missing)}")
    frame = pd.DataFrame(index=cells.index)
    for column in cells.columns:
        texts = cells[column]
        if column == "terrain":
            frame[column] = texts.map(restore)
            refuse_cells(path, column, frame[column], lambda v: v != "", "names")
        elif column == "m":
            values = parse_cells(path, column, texts, lambda t: parse_count(t, low=1), "integers")
            frame[column] = pd.Series(values, index=texts.index, dtype="int64")
        else:

            def measure(text: str) -> float:
                value = float(text) if text != "" else math.nan  # NaN: a measure undefined
                if math.isinf(value):
                    raise ValueError("infinite")
                return value

            values = parse_cells(path, column, texts, measure, "numbers")
            frame[column] = pd.Series(values, index=texts.index, dtype="float64")
    return frame


def read_run(out: str | Path, terrain: str, evaluator: str, m: int, run: int) -> RunRecord:
    """The run file of one run (a row of ``results.csv``: terrain, evaluator, m, run), read
    through the core's bounded JSON layer and checked (:meth:`RunRecord.read`).

    Raises
    ------
    StudyConfigError
        The file is missing, is not plain JSON (``NaN`` included) or not a whole run of this
        row; one line naming it.
    """
    key = f"{terrain}/{evaluator}/m{int(m)}/r{int(run)}"
    relative = f"runs/{run_filename(key)}"
    path = Path(out) / relative
    if entry_kind(out, relative) is None:
        raise StudyConfigError(f"{path}: missing (the run file of {key}); run the study again")
    expected = {"key": key, "terrain": terrain, "evaluator": evaluator, "m": m, "run": run}
    return RunRecord.read(path, expected, folder=Path(out))


def _table_bytes(folder: Path, relative: str) -> bytes:
    """A table of the folder: a regular file reached without following a link, bounded."""
    try:
        return read_bytes(folder, relative)
    except OSError as exc:
        raise StudyConfigError(f"{folder / relative}: cannot read: {exc.strerror or exc}") from None
