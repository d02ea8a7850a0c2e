"""THE study folder: the one module that writes and reads what a study leaves on disk.

A study's output folder holds:

- ``study.json``: the normalised study, its config hash, the evaluators' specs, seeds, versions,
  date (:func:`read_meta`);
- ``terrains/<name>.geojson``: each terrain classified at its default distance (class and side of
  every obstacle, both lanes, the start), so that a report can draw it without the terrain files
  (:func:`read_terrains`);
- ``terrains/generated/<name>.geojson``: the bytes of each generated terrain, as the study read
  them (what ``terrainkit generate`` writes for the set's definition);
- ``runs/<key>.json``: each finished run on its own, written atomically when it arrives;
- ``results.csv``: one tidy row per run, assembled from the run files at the end
  (:func:`read_results`);
- ``complexity.csv``: one row per terrain × m, the complexity measures of the section a walk of
  m actions sweeps on flat ground (:func:`write_complexity`, :func:`read_complexity`).

Actions are written in the syntax of ``plan --actions`` (:func:`planner.actions.format_actions`).

The folder is input like any other: what is read is checked cell by cell and member by member
(:mod:`planner.study._records`), and one error names the file, row or member and what is wrong.
A folder has one writer at a time (:func:`lock`); ``--force`` removes only what the folder's
``study.json`` records as written by its study. CSV text cells are neutralised against formula
injection when written and restored when read; every JSON file is RFC 8259 (non-finite -> null).
The module is over 500 lines because it is the one owner of the folder's layout, both ways.

:mod:`planner.study.run` writes through :func:`lock`, :func:`prepare`, :func:`store_run` and
:func:`write_results`; ``reports`` reads through :func:`read_meta`, :func:`read_results`,
:func:`read_terrains` (as GeoJSON), :func:`read_terrain` (as a terrain, by the core's reader),
:func:`read_complexity` and :func:`read_robot`. Nothing else opens these files.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import json
import math
import os
import platform
import re
import stat
from collections.abc import Callable, Iterable, Iterator, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from planner.actions import format_actions
from planner.study._records import (
    _OPTIONAL_INT_COLUMNS,
    _REQUIRED_COLUMNS,
    COMPLEXITY_COLUMNS,
    COUNT_COLUMNS,
    RESULT_COLUMNS,
    STOP_COLUMNS,
    TIMING_COLUMNS,
    check_copy,
    check_meta,
    check_rows,
    check_run,
    parse_cells,
    parse_column,
    parse_count,
    read_cells,
    refuse_cells,
)
from planner.study.config import OPTIMUM
from planner.study.tasks import FORMAT_VERSION, SEED_DERIVATION, StudyPlan, Task
from terrainkit._csv_cells import neutralise_frame, restore
from terrainkit._io import plain_json, write_atomic
from terrainkit.errors import OutputError, StudyConfigError, TerrainkitError
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = [
    "COMPLEXITY_COLUMNS",
    "COUNT_COLUMNS",
    "LOCK_NAME",
    "RESULT_COLUMNS",
    "STUDY_PACKAGES",
    "TIMING_COLUMNS",
    "classified_geojson",
    "is_study_file",
    "lock",
    "prepare",
    "read_complexity",
    "read_meta",
    "read_results",
    "read_robot",
    "read_terrain",
    "read_terrains",
    "robot_from_record",
    "store_run",
    "stored_keys",
    "versions",
    "write_complexity",
    "write_results",
]

#: Packages whose versions ``study.json`` records: the ones a study's results depend on.
STUDY_PACKAGES: tuple[str, ...] = (
    "terrainkit",
    "numpy",
    "scipy",
    "shapely",
    "pandas",
    "distributed",
)

#: The lock file of a study folder (:func:`lock`): one writer at a time.
LOCK_NAME = ".terrainkit.lock"
#: Files of a study folder besides ``runs/`` and ``terrains/`` (all written by the study).
_OWN_FILES = ("study.json", "results.csv", "complexity.csv")
#: The file names a study gives its classified and generated terrain copies.
_TERRAIN_FILE = re.compile(r"terrains/(generated/)?[^/]+\.geojson")
_RUN_FILE = re.compile(r"[A-Za-z0-9._-]+-[0-9a-f]{8}\.json")


# --------------------------------------------------------------------------------------------
# One writer at a time


@contextlib.contextmanager
def lock(out: Path) -> Iterator[None]:
    """Hold the study folder ``out`` (created if missing) for this process while in the block.

    The lock is an ``flock`` on ``OUT/.terrainkit.lock``, which holds the pid of its holder; the
    kernel drops it when the holder ends in any way (``kill -9`` included), so a stale lock
    never needs removing. Without ``fcntl`` (Windows) there is no lock.

    Raises
    ------
    StudyConfigError
        Another process holds the folder; the message names its pid.
    OutputError
        ``out`` cannot be made a folder.
    """
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        reason = (
            "is not a folder"
            if isinstance(exc, FileExistsError | NotADirectoryError)
            else (f"cannot write: {exc.strerror or exc}")
        )
        raise OutputError(f"{out}: {reason}") from None
    try:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows
            fcntl = None
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
                raise StudyConfigError(
                    f"{out}: another study is writing into this folder (pid {holder}); wait "
                    "for it to end, or write to another folder with -o"
                ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        yield
    finally:
        os.close(fd)  # closing the file releases the flock


# --------------------------------------------------------------------------------------------
# Writing


def _terrain_files(plan: StudyPlan) -> list[str]:
    files = []
    for terrain in plan.terrains:
        if terrain.generated is not None:
            files.append(f"terrains/generated/{terrain.name}.geojson")
        files.append(f"terrains/{terrain.name}.geojson")
    return files


def _inputs(plan: StudyPlan) -> list[Path]:
    paths = [Path(plan.study.source), *plan.study.terrains]
    if plan.study.robot is not None:
        paths.append(plan.study.robot)
    return [p.resolve() for p in paths if p.exists()]


def prepare(out: Path, plan: StudyPlan, force: bool) -> None:
    """Make ``out`` the folder of ``plan``: check or write ``study.json`` and the terrains.

    Call it holding :func:`lock`. A folder of this study (same config hash) is resumed; another
    study's folder is refused, or with ``force`` cleared of the files its ``study.json`` records
    as written by it (and of its run files), nothing else. A new study never writes over a file
    it did not write: a file in its way is refused, even with ``force``.

    Raises
    ------
    StudyConfigError
        ``out`` holds another study's results (config hash), or is a non-empty folder that is no
        study folder, and ``force`` is false; one of the study's inputs lies where the study
        writes; a file the study would write is in the way.
    OutputError
        A file of the folder is a folder or a special file.
    """
    for path in _inputs(plan):
        if is_study_file(out, path):
            raise StudyConfigError(
                f"{path}: is an input of this study inside its output folder {out}, where the "
                "study writes; move it, or write to another folder with -o"
            )
    meta_path = out / "study.json"
    resume = False
    if meta_path.is_file():
        meta = _json_or_none(meta_path)
        old_hash = meta.get("config_hash") if isinstance(meta, dict) else None
        resume = old_hash == plan.config_hash
        old_format = _format_of(meta)
        if not resume and not force and old_format is not None and old_format < FORMAT_VERSION:
            raise StudyConfigError(
                f"{out}: a study folder of format {old_format}, from an older terrainkit "
                f"(this one writes format {FORMAT_VERSION}: stuck walks are stored as results); "
                "use --force to run the study again there, or write to a new folder with -o"
            )
        if not resume:
            if not force:
                what = (
                    f"config hash {old_hash[:12]}"
                    if isinstance(old_hash, str)
                    else "its study.json is damaged"
                )
                raise StudyConfigError(
                    f"{out}: holds results of a different study ({what}, this study "
                    f"{plan.config_hash[:12]}): the study file, a terrain or the robot changed. "
                    "Use --force to discard the old results, or write to a new folder with -o."
                )
            _clear(out, meta)
    elif any(p.name != LOCK_NAME for p in out.iterdir()) and not force:
        raise StudyConfigError(
            f"{out}: exists, is not empty and is not a study folder (no study.json); "
            "choose a new folder with -o or use --force to write into it"
        )
    for relative in ("runs", "terrains", "terrains/generated"):
        if os.path.lexists(out / relative) and not (out / relative).is_dir():
            raise OutputError(
                f"{out / relative}: is not a folder, where the study keeps its {relative}; "
                "remove it, or write to another folder with -o"
            )
    files = [*_OWN_FILES, *_terrain_files(plan)]
    runs = [f"runs/{task.filename}" for task in plan.tasks]
    for relative in [*files, *runs]:
        path = out / relative
        if not resume and os.path.lexists(path):
            if relative.startswith("runs/") and check_run(_json_or_none(path)) is None:
                continue  # a whole run record: stored_keys decides whether it is this study's
            raise StudyConfigError(
                f"{path}: is in the way of the study's own file and was not written by a "
                "study here; move it, or write to another folder with -o"
            )
        _regular_or_missing(path)
    if not resume:
        write_atomic(meta_path, _dumps(_meta(plan, files), indent=2, sort_keys=True))
    for terrain in plan.terrains:
        if terrain.generated is not None:
            written = out / "terrains" / "generated" / f"{terrain.name}.geojson"
            if not written.is_file():
                write_atomic(written, terrain.content)
        target = out / "terrains" / f"{terrain.name}.geojson"
        if not target.is_file():
            document = classified_geojson(plan.parsed[terrain.name], plan.robot)
            write_atomic(target, _dumps(document, separators=(",", ":")))


def _format_of(meta: Any) -> int | None:
    """The folder format a ``study.json`` records (``config.format``), or ``None``."""
    config = meta.get("config") if isinstance(meta, dict) else None
    found = config.get("format") if isinstance(config, dict) else None
    return found if isinstance(found, int) and not isinstance(found, bool) else None


def _dumps(value: Any, **options: Any) -> str:
    """RFC 8259 JSON (a non-finite number is null, never NaN or Infinity), one line ending."""
    return _dumps_plain(value, **options)[0]


def _dumps_plain(value: Any, **options: Any) -> tuple[str, bool]:
    """:func:`_dumps` of ``value``, and whether ``value`` was plain JSON data as it stood.

    A run's record is plain JSON data already (the worker builds it of Python numbers and
    strings): json's C encoder writes it as it stands, the same text that walking it through
    plain_json first gives, at a fraction of the cost.
    """
    try:
        return json.dumps(value, allow_nan=False, **options) + "\n", True
    except (TypeError, ValueError):  # NumPy scalars, pandas' NA, non-finite numbers
        return json.dumps(plain_json(value), allow_nan=False, **options) + "\n", False


def _regular_or_missing(path: Path) -> None:
    try:
        mode = path.lstat().st_mode
    except FileNotFoundError:
        return
    except OSError as exc:
        raise OutputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise OutputError(
            f"{path}: is {kind}, where the study keeps a file of its own; remove it, or write "
            "to another folder with -o"
        )


def _json_or_none(path: Path) -> Any:
    try:
        return json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, ValueError, RecursionError):
        return None


def _meta(plan: StudyPlan, files: list[str]) -> dict[str, Any]:
    return {
        "config_hash": plan.config_hash,
        "study_file": plan.study.source,
        "config": plan.config,
        "specs": {
            name: {
                "evaluator": plan.study.base(name),  # the registered evaluator a variant runs
                "deterministic": bool(spec.deterministic),
                "learner": bool(spec.learner),
                "parameters": plain_json(
                    dict(getattr(spec, "parameters", {}) or {}), nonfinite="repr"
                ),
                "description": str(getattr(spec, "description", "")),
            }
            for name, spec in plan.specs.items()
        },
        "seeds": {"base": plan.study.seed, "derivation": SEED_DERIVATION},
        "tasks": len(plan.tasks),
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "versions": versions(),
        # what --force may remove: the files this study writes (its run files carry its hash)
        "files": files,
    }


def _clear(out: Path, meta: Any) -> None:
    """Remove what the study of ``meta`` (old ``study.json``) wrote, and nothing else.

    Its files are those it recorded (``files``; a study folder from before that record: its
    own files and its terrains' copies by name), each of which must be a name a study gives
    its files, so a tampered record cannot remove anything else; its runs are the run files
    carrying its config hash.
    """
    meta = meta if isinstance(meta, dict) else {}
    recorded = meta.get("files")
    if not isinstance(recorded, list):  # a folder written before studies recorded their files
        config = meta.get("config") if isinstance(meta.get("config"), dict) else {}
        entries = config.get("terrains") if isinstance(config.get("terrains"), list) else []
        names = [
            e["name"] for e in entries if isinstance(e, dict) and isinstance(e.get("name"), str)
        ]
        recorded = [*_OWN_FILES]
        for name in names:
            recorded += [f"terrains/{name}.geojson", f"terrains/generated/{name}.geojson"]
    for relative in recorded:
        if isinstance(relative, str) and (
            relative in _OWN_FILES
            or (_TERRAIN_FILE.fullmatch(relative) and ".." not in relative.split("/"))
        ):
            path = out / relative
            if path.is_symlink() or path.is_file():
                path.unlink()
    (out / "study.json").unlink(missing_ok=True)
    old_hash = meta.get("config_hash")
    runs_dir = out / "runs"
    if isinstance(old_hash, str) and runs_dir.is_dir() and not runs_dir.is_symlink():
        for path in runs_dir.iterdir():
            if _RUN_FILE.fullmatch(path.name) and path.is_file():
                record = _json_or_none(path)
                if isinstance(record, dict) and record.get("config_hash") == old_hash:
                    path.unlink()
            elif path.name.startswith(".") and path.name.endswith(".tmp"):
                path.unlink(missing_ok=True)  # a write of ours cut short
    for folder_path in (runs_dir, out / "terrains" / "generated", out / "terrains"):
        with contextlib.suppress(OSError):
            folder_path.rmdir()  # only when empty: what is left is not the study's


def stored_keys(out: Path, plan: StudyPlan, warn: Callable[[str], None] | None = None) -> set[str]:
    """Keys of the runs of ``plan`` already stored whole in ``out/runs``.

    A run file that is not a whole record of its run (damaged or edited by hand) is run again
    and replaced, with one ``warn`` line naming it; left-over temporary files of a write cut
    short go (call it holding :func:`lock`: no other process is writing).
    """
    runs_dir = out / "runs"
    stored: set[str] = set()
    if not runs_dir.is_dir():
        return stored
    for task in plan.tasks:
        path = runs_dir / task.filename
        if not path.exists():
            continue
        record = _json_or_none(path)
        expected = {
            "key": task.key,
            "terrain": task.terrain.name,
            "evaluator": task.evaluator,
            "m": task.m,
            "run": task.run,
            "seed": task.seed,
        }
        wrong = "not JSON" if record is None else check_run(record, expected)
        if wrong is None and record.get("config_hash") == plan.config_hash:
            stored.add(task.key)
        elif warn is not None:
            reason = wrong or "config_hash: another study's"
            warn(f"{path}: not a stored run of this study ({reason}); running it again")
    for leftover in runs_dir.glob(".*.tmp"):  # a write cut short by kill -9
        leftover.unlink(missing_ok=True)
    return stored


def store_run(out: Path, task: Task, record: Mapping[str, Any], digest: str) -> bool:
    """Write one finished run (:func:`planner.study.run.execute_task`'s record) atomically.

    RFC 8259 JSON: a non-finite number an evaluator returned is written as null (and the run
    is then refused when read back, so the study names it rather than reporting it). True when
    the record was plain JSON data as it stood, so that reading the file back gives the record
    itself (:func:`write_results` may then take it as it is).
    """
    text, plain = _dumps_plain({"config_hash": digest, **record}, sort_keys=True)
    write_atomic(out / "runs" / task.filename, text)
    return plain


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
            record = _json_or_none(path)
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
    write_atomic(out / "results.csv", frame.to_csv(index=False, lineterminator="\n"))
    return sum(row["stopped_at"] is not None for row in rows)


def write_complexity(out: Path, rows: Iterable[Mapping[str, Any]]) -> None:
    """Write ``out/complexity.csv``: one row per terrain × m (``COMPLEXITY_COLUMNS`` and the
    measures of :data:`terrainkit.complexity.MEASURES`, in that order); text cells neutralised
    as in ``results.csv``."""
    import pandas as pd

    from terrainkit.complexity import MEASURES

    columns = [*COMPLEXITY_COLUMNS, *(measure.name for measure in MEASURES)]
    frame = neutralise_frame(pd.DataFrame(list(rows), columns=columns))
    write_atomic(out / "complexity.csv", frame.to_csv(index=False, lineterminator="\n"))


def is_study_file(out: str | Path, path: str | Path) -> bool:
    """Whether ``path`` is (or would be) one of the files a study keeps in ``out``.

    ``study.json``, ``results.csv``, ``complexity.csv``, the lock, and anything under
    ``runs/`` or ``terrains/``: no command but the study writes there (``report -o`` is
    refused), and no input of a study may lie there.
    """
    folder = Path(out).resolve()
    try:
        relative = Path(path).resolve().relative_to(folder)
    except ValueError:
        return False
    parts = relative.parts
    return bool(parts) and (
        (len(parts) == 1 and parts[0] in (*_OWN_FILES, LOCK_NAME))
        or parts[0] in ("runs", "terrains")
    )


def classified_geojson(terrain: Terrain, robot: Robot) -> dict[str, Any]:
    """The terrain classified at its default distance, as the folder keeps it.

    ``Classification.to_geojson`` (each obstacle's class, side and records per side; both
    lanes), plus the start as a feature and a ``terrainkit`` member with the distance and
    counts. The report draws terrains from this.
    """
    from terrainkit.classify import survey

    measured = survey(terrain, robot)
    distance = float(measured.default_distance)
    description = measured.classify(distance)
    document = description.to_geojson()
    features = [
        f for f in document["features"] if (f.get("properties") or {}).get("kind") != "start"
    ]
    start = terrain.start
    features.append(
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [start.x, start.y]},
            "properties": {"kind": "start", "heading": start.heading, "distance": distance},
        }
    )
    document["features"] = features
    document["terrainkit"] = {
        "name": terrain.name,
        "distance": distance,
        "counts": {key: int(description.counts[key]) for key in COUNT_COLUMNS},
        "violations": len(description.violations),
        "robot": robot.to_dict(),
    }
    return plain_json(document)


def versions(packages: Iterable[str] = STUDY_PACKAGES) -> dict[str, str]:
    """Versions of Python and of ``packages`` ("not installed" for those missing).

    Examples
    --------
    >>> sorted(versions(["numpy"]))
    ['numpy', 'python']
    """
    found = {"python": platform.python_version()}
    for package in packages:
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = "not installed"
    return found


# --------------------------------------------------------------------------------------------
# Reading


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
    if not path.is_file():
        if os.path.lexists(path):
            raise StudyConfigError(f"{path}: not a file")
        hint = (
            "the study has not finished: rerun `terrainkit study` to complete it"
            if (folder / "study.json").is_file()
            else "run `terrainkit study STUDY.toml -o FOLDER` first"
        )
        raise StudyConfigError(f"{folder}: no results.csv ({hint})")
    cells = read_cells(path, "a results table")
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
    if not path.is_file():
        if os.path.lexists(path):
            raise StudyConfigError(f"{path}: not a file")
        return pd.DataFrame()
    cells = read_cells(path, "a complexity table")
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


def read_meta(out: str | Path) -> dict[str, Any]:
    """``OUT/study.json``: the config, specs, seeds, versions, date; ``{}`` when it is missing.

    Raises
    ------
    StudyConfigError
        ``study.json`` is not a JSON object, or a member is not what a study writes there.
    """
    path = Path(out) / "study.json"
    if not path.is_file():
        if os.path.lexists(path):
            raise StudyConfigError(f"{path}: not a file")
        return {}
    meta = _read_json(path)
    if not isinstance(meta, dict):
        raise StudyConfigError(f"{path}: not a JSON object")
    wrong = check_meta(meta)
    if wrong is not None:
        raise StudyConfigError(f"{path}: {wrong}")
    return meta


def read_terrains(out: str | Path) -> dict[str, dict[str, Any]]:
    """Terrain name -> its classified GeoJSON (``OUT/terrains/<name>.geojson``), by name.

    Each copy is read back by the core's reader (:func:`terrainkit.io.read_terrain`), and its
    ``terrainkit`` member (distance, counts) checked.

    Raises
    ------
    StudyConfigError
        A copy is not JSON, not a terrain, or its ``terrainkit`` member is not a study's.
    """
    from terrainkit.io import read_terrain as read_any

    found: dict[str, dict[str, Any]] = {}
    for path in sorted((Path(out) / "terrains").glob("*.geojson")):
        document = _read_json(path)
        terrain, problems = (
            read_any(document, name=str(path))
            if isinstance(document, dict)
            else (
                None,
                [],
            )
        )
        if terrain is None:
            reason = problems[0].message if problems else "not a GeoJSON object"
            raise StudyConfigError(f"{path}: not a classified terrain ({reason})")
        wrong = check_copy(document.get("terrainkit"))
        if wrong is not None:
            raise StudyConfigError(f"{path}: terrainkit.{wrong}")
        found[path.stem] = document
    return found


def read_terrain(out: str | Path, name: str) -> Terrain:
    """The classified copy ``OUT/terrains/<name>.geojson`` read back by the core's reader.

    Raises
    ------
    TerrainFileError
        The copy is missing or does not read as a terrain (the reader's message).
    """
    from terrainkit.io import load_terrain

    return load_terrain(Path(out) / "terrains" / f"{name}.geojson")


def robot_from_record(record: Mapping[str, Any], where: str = "robot") -> Robot:
    """The robot of a record made by ``Robot.to_dict`` (in ``study.json`` and in every task).

    Raises
    ------
    StudyConfigError
        The record is not a robot's; the message starts with ``where``.
    """
    fields = {f.name for f in dataclasses.fields(Robot)}
    if not isinstance(record, Mapping) or set(record) - fields:
        raise StudyConfigError(f"{where}: not a robot record: {record!r}")
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in record.items()}
    try:
        return Robot(**values)
    except (TypeError, TerrainkitError) as exc:
        raise StudyConfigError(f"{where}: not a robot record ({exc})") from None


def read_robot(out: str | Path) -> Robot | None:
    """The robot the study ran with (``study.json``), or None when the folder records none.

    Raises
    ------
    StudyConfigError
        ``study.json`` is not JSON, or its robot record is not a robot's.
    """
    record = (read_meta(out).get("config") or {}).get("robot")
    if not record:
        return None
    return robot_from_record(record, f"{Path(out) / 'study.json'}: config.robot")


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_bytes().decode("utf-8"))
    except OSError as exc:
        raise StudyConfigError(f"{path}: cannot read: {exc.strerror}") from None
    except (ValueError, RecursionError) as exc:  # UnicodeDecodeError is a ValueError
        reason = "nested too deeply" if isinstance(exc, RecursionError) else exc
        raise StudyConfigError(f"{path}: not JSON ({reason})") from None
