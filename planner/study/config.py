"""Study files: the TOML that names a study's terrains, robot, m values, evaluators and seed.

:func:`load_study` reads and validates one (see ``docs/study.md``); :func:`parse_study` validates an
already-parsed mapping. Everything a study does with the result is in :mod:`planner.study.tasks`
(expansion into runs), :mod:`planner.study.run` (running) and :mod:`planner.study.results` (the
output folder).
"""

from __future__ import annotations

import glob
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from terrainkit._io import read_toml
from terrainkit.errors import StudyConfigError

__all__ = ["OPTIMUM", "Study", "load_study", "parse_study"]

#: The evaluator whose distance fills ``optimal_distance``; run once per (terrain, m) if registered.
OPTIMUM = "optimal"

_STUDY_KEYS = ("name", "terrains", "robot", "actions", "runs", "cycles", "evaluators", "seed")
_TOP_KEYS = ("study", "evaluators")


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
