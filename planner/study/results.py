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

:mod:`planner.study.run` writes through :func:`prepare`, :func:`store_run` and
:func:`write_results`; ``reports`` reads through :func:`read_meta`, :func:`read_results`,
:func:`read_terrains` (as GeoJSON), :func:`read_terrain` (as a terrain, by the core's reader),
:func:`read_complexity` and :func:`read_robot`. Nothing else opens these files.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import math
import platform
import shutil
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from planner.actions import format_actions
from planner.study.config import OPTIMUM
from planner.study.tasks import SEED_DERIVATION, StudyPlan, Task
from terrainkit._io import plain_json, write_atomic
from terrainkit.errors import StudyConfigError, TerrainkitError
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = [
    "COMPLEXITY_COLUMNS",
    "COUNT_COLUMNS",
    "RESULT_COLUMNS",
    "STUDY_PACKAGES",
    "TIMING_COLUMNS",
    "classified_geojson",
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
)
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
#: Packages whose versions ``study.json`` records: the ones a study's results depend on.
STUDY_PACKAGES: tuple[str, ...] = (
    "terrainkit",
    "numpy",
    "scipy",
    "shapely",
    "pandas",
    "distributed",
)

_INT_COLUMNS = ("m", "run", "seed", *COUNT_COLUMNS, "violations")
_OPTIONAL_INT_COLUMNS = ("cycles", "cycles_to_max")
#: What a results table needs to be read at all (older or hand-made tables may lack the rest).
_REQUIRED_COLUMNS = ("terrain", "evaluator", "m", "run", "distance", "cycles_to_max", "actions")


# --------------------------------------------------------------------------------------------
# Writing


def prepare(out: Path, plan: StudyPlan, force: bool) -> None:
    """Make ``out`` the folder of ``plan``: check or write ``study.json`` and the terrains.

    Raises
    ------
    StudyConfigError
        ``out`` holds another study's results (config hash), or is a non-empty folder that is no
        study folder, and ``force`` is false.
    """
    meta_path = out / "study.json"
    if meta_path.is_file():
        try:
            old_hash = json.loads(meta_path.read_text(encoding="utf-8")).get("config_hash")
        except (OSError, ValueError, RecursionError, AttributeError):
            old_hash = None
        if old_hash != plan.config_hash:
            if not force:
                raise StudyConfigError(
                    f"{out}: holds results of a different study (config hash "
                    f"{str(old_hash)[:12]}, this study {plan.config_hash[:12]}): the study file, "
                    "a terrain or the robot changed. Use --force to discard the old results, "
                    "or write to a new folder with -o."
                )
            _clear(out)
    elif out.is_dir() and any(out.iterdir()):
        if not force:
            raise StudyConfigError(
                f"{out}: exists, is not empty and is not a study folder (no study.json); "
                "choose a new folder with -o or use --force to write into it"
            )
        _clear(out)
    out.mkdir(parents=True, exist_ok=True)
    if not meta_path.is_file():
        write_atomic(meta_path, json.dumps(_meta(plan), indent=2, sort_keys=True) + "\n")
    for terrain in plan.terrains:
        if terrain.generated is not None:
            written = out / "terrains" / "generated" / f"{terrain.name}.geojson"
            if not written.is_file():
                write_atomic(written, terrain.content)
        target = out / "terrains" / f"{terrain.name}.geojson"
        if not target.is_file():
            document = classified_geojson(plan.parsed[terrain.name], plan.robot)
            write_atomic(
                target, json.dumps(document, separators=(",", ":"), allow_nan=False) + "\n"
            )


def _meta(plan: StudyPlan) -> dict[str, Any]:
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
    }


def _clear(out: Path) -> None:
    for name in ("runs", "terrains"):
        shutil.rmtree(out / name, ignore_errors=True)
    for name in ("study.json", "results.csv", "complexity.csv"):
        (out / name).unlink(missing_ok=True)


def stored_keys(out: Path, plan: StudyPlan) -> set[str]:
    """Keys of the runs of ``plan`` already stored in ``out/runs`` (left-over temporaries go)."""
    runs_dir = out / "runs"
    keys = {task.key for task in plan.tasks}
    stored: set[str] = set()
    if not runs_dir.is_dir():
        return stored
    for path in runs_dir.glob("*.json"):
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
            key, digest = record.get("key"), record.get("config_hash")
        except (OSError, ValueError, RecursionError, AttributeError):
            continue  # cannot happen with atomic writes, but a hand-edited file is simply rerun
        if digest == plan.config_hash and key in keys:
            stored.add(key)
    for leftover in runs_dir.glob(".*.tmp"):  # a write cut short by kill -9
        leftover.unlink(missing_ok=True)
    return stored


def store_run(out: Path, task: Task, record: Mapping[str, Any], digest: str) -> None:
    """Write one finished run (:func:`planner.study.run.execute_task`'s record) atomically."""
    document = {"config_hash": digest, **record}
    write_atomic(
        out / "runs" / task.filename, json.dumps(document, sort_keys=True, allow_nan=False) + "\n"
    )


def write_results(out: Path, plan: StudyPlan) -> None:
    """Assemble ``out/results.csv`` from the stored runs, in the plan's order of tasks."""
    import pandas as pd

    rows: list[dict[str, Any]] = []
    optimum: dict[tuple[str, int], float] = {}
    for task in plan.tasks:
        record = json.loads((out / "runs" / task.filename).read_text(encoding="utf-8"))
        result = record["result"]
        row = {column: result.get(column) for column in RESULT_COLUMNS}
        row["actions"] = format_actions(result["actions"])
        row["advances"] = ",".join(repr(float(a)) for a in result["advances"])
        row["wall_s"] = record["timing"]["wall_s"]
        rows.append(row)
        if task.evaluator == OPTIMUM:
            optimum[(task.terrain.name, task.m)] = float(result["distance"])
    for row in rows:
        row["optimal_distance"] = optimum.get((row["terrain"], row["m"]), math.nan)
    frame = pd.DataFrame(rows, columns=[*RESULT_COLUMNS, *TIMING_COLUMNS])
    for column in _OPTIONAL_INT_COLUMNS:
        frame[column] = frame[column].astype("Int64")
    write_atomic(out / "results.csv", frame.to_csv(index=False, lineterminator="\n"))


def write_complexity(out: Path, rows: Iterable[Mapping[str, Any]]) -> None:
    """Write ``out/complexity.csv``: one row per terrain × m (``COMPLEXITY_COLUMNS`` and the
    measures of :data:`terrainkit.complexity.MEASURES`, in that order)."""
    import pandas as pd

    from terrainkit.complexity import MEASURES

    columns = [*COMPLEXITY_COLUMNS, *(measure.name for measure in MEASURES)]
    frame = pd.DataFrame(list(rows), columns=columns)
    write_atomic(out / "complexity.csv", frame.to_csv(index=False, lineterminator="\n"))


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
    (``actions`` in the syntax of :func:`planner.actions.parse_actions`).

    Raises
    ------
    StudyConfigError
        There is no ``results.csv`` (the study has not finished, or never ran there), or it is
        not a results table.
    """
    import pandas as pd

    folder = Path(out)
    path = folder / "results.csv"
    if not path.is_file():
        hint = (
            "the study has not finished: rerun `terrainkit study` to complete it"
            if (folder / "study.json").is_file()
            else "run `terrainkit study STUDY.toml -o FOLDER` first"
        )
        raise StudyConfigError(f"{folder}: no results.csv ({hint})")
    text_columns = {name: str for name in ("terrain", "evaluator", "actions", "advances")}
    try:
        frame = pd.read_csv(path, dtype=text_columns, keep_default_na=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise StudyConfigError(f"{path}: not a results table ({exc})") from None
    missing = [c for c in _REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        raise StudyConfigError(f"{path}: missing columns {', '.join(missing)}")
    try:
        for column in _INT_COLUMNS:
            if column in frame.columns:
                frame[column] = frame[column].astype("int64")
        for column in _OPTIONAL_INT_COLUMNS:
            if column in frame.columns:
                frame[column] = frame[column].astype("Int64")
    except (TypeError, ValueError) as exc:
        raise StudyConfigError(f"{path}: column {column!r} is not integers ({exc})") from None
    frame["actions"] = frame["actions"].fillna("")
    return frame


def read_complexity(out: str | Path) -> Any:
    """``OUT/complexity.csv`` as a pandas DataFrame (``m`` integers, the rest floats); an empty
    frame when the folder has none (a study run before it was written).

    Raises
    ------
    StudyConfigError
        ``complexity.csv`` is not a complexity table.
    """
    import pandas as pd

    path = Path(out) / "complexity.csv"
    if not path.is_file():
        return pd.DataFrame()
    try:
        frame = pd.read_csv(path, dtype={"terrain": str})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise StudyConfigError(f"{path}: not a complexity table ({exc})") from None
    missing = [c for c in COMPLEXITY_COLUMNS if c not in frame.columns]
    if missing:
        raise StudyConfigError(f"{path}: missing columns {', '.join(missing)}")
    try:
        frame["m"] = frame["m"].astype("int64")
    except (TypeError, ValueError) as exc:
        raise StudyConfigError(f"{path}: column 'm' is not integers ({exc})") from None
    return frame


def read_meta(out: str | Path) -> dict[str, Any]:
    """``OUT/study.json``: the config, specs, seeds, versions, date; ``{}`` when it is missing.

    Raises
    ------
    StudyConfigError
        ``study.json`` is not a JSON object.
    """
    path = Path(out) / "study.json"
    if not path.is_file():
        return {}
    meta = _read_json(path)
    if not isinstance(meta, dict):
        raise StudyConfigError(f"{path}: not a JSON object")
    return meta


def read_terrains(out: str | Path) -> dict[str, dict[str, Any]]:
    """Terrain name -> its classified GeoJSON (``OUT/terrains/<name>.geojson``), by name.

    Raises
    ------
    StudyConfigError
        A file is not JSON.
    """
    return {
        path.stem: _read_json(path) for path in sorted((Path(out) / "terrains").glob("*.geojson"))
    }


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
