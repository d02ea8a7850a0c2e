"""A study folder's metadata and layout: ``study.json``, the terrain copies, what a study owns.

:func:`prepare` makes a folder a study's (``study.json``, ``terrains/``), resuming the same
study and clearing, with ``--force``, only what another study recorded as its own
(:func:`is_study_file`); :func:`read_meta` reads ``study.json`` back as a
:class:`~planner.study.records.StudyMeta`, :func:`read_terrains` the classified copies (as
GeoJSON, through the core's reader), :func:`classified_terrain` one of them as a terrain,
:func:`read_robot` the robot the study ran with.

A little over 500 lines: what a study owns in its folder and how ``--force`` proves a file is
its own before removing it (hashes, names, run records) stay beside the code that writes those
files, so that what is written and what may be removed read side by side.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import platform
import re
from collections.abc import Callable, Iterable, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from planner.study._copies import classified_geojson
from planner.study._files import (
    decode_json,
    dumps,
    entry_kind,
    holds,
    json_or_none,
    list_folder,
    read_bytes,
    read_json,
    remove_file,
    remove_folder,
    sha256,
    write_file,
)
from planner.study._lock import LOCK_NAME
from planner.study._records import check_copy, check_meta, check_run
from planner.study.records import StudyMeta
from planner.study.tasks import FORMAT_VERSION, SEED_DERIVATION, StudyPlan
from terrainkit._io import encode_text, plain_json
from terrainkit.errors import OutputError, StudyConfigError, TerrainFileError, TerrainkitError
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
#: The long-format actions table (one row per action), written on demand (``--actions``).
ACTIONS_FILE = "actions.csv"
#: The file names a study gives its classified and generated terrain copies.
_TERRAIN_FILE = re.compile(r"terrains/(generated/)?[^/]+\.geojson")
_RUN_FILE = re.compile(r"[A-Za-z0-9._-]+-[0-9a-f]{8}\.json")
#: The temporary files of a write cut short (:func:`planner.study._files.write_file`).
_TEMPORARY = re.compile(r"\..+\.tmp")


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
    as written by it, each only when its bytes are what that study wrote (the SHA-256 it
    recorded), and of its run files, nothing else. A new study never writes over a file it did
    not write: a file in its way is refused, even with ``force``. Nothing in ``out`` is
    followed: a link where the study keeps a file or a folder is refused before anything is
    removed or written (:mod:`planner.study._files`).

    Raises
    ------
    StudyConfigError
        ``out`` holds another study's results (config hash), or is a non-empty folder that is no
        study folder, and ``force`` is false; one of the study's inputs lies where the study
        writes; a file the study would write is in the way; a file or folder of the study is
        a link or a special file.
    OutputError
        A file of the folder is a folder or a special file.
    """
    for path in _inputs(plan):
        if is_study_file(out, path):
            raise StudyConfigError(
                f"{path}: is an input of this study inside its output folder {out}, where the "
                "study writes; move it, or write to another folder with -o"
            )
    for relative in ("runs", "terrains", "terrains/generated"):  # before anything is removed
        kind = entry_kind(out, relative)
        if kind is not None and kind != "a folder":
            raise OutputError(
                f"{out / relative}: is {kind}, not a folder, where the study keeps its "
                f"{relative}; a study folder is read without following links (remove it, or "
                "write to another folder with -o)"
            )
    resume = False
    kind = entry_kind(out, "study.json")
    if kind is not None:
        if kind != "a regular file":
            raise OutputError(
                f"{out / 'study.json'}: is {kind}, where the study keeps a file of its own; "
                "remove it, or write to another folder with -o"
            )
        raw, meta, why = _raw_meta(out)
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
                    else f"its study.json is damaged: {why or 'no config hash'}"
                )
                raise StudyConfigError(
                    f"{out}: holds results of a different study ({what}, this study "
                    f"{plan.config_hash[:12]}): the study file, a terrain or the robot changed. "
                    "Use --force to discard the old results, or write to a new folder with -o."
                )
            _clear(out, meta, raw)
    elif any(name != LOCK_NAME for name in list_folder(out, ".")) and not force:
        raise StudyConfigError(
            f"{out}: exists, is not empty and is not a study folder (no study.json); "
            "choose a new folder with -o or use --force to write into it"
        )
    copies = _copies(plan)
    files = [*OWN_FILES, *copies]
    runs = [f"runs/{task.filename}" for task in plan.tasks]
    for relative in [*files, *runs]:
        kind = entry_kind(out, relative)
        if kind is None:
            continue
        if kind != "a regular file":
            raise OutputError(
                f"{out / relative}: is {kind}, where the study keeps a file of its own; remove "
                "it, or write to another folder with -o"
            )
        if not resume:
            if relative.startswith("runs/") and check_run(json_or_none(out, relative)) is None:
                continue  # a whole run record: stored_keys decides whether it is this study's
            raise StudyConfigError(
                f"{out / relative}: is in the way of the study's own file and was not written "
                "by a study here; move it, or write to another folder with -o"
            )
    if not resume:
        written = {relative: sha256(data) for relative, data in copies.items()}
        write_file(out, "study.json", dumps(_meta(plan, files, written), indent=2, sort_keys=True))
    for relative, data in copies.items():
        if entry_kind(out, relative) is None:
            write_file(out, relative, data)
        elif not holds(out, relative, data):  # resumed: the copy must be what the study wrote
            raise StudyConfigError(
                f"{out / relative}: is not the file this study wrote there (its bytes changed "
                "since); remove it and run the same command again to have it written again, "
                "or use another folder"
            )


def _copies(plan: StudyPlan) -> dict[str, bytes]:
    """The terrain files the study keeps (relative path -> bytes): each generated terrain's
    bytes and every terrain's classified copy."""
    copies: dict[str, bytes] = {}
    for terrain in plan.terrains:
        if terrain.generated is not None:
            copies[f"terrains/generated/{terrain.name}.geojson"] = terrain.content
        document = classified_geojson(
            plan.parsed[terrain.name], plan.robot, heightmap=_heightmap_of(plan, terrain.source)
        )
        copies[f"terrains/{terrain.name}.geojson"] = encode_text(
            dumps(document, separators=(",", ":"))
        )
    return copies


def _raw_meta(out: Path) -> tuple[bytes | None, Any, str | None]:
    """``study.json``'s bytes and JSON value (None for what does not read or decode), and why
    not."""
    try:
        raw = read_bytes(out, "study.json")
    except StudyConfigError as exc:
        return None, None, str(exc)
    except OSError as exc:
        return None, None, f"cannot read: {exc.strerror or exc}"
    value, why = decode_json(raw)
    return raw, value, why


def record_written(out: Path, written: Mapping[str, bytes]) -> None:
    """Record in ``study.json`` the files the study just wrote (relative path -> bytes), with
    their SHA-256: what ``--force`` may remove later (call it holding :func:`lock`)."""
    _, meta, _ = _raw_meta(out)
    if not isinstance(meta, dict):
        return  # no study.json of this study: nothing records (prepare wrote one)
    files = list(meta.get("files") or [])
    hashes = dict(meta.get("written") or {})
    for relative, data in written.items():
        if relative not in files:
            files.append(relative)
        hashes[relative] = sha256(data)
    if files == meta.get("files") and hashes == meta.get("written"):
        return
    meta["files"], meta["written"] = files, hashes
    write_file(out, "study.json", dumps(meta, indent=2, sort_keys=True))


def study_format(meta: Any) -> int | None:
    """The folder format a ``study.json`` records (``config.format``), or ``None``."""
    config = meta.get("config") if isinstance(meta, dict) else None
    found = config.get("format") if isinstance(config, dict) else None
    return found if isinstance(found, int) and not isinstance(found, bool) else None


def _meta(plan: StudyPlan, files: list[str], written: Mapping[str, str]) -> dict[str, Any]:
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
        # what --force may remove: the files this study writes, each only while its bytes are
        # those it wrote (written: their SHA-256); its run files carry its config hash
        "files": files,
        "written": dict(written),
    }


def _legacy(relative: str) -> Any:
    """What the bytes of ``relative`` must be to count as the study's own without the hash it
    recorded: a table of the study's (results, complexity, actions) by its header, also when
    re-saved since; a classified copy of that terrain in a folder written before studies
    recorded hashes. None: removable only by its hash (a generated terrain's bytes)."""
    headers = {
        "results.csv": b"terrain,evaluator,m,run,",
        "complexity.csv": b"terrain,m,section,flat_distance,",
        ACTIONS_FILE: b"terrain,evaluator,m,run,step,action,advance",
    }
    if relative in headers:
        return lambda data: data.startswith(headers[relative])
    found = re.fullmatch(r"terrains/([^/]+)\.geojson", relative)
    if found is None:
        return None

    def copy_of_terrain(data: bytes) -> bool:
        value = decode_json(data)[0]
        member = value.get("terrainkit") if isinstance(value, dict) else None
        return isinstance(member, dict) and member.get("name") == found.group(1)

    return copy_of_terrain


def _either(digest: Any, check: Callable[[bytes], bool]) -> Callable[[bytes], bool]:
    return lambda data: (isinstance(digest, str) and sha256(data) == digest) or check(data)


def _is_own_name(relative: Any) -> bool:
    return isinstance(relative, str) and (
        relative in OWN_FILES
        or relative == ACTIONS_FILE
        or (_TERRAIN_FILE.fullmatch(relative) is not None and ".." not in relative.split("/"))
    )


def _clear(out: Path, meta: Any, raw: bytes | None) -> None:
    """Remove what the study of ``meta`` (old ``study.json``, whose bytes are ``raw``) wrote,
    and nothing else.

    Its files are those it recorded (``files``; a study folder from before that record: its
    own files and its terrains' copies by name), each of which must be a name a study gives its
    files, and is removed only when its bytes are what the study wrote (the SHA-256 it recorded
    in ``written``; before that record, a check of what the study writes there): a stranger's
    ``study.json`` naming a file of the user's removes nothing. Its runs are the run files
    carrying its config hash, each a whole run record of its name. Everything is reached
    without following a link and removed by its folder's descriptor (``unlinkat``).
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
    hashes = dict(meta.get("written")) if isinstance(meta.get("written"), dict) else {}
    config = meta.get("config") if isinstance(meta.get("config"), dict) else {}
    for entry in config.get("terrains") if isinstance(config.get("terrains"), list) else []:
        if isinstance(entry, dict) and isinstance(entry.get("name"), str):
            # a generated terrain's bytes are what the config hash counts (before 'written')
            generated = f"terrains/generated/{entry['name']}.geojson"
            hashes.setdefault(generated, entry.get("sha256"))
    for relative in recorded:
        if not _is_own_name(relative) or relative == "study.json":
            continue
        digest = hashes.get(relative)
        legacy = _legacy(relative)
        if isinstance(digest, str) and (legacy is None or relative.startswith("terrains/")):
            remove_file(out, relative, digest)
        elif legacy is not None:  # a table re-saved since (say by pandas) is still the study's
            remove_file(out, relative, _either(digest, legacy))
    old_hash = meta.get("config_hash")
    if isinstance(old_hash, str):
        for name in list_folder(out, "runs"):
            if _RUN_FILE.fullmatch(name):
                remove_file(out, f"runs/{name}", _run_of(old_hash, name))
            elif _TEMPORARY.fullmatch(name):
                remove_file(out, f"runs/{name}")  # a write of ours cut short
    if raw is not None:
        remove_file(out, "study.json", sha256(raw))
    for folder_path in ("runs", "terrains/generated", "terrains"):
        remove_folder(out, folder_path)  # only when empty: what is left is not the study's


def _run_of(config_hash: str, name: str) -> Any:
    """A check of a run file's bytes: a whole run of the study ``config_hash`` stored under
    its own name ``name``."""
    from planner.study.tasks import run_filename

    def check(data: bytes) -> bool:
        record = decode_json(data)[0]
        return (
            isinstance(record, dict)
            and record.get("config_hash") == config_hash
            and check_run(record) is None
            and run_filename(record["key"]) == name
        )

    return check


def is_study_file(out: str | Path, path: str | Path) -> bool:
    """Whether ``path`` is (or would be) one of the files a study keeps in ``out``.

    ``study.json``, ``results.csv``, ``complexity.csv``, ``actions.csv``, the lock, and
    anything under ``runs/`` or ``terrains/``: no command but the study writes there
    (``report -o`` is refused), and no input of a study may lie there.
    """
    folder = Path(out).resolve()
    try:
        relative = Path(path).resolve().relative_to(folder)
    except ValueError:
        return False
    parts = relative.parts
    return bool(parts) and (
        (len(parts) == 1 and parts[0] in (*OWN_FILES, ACTIONS_FILE, LOCK_NAME))
        or parts[0] in ("runs", "terrains")
    )


def _heightmap_of(plan: StudyPlan, source: str) -> dict[str, Any] | None:
    """How a heightmap terrain's obstacles were found (the raster's file name and the study's
    ``config["heightmap"]``), or None for a vector map."""
    from terrainkit._raster import RASTER_SUFFIXES

    options = plan.config.get("heightmap")
    if options is None or Path(source).suffix.lower() not in RASTER_SUFFIXES:
        return None
    return {"raster": Path(source).name, **options}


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
        ``study.json`` is a link or not a regular file, not a JSON object, or a member is not
        what a study writes there.
    """
    path = Path(out) / "study.json"
    if entry_kind(out, "study.json") is None:
        return {}
    meta = read_json(out, "study.json")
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
        ``study.json`` is a link or not a regular file, not plain JSON, or a member is not
        what a study writes there.
    """
    path = Path(out) / "study.json"
    if entry_kind(out, "study.json") is None:
        return StudyMeta()
    return StudyMeta.from_json(read_json(out, "study.json"), str(path))


def read_terrains(out: str | Path) -> dict[str, dict[str, Any]]:
    """Terrain name -> its classified GeoJSON (``OUT/terrains/<name>.geojson``), by name.

    Each copy is a regular file reached without following a link (:mod:`planner.study._files`),
    read once by the core's reader (its limits, NaN refused), and its ``terrainkit`` member
    (distance, counts) checked.

    Raises
    ------
    StudyConfigError
        ``terrains/`` or a copy is a link or a special file, or a copy is not JSON, not a
        terrain, or its ``terrainkit`` member is not a study's.
    """
    from terrainkit.io import read_terrain
    from terrainkit.problems import first_error

    found: dict[str, dict[str, Any]] = {}
    for name in list_folder(out, "terrains"):
        if not name.endswith(".geojson") or name.startswith("."):
            continue
        path = Path(out) / "terrains" / name
        reading = read_terrain(_copy_bytes(out, name), name=str(path))  # the one reader
        document = reading.data
        if reading.terrain is None or not isinstance(document, dict):
            error = first_error(reading.problems)
            reason = error.message if error is not None else "not a GeoJSON object"
            raise StudyConfigError(f"{path}: not a classified terrain ({reason})")
        wrong = check_copy(document.get("terrainkit"))
        if wrong is not None:
            raise StudyConfigError(f"{path}: terrainkit.{wrong}")
        found[path.name[: -len(".geojson")]] = document
    return found


def _copy_bytes(out: str | Path, name: str) -> bytes:
    path = Path(out) / "terrains" / name
    try:
        return read_bytes(out, f"terrains/{name}")
    except FileNotFoundError:
        raise TerrainFileError(str(path), "no such file (the study's classified copy)") from None
    except OSError as exc:
        raise StudyConfigError(f"{path}: cannot read: {exc.strerror or exc}") from None


def classified_terrain(out: str | Path, name: str) -> Terrain:
    """The classified copy ``OUT/terrains/<name>.geojson`` read back by the core's reader.

    Raises
    ------
    StudyConfigError
        The copy is a link or a special file.
    TerrainFileError
        The copy is missing or does not read as a terrain (the reader's message).
    """
    from terrainkit.io import load_terrain

    path = Path(out) / "terrains" / f"{name}.geojson"
    return load_terrain(_copy_bytes(out, f"{name}.geojson"), name=str(path))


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
