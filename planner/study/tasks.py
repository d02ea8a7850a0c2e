"""A study expanded into tasks: one per run, each with its seed, and the study's config hash.

:func:`plan_tasks` reads every terrain once, through the core's reader (so a study judges a
terrain file exactly as ``terrainkit classify`` does), generates the study's generated sets and
reads their bytes through the same reader, refuses a terrain whose path the robot cannot walk
(:func:`terrainkit.validate.path_problems`, as ``plan`` does), checks the evaluators (registered
names or named variants) and their parameters, and gives one :class:`Task` per (terrain,
evaluator, m, run). A task carries everything a worker needs — the terrain's bytes, the robot,
the evaluator's name and parameters, the seed — and nothing from the parent's disk, so it runs the
same on this machine or on a Dask cluster.
"""

from __future__ import annotations

import hashlib
import json
import re
import zlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from planner.study.config import OPTIMUM, GeneratedSet, Study
from terrainkit._io import encode_text, plain_json
from terrainkit.context import MapContext
from terrainkit.errors import (
    EvaluatorNotFound,
    ParameterError,
    RobotConfigError,
    StudyConfigError,
)
from terrainkit.io import describe, load_terrain, read_terrain
from terrainkit.problems import Problem, first_error
from terrainkit.robot import Robot, load_robot
from terrainkit.terrain import Terrain

__all__ = [
    "FORMAT_VERSION",
    "SEED_DERIVATION",
    "EvaluatorSource",
    "PlannerSource",
    "StudyPlan",
    "Task",
    "TerrainInput",
    "UnwalkableTerrain",
    "config_hash",
    "derive_seed",
    "plan_tasks",
    "read_terrain_bytes",
    "run_filename",
]

#: How :func:`derive_seed` makes a run's seed (written into ``study.json``).
SEED_DERIVATION = "SeedSequence([seed, crc32(terrain name), m, run]).generate_state(1, uint32)[0]"
#: Bumped whenever the layout of the output folder or the seed derivation changes. 2: a walk
#: that gets stuck is a result (``stopped_at``, ``stop_reason`` in run records and results.csv).
#: 3: a run file records its walk (``trunk``, ``feet``, ``crossings``; docs/study.md).
FORMAT_VERSION = 3


class UnwalkableTerrain(StudyConfigError):
    """A readable terrain whose path the robot cannot walk (``terrainkit study`` exits 1).

    The message is one line naming the file and the first path finding of severity error
    (:func:`terrainkit.validate.path_problems`, docs/verdicts.md); ``problems`` holds them all.
    """

    def __init__(self, message: str, problems: tuple[Problem, ...] = ()) -> None:
        self.problems = problems
        super().__init__(message)

    def __reduce__(self):  # type: ignore[no-untyped-def]
        return type(self), (str(self), self.problems)


# --------------------------------------------------------------------------------------------
# Seeds


def derive_seed(seed: int, terrain: str, m: int, run: int) -> int:
    """The seed of one run: stable across machines, Python versions and processes.

    ``numpy.random.SeedSequence([seed, crc32(terrain), m, run]).generate_state(1, uint32)[0]``,
    with ``terrain`` the terrain's name (its file stem) encoded as UTF-8. Python's ``hash()`` is
    salted per process and therefore never used. The evaluator is not an input: every evaluator
    and every variant of one get the same seed in the same (terrain, m, run), a paired comparison.

    Examples
    --------
    >>> derive_seed(0, "paper-1", 3, 0) == derive_seed(0, "paper-1", 3, 0)
    True
    """
    entropy = [int(seed), zlib.crc32(terrain.encode("utf-8")), int(m), int(run)]
    return int(np.random.SeedSequence(entropy).generate_state(1, dtype=np.uint32)[0])


def run_filename(key: str) -> str:
    """The run file's name in ``OUT/runs``: readable, and unique through a CRC of the key."""
    slug = re.sub(r"[^A-Za-z0-9._-]+", "_", key.replace("/", "__"))[:120]
    return f"{slug}-{zlib.crc32(key.encode('utf-8')):08x}.json"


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
    """A terrain as it travels to a worker: the file's bytes and their SHA-256.

    Workers read ``content`` with :func:`read_terrain_bytes`, the core's reader, once per
    process (they cache by ``digest``). ``generated`` names the generated set a terrain comes
    from (None for a file); the study folder keeps the bytes of generated terrains.
    """

    name: str
    source: str
    digest: str
    content: bytes = field(repr=False, compare=False)
    generated: str | None = None


@dataclass(frozen=True)
class Task:
    """One run of one evaluator: everything a worker needs, nothing from the parent's disk.

    ``evaluator`` is the name the study runs it under (a registered name or a variant's name,
    the ``evaluator`` column of ``results.csv``); ``base`` the registered evaluator it creates
    (None: ``evaluator`` itself).
    """

    key: str
    terrain: TerrainInput
    robot: Mapping[str, Any]
    evaluator: str
    params: Mapping[str, Any]
    m: int
    run: int
    seed: int
    source: Any = field(repr=False)
    base: str | None = None

    @property
    def registered(self) -> str:
        """The registered evaluator this task creates (its variant's base, or its name)."""
        return self.evaluator if self.base is None else self.base

    @property
    def filename(self) -> str:
        """The run file's name in ``OUT/runs`` (:func:`run_filename` of its key)."""
        return run_filename(self.key)


@dataclass(frozen=True)
class StudyPlan:
    """A study expanded into tasks, with its evaluators' specs and parameters and config hash.

    ``parsed`` holds each terrain as the parent read it (by name), for the classified copies
    the study folder keeps; tasks carry only the bytes. ``warnings`` are the reader's warnings
    on the terrain files (say a UTF-8 byte-order mark), one line each, as ``classify`` shows them.
    """

    study: Study
    robot: Robot
    terrains: tuple[TerrainInput, ...]
    evaluators: tuple[str, ...]
    specs: Mapping[str, Any]
    params: Mapping[str, Mapping[str, Any]]
    tasks: tuple[Task, ...]
    config: Mapping[str, Any]
    config_hash: str
    parsed: Mapping[str, Terrain] = field(default_factory=dict, repr=False, compare=False)
    warnings: tuple[str, ...] = ()


def plan_tasks(study: Study, source: EvaluatorSource | None = None) -> StudyPlan:
    """Expand a study into its tasks, validating terrains, evaluator names and parameters.

    Deterministic evaluators get one task per (terrain, m), with run 0; the others ``study.runs``.
    The ``optimal`` evaluator, when registered, is always planned (it fills ``optimal_distance``).

    Raises
    ------
    TerrainFileError
        A terrain file cannot be read: the core reader's message (file, feature, what is wrong),
        the same that ``terrainkit classify`` gives for that file.
    StudyConfigError
        The robot, an evaluator name or an evaluator parameter is refused.
    """
    source = PlannerSource() if source is None else source
    robot = _load_robot(study)
    parsed: dict[str, Terrain] = {}
    terrains: list[TerrainInput] = []
    warnings: list[str] = []
    for terrain_input, terrain, found in _terrain_inputs(study, robot):
        _refuse_unwalkable(terrain, robot)
        terrains.append(terrain_input)
        parsed[terrain_input.name] = terrain
        warnings.extend(found)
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
        base = study.base(name)
        where = f"evaluators.{name}.evaluator" if base != name else "study.evaluators"
        try:
            spec = source.spec(base)
        except EvaluatorNotFound as exc:
            raise StudyConfigError(f"{study.source}: {where}: {exc}") from None
        if base != name and name in registered:
            raise StudyConfigError(
                f"{study.source}: evaluators.{name}: names the registered evaluator {name!r}; "
                f"give the variant of {base!r} another name"
            )
        chosen = dict(study.params.get(name, {}))
        if spec.learner and study.cycles is not None:
            chosen["cycles"] = study.cycles
        try:
            source.create(base, chosen)
        except (ParameterError, TypeError) as exc:
            raise StudyConfigError(f"{study.source}: evaluators.{name}: {exc}") from None
        specs[name] = spec
        params[name] = chosen
    tasks: list[Task] = []
    robot_data = robot.to_dict()
    for terrain in terrains:
        for name in evaluators:
            runs = 1 if specs[name].deterministic else study.runs
            base = study.base(name)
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
                            base=None if base == name else base,
                        )
                    )
    config: dict[str, Any] = {
        "format": FORMAT_VERSION,
        "name": study.name,
        "terrains": [{"name": t.name, "sha256": t.digest} for t in terrains],
        "robot": robot_data,
        "actions": list(study.actions),
        "runs": study.runs,
        "cycles": study.cycles,
        "evaluators": evaluators,
        "params": {name: plain_json(params[name], nonfinite="repr") for name in evaluators},
        # the values every parameter takes, defaults included: a changed default is a changed study
        "effective_params": {
            name: plain_json(
                {**dict(getattr(specs[name], "parameters", {}) or {}), **params[name]},
                nonfinite="repr",
            )
            for name in evaluators
        },
        "seed": study.seed,
    }
    # Present only when used, so that the hash of a study without them is what it always was.
    variants = {name: study.base(name) for name in evaluators if study.base(name) != name}
    if variants:
        config["variants"] = variants
    if study.generated:
        config["generated"] = [generated.to_config() for generated in study.generated]
    if study.replicates > 1:
        config["replicates"] = study.replicates
    if study.heights is not None:  # how the heightmaps were read (the window: its effective mm)
        config["heightmap"] = {
            "step_height": study.heights.step_height,
            "cell_size": study.heights.cell_size,
            "ground_window": study.heights.window(robot),
        }
    return StudyPlan(
        study=study,
        robot=robot,
        terrains=tuple(terrains),
        evaluators=tuple(evaluators),
        specs=specs,
        params=params,
        tasks=tuple(tasks),
        config=config,
        config_hash=config_hash(config),
        parsed=parsed,
        warnings=tuple(warnings),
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


def read_terrain_bytes(content: bytes, source: str) -> Terrain:
    """A terrain file's bytes read by the core's reader; ``source`` names it in messages.

    Raises
    ------
    TerrainFileError
        The bytes are not a readable terrain; the message names ``source`` and the feature.
    """
    return load_terrain(content, name=source)


def _terrain_inputs(
    study: Study, robot: Robot
) -> Iterator[tuple[TerrainInput, Terrain, list[str]]]:
    """Every terrain of the study, read by the core's reader: the files, then the generated sets."""
    context = MapContext(robot=robot, heights=study.heights)  # heightmaps as classify reads them
    for path in study.terrains:
        yield _read_terrain_input(path, context)
    for index, generated in enumerate(study.generated):
        yield from _generated_inputs(study, index, generated, robot)


def _generated_inputs(
    study: Study, index: int, generated: GeneratedSet, robot: Robot
) -> Iterator[tuple[TerrainInput, Terrain, list[str]]]:
    """The terrains of one generated set, as ``terrainkit generate`` writes them, read back."""
    from terrainkit.generate import dumps_terrain, generate_terrains

    where = f"{study.source}: study.generated[{index}]"
    drawn = generate_terrains(
        generated.count,
        robot,
        counts=generated.counts,
        distance=generated.distance,
        seed=np.random.SeedSequence(generated.seed),
        shapes=generated.shapes,  # type: ignore[arg-type]
    )
    names = iter(generated.terrain_names)
    while True:
        try:
            data = next(drawn, None)
        except ParameterError as exc:  # the request cannot be placed: the generator says why
            raise StudyConfigError(f"{where}: {exc}") from None
        if data is None:
            return
        name = next(names)
        content = dumps_terrain(data).encode("utf-8")
        # named like the file the study folder keeps it as: the terrain's name is its stem
        source = f"{where}/{name}.geojson"
        reading = read_terrain(content, name=source)
        error = first_error(reading.problems)
        if error is not None or reading.terrain is None:
            raise (error or Problem.of("internal-error", "no terrain")).to_error(source)
        terrain = reading.terrain
        digest = hashlib.sha256(content).hexdigest()
        found = [describe(problem, terrain.source) for problem in reading.problems]
        yield TerrainInput(name, source, digest, content, generated.name), terrain, found


def _refuse_unwalkable(terrain: Terrain, robot: Robot) -> None:
    """Raise :class:`UnwalkableTerrain` when the terrain's path has a finding of severity error,
    judged at its described distance as ``classify`` and ``plan`` judge it (docs/verdicts.md)."""
    from terrainkit.classify import survey
    from terrainkit.validate import path_problems

    errors = tuple(
        problem
        for problem in path_problems(survey(terrain, robot).classify())
        if problem.severity == "error"
    )
    if not errors:
        return
    more = len(errors) - 1
    also = f" (and {more} more: terrainkit validate {terrain.source})" if more else ""
    raise UnwalkableTerrain(f"{describe(errors[0], terrain.source)}; not studied{also}", errors)


def _read_back(content: bytes, source: str) -> Terrain:
    """A terrain's GeoJSON read by the core's reader, as the workers will read it."""
    reading = read_terrain(content, name=source)
    error = first_error(reading.problems)
    if error is not None or reading.terrain is None:
        raise (error or Problem.of("internal-error", "no terrain")).to_error(source)
    return reading.terrain


def _read_terrain_input(
    path: Path, context: MapContext | None = None
) -> tuple[TerrainInput, Terrain, list[str]]:
    """One terrain file read once, through the core's reader and its limits (``input-bytes``,
    and those of OGR sources and heightmaps: a map ``classify`` refuses is refused here in the
    same line, and one it reads is studied), in ``context`` (the study's robot and heightmap
    options); its bytes travel to the workers (an OGR source's or a heightmap's terrain as
    GeoJSON)."""
    reading = (
        read_terrain(path, name=str(path))
        if context is None
        else context.read(path, name=str(path))
    )
    error = first_error(reading.problems)
    if error is not None:
        raise error.to_error(reading.source)
    terrain = reading.terrain
    if terrain is None:  # pragma: no cover - the reader gives a terrain when nothing is an error
        raise StudyConfigError(f"{path}: not a terrain")
    content = reading.raw
    if content is None:
        # An OGR source (a GeoPackage, a Shapefile, ...) or a heightmap (its obstacle
        # polygons, found with the study's step height): the terrain as the reader read it, in
        # GeoJSON with its frame (units, CRS, start), is what travels to the workers and what
        # the config hash counts; the workers read it by the same reader.
        content = encode_text(json.dumps(terrain.to_geojson(), separators=(",", ":")))
        terrain = _read_back(content, str(path))
    digest = hashlib.sha256(content).hexdigest()
    warnings = [describe(problem, terrain.source) for problem in reading.problems]
    return TerrainInput(path.stem, str(path), digest, content), terrain, warnings
