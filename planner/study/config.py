"""Study files: the TOML that names a study's terrains, robot, m values, evaluators and seed.

:func:`load_study` reads and validates one (see ``docs/study.md``); :func:`parse_study` validates an
already-parsed mapping. A study's terrains are files (``study.terrains``), generated sets
(``[[study.generated]]``, :class:`GeneratedSet`), or both; its evaluators are registered names or
named variants of one (``[evaluators.NAME]`` with ``evaluator = "BASE"``). Everything a study does
with the result is in :mod:`planner.study.tasks` (expansion into runs), :mod:`planner.study.run`
(running) and :mod:`planner.study.results` (the output folder).
"""

from __future__ import annotations

import glob
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from terrainkit._io import read_toml
from terrainkit.errors import ParameterError, StudyConfigError
from terrainkit.limits import check_at_most, limit

if TYPE_CHECKING:  # imported where built: the study file is read before numpy is needed
    from terrainkit.context import HeightmapOptions

__all__ = ["COUNT_KEYS", "OPTIMUM", "SHAPES", "GeneratedSet", "Study", "load_study", "parse_study"]

#: The evaluator whose distance fills ``optimal_distance``; run once per (terrain, m) if registered.
OPTIMUM = "optimal"

_STUDY_KEYS = (
    "name",
    "terrains",
    "generated",
    "robot",
    "actions",
    "runs",
    "cycles",
    "evaluators",
    "seed",
    "replicates",
    "run_timeout",
    *("step_height", "cell_size", "ground_window"),
)
#: Seconds a run of a plugin may take before it is ended with its processes and recorded as
#: failed (``study.run_timeout``; planner.guest).
RUN_TIMEOUT = 3600.0
_TOP_KEYS = ("study", "evaluators")
#: The requested counts of a generated set (``terrainkit.generate.COUNT_KEYS``, Table 2's order).
COUNT_KEYS: tuple[str, ...] = ("small_left", "large_left", "small_right", "large_right")
#: Obstacle shapes of a generated set (``terrainkit generate --shapes``).
SHAPES: tuple[str, ...] = ("rect", "convex", "any")
_GENERATED_KEYS = ("name", "count", "seed", "distance", "shapes", *COUNT_KEYS)
#: The key of an ``[evaluators.NAME]`` table that makes NAME a variant of a registered evaluator.
VARIANT_KEY = "evaluator"
#: Names of terrains, generated sets and variants: they become file names and run keys.
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


@dataclass(frozen=True)
class GeneratedSet:
    """A set of generated terrains (one ``[[study.generated]]`` table).

    The set is exactly what ``terrainkit generate --count COUNT --seed SEED --distance D
    --shapes S --small-left ...`` writes (:func:`terrainkit.generate.generate_terrains` with
    ``SeedSequence(seed)``), for the study's robot; its terrains are named ``NAME-0001``, ...

    Parameters
    ----------
    name
        The prefix of its terrains' names.
    count
        How many terrains.
    counts
        The requested counts per class and side: a number, or an inclusive range ``(lo, hi)``
        drawn per terrain.
    distance
        The distance D [mm] the counts are for (written into each terrain's start).
    shapes
        ``"rect"``, ``"convex"`` or ``"any"``.
    seed
        The set's seed: the same seed, the same bytes.
    """

    name: str
    count: int
    counts: Mapping[str, int | tuple[int, int]]
    distance: float
    shapes: str
    seed: int

    @property
    def terrain_names(self) -> tuple[str, ...]:
        """The names of its terrains, in order (``NAME-0001``, ...)."""
        width = max(4, len(str(self.count)))
        return tuple(f"{self.name}-{i:0{width}d}" for i in range(1, self.count + 1))

    def to_config(self) -> dict[str, object]:
        """The set's definition as plain JSON data (counted in the config hash)."""
        return {
            "name": self.name,
            "count": self.count,
            "counts": {k: list(v) if isinstance(v, tuple) else v for k, v in self.counts.items()},
            "distance": self.distance,
            "shapes": self.shapes,
            "seed": self.seed,
        }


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
    generated
        Generated sets (``[[study.generated]]``), whose terrains follow the files.
    robot
        Robot file, or None for the bundled default robot.
    actions
        The m values.
    runs
        Runs per (terrain, m, evaluator) cell of a non-deterministic evaluator.
    cycles
        Learning cycles given to every learner, or None for each learner's default.
    evaluators
        Evaluator names, in the file's order: registered names or names of variants.
    seed
        The base seed every run's seed is derived from (:func:`derive_seed`).
    params
        Hyperparameter overrides per evaluator (``[evaluators.NAME]`` tables, without the
        ``evaluator`` key).
    bases
        Variant name -> the registered evaluator it configures (``evaluator = "BASE"``); names
        absent here are registered evaluators themselves (see :meth:`base`).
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
    generated: tuple[GeneratedSet, ...] = ()
    bases: Mapping[str, str] = field(default_factory=dict)
    #: Replicate studies the runs form: runs ``k*r ... (k+1)*r - 1`` of each cell (``r`` = runs /
    #: replicates) are replicate ``k``, each run with its own derived seed (the report groups them).
    replicates: int = 1
    #: Seconds a plugin's run may take (``study.run_timeout``): past it, the run is ended with
    #: its processes and recorded as failed. Not part of the config hash (results are the same).
    run_timeout: float = RUN_TIMEOUT
    #: How heightmap terrains become obstacles (``study.step_height``, ``study.cell_size``,
    #: ``study.ground_window``; a ``terrainkit.context.HeightmapOptions``), None without them.
    heights: HeightmapOptions | None = None

    def base(self, name: str) -> str:
        """The registered evaluator that runs under ``name`` (``name`` itself unless a variant).

        Examples
        --------
        >>> study = parse_study({"study": {"generated": [{"count": 2, "seed": 1}], "actions": [3],
        ...     "evaluators": ["qlearning-mm"]}, "evaluators": {"qlearning-mm": {
        ...     "evaluator": "qlearning", "reward_unit": "mm"}}})
        >>> study.base("qlearning-mm"), study.params["qlearning-mm"]
        ('qlearning', {'reward_unit': 'mm'})
        """
        return self.bases.get(name, name)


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

    generated = _generated_sets(table, fail)
    terrains = _terrain_paths(table, base, fail, required=not generated)
    names = {p.stem for p in terrains}
    for generated_set in generated:
        for terrain_name in generated_set.terrain_names:
            if terrain_name in names:
                raise fail(
                    "study.generated",
                    f"set {generated_set.name!r} names a terrain {terrain_name!r} that the study "
                    "already has: give the set another name",
                )
            names.add(terrain_name)
    robot_entry = table.get("robot")
    robot: Path | None = None
    if robot_entry is not None:
        if not isinstance(robot_entry, str) or not robot_entry:
            raise fail("study.robot", f"must be a path string; got {robot_entry!r}")
        if "\0" in robot_entry:
            raise fail("study.robot", f"{robot_entry!r} holds a NUL character; no path does")
        robot = (base / robot_entry).resolve()
        if not robot.is_file():
            raise fail("study.robot", f"no such file: {robot}")

    actions = _int_list(table, "actions", fail, required=True)
    runs = _positive_int(table, "runs", fail, default=1)
    cycles = _positive_int(table, "cycles", fail, default=None)
    # replicate studies of one design: each cell's runs split into blocks of runs / replicates
    replicates = _positive_int(table, "replicates", fail, default=1)
    if runs % replicates:
        raise fail("study.replicates", f"must divide study.runs = {runs}; got {replicates}")
    # the study's limits (docs/cli.md), before anything is planned or allocated
    _within(source, "study-terrains", len(names), f"study.terrains: {len(names)} terrains")
    _within(source, "study-m", max(actions), f"study.actions: m = {max(actions)}")
    _within(source, "study-runs", runs, f"study.runs = {runs}")
    if cycles is not None:
        _within(source, "study-cycles", cycles, f"study.cycles = {cycles}")
    run_timeout = table.get("run_timeout", RUN_TIMEOUT)
    if (
        isinstance(run_timeout, bool)
        or not isinstance(run_timeout, int | float)
        or not 0 < run_timeout <= 10**7
    ):
        raise fail("study.run_timeout", f"must be seconds in (0, 1e7]; got {run_timeout!r}")
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail("study.seed", f"must be an integer >= 0; got {seed!r}")
    heights = _heightmap_options(table, terrains, fail)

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
    bases: dict[str, str] = {}
    for evaluator, values in overrides.items():
        where = f"evaluators.{evaluator}"
        if evaluator not in evaluators and evaluator != OPTIMUM:
            raise fail(where, f"not in study.evaluators ({', '.join(evaluators)})")
        if not isinstance(values, Mapping):
            raise fail(where, "must be a table of parameter = value")
        if "cycles" in values:
            raise fail(f"{where}.cycles", "set learning cycles with study.cycles")
        chosen = dict(values)
        if VARIANT_KEY in chosen:
            chosen_base = chosen.pop(VARIANT_KEY)
            if not isinstance(chosen_base, str) or not _NAME.fullmatch(chosen_base):
                raise fail(
                    f"{where}.{VARIANT_KEY}",
                    f"must be the name of a registered evaluator; got {chosen_base!r}",
                )
            if chosen_base != evaluator:
                if not _NAME.fullmatch(evaluator):
                    raise fail(
                        where,
                        "a variant's name may hold only letters, digits, '.', '_' and '-' "
                        "(and start with a letter or digit)",
                    )
                if evaluator == OPTIMUM:
                    raise fail(where, f"{OPTIMUM!r} fills optimal_distance: it cannot be a variant")
                bases[evaluator] = chosen_base
        params[evaluator] = chosen

    n_terrains = len(terrains) + sum(g.count for g in generated)
    tasks = n_terrains * len(actions) * len(evaluators) * runs
    _within(source, "study-tasks", tasks, f"{tasks:,} runs in all")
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
        generated=generated,
        bases=bases,
        replicates=replicates,
        run_timeout=float(run_timeout),
        heights=heights,
    )


def _heightmap_options(
    table: Mapping[str, Any], terrains: tuple[Path, ...], fail: Callable
) -> HeightmapOptions | None:
    """The study's ``HeightmapOptions`` (``study.step_height``, ``study.cell_size``,
    ``study.ground_window``, mm), or None; a heightmap terrain needs a step height."""
    keys = ("step_height", "cell_size", "ground_window")
    given = {key: table[key] for key in keys if key in table}
    if not given:
        from terrainkit._raster import RASTER_SUFFIXES

        rasters = [p for p in terrains if p.suffix.lower() in RASTER_SUFFIXES]
        if rasters:
            raise fail(
                "study.step_height",
                f"missing: {rasters[0].name} is a heightmap; name the step height (mm) its "
                "obstacles stand out of the ground by, e.g. step_height = 2.0",
            )
        return None
    if "step_height" not in given:
        other = next(iter(given))
        raise fail("study.step_height", f"missing: study.{other} is for heightmaps, which need it")
    for key, value in given.items():
        number = not isinstance(value, bool) and isinstance(value, int | float)
        if not number or not math.isfinite(value) or value <= 0:
            raise fail(f"study.{key}", f"must be a number of mm > 0; got {value!r}")
    from terrainkit.context import HeightmapOptions

    try:
        return HeightmapOptions(**given)
    except ParameterError as exc:  # past a limit: the line names it
        raise fail(f"study.{exc.parameter or 'step_height'}", str(exc)) from None


def _generated_sets(table: Mapping[str, Any], fail: Callable) -> tuple[GeneratedSet, ...]:
    entries = table.get("generated")
    if entries is None:
        return ()
    if isinstance(entries, Mapping):
        entries = [entries]
    if not isinstance(entries, list) or not entries:
        raise fail("study.generated", "must be one or more [[study.generated]] tables")
    sets: list[GeneratedSet] = []
    most = int(limit("count"))
    for index, entry in enumerate(entries):
        where = f"study.generated[{index}]"
        if not isinstance(entry, Mapping):
            raise fail(where, "must be a table (count, seed, distance, shapes, counts)")
        for key in entry:
            if key not in _GENERATED_KEYS:
                raise fail(f"{where}.{key}", f"unknown key (allowed: {', '.join(_GENERATED_KEYS)})")
        name = entry.get("name", "generated" if len(entries) == 1 else f"generated{index + 1}")
        if not isinstance(name, str) or not _NAME.fullmatch(name):
            raise fail(
                f"{where}.name",
                f"must be a name of letters, digits, '.', '_' and '-'; got {name!r}",
            )
        if any(other.name == name for other in sets):
            raise fail(f"{where}.name", f"two generated sets are named {name!r}")
        count = entry.get("count")
        if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= most:
            raise fail(f"{where}.count", f"must be an integer in [1, {most}]; got {count!r}")
        seed = entry.get("seed")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise fail(
                f"{where}.seed",
                f"must be an integer >= 0 (the same seed writes the same terrains); got {seed!r}",
            )
        distance = entry.get("distance", 140.0)
        if (
            isinstance(distance, bool)
            or not isinstance(distance, int | float)
            or not 0 < distance < float("inf")
        ):
            raise fail(f"{where}.distance", f"must be a positive number of mm; got {distance!r}")
        shapes = entry.get("shapes", "any")
        if shapes not in SHAPES:
            raise fail(f"{where}.shapes", f"must be one of {', '.join(SHAPES)}; got {shapes!r}")
        counts: dict[str, int | tuple[int, int]] = {}
        for key in COUNT_KEYS:
            value = entry.get(key, 0)
            if _count(value):
                counts[key] = value
            elif isinstance(value, list) and len(value) == 2 and all(map(_count, value)):
                if value[0] > value[1]:
                    raise fail(f"{where}.{key}", f"a range [lo, hi] needs lo <= hi; got {value!r}")
                counts[key] = (value[0], value[1])
            else:
                raise fail(
                    f"{where}.{key}",
                    f"must be a count >= 0 or a range [lo, hi] of counts; got {value!r}",
                )
        sets.append(GeneratedSet(name, count, counts, float(distance), shapes, seed))
    return tuple(sets)


def _within(source: str, name: str, value: int, what: str) -> None:
    """Refuse ``value`` past the limit ``name`` (:mod:`terrainkit.limits`) naming the file."""
    try:
        check_at_most(name, value, what)
    except ParameterError as exc:
        raise StudyConfigError(f"{source}: {exc}") from None


def _count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _terrain_paths(
    table: Mapping[str, Any], base: Path, fail: Callable, *, required: bool = True
) -> tuple[Path, ...]:
    entries = table.get("terrains")
    if entries is None:
        if not required:
            return ()
        raise fail(
            "study.terrains",
            "missing: list terrain files (globs allowed) or declare [[study.generated]] sets",
        )
    if isinstance(entries, str):
        entries = [entries]
    if not isinstance(entries, list) or not entries or not all(isinstance(e, str) for e in entries):
        raise fail("study.terrains", f"must be a non-empty list of paths; got {entries!r}")
    paths: list[Path] = []
    for entry in entries:
        if "\0" in entry:
            raise fail("study.terrains", f"{entry!r} holds a NUL character; no path does")
        pattern = str(base / entry)
        if glob.has_magic(entry):
            found = sorted(p.resolve() for p in _glob(base, entry, fail))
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


def _glob(base: Path, entry: str, fail: Callable) -> list[Path]:
    """The files a glob of ``study.terrains`` matches, relative to ``base``: ``*``, ``?`` and
    ``[...]`` within a name, ``**`` any number of folders. A link to a folder is not entered
    (a link loop cannot hang planning), names starting with ``.`` match only a pattern that
    starts so (as :mod:`glob`), and at most the ``study-glob`` limit of folder entries is
    visited (:mod:`terrainkit.limits`); past it the study is refused in one line."""
    import fnmatch
    import os

    parts = [p for p in Path(entry).parts]
    root = Path(parts[0]) if Path(entry).is_absolute() else base
    if Path(entry).is_absolute():
        parts = parts[1:]
    bound = int(limit("study-glob"))
    visited = 0
    found: set[Path] = set()

    def entries(folder: Path) -> list[os.DirEntry[str]]:
        nonlocal visited
        try:
            with os.scandir(folder) as listing:
                items = []
                for item in listing:
                    visited += 1
                    if visited > bound:
                        raise fail(
                            "study.terrains",
                            f"{entry!r} visits more than {bound:,} folder entries (the "
                            "study-glob limit); name the files or a narrower pattern, or raise "
                            "it with TERRAINKIT_MAX_GLOB=N",
                        )
                    items.append(item)
                return items
        except OSError:
            return []

    def is_folder(item: os.DirEntry[str]) -> bool:
        try:
            return item.is_dir(follow_symlinks=False)
        except OSError:
            return False

    def walk(folder: Path, rest: list[str]) -> None:
        if not rest:
            return
        head, tail = rest[0], rest[1:]
        if head == "**":
            walk(folder, tail)  # zero folders
            for item in entries(folder):
                if item.name.startswith("."):
                    continue
                if is_folder(item):
                    walk(Path(item.path), rest)
                elif not tail and item.is_file():
                    found.add(Path(item.path))
            return
        if not glob.has_magic(head):
            target = folder / head
            if not tail:
                if target.is_file():
                    found.add(target)
            elif target.is_dir():
                walk(target, tail)
            return
        for item in entries(folder):
            if item.name.startswith(".") and not head.startswith("."):
                continue
            if not fnmatch.fnmatchcase(item.name, head):
                continue
            if not tail:
                try:
                    if item.is_file():
                        found.add(Path(item.path))
                except OSError:
                    continue
            elif is_folder(item):
                walk(Path(item.path), tail)

    walk(root, parts)
    return sorted(found)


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
