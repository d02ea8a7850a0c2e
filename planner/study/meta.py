"""A study folder's metadata and layout: ``study.json``, the terrain copies, what a study owns.

:func:`prepare` makes a folder a study's (``study.json``, ``terrains/``), resuming the same
study and clearing, with ``--force``, only what another study recorded as its own
(:func:`is_study_file`); :func:`read_meta` reads ``study.json`` back as a
:class:`~planner.study.records.StudyMeta`, :func:`read_terrains` the classified copies (as
GeoJSON, through the core's reader), :func:`classified_terrain` one of them as a terrain,
:func:`read_robot` the robot the study ran with.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import os
import platform
import re
import stat
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from planner.study._files import dumps, json_or_none, read_json
from planner.study._lock import LOCK_NAME
from planner.study._records import COUNT_COLUMNS, check_copy, check_meta, check_run
from planner.study.records import StudyMeta
from planner.study.tasks import FORMAT_VERSION, SEED_DERIVATION, StudyPlan
from terrainkit._io import plain_json, write_atomic
from terrainkit.errors import OutputError, StudyConfigError, TerrainkitError
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = [
    "STUDY_PACKAGES",
    "classified_geojson",
    "classified_terrain",
    "is_study_file",
    "prepare",
    "read_meta",
    "read_robot",
    "read_study_meta",
    "read_terrains",
    "robot_from_record",
    "study_format",
    "versions",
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
#: Files of a study folder besides ``runs/`` and ``terrains/`` (all written by the study).
OWN_FILES = ("study.json", "results.csv", "complexity.csv")
#: The file names a study gives its classified and generated terrain copies.
_TERRAIN_FILE = re.compile(r"terrains/(generated/)?[^/]+\.geojson")
_RUN_FILE = re.compile(r"[A-Za-z0-9._-]+-[0-9a-f]{8}\.json")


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
        meta = json_or_none(meta_path)
        old_hash = meta.get("config_hash") if isinstance(meta, dict) else None
        resume = old_hash == plan.config_hash
        old_format = study_format(meta)
        if not resume and not force and old_format is not None and old_format < FORMAT_VERSION:
            raise StudyConfigError(
                f"{out}: a study folder of format {old_format}, from an older terrainkit "
                f"(this one writes format {FORMAT_VERSION}: each run records its walk); "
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
    files = [*OWN_FILES, *_terrain_files(plan)]
    runs = [f"runs/{task.filename}" for task in plan.tasks]
    for relative in [*files, *runs]:
        path = out / relative
        if not resume and os.path.lexists(path):
            if relative.startswith("runs/") and check_run(json_or_none(path)) is None:
                continue  # a whole run record: stored_keys decides whether it is this study's
            raise StudyConfigError(
                f"{path}: is in the way of the study's own file and was not written by a "
                "study here; move it, or write to another folder with -o"
            )
        _regular_or_missing(path)
    if not resume:
        write_atomic(meta_path, dumps(_meta(plan, files), indent=2, sort_keys=True))
    for terrain in plan.terrains:
        if terrain.generated is not None:
            written = out / "terrains" / "generated" / f"{terrain.name}.geojson"
            if not written.is_file():
                write_atomic(written, terrain.content)
        target = out / "terrains" / f"{terrain.name}.geojson"
        if not target.is_file():
            document = classified_geojson(plan.parsed[terrain.name], plan.robot)
            write_atomic(target, dumps(document, separators=(",", ":")))


def study_format(meta: Any) -> int | None:
    """The folder format a ``study.json`` records (``config.format``), or ``None``."""
    config = meta.get("config") if isinstance(meta, dict) else None
    found = config.get("format") if isinstance(config, dict) else None
    return found if isinstance(found, int) and not isinstance(found, bool) else None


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
        recorded = [*OWN_FILES]
        for name in names:
            recorded += [f"terrains/{name}.geojson", f"terrains/generated/{name}.geojson"]
    for relative in recorded:
        if isinstance(relative, str) and (
            relative in OWN_FILES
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
                record = json_or_none(path)
                if isinstance(record, dict) and record.get("config_hash") == old_hash:
                    path.unlink()
            elif path.name.startswith(".") and path.name.endswith(".tmp"):
                path.unlink(missing_ok=True)  # a write of ours cut short
    for folder_path in (runs_dir, out / "terrains" / "generated", out / "terrains"):
        with contextlib.suppress(OSError):
            folder_path.rmdir()  # only when empty: what is left is not the study's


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
        (len(parts) == 1 and parts[0] in (*OWN_FILES, LOCK_NAME))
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
    meta = read_json(path)
    if not isinstance(meta, dict):
        raise StudyConfigError(f"{path}: not a JSON object")
    wrong = check_meta(meta)
    if wrong is not None:
        raise StudyConfigError(f"{path}: {wrong}")
    return meta


def read_study_meta(out: str | Path) -> StudyMeta:
    """``OUT/study.json`` as a :class:`~planner.study.records.StudyMeta` (empty when missing).

    Raises
    ------
    StudyConfigError
        ``study.json`` is not plain JSON, or a member is not what a study writes there.
    """
    path = Path(out) / "study.json"
    if not path.is_file():
        if os.path.lexists(path):
            raise StudyConfigError(f"{path}: not a file")
        return StudyMeta()
    return StudyMeta.from_json(read_json(path), str(path))


def read_terrains(out: str | Path) -> dict[str, dict[str, Any]]:
    """Terrain name -> its classified GeoJSON (``OUT/terrains/<name>.geojson``), by name.

    Each copy is read once, by the core's reader (its limits, NaN refused), and its
    ``terrainkit`` member (distance, counts) checked.

    Raises
    ------
    StudyConfigError
        A copy is not JSON, not a terrain, or its ``terrainkit`` member is not a study's.
    """
    from terrainkit.io import read_terrain
    from terrainkit.problems import first_error

    found: dict[str, dict[str, Any]] = {}
    for path in sorted((Path(out) / "terrains").glob("*.geojson")):
        reading = read_terrain(path, name=str(path))  # bounded, NaN refused: the one reader
        document = reading.data
        if reading.terrain is None or not isinstance(document, dict):
            error = first_error(reading.problems)
            reason = error.message if error is not None else "not a GeoJSON object"
            raise StudyConfigError(f"{path}: not a classified terrain ({reason})")
        wrong = check_copy(document.get("terrainkit"))
        if wrong is not None:
            raise StudyConfigError(f"{path}: terrainkit.{wrong}")
        found[path.stem] = document
    return found


def classified_terrain(out: str | Path, name: str) -> Terrain:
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
