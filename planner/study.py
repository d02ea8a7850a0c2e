"""Studies: many evaluator runs over terrains × m × runs, stored run by run so they can resume.

A study file (TOML, see ``docs/study.md``) names terrains, a robot, the m values, the evaluators and
their parameters, the runs per cell and a base seed. :func:`load_study` reads and validates it;
:func:`plan_tasks` expands it into one :class:`Task` per run; :func:`run_study` executes the tasks
on an executor (:mod:`planner.executors`) and writes, into an output folder:

- ``study.json``: the normalised study, its config hash, the robot, versions, date;
- ``terrains/<name>.geojson``: each terrain with its obstacles classified (class and side), its
  lanes and its start, so that a report can draw it without the terrain files;
- ``runs/<key>.json``: each finished run on its own, written atomically when it arrives;
- ``results.csv``: one tidy row per run, assembled from the run files at the end.

Rerunning the same study into the same folder skips every stored run, so an interrupted study
(Ctrl-C or ``kill -9``) loses only the runs that were in flight and ends with exactly the results of
an uninterrupted one. A folder made by a different study (another config hash) is refused.
"""

from __future__ import annotations

import datetime as _dt
import glob
import hashlib
import json
import math
import platform
import re
import shutil
import time
import zlib
from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from terrainkit._io import read_toml, write_atomic
from terrainkit.errors import (
    EvaluatorNotFound,
    ParameterError,
    RobotConfigError,
    StudyConfigError,
    TerrainFileError,
    TerrainkitError,
)
from terrainkit.robot import Robot, load_robot

__all__ = [
    "RESULT_COLUMNS",
    "TIMING_COLUMNS",
    "EvaluatorSource",
    "PlannerSource",
    "Study",
    "StudyOutcome",
    "StudyPlan",
    "Task",
    "TerrainInput",
    "config_hash",
    "derive_seed",
    "execute_task",
    "load_study",
    "parse_study",
    "plan_tasks",
    "read_results",
    "run_study",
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

#: The evaluator whose distance fills ``optimal_distance``; run once per (terrain, m) if registered.
OPTIMUM = "optimal"
#: How :func:`derive_seed` makes a run's seed (written into ``study.json``).
SEED_DERIVATION = "SeedSequence([seed, crc32(terrain name), m, run]).generate_state(1, uint32)[0]"
#: Bumped whenever the layout of the output folder or the seed derivation changes.
FORMAT_VERSION = 1

_STUDY_KEYS = ("name", "terrains", "robot", "actions", "runs", "cycles", "evaluators", "seed")
_TOP_KEYS = ("study", "evaluators")
_COUNT_KEYS = (
    "small_left",
    "large_left",
    "small_right",
    "large_right",
    "impassable_left",
    "impassable_right",
)


# --------------------------------------------------------------------------------------------
# Study files


@dataclass(frozen=True)
class Study:
    """A validated study file.

    Parameters
    ----------
    name
        The study's name (``study.name``, default the file's stem).
    source
        The study file it was read from (for messages).
    terrains
        Terrain files, resolved relative to the study file, globs expanded, in the file's order.
    robot
        Robot file, or None for the bundled default robot.
    actions
        The m values.
    runs
        Runs per (terrain, m, evaluator) cell of a non-deterministic evaluator.
    cycles
        Learning cycles given to every learner, or None for each learner's default.
    evaluators
        Evaluator names, in the file's order.
    seed
        The base seed every run's seed is derived from (:func:`derive_seed`).
    params
        Hyperparameter overrides per evaluator (``[evaluators.NAME]`` tables).
    """

    name: str
    source: str
    terrains: tuple[Path, ...]
    robot: Path | None
    actions: tuple[int, ...]
    runs: int
    cycles: int | None
    evaluators: tuple[str, ...]
    seed: int
    params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)


def load_study(path: str | Path) -> Study:
    """Read and validate a study TOML file.

    Paths inside it are relative to the file; terrain entries may be globs.

    Raises
    ------
    StudyConfigError
        The file is missing or not TOML, a key is unknown, or a value is bad; the message names the
        file and the key.

    Examples
    --------
    >>> from terrainkit._data import data_path
    >>> load_study(data_path("studies", "paper.toml")).actions
    (3, 6, 9, 12, 15)
    """
    source = Path(path)
    raw = read_toml(source, StudyConfigError, "study file")
    return parse_study(raw, source=str(source), base=source.resolve().parent, stem=source.stem)


def parse_study(
    raw: Mapping[str, Any],
    *,
    source: str = "<study>",
    base: Path | None = None,
    stem: str = "study",
) -> Study:
    """Validate the mapping of a study file; relative paths are taken from ``base``."""
    base = Path.cwd() if base is None else base

    def fail(key: str, message: str) -> StudyConfigError:
        return StudyConfigError(f"{source}: {key}: {message}")

    if not isinstance(raw, Mapping):
        raise StudyConfigError(f"{source}: must be a TOML table")
    for key in raw:
        if key not in _TOP_KEYS:
            raise fail(key, f"unknown key (allowed: {', '.join(_TOP_KEYS)})")
    table = raw.get("study")
    if not isinstance(table, Mapping):
        raise fail("study", "missing [study] table" if table is None else "must be a table")
    for key in table:
        if key not in _STUDY_KEYS:
            raise fail(f"study.{key}", f"unknown key (allowed: {', '.join(_STUDY_KEYS)})")

    name = table.get("name", stem)
    if not isinstance(name, str) or not name.strip():
        raise fail("study.name", f"must be a non-empty string; got {name!r}")

    terrains = _terrain_paths(table, base, fail)
    robot_entry = table.get("robot")
    robot: Path | None = None
    if robot_entry is not None:
        if not isinstance(robot_entry, str) or not robot_entry:
            raise fail("study.robot", f"must be a path string; got {robot_entry!r}")
        robot = (base / robot_entry).resolve()
        if not robot.is_file():
            raise fail("study.robot", f"no such file: {robot}")

    actions = _int_list(table, "actions", fail, required=True)
    runs = _positive_int(table, "runs", fail, default=1)
    cycles = _positive_int(table, "cycles", fail, default=None)
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail("study.seed", f"must be an integer >= 0; got {seed!r}")

    evaluators = table.get("evaluators")
    if evaluators is None:
        raise fail("study.evaluators", "missing: list the evaluators to run, e.g. ['qlearning']")
    if (
        not isinstance(evaluators, list)
        or not evaluators
        or not all(isinstance(e, str) and e for e in evaluators)
    ):
        raise fail("study.evaluators", f"must be a non-empty list of names; got {evaluators!r}")
    if len(set(evaluators)) != len(evaluators):
        raise fail("study.evaluators", f"lists an evaluator twice: {evaluators!r}")

    overrides = raw.get("evaluators", {})
    if not isinstance(overrides, Mapping):
        raise fail("evaluators", "must hold one table of parameters per evaluator")
    params: dict[str, dict[str, Any]] = {}
    for evaluator, values in overrides.items():
        if evaluator not in evaluators and evaluator != OPTIMUM:
            raise fail(
                f"evaluators.{evaluator}",
                f"not in study.evaluators ({', '.join(evaluators)})",
            )
        if not isinstance(values, Mapping):
            raise fail(f"evaluators.{evaluator}", "must be a table of parameter = value")
        if "cycles" in values:
            raise fail(f"evaluators.{evaluator}.cycles", "set learning cycles with study.cycles")
        params[evaluator] = dict(values)

    return Study(
        name=name,
        source=source,
        terrains=terrains,
        robot=robot,
        actions=actions,
        runs=runs,
        cycles=cycles,
        evaluators=tuple(evaluators),
        seed=seed,
        params=params,
    )


def _terrain_paths(table: Mapping[str, Any], base: Path, fail: Callable) -> tuple[Path, ...]:
    entries = table.get("terrains")
    if entries is None:
        raise fail("study.terrains", "missing: list terrain files (globs allowed)")
    if isinstance(entries, str):
        entries = [entries]
    if not isinstance(entries, list) or not entries or not all(isinstance(e, str) for e in entries):
        raise fail("study.terrains", f"must be a non-empty list of paths; got {entries!r}")
    paths: list[Path] = []
    for entry in entries:
        pattern = str(base / entry)
        if glob.has_magic(entry):
            found = sorted(Path(p).resolve() for p in glob.glob(pattern, recursive=True))
            found = [p for p in found if p.is_file()]
            if not found:
                raise fail("study.terrains", f"{entry!r} matches no file")
        else:
            found = [Path(pattern).resolve()]
            if not found[0].is_file():
                raise fail("study.terrains", f"no such file: {found[0]}")
        paths.extend(p for p in found if p not in paths)
    names: dict[str, Path] = {}
    for path in paths:
        if path.stem in names:
            raise fail(
                "study.terrains",
                f"two terrain files share the name {path.stem!r}: {names[path.stem]} and {path}",
            )
        names[path.stem] = path
    return tuple(paths)


def _int_list(table: Mapping[str, Any], key: str, fail: Callable, *, required: bool) -> tuple:
    values = table.get(key)
    if values is None and required:
        raise fail(f"study.{key}", "missing")
    if (
        not isinstance(values, list)
        or not values
        or not all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in values)
    ):
        raise fail(f"study.{key}", f"must be a non-empty list of positive integers; got {values!r}")
    if len(set(values)) != len(values):
        raise fail(f"study.{key}", f"lists a value twice: {values!r}")
    return tuple(values)


def _positive_int(table: Mapping[str, Any], key: str, fail: Callable, *, default: Any) -> Any:
    value = table.get(key, default)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise fail(f"study.{key}", f"must be a positive integer; got {value!r}")
    return value


# --------------------------------------------------------------------------------------------
# Seeds


def derive_seed(seed: int, terrain: str, m: int, run: int) -> int:
    """The seed of one run: stable across machines, Python versions and processes.

    ``numpy.random.SeedSequence([seed, crc32(terrain), m, run]).generate_state(1, uint32)[0]``,
    with ``terrain`` the terrain's name (its file stem) encoded as UTF-8. Python's ``hash()`` is
    salted per process and therefore never used.

    Examples
    --------
    >>> derive_seed(0, "paper-1", 3, 0) == derive_seed(0, "paper-1", 3, 0)
    True
    """
    entropy = [int(seed), zlib.crc32(terrain.encode("utf-8")), int(m), int(run)]
    return int(np.random.SeedSequence(entropy).generate_state(1, dtype=np.uint32)[0])


# --------------------------------------------------------------------------------------------
# Evaluators: where they come from


class EvaluatorSource(Protocol):
    """Where a study finds its evaluators (the planner's registry, by default).

    It is pickled into every task, so it must be a small object of an importable class.
    """

    def names(self) -> tuple[str, ...]:
        """Registered evaluator names."""
        ...

    def spec(self, name: str) -> Any:
        """The evaluator's spec: ``.deterministic``, ``.learner``, ``.parameters``."""
        ...

    def create(self, name: str, params: Mapping[str, Any]) -> Any:
        """A configured evaluator with ``.evaluate(terrain, robot, m, seed=None)``."""
        ...


@dataclass(frozen=True)
class PlannerSource:
    """The planner's registry (``planner.get_evaluator`` / ``planner.evaluator_spec``)."""

    def names(self) -> tuple[str, ...]:
        import planner

        return tuple(planner.evaluator_names())

    def spec(self, name: str) -> Any:
        import planner

        return planner.evaluator_spec(name)

    def create(self, name: str, params: Mapping[str, Any]) -> Any:
        import planner

        return planner.get_evaluator(name, **params)


# --------------------------------------------------------------------------------------------
# Tasks


@dataclass(frozen=True)
class TerrainInput:
    """A terrain as it travels to a worker: its parsed JSON and a digest of the file's bytes."""

    name: str
    source: str
    digest: str
    data: Mapping[str, Any] = field(repr=False, compare=False)


@dataclass(frozen=True)
class Task:
    """One run of one evaluator: everything a worker needs, nothing from the parent's disk."""

    key: str
    terrain: TerrainInput
    robot: Mapping[str, Any]
    evaluator: str
    params: Mapping[str, Any]
    m: int
    run: int
    seed: int
    source: Any = field(repr=False)

    @property
    def filename(self) -> str:
        """The run file's name in ``OUT/runs``: readable, and unique through a CRC of the key."""
        slug = re.sub(r"[^A-Za-z0-9._-]+", "_", self.key.replace("/", "__"))[:120]
        return f"{slug}-{zlib.crc32(self.key.encode('utf-8')):08x}.json"


@dataclass(frozen=True)
class StudyPlan:
    """A study expanded into tasks, with its evaluators' specs and parameters and config hash."""

    study: Study
    robot: Robot
    terrains: tuple[TerrainInput, ...]
    evaluators: tuple[str, ...]
    specs: Mapping[str, Any]
    params: Mapping[str, Mapping[str, Any]]
    tasks: tuple[Task, ...]
    config: Mapping[str, Any]
    config_hash: str


def plan_tasks(study: Study, source: EvaluatorSource | None = None) -> StudyPlan:
    """Expand a study into its tasks, validating evaluator names and parameters.

    Deterministic evaluators get one task per (terrain, m), with run 0; the others ``study.runs``.
    The ``optimal`` evaluator, when registered, is always planned (it fills ``optimal_distance``).
    """
    source = PlannerSource() if source is None else source
    robot = _load_robot(study)
    terrains = tuple(_terrain_input(path, study) for path in study.terrains)
    evaluators = list(study.evaluators)
    try:
        registered = set(source.names())
    except Exception as exc:  # the planner missing entirely is a setup problem, not a bad study
        raise StudyConfigError(f"{study.source}: cannot list evaluators: {exc}") from exc
    if OPTIMUM not in evaluators and OPTIMUM in registered:
        evaluators.append(OPTIMUM)
    specs: dict[str, Any] = {}
    params: dict[str, dict[str, Any]] = {}
    for name in evaluators:
        try:
            spec = source.spec(name)
        except EvaluatorNotFound as exc:
            raise StudyConfigError(f"{study.source}: study.evaluators: {exc}") from None
        chosen = dict(study.params.get(name, {}))
        if spec.learner and study.cycles is not None:
            chosen["cycles"] = study.cycles
        try:
            source.create(name, chosen)
        except (ParameterError, TypeError) as exc:
            raise StudyConfigError(f"{study.source}: evaluators.{name}: {exc}") from None
        specs[name] = spec
        params[name] = chosen
    tasks: list[Task] = []
    robot_data = robot.to_dict()
    for terrain in terrains:
        for name in evaluators:
            runs = 1 if specs[name].deterministic else study.runs
            for m in study.actions:
                for run in range(runs):
                    tasks.append(
                        Task(
                            key=f"{terrain.name}/{name}/m{m}/r{run}",
                            terrain=terrain,
                            robot=robot_data,
                            evaluator=name,
                            params=params[name],
                            m=m,
                            run=run,
                            seed=derive_seed(study.seed, terrain.name, m, run),
                            source=source,
                        )
                    )
    config = {
        "format": FORMAT_VERSION,
        "name": study.name,
        "terrains": [{"name": t.name, "sha256": t.digest} for t in terrains],
        "robot": robot_data,
        "actions": list(study.actions),
        "runs": study.runs,
        "cycles": study.cycles,
        "evaluators": evaluators,
        "params": {name: _jsonable(params[name]) for name in evaluators},
        # the values every parameter takes, defaults included: a changed default is a changed study
        "effective_params": {
            name: _jsonable({**dict(getattr(specs[name], "parameters", {}) or {}), **params[name]})
            for name in evaluators
        },
        "seed": study.seed,
    }
    return StudyPlan(
        study=study,
        robot=robot,
        terrains=terrains,
        evaluators=tuple(evaluators),
        specs=specs,
        params=params,
        tasks=tuple(tasks),
        config=config,
        config_hash=config_hash(config),
    )


def config_hash(config: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of a normalised study (terrain and robot contents included)."""
    canonical = json.dumps(config, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def _load_robot(study: Study) -> Robot:
    try:
        return load_robot(study.robot)
    except RobotConfigError as exc:
        raise StudyConfigError(f"{study.source}: study.robot: {exc}") from None


def _terrain_input(path: Path, study: Study) -> TerrainInput:
    from terrainkit.terrain import parse_terrain

    raw = path.read_bytes()
    try:
        data = json.loads(raw.decode("utf-8"))
        parse_terrain(data, str(path))  # fail here, once, rather than in every worker
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise StudyConfigError(
            f"{study.source}: study.terrains: {path}: not JSON ({exc})"
        ) from None
    except TerrainFileError as exc:
        raise StudyConfigError(f"{study.source}: study.terrains: {exc}") from None
    return TerrainInput(
        name=path.stem, source=str(path), digest=hashlib.sha256(raw).hexdigest(), data=data
    )


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in sorted(value.items())}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    return value


# --------------------------------------------------------------------------------------------
# The worker side

#: Per worker process: the last few terrains parsed (with their intervals) and evaluators made.
#: Bounded, so that a study over many large maps does not keep them all in memory.
_CACHE_SIZE = 16
_TERRAINS: OrderedDict[str, tuple[Any, Any]] = OrderedDict()
_EVALUATORS: OrderedDict[str, Any] = OrderedDict()


def _cached(cache: OrderedDict[str, Any], key: str, make: Callable[[], Any]) -> Any:
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    value = cache[key] = make()
    while len(cache) > _CACHE_SIZE:
        cache.popitem(last=False)
    return value


def execute_task(task: Task) -> dict[str, Any]:
    """Run one task and return its record: ``{"key", "result", "timing"}`` (plain JSON data).

    Runs in a worker process; terrains and evaluators are cached per process.

    Raises
    ------
    StudyConfigError
        The evaluator or the classification refused the terrain, robot or parameters; the message
        names the run.
    """
    try:
        return _execute(task)
    except TerrainkitError as exc:
        # Re-raised as a plain StudyConfigError: it names the run, and it survives the trip back
        # from a worker process (pickling), which not every error class with a richer __init__ does.
        raise StudyConfigError(f"run {task.key}: {exc}") from None


def _execute(task: Task) -> dict[str, Any]:
    from terrainkit.classify import classify, obstacle_intervals
    from terrainkit.terrain import parse_terrain

    start = time.perf_counter()
    robot = Robot(**{**task.robot, "centers": tuple(task.robot["centers"])})

    def read() -> tuple[Any, Any]:
        terrain = parse_terrain(task.terrain.data, task.terrain.source)
        return terrain, obstacle_intervals(terrain, robot)

    terrain_key = task.terrain.digest + json.dumps(task.robot, sort_keys=True)
    terrain, intervals = _cached(_TERRAINS, terrain_key, read)
    evaluator_key = task.evaluator + json.dumps(_jsonable(task.params), sort_keys=True)
    evaluator = _cached(
        _EVALUATORS, evaluator_key, lambda: task.source.create(task.evaluator, task.params)
    )
    evaluation = evaluator.evaluate(terrain, robot, task.m, seed=task.seed)
    description = classify(terrain, robot, float(evaluation.distance), intervals=intervals)
    counts = {key: int(description.counts[key]) for key in _COUNT_KEYS}
    curve = evaluation.learning_curve
    result = {
        "terrain": task.terrain.name,
        "evaluator": task.evaluator,
        "m": task.m,
        "run": task.run,
        "seed": task.seed,
        "distance": float(evaluation.distance),
        "cycles": None if evaluation.cycles is None else int(evaluation.cycles),
        "cycles_to_max": (
            None if evaluation.cycles_to_max is None else int(evaluation.cycles_to_max)
        ),
        **counts,
        "violations": len(description.violations),
        "actions": [list(action) for action in evaluation.actions],
        "advances": [float(a) for a in evaluation.advances],
        "learning_curve": None if curve is None else [float(c) for c in curve],
        "params": _jsonable(task.params),
    }
    return {
        "key": task.key,
        "result": result,
        "timing": {"wall_s": time.perf_counter() - start},
    }


# --------------------------------------------------------------------------------------------
# Running a study


@dataclass(frozen=True)
class StudyOutcome:
    """What :func:`run_study` did: where, how many runs in all, how many it ran now."""

    out: Path
    config_hash: str
    total: int
    ran: int
    reused: int


Progress = Callable[[int, int, Mapping[str, Any] | None], None]


def run_study(
    study: Study,
    out: str | Path,
    *,
    executor: Any = None,
    force: bool = False,
    source: EvaluatorSource | None = None,
    progress: Progress | None = None,
) -> StudyOutcome:
    """Run every task of ``study`` not yet stored in ``out``; write ``out/results.csv``.

    Parameters
    ----------
    study
        From :func:`load_study`.
    out
        The output folder; created if missing. Runs already stored there are kept.
    executor
        From :mod:`planner.executors` (``map_unordered(fn, tasks)``); default a local process pool.
    force
        Discard the stored runs of a different study instead of refusing.
    source
        Where evaluators come from; default the planner's registry.
    progress
        Called as ``progress(done, total, record)`` after each run is stored (and once at the start
        with ``record=None``).

    Raises
    ------
    StudyConfigError
        ``out`` holds results of a different study (config hash) and ``force`` is false, or ``out``
        is not a study folder.
    """
    from planner.executors import LocalExecutor

    plan = plan_tasks(study, source)
    out = Path(out)
    _prepare_out(out, plan, force)
    runs_dir = out / "runs"
    stored = _stored_keys(runs_dir, plan)
    pending = [task for task in plan.tasks if task.key not in stored]
    # Longest first (runs grow with m), so that no long run starts last and idles the other
    # workers; the order of execution changes nothing in the results.
    pending.sort(key=lambda task: -task.m)
    total = len(plan.tasks)
    done = total - len(pending)
    if progress is not None:
        progress(done, total, None)
    if pending:
        owned = executor is None
        executor = LocalExecutor() if owned else executor
        try:
            for task, record in executor.map_unordered(execute_task, pending):
                _store_run(runs_dir / task.filename, record, plan.config_hash)
                done += 1
                if progress is not None:
                    progress(done, total, record)
        finally:
            if owned:
                executor.close()
    frame = _assemble(plan, runs_dir)
    write_atomic(out / "results.csv", frame.to_csv(index=False, lineterminator="\n"))
    return StudyOutcome(
        out=out,
        config_hash=plan.config_hash,
        total=total,
        ran=len(pending),
        reused=total - len(pending),
    )


def _prepare_out(out: Path, plan: StudyPlan, force: bool) -> None:
    meta_path = out / "study.json"
    if meta_path.is_file():
        try:
            old = json.loads(meta_path.read_text(encoding="utf-8"))
            old_hash = old.get("config_hash")
        except (OSError, ValueError):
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
        meta = {
            "config_hash": plan.config_hash,
            "study_file": plan.study.source,
            "config": plan.config,
            "specs": {
                name: {
                    "deterministic": bool(spec.deterministic),
                    "learner": bool(spec.learner),
                    "parameters": _jsonable(dict(getattr(spec, "parameters", {}) or {})),
                    "description": str(getattr(spec, "description", "")),
                }
                for name, spec in plan.specs.items()
            },
            "seeds": {
                "base": plan.study.seed,
                "derivation": SEED_DERIVATION,
            },
            "tasks": len(plan.tasks),
            "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "versions": versions(),
        }
        write_atomic(meta_path, json.dumps(meta, indent=2, sort_keys=True) + "\n")
    for terrain in plan.terrains:
        target = out / "terrains" / f"{terrain.name}.geojson"
        if not target.is_file():
            document = _classified_geojson(terrain, plan.robot)
            write_atomic(
                target, json.dumps(document, separators=(",", ":"), allow_nan=False) + "\n"
            )


def _clear(out: Path) -> None:
    for name in ("runs", "terrains"):
        shutil.rmtree(out / name, ignore_errors=True)
    for name in ("study.json", "results.csv"):
        (out / name).unlink(missing_ok=True)


def _stored_keys(runs_dir: Path, plan: StudyPlan) -> set[str]:
    keys = {task.key for task in plan.tasks}
    stored: set[str] = set()
    if not runs_dir.is_dir():
        return stored
    for path in runs_dir.glob("*.json"):
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue  # cannot happen with atomic writes, but a hand-edited file is simply rerun
        if record.get("config_hash") == plan.config_hash and record.get("key") in keys:
            stored.add(record["key"])
    for leftover in runs_dir.glob(".*.tmp"):  # a write cut short by kill -9
        leftover.unlink(missing_ok=True)
    return stored


def _store_run(path: Path, record: Mapping[str, Any], digest: str) -> None:
    document = {"config_hash": digest, **record}
    write_atomic(path, json.dumps(document, sort_keys=True, allow_nan=False) + "\n")


def _assemble(plan: StudyPlan, runs_dir: Path) -> Any:
    import pandas as pd

    rows: list[dict[str, Any]] = []
    optimum: dict[tuple[str, int], float] = {}
    for task in plan.tasks:
        record = json.loads((runs_dir / task.filename).read_text(encoding="utf-8"))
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
    for column in ("cycles", "cycles_to_max"):
        frame[column] = frame[column].astype("Int64")
    return frame


def format_actions(actions: Iterable[Sequence[str]]) -> str:
    """``[["R1","L2","R3"], ["L1"]]`` -> ``"R1+L2+R3,L1"`` (the syntax of ``plan --actions``).

    An action that swings no leg is written ``-``.
    """
    return ",".join("+".join(action) if action else "-" for action in actions)


def read_results(out: str | Path) -> Any:
    """``OUT/results.csv`` as a pandas DataFrame with the dtypes :func:`run_study` wrote."""
    import pandas as pd

    frame = pd.read_csv(Path(out) / "results.csv", dtype={"actions": str, "advances": str})
    for column in ("cycles", "cycles_to_max"):
        frame[column] = frame[column].astype("Int64")
    return frame


def _classified_geojson(terrain_input: TerrainInput, robot: Robot) -> dict[str, Any]:
    """The terrain classified at its default distance (``Classification.to_geojson``: each
    obstacle's class, side and records per side; both lanes), plus its start as a feature and a
    ``terrainkit`` member with the distance and counts. The report draws terrains from this."""
    from terrainkit.classify import classify, default_distance, obstacle_intervals
    from terrainkit.terrain import parse_terrain

    terrain = parse_terrain(terrain_input.data, terrain_input.source)
    intervals = obstacle_intervals(terrain, robot)
    distance = float(default_distance(terrain, intervals))
    description = classify(terrain, robot, distance, intervals=intervals)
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
        "counts": {key: int(description.counts[key]) for key in _COUNT_KEYS},
        "violations": len(description.violations),
        "robot": robot.to_dict(),
    }
    return _jsonable_document(document)


def _jsonable_document(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable_document(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable_document(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def versions() -> dict[str, str]:
    """Versions of Python and of the packages whose behaviour a study's results depend on."""
    found = {"python": platform.python_version()}
    for package in ("terrainkit", "numpy", "scipy", "shapely", "pandas", "distributed"):
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = "not installed"
    return found
