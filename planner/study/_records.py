"""What a study folder may hold, checked as it is read: results rows, run records, study.json.

A study folder is input like any other (``docs/security.md``): it may have been copied between
machines, edited by hand or damaged. :mod:`planner.study.results` reads it only through these
checks, so a table or a record that is not what a study writes is one
:class:`~terrainkit.errors.StudyConfigError` naming the file, the row or member and what is
wrong — never a traceback in the code that uses it.

A little over 500 lines: every member check of every file the folder holds (results rows,
complexity rows, run records with their walks, study.json, the terrain copies' member) stays
in one place, so that what a study writes and what it accepts back read side by side.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from terrainkit._csv_cells import restore
from terrainkit.errors import StudyConfigError

__all__ = [
    "COMPLEXITY_COLUMNS",
    "COUNT_COLUMNS",
    "RESULT_COLUMNS",
    "STOP_COLUMNS",
    "TIMING_COLUMNS",
    "check_copy",
    "check_meta",
    "check_rows",
    "check_run",
    "parse_cells",
    "parse_column",
    "parse_count",
    "parse_float",
    "read_cells",
    "refuse_cells",
]

#: Whole numbers in a results table or a run record: at most this (a seed is a uint32; no count,
#: m, run or cycle of a study within its limits comes near it).
MAX_WHOLE = 2**63 - 1
#: A distance or an advance beyond this many mm is no walk (coordinates are bounded by 1e9 mm).
MAX_DISTANCE = 1e15
#: The types of the numbers json reads (a learning curve is checked by these at once).
_NUMBER_TYPES = frozenset({int, float})

#: Columns of ``results.csv`` that are results: identical whichever executor ran the study.
RESULT_COLUMNS: tuple[str, ...] = (
    "terrain",
    "evaluator",
    "m",
    "run",
    "seed",
    "distance",
    "optimal_distance",
    "cycles",
    "cycles_to_max",
    "small_left",
    "large_left",
    "small_right",
    "large_right",
    "impassable_left",
    "impassable_right",
    "violations",
    "actions",
    "advances",
    "stopped_at",
    "stop_reason",
)
#: The columns a study folder of format 1 lacks (its walks all had m actions: a stuck one
#: could not be stored).
STOP_COLUMNS: tuple[str, ...] = ("stopped_at", "stop_reason")
#: Columns of ``results.csv`` that measure the machine, not the study; they differ between runs.
TIMING_COLUMNS: tuple[str, ...] = ("wall_s",)
#: The obstacle counts of a run's classification at its distance (columns of ``results.csv``).
COUNT_COLUMNS: tuple[str, ...] = (
    "small_left",
    "large_left",
    "small_right",
    "large_right",
    "impassable_left",
    "impassable_right",
)
#: The columns of ``complexity.csv`` before the measures (``terrainkit.complexity.MEASURES``).
COMPLEXITY_COLUMNS: tuple[str, ...] = ("terrain", "m", "section", "flat_distance")
_INT_COLUMNS = ("m", "run", "seed", *COUNT_COLUMNS, "violations")
_OPTIONAL_INT_COLUMNS = ("cycles", "cycles_to_max", "stopped_at")
#: What a results table needs to be read at all; the other result columns are checked after
#: these columns' cells, so that a message names the first thing wrong.
_REQUIRED_COLUMNS = ("terrain", "evaluator", "m", "run", "distance", "cycles_to_max", "actions")
_TEXT_COLUMNS = ("terrain", "evaluator", "actions", "advances", "stop_reason")


def parse_count(text: str, *, low: int = 0) -> int:
    """A whole number ``>= low`` written as a results table writes it (``"3"``).

    Raises
    ------
    ValueError
        ``text`` is not such a number; the message says what it is instead.
    """
    cleaned = text.strip()
    if cleaned.endswith(".0"):  # pandas writes a whole float column so; its value is whole
        cleaned = cleaned[:-2]
    if not cleaned.lstrip("+-").isdigit() or len(cleaned) > 20:
        raise ValueError("not a whole number")
    value = int(cleaned)
    if not low <= value <= MAX_WHOLE:
        raise ValueError(f"out of range [{low}, {MAX_WHOLE}]")
    return value


def parse_float(text: str, *, signed: bool = True) -> float:
    """A finite number of mm (or seconds, ``signed=False``: ``>= 0``) of magnitude at most
    :data:`MAX_DISTANCE`.

    Raises
    ------
    ValueError
        ``text`` is not such a number.
    """
    try:
        value = float(text)
    except ValueError:
        raise ValueError("not a number") from None
    if not math.isfinite(value):
        raise ValueError("not finite")
    if not (-MAX_DISTANCE if signed else 0) <= value <= MAX_DISTANCE:
        low = f"-{MAX_DISTANCE:g}" if signed else "0"
        raise ValueError(f"out of range [{low}, {MAX_DISTANCE:g}]")
    return value


# --------------------------------------------------------------------------------------------
# Run records (runs/*.json)


def _whole(value: Any, low: int = 0) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and low <= value <= MAX_WHOLE


def _finite(value: Any, *, signed: bool = True) -> bool:
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and (-MAX_DISTANCE if signed else 0) <= value <= MAX_DISTANCE
    )


_RUN_WHOLE = (
    ("m", 1),
    ("run", 0),
    ("seed", 0),
    ("small_left", 0),
    ("large_left", 0),
    ("small_right", 0),
    ("large_right", 0),
    ("impassable_left", 0),
    ("impassable_right", 0),
    ("violations", 0),
)


def check_run(record: Any, expected: Mapping[str, Any] | None = None) -> str | None:
    """What is wrong with a run record (``runs/<key>.json``), or None when it is a whole run.

    ``expected`` (``key``, ``config_hash``, ``terrain``, ``evaluator``, ``m``, ``run``, ``seed``)
    are values the record must carry: the task it is stored for.
    """
    from planner.actions import parse_action

    if not isinstance(record, Mapping):
        return f"not a JSON object but {type(record).__name__}"
    for member in ("key", "config_hash"):
        if not isinstance(record.get(member), str):
            return f"{member}: missing or not a string"
    result, timing = record.get("result"), record.get("timing")
    if not isinstance(result, Mapping):
        return "result: missing or not an object"
    if not isinstance(timing, Mapping) or not _finite(timing.get("wall_s"), signed=False):
        return "timing.wall_s: missing or not a finite number of seconds >= 0"
    for member in ("terrain", "evaluator"):
        if not isinstance(result.get(member), str) or not result[member]:
            return f"result.{member}: missing or not a name"
    for member, low in _RUN_WHOLE:
        if not _whole(result.get(member), low):
            return f"result.{member}: missing or not a whole number >= {low}"
    if not _finite(result.get("distance")):
        return "result.distance: missing or not a finite number of mm"
    cycles, to_max = result.get("cycles"), result.get("cycles_to_max")
    if cycles is not None and not _whole(cycles):
        return "result.cycles: not a whole number >= 0 (or null)"
    if to_max is not None and not (_whole(to_max) and (cycles is None or to_max <= cycles)):
        return "result.cycles_to_max: not a whole number in [0, cycles] (or null)"
    actions, advances = result.get("actions"), result.get("advances")
    stopped_at, reason = result.get("stopped_at"), result.get("stop_reason")
    if stopped_at is None:
        if not isinstance(actions, list) or len(actions) != result["m"]:
            return (
                "result.actions: missing or not a list of m actions (and no stopped_at: "
                "not a stuck walk)"
            )
        if reason is not None:
            return "result.stop_reason: a reason where the walk has all m actions"
    else:
        if not _whole(stopped_at) or stopped_at >= result["m"]:
            return "result.stopped_at: not a whole number in [0, m) (or null)"
        if not isinstance(actions, list) or len(actions) != stopped_at:
            return f"result.actions: missing or not a list of stopped_at = {stopped_at} actions"
        if not isinstance(reason, str) or not reason:
            return "result.stop_reason: missing or not a sentence where the walk stopped early"
        blockage = result.get("blockage")
        if blockage is not None and not isinstance(blockage, Mapping):
            return "result.blockage: not an object (or null)"
    for position, action in enumerate(actions, start=1):
        if not isinstance(action, list) or not all(isinstance(leg, str) for leg in action):
            return f"result.actions[{position}]: not a list of leg names"
        try:
            if action:
                parse_action("+".join(action), position=position)
        except ValueError as exc:
            return f"result.actions: {exc}"
    if not isinstance(advances, list) or len(advances) != len(actions):
        return "result.advances: missing or not one number per action"
    if not all(_finite(a) for a in advances):
        return "result.advances: not all finite numbers of mm"
    curve = result.get("learning_curve")
    # run-length pairs [distance, cycles]: JSON's numbers are exactly int or float, checked by
    # their types at once (hundreds per run)
    if curve is not None and not _pairs(curve):
        return (
            "result.learning_curve: not {distance: [numbers], cycles: [whole numbers >= 1]} of "
            "one length (or null)"
        )
    wrong = _check_walk(result, len(actions))
    if wrong is not None:
        return wrong
    available = result.get("available")
    if available is not None and not (
        isinstance(available, list)
        and len(available) == len(actions) + 1
        and set(map(type, available)) <= {int}
        and min(available) >= 0
    ):
        return "result.available: not one whole number >= 0 per state of the walk (or null)"
    for member, value in (expected or {}).items():
        found = record.get(member) if member in ("key", "config_hash") else result.get(member)
        if found != value:
            return f"{member}: {found!r} where this study's run has {value!r}"
    return None


def _all_finite(values: list[Any]) -> bool:
    """Every value a finite number of mm (:func:`_finite`), checked at C speed: a study has
    thousands of run files of a hundred footholds each."""
    if not values:
        return True
    if not set(map(type, values)) <= _NUMBER_TYPES:
        return False
    try:
        total = math.fsum(values)
    except OverflowError:
        return False
    return math.isfinite(total) and min(values) >= -MAX_DISTANCE and max(values) <= MAX_DISTANCE


def _pairs(curve: Any) -> bool:
    """A run-length learning curve: ``{"distance": [numbers], "cycles": [whole numbers >= 1]}``
    of one length."""
    if not isinstance(curve, dict) or set(curve) != {"distance", "cycles"}:
        return False
    values, counts = curve["distance"], curve["cycles"]
    return (
        isinstance(values, list)
        and isinstance(counts, list)
        and len(values) == len(counts)
        and set(map(type, values)) <= _NUMBER_TYPES
        and set(map(type, counts)) <= {int}
        and (not counts or min(counts) >= 1)
    )


def _check_walk(result: Mapping[str, Any], done: int) -> str | None:
    """What is wrong with a run's recorded walk (format 3: ``trunk``, ``feet``, ``crossings``,
    or ``walk_error`` alone when the walking model cannot take the evaluator's walk)."""
    trunk, feet, crossings = result.get("trunk"), result.get("feet"), result.get("crossings")
    error = result.get("walk_error")
    if error is not None:  # a walk the walking model cannot take: stored without it
        if not isinstance(error, str) or not error:
            return "result.walk_error: not a sentence (or null)"
        if trunk is not None or feet is not None or crossings is not None:
            return "result.walk_error: beside a recorded walk"
        return None
    if not isinstance(trunk, list) or len(trunk) != done + 1 or not _all_finite(trunk):
        return "result.trunk: missing or not one finite number of mm per action and the start"
    if not isinstance(feet, list) or len(feet) != done + 1:
        return "result.feet: missing or not six footholds per action and the start"
    for k, six in enumerate(feet):
        if not isinstance(six, list) or len(six) != 6 or not _all_finite(six):
            return f"result.feet[{k}]: not six finite numbers of mm"
    if not isinstance(crossings, list):
        return "result.crossings: missing or not a list"
    for k, c in enumerate(crossings):
        if not (
            isinstance(c, list)
            and len(c) == 9
            and c[0] in ("left", "right")
            and isinstance(c[1], str)
            and isinstance(c[2], list)
            and all(isinstance(i, str) for i in c[2])
            and _finite(c[3])
            and _finite(c[4])
            and isinstance(c[5], bool)
            and isinstance(c[6], str)
            and c[6][:1] == ("L" if c[0] == "left" else "R")
            and _finite(c[7])
            and ((c[8] is None) if not c[5] else (_whole(c[8], 1) and c[8] <= done))
        ):
            return (
                f"result.crossings[{k}]: not [side, class, ids, u_start, u_end, crossed, leg, "
                "foot_u, action]"
            )
    return None


# --------------------------------------------------------------------------------------------
# study.json

#: The members of ``study.json`` that the report and the study read, with what each must be
#: (members may be missing: a folder of an older study, or a bare one).
_Check = Callable[[Any], bool]


def _is(kind: type | tuple[type, ...]) -> _Check:
    return lambda value: isinstance(value, kind) and not isinstance(value, bool)


def _optional(check: _Check) -> _Check:
    return lambda value: value is None or check(value)


def _list_of(check: _Check) -> _Check:
    return lambda value: isinstance(value, list) and all(check(v) for v in value)


def _map_of(check: _Check) -> _Check:
    return lambda value: isinstance(value, dict) and all(check(v) for v in value.values())


def _object(members: Mapping[str, tuple[_Check, str]]) -> _Check:
    return lambda value: isinstance(value, dict) and _first_wrong(value, members, "") is None


_boolean: _Check = lambda value: isinstance(value, bool)  # noqa: E731
_text = _is(str)
_whole_check: _Check = lambda value: _whole(value)  # noqa: E731

_SPEC = {
    "deterministic": (_boolean, "true or false"),
    "learner": (_boolean, "true or false"),
    "parameters": (_is(dict), "an object"),
    "description": (_text, "a string"),
    "evaluator": (_text, "a name"),
}
_TERRAIN_ENTRY = {"name": (_text, "a name"), "sha256": (_text, "a string")}
_CONFIG = {
    "name": (_text, "a string"),
    "terrains": (
        _list_of(lambda t: _object(_TERRAIN_ENTRY)(t) and isinstance(t.get("name"), str)),
        "a list of {name, sha256} objects",
    ),
    "robot": (_optional(_is(dict)), "a robot record (an object) or null"),
    "actions": (_list_of(lambda v: _whole(v, 1)), "a list of whole numbers >= 1"),
    "runs": (lambda v: _whole(v, 1), "a whole number >= 1"),
    "cycles": (_optional(lambda v: _whole(v, 1)), "a whole number >= 1 or null"),
    "evaluators": (_list_of(_text), "a list of names"),
    "seed": (_whole_check, "a whole number >= 0"),
    "params": (_map_of(_is(dict)), "an object of parameter objects"),
    "effective_params": (_map_of(_is(dict)), "an object of parameter objects"),
}
_META = {
    "config_hash": (_text, "a string"),
    "study_file": (_text, "a string"),
    "created": (_text, "a string"),
    "tasks": (_whole_check, "a whole number >= 0"),
    "config": (_is(dict), "an object"),
    "specs": (_map_of(_object(_SPEC)), "an object of evaluator specs"),
    "seeds": (_object({"base": (_whole_check, "a whole number"), "derivation": (_text, "")}), ""),
    "versions": (_map_of(_text), "an object of version strings"),
    "files": (_list_of(_text), "a list of relative paths"),
    "written": (_map_of(_text), "an object of SHA-256 digests by relative path"),
}


def _first_wrong(
    value: Mapping[str, Any], members: Mapping[str, tuple[_Check, str]], prefix: str
) -> str | None:
    for member, (check, wanted) in members.items():
        if member in value and not check(value[member]):
            return f"{prefix}{member}: must be {wanted or 'as a study writes it'}"
    return None


def check_meta(meta: Any) -> str | None:
    """What is wrong with the content of ``study.json``, or None when a study could have
    written it (members may be missing; those present have the types a study writes)."""
    if not isinstance(meta, dict):
        return f"not a JSON object but {type(meta).__name__}"
    wrong = _first_wrong(meta, _META, "")
    if wrong is None and isinstance(meta.get("config"), dict):
        wrong = _first_wrong(meta["config"], _CONFIG, "config.")
    return wrong


# --------------------------------------------------------------------------------------------
# Tables (results.csv, complexity.csv) and classified copies


def read_cells(path: Path, what: str, raw: bytes) -> Any:
    """Every cell of a CSV file (``raw``, the bytes of ``path``) as text."""
    import io

    import pandas as pd

    try:
        cells = pd.read_csv(io.BytesIO(raw), dtype=str, keep_default_na=False, na_filter=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise StudyConfigError(f"{path}: not {what} ({reason})") from None
    except (OSError, ValueError) as exc:
        raise StudyConfigError(f"{path}: not {what} ({exc})") from None
    duplicated = [str(c) for c in cells.columns[cells.columns.duplicated()]]
    if duplicated or any(str(c).startswith("Unnamed: ") for c in cells.columns):
        raise StudyConfigError(f"{path}: not {what} (a column without a name or twice named)")
    return cells


def parse_column(path: Path, cells: Any, column: str) -> Any:
    """One column of a results table, parsed and checked cell by cell."""
    import pandas as pd

    texts = cells[column]
    if column in _TEXT_COLUMNS or column not in (*RESULT_COLUMNS, *TIMING_COLUMNS):
        values = texts.map(restore)
        if column in ("terrain", "evaluator"):
            refuse_cells(path, column, values, lambda v: v != "", "names")
        return values
    if column in _INT_COLUMNS:
        low = 1 if column == "m" else 0
        return pd.Series(
            parse_cells(path, column, texts, lambda t: parse_count(t, low=low), "integers"),
            index=texts.index,
            dtype="int64",
        )
    if column in _OPTIONAL_INT_COLUMNS:
        values = parse_cells(
            path, column, texts, lambda t: None if t == "" else parse_count(t), "integers"
        )
        return pd.Series(values, index=texts.index, dtype="Int64")
    # distance, optimal_distance, wall_s: numbers (optimal_distance and wall_s may be empty)
    optional = column != "distance"
    signed = column != "wall_s"

    def number(text: str) -> float:
        return math.nan if optional and text == "" else parse_float(text, signed=signed)

    return pd.Series(
        parse_cells(path, column, texts, number, "finite numbers"),
        index=texts.index,
        dtype="float64",
    )


def parse_cells(path: Path, column: str, texts: Any, parse: Callable, what: str) -> list[Any]:
    values = []
    for row, text in enumerate(texts, start=1):
        try:
            values.append(parse(text))
        except ValueError as exc:
            raise StudyConfigError(
                f"{path}: column {column!r} is not {what}: row {row} holds {text!r} ({exc})"
            ) from None
    return values


def refuse_cells(path: Path, column: str, values: Any, ok: Callable, what: str) -> None:
    for row, value in enumerate(values, start=1):
        if not ok(value):
            raise StudyConfigError(
                f"{path}: column {column!r} is not {what}: row {row} holds {value!r}"
            )


def check_rows(path: Path, frame: Any) -> None:
    """What holds between the cells of a row: actions and advances per m (per ``stopped_at``
    for a stuck walk, with its reason), cycles, unique runs."""
    from planner.actions import parse_actions

    seen: dict[tuple[Any, ...], int] = {}
    columns = list(frame.columns)
    for row, values in enumerate(frame.itertuples(index=False, name=None), start=1):
        cell = dict(zip(columns, values, strict=True))
        where = f"{path}: row {row}"
        stopped_at = cell.get("stopped_at")
        stopped = stopped_at is not None and not _missing(stopped_at)
        try:
            # a walk stuck where it started has no actions: an empty cell
            empty = stopped and stopped_at == 0 and cell["actions"] == ""
            actions = [] if empty else parse_actions(cell["actions"])
        except ValueError as exc:
            raise StudyConfigError(f"{where}, column 'actions': {exc}") from None
        reason = cell.get("stop_reason")
        if stopped:
            if stopped_at >= cell["m"]:
                raise StudyConfigError(
                    f"{where}, column 'stopped_at': {stopped_at} is not below m ({cell['m']})"
                )
            if not reason:
                raise StudyConfigError(
                    f"{where}, column 'stop_reason': empty where the walk stopped at action "
                    f"{stopped_at}"
                )
        elif reason:
            raise StudyConfigError(
                f"{where}, column 'stop_reason': a reason where stopped_at is empty"
            )
        wanted, what = (stopped_at, "stopped_at") if stopped else (cell["m"], "m")
        if len(actions) != wanted:
            raise StudyConfigError(
                f"{where}, column 'actions': {len(actions)} actions where {what} is {wanted}"
            )
        if "advances" in cell:
            parts = cell["advances"].split(",") if cell["advances"] else []
            try:
                [parse_float(p) for p in parts]
            except ValueError as exc:
                raise StudyConfigError(f"{where}, column 'advances': {exc}") from None
            if len(parts) != wanted:
                raise StudyConfigError(
                    f"{where}, column 'advances': {len(parts)} advances where {what} is {wanted}"
                )
        cycles, to_max = cell.get("cycles"), cell["cycles_to_max"]
        if cycles is not None and not _missing(cycles) and not _missing(to_max) and to_max > cycles:
            raise StudyConfigError(
                f"{where}, column 'cycles_to_max': {to_max} is more than its cycles ({cycles})"
            )
        key = (cell["terrain"], cell["evaluator"], cell["m"], cell["run"])
        if key in seen:
            raise StudyConfigError(
                f"{where}: repeats the run of row {seen[key]} (terrain {key[0]!r}, evaluator "
                f"{key[1]!r}, m {key[2]}, run {key[3]})"
            )
        seen[key] = row


def _missing(value: Any) -> bool:
    import pandas as pd

    return value is None or value is pd.NA or (isinstance(value, float) and math.isnan(value))


def check_copy(member: Any) -> str | None:
    if member is None:
        return None
    if not isinstance(member, dict):
        return "must be an object"
    distance = member.get("distance")
    if distance is not None and not (
        isinstance(distance, int | float)
        and not isinstance(distance, bool)
        and math.isfinite(distance)
    ):
        return "distance: must be a finite number"
    counts = member.get("counts")
    if counts is not None and not (
        isinstance(counts, dict)
        and all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in counts.values())
    ):
        return "counts: must be an object of whole numbers"
    if not isinstance(member.get("robot", {}), dict):
        return "robot: must be a robot record"
    return None
