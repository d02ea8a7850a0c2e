"""``results.csv`` checked against ``study.json`` and the run records before a report.

Each cell of ``results.csv`` is checked on its own when read (:mod:`planner.study._records`);
this module checks what holds between them and the rest of the folder, so that a table no study
could have written — edited by hand or made up by a stranger — is refused in one line naming
the row and what is wrong, before a report is built of it:

- every row is a run of the study ``study.json`` describes (its terrains, evaluators, m values
  and runs), and every run of it has its row (a deleted row is named);
- each walk's actions are legal actions of the study's robot
  (:func:`planner.actions.action_set`), its distance is the sum of its advances, and it is not
  longer than the exact optimum of its cell (``optimal_distance``, which is the ``optimal``
  row's distance);
- each row is what its run file records (:func:`check_rows_against_runs`: distance, actions,
  advances, where a stuck walk stopped, seed, cycles).

The run files the check read are handed back (:class:`~planner.study.records.RunRecord` by
``(terrain, evaluator, m, run)``), so that what is built of the folder reads none of them again.

A folder without ``study.json`` (a bare table) gets only the checks that need none of it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from planner.study._files import load_json
from planner.study._records import COUNT_COLUMNS, check_run
from planner.study.records import RunRecord, StudyMeta
from terrainkit.errors import StudyConfigError

__all__ = ["check_rows_against_meta", "check_rows_against_runs", "close"]

#: The relative tolerance of "equal" distances (a sum of advances, the optimum): well above
#: the rounding of a sum of at most a thousand advances, far below a millimetre.
TOLERANCE = 1e-9


def close(a: float, b: float) -> bool:
    """``a`` and ``b`` equal up to the rounding of a sum (:data:`TOLERANCE`, relative)."""
    return abs(a - b) <= TOLERANCE * max(1.0, abs(a), abs(b))


def _rows(frame: Any) -> list[dict[str, Any]]:
    columns = list(frame.columns)
    return [dict(zip(columns, v, strict=True)) for v in frame.itertuples(index=False, name=None)]


def _missing(value: Any) -> bool:
    import pandas as pd

    return value is None or value is pd.NA or (isinstance(value, float) and math.isnan(value))


def _legal_actions(meta: StudyMeta) -> set[tuple[str, ...]]:
    from planner.actions import action_set
    from planner.study.meta import robot_from_record
    from terrainkit.robot import Robot

    robot = Robot() if not meta.robot else robot_from_record(meta.robot, "study.json: robot")
    return set(action_set(robot))


def check_rows_against_meta(path: Path, frame: Any, meta: StudyMeta) -> None:
    """Refuse a results table whose rows are not the runs of ``meta``'s study, or whose walks
    no study of it could have made (illegal actions, a distance that is not the sum of its
    advances or beyond the optimum of its cell).

    Raises
    ------
    StudyConfigError
        ``path: row N ...: what is wrong`` (one line).
    """
    from planner.actions import parse_actions
    from planner.study.config import OPTIMUM

    rows = _rows(frame)
    legal = _legal_actions(meta)
    optimum: dict[tuple[str, int], float] = {}
    for row in rows:
        if row["evaluator"] == OPTIMUM:
            optimum[(row["terrain"], row["m"])] = row["distance"]
    for number, row in enumerate(rows, start=1):
        where = f"{path}: row {number}"
        actions = parse_actions(row["actions"]) if row["actions"] else ()
        for position, action in enumerate(actions, start=1):
            if action not in legal:
                raise StudyConfigError(
                    f"{where}, column 'actions': action {position} ({'+'.join(action) or '-'}) "
                    "is not a legal action of the study's robot (not static-stable, or no leg)"
                )
        if "advances" in row:
            advances = [float(a) for a in row["advances"].split(",")] if row["advances"] else []
            if any(a < 0 for a in advances):
                raise StudyConfigError(f"{where}, column 'advances': a negative advance")
            if not close(math.fsum(advances), row["distance"]):
                raise StudyConfigError(
                    f"{where}, column 'distance': {row['distance']:g} mm is not the sum of its "
                    f"advances ({math.fsum(advances):g} mm)"
                )
        best = optimum.get((row["terrain"], row["m"]))
        stated = row.get("optimal_distance")
        if best is not None and not _missing(stated) and not close(stated, best):
            raise StudyConfigError(
                f"{where}, column 'optimal_distance': {stated:g} mm where the optimal run "
                f"of terrain {row['terrain']!r}, m {row['m']} walked {best:g} mm"
            )
        if best is not None and row["distance"] > best and not close(row["distance"], best):
            raise StudyConfigError(
                f"{where}, column 'distance': {row['distance']:g} mm is beyond the exact optimum "
                f"of its cell ({best:g} mm, terrain {row['terrain']!r}, m {row['m']}): no walk "
                "of the walking model is longer"
            )
    if meta.config:
        _check_the_runs(path, rows, meta)


def _check_the_runs(path: Path, rows: list[dict[str, Any]], meta: StudyMeta) -> None:
    """Every row a run of the study, and every run of it a row."""
    terrains, evaluators, actions = set(meta.terrains), set(meta.evaluators), set(meta.actions)
    runs = meta.runs or 1
    for number, row in enumerate(rows, start=1):
        where = f"{path}: row {number}"
        for column, known, what in (
            ("terrain", terrains, "terrains"),
            ("evaluator", evaluators, "evaluators"),
            ("m", actions, "m values (actions)"),
        ):
            if known and row[column] not in known:
                raise StudyConfigError(
                    f"{where}, column {column!r}: {row[column]!r} is not one of the study's "
                    f"{what} in study.json"
                )
        deterministic = bool((meta.specs.get(row["evaluator"]) or {}).get("deterministic"))
        most = 1 if deterministic else runs
        if not 0 <= row["run"] < most:
            raise StudyConfigError(
                f"{where}, column 'run': {row['run']} is not a run of the study (runs 0 to "
                f"{most - 1} of {row['evaluator']!r} in study.json)"
            )
    if not (terrains and evaluators and actions and meta.specs):
        return
    have = {(r["terrain"], r["evaluator"], r["m"], r["run"]) for r in rows}
    for terrain in meta.terrains:
        for evaluator in meta.evaluators:
            spec = meta.specs.get(evaluator) or {}
            for m in meta.actions:
                for run in range(1 if spec.get("deterministic") else runs):
                    if (terrain, evaluator, m, run) not in have:
                        raise StudyConfigError(
                            f"{path}: no row for the run of terrain {terrain!r}, evaluator "
                            f"{evaluator!r}, m {m}, run {run} that study.json plans (a row "
                            "deleted?); run the study again to rebuild results.csv"
                        )


#: The columns of a row that its run file records, by the run file's member.
_RECORDED = ("seed", "cycles", "cycles_to_max", "stopped_at", *COUNT_COLUMNS, "violations")


RunKey = tuple[str, str, int, int]


def check_rows_against_runs(folder: Path, path: Path, frame: Any) -> dict[RunKey, RunRecord]:
    """Refuse a results table whose rows are not what their run files record (each run file
    read once, without following links, bounded, checked as a whole run of its row: key,
    terrain, evaluator, m and run).

    Returns every run file read, as its record, by ``(terrain, evaluator, m, run)``.

    Raises
    ------
    StudyConfigError
        ``path: row N ...: what is wrong`` (one line), or the run file's own line.
    """
    from planner.actions import format_actions
    from planner.study.tasks import run_filename

    read: dict[RunKey, RunRecord] = {}
    for number, row in enumerate(_rows(frame), start=1):
        key = f"{row['terrain']}/{row['evaluator']}/m{row['m']}/r{row['run']}"
        relative = f"runs/{run_filename(key)}"
        where = f"{path}: row {number}"
        record, why = load_json(folder, relative)
        expected = {name: row[name] for name in ("terrain", "evaluator", "m", "run")}
        wrong = why if record is None else check_run(record, {"key": key, **expected})
        if wrong is not None:
            raise StudyConfigError(
                f"{where} (the run {key}): its run file {folder / relative} is no whole run "
                f"({wrong}); run the study again"
            )
        result: Mapping[str, Any] = record["result"]
        if not close(float(result["distance"]), row["distance"]):
            raise StudyConfigError(
                f"{where}, column 'distance': {row['distance']:g} mm where its run file records "
                f"{float(result['distance']):g} mm"
            )
        if format_actions(result["actions"]) != row["actions"]:
            raise StudyConfigError(
                f"{where}, column 'actions': not the actions its run file records"
            )
        if "advances" in row:
            recorded = ",".join(repr(float(a)) for a in result["advances"])
            if recorded != row["advances"]:
                raise StudyConfigError(
                    f"{where}, column 'advances': not the advances its run file records"
                )
        for column in _RECORDED:
            if column not in row:
                continue
            stated = None if _missing(row[column]) else row[column]
            if stated != result.get(column):
                raise StudyConfigError(
                    f"{where}, column {column!r}: {stated!r} where its run file records "
                    f"{result.get(column)!r}"
                )
        # made a record now: its tuples leave the garbage collector's lists, where a folder's
        # thousands of JSON lists kept until the report needs them made every collection slower
        read[row["terrain"], row["evaluator"], int(row["m"]), int(row["run"])] = RunRecord.checked(
            record
        )
    return read
