"""Where the feet landed: each counted obstacle of a walk, crossed or only reached.

Table 2 counts an obstacle for a walk of distance D when it lies on the path section the leg
workspaces sweep, up to the front of the front workspace at ``u = D + front``. That does not say a
foot got past it: the walk may end with its front foot in front of it. An obstacle is **crossed**
when a foot of its side has landed beyond its far end (``u > u_end``, along the walking direction)
after some action of the walk; otherwise it was only **reached**.

The footholds come from replaying a run's recorded actions on the walking model
(:class:`planner.model.WalkingModel`); the obstacles' extents along the path from the
classification records (``u_start``, ``u_end``) at the walked distance.

A study of hundreds of terrains replays thousands of walks at thousands of distances, so
:class:`Replays` classifies each terrain once, at the farthest distance any of its walks needs,
and takes the records at a shorter distance D as those rows with ``u_start <= front + D`` (the
records of every distance are the rows of the farthest one that satisfy the same test, in the
same order: the test classify applies, see :class:`Obstacles`). From :data:`PARALLEL_WALKS`
walks on, a second (forked) process replays half of the terrains (:meth:`Replays.prefetch`).

A little over 500 lines: the cache of models, classifications and replays (:class:`Replays`)
stays beside the crossing rule it serves, so that both read as one.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from terrainkit.classify import classify
from terrainkit.errors import TerrainFileError, TerrainkitError
from terrainkit.robot import LEGS, Robot
from terrainkit.terrain import Terrain

__all__ = [
    "Crossing",
    "Obstacles",
    "Replays",
    "Walk",
    "run_crossings",
    "study_crossings",
    "study_walks",
    "walk_crossings",
]


@dataclass(frozen=True)
class Crossing:
    """One obstacle counted for a walk, and how far the feet of its side got.

    ``crossed``: a foot of ``side`` landed beyond ``u_end``; then ``leg`` is the first such foot,
    ``action`` the action (1-based) it landed in and ``foot_u`` where. Otherwise ``leg`` and
    ``foot_u`` are the foremost foot of that side at the end of the walk (``action`` None).
    """

    side: str
    cls: str
    ids: tuple[str, ...]
    u_start: float
    u_end: float
    crossed: bool
    leg: str
    foot_u: float
    action: int | None

    @property
    def status(self) -> str:
        return "crossed" if self.crossed else "reached"

    def to_dict(self) -> dict[str, Any]:
        # the fields in order, as dataclasses.asdict gives them (without its deep copies)
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return fields | {"ids": list(self.ids), "status": self.status}

    def describe(self) -> str:
        """E.g. ``large left obstacle at 95.5–107.7 mm: only reached, L1 ends at 95 mm``."""
        where = f"{self.cls} {self.side} obstacle at {self.u_start:g}–{self.u_end:g} mm"
        if self.crossed:
            landed = f"{self.leg} landed at {self.foot_u:g} mm in action {self.action}"
            return f"{where}: crossed, {landed}"
        return f"{where}: only reached, {self.leg} ends at {self.foot_u:g} mm"


def _name(leg: Any) -> str:
    return str(getattr(leg, "name", leg))


_LEG_NAMES = tuple(_name(leg) for leg in LEGS)


@functools.lru_cache(maxsize=1 << 16)
def _parsed(actions: str) -> tuple[Any, ...]:
    """``planner.actions.parse_actions``, once per text (a study's runs repeat their walks)."""
    from planner.actions import parse_actions

    return parse_actions(actions)


@dataclass(frozen=True)
class Obstacles:
    """The classification records of one terrain at one distance, as plain columns: what
    :func:`walk_crossings` reads of them (``side, class, ids, u_start, u_end``), in the records'
    order, and the front of the robot's reach (``front``, mm ahead of the trunk centre).

    :meth:`upto` gives the records at a shorter distance without classifying again: classify
    keeps an interval when ``u_end >= rear`` and ``u_start <= front + distance``; the first test
    does not depend on the distance, so the records at D are the rows with
    ``u_start <= front + D``, in the same order.
    """

    distance: float
    front: float
    side: tuple[str, ...]
    cls: tuple[str, ...]
    ids: tuple[tuple[str, ...], ...]
    u_start: np.ndarray
    u_end: np.ndarray

    @classmethod
    def of(cls, terrain: Terrain, robot: Robot, distance: float) -> Obstacles:
        """The records of ``classify(terrain, robot, distance)``."""
        records = classify(terrain, robot, float(distance)).records
        return cls.from_records(records, float(distance), float(robot.reach[1]))

    @classmethod
    def from_records(cls, records: pd.DataFrame, distance: float, front: float) -> Obstacles:
        """The columns of classification ``records`` made at ``distance``."""
        return cls(
            distance,
            front,
            tuple(str(s) for s in records["side"].tolist()),
            tuple(str(c) for c in records["class"].tolist()),
            tuple(tuple(str(i) for i in ids) for ids in records["ids"].tolist()),
            records["u_start"].to_numpy(dtype=float),
            records["u_end"].to_numpy(dtype=float),
        )

    def upto(self, distance: float) -> Obstacles:
        """The records at ``distance`` (at most :attr:`distance`)."""
        distance = float(distance)
        if distance > self.distance:
            raise ValueError(f"records made at {self.distance:g} mm, asked for {distance:g} mm")
        keep = np.flatnonzero(self.u_start <= self.front + distance)
        if len(keep) == len(self.u_start):
            return self
        pick = keep.tolist()
        return Obstacles(
            distance,
            self.front,
            tuple(self.side[k] for k in pick),
            tuple(self.cls[k] for k in pick),
            tuple(self.ids[k] for k in pick),
            self.u_start[keep],
            self.u_end[keep],
        )


def walk_crossings(
    model: Any,
    terrain: Terrain,
    robot: Robot,
    actions: str,
    distance: float,
    records: pd.DataFrame | Obstacles | None = None,
) -> tuple[Crossing, ...]:
    """Replay ``actions`` (``"R1+L2+R3,L1+R2+L3"``) on ``model`` and mark each obstacle that the
    classification at ``distance`` counts as crossed or only reached.

    ``records``: that classification's records, if already computed (a frame, or
    :class:`Obstacles`).

    Raises
    ------
    TerrainkitError
        An action is not available where the recorded walk took it.
    """
    steps = model.walk(_parsed(actions)) if actions.strip() else []
    feet = steps[-1].feet_after if steps else model.feet(model.start)
    landings = [
        (j, _name(leg), float(landing))
        for j, step in enumerate(steps, start=1)
        for leg, _, landing in step.swings
    ]
    if records is None:
        records = Obstacles.of(terrain, robot, distance)
    elif not isinstance(records, Obstacles):
        records = Obstacles.from_records(records, float(distance), float(robot.reach[1]))
    found = []
    columns = (
        records.side,
        records.cls,
        records.ids,
        records.u_start.tolist(),
        records.u_end.tolist(),
    )
    for side, cls, ids, u_start, u_end in zip(*columns, strict=True):
        side, u_end = str(side), float(u_end)
        letter = "L" if side == "left" else "R"
        beyond = ((j, leg, u) for j, leg, u in landings if leg[0] == letter and u > u_end)
        first = next(beyond, None)
        if first is not None:
            j, leg, u = first
            crossed, action = True, j
        else:
            leg, u = max(
                ((n, float(f)) for n, f in zip(_LEG_NAMES, feet, strict=True) if n[0] == letter),
                key=lambda item: item[1],
            )
            crossed, action = False, None
        found.append(
            Crossing(
                side,
                str(cls),
                tuple(str(i) for i in ids),
                float(u_start),
                u_end,
                crossed,
                leg,
                u,
                action,
            )
        )
    return tuple(found)


def run_crossings(
    runs: pd.DataFrame,
    terrains: Mapping[str, Terrain],
    robot: Robot,
    *,
    replays: Replays | None = None,
) -> tuple[dict[Any, tuple[Crossing, ...] | None], dict[str, str]]:
    """:func:`walk_crossings` of every run (``terrain, distance, actions``), by row label.

    Returns the crossings (None where a run could not be replayed) and, per terrain that could
    not be replayed, why. ``replays``: the models, classifications and replays to reuse and
    keep for later calls (:class:`Replays`); by default fresh ones.
    """
    cache = Replays.of(terrains, robot) if replays is None else replays
    problems: dict[str, str] = {}
    out: dict[Any, tuple[Crossing, ...] | None] = {}
    columns = (runs["terrain"].astype(str), runs["distance"].astype(float), runs["actions"])
    numbers = runs["run"] if "run" in runs.columns else pd.Series(None, index=runs.index)
    for name, farthest in columns[1].groupby(columns[0], sort=False).max().items():
        cache.reach(str(name), float(farthest))  # each terrain classified once, at its farthest
    walks = zip(columns[0].tolist(), columns[2].tolist(), columns[1].tolist(), strict=True)
    cache.prefetch(terrains, robot, [(n, str(a), d) for n, a, d in walks])
    for label, name, distance, actions, run in zip(
        runs.index, *(c.tolist() for c in columns), numbers.tolist(), strict=True
    ):
        out[label] = None
        if name not in terrains:
            problems.setdefault(name, "the study folder holds no copy of the terrain")
            continue
        if name not in problems:
            model = cache.model(name, terrains[name], robot)
            if isinstance(model, TerrainkitError):
                problems[name] = f"the walking model cannot stand on it ({model})"
        if name in problems:
            continue
        found = cache.crossings(name, terrains[name], robot, str(actions), distance)
        if isinstance(found, TerrainkitError):
            problems.setdefault(name, f"run {run}: the recorded walk replays no more ({found})")
        else:
            out[label] = found
    return out, problems


@dataclass(frozen=True)
class Walk:
    """A replayed walk: the trunk and the six feet (``u`` in mm along the walking direction,
    trunk at 0 at the start) at the start and after each action.

    ``feet[k]`` is ordered as :data:`terrainkit.robot.LEG_NAMES`; index 0 is the start.
    ``swung[k]`` names the legs that swung in action ``k`` (``swung[0]`` is empty).
    """

    trunk: tuple[float, ...]
    feet: tuple[tuple[float, ...], ...]
    swung: tuple[tuple[str, ...], ...]


class Replays:
    """Walking models, classifications and replayed walks of one study, each made once.

    A report reads the same walks several times: claim 7 the crossings of every run of the
    evaluator under study, the sensitivity section the best walks of each variant (many of them
    the same), the walk figures the best walks again. One walking model per terrain (its
    expanded states kept), one classification per (terrain, distance) and one replay per
    (terrain, actions, distance) serve them all. What a replay raised is kept too, so that each
    caller reports it as it would have alone.

    ``folder``, ``meta``: the study folder and its ``study.json``, whose robot and classified
    terrain copies are read on first use (:meth:`inputs`).
    """

    def __init__(self, folder: Path | None = None, meta: Mapping[str, Any] | None = None) -> None:
        self.folder = None if folder is None else Path(folder)
        self.meta = meta or {}
        self._robot: tuple[Robot | None] | None = None
        self._terrains: dict[str, Terrain | str | None] = {}
        self._models: dict[str, Any] = {}
        self._obstacles: dict[str, Obstacles] = {}
        self._farthest: dict[str, float] = {}
        self._crossings: dict[tuple[str, str, float], Any] = {}
        self._walks: dict[tuple[str, str], Walk | str] = {}

    @classmethod
    def of(cls, terrains: Mapping[str, Terrain], robot: Robot) -> Replays:
        """Replays over terrains and a robot already read (no study folder)."""
        replays = cls()
        replays._robot = (robot,)
        replays._terrains.update(terrains)
        return replays

    def inputs(self, names: list[str]) -> tuple[Robot | None, dict[str, Terrain], dict[str, str]]:
        """The robot of ``study.json`` and the study folder's classified copies of the terrains
        ``names`` (``terrains/<name>.geojson``), read through :mod:`planner.study.results`; per
        terrain that cannot be read, why (a copy that is missing is left out silently)."""
        from planner.study import results as study_folder

        if self._robot is None:
            config = (self.meta.get("config") or {}).get("robot")
            robot = None
            if config:
                where = f"{Path(self.folder or '.') / 'study.json'}: config.robot"
                robot = study_folder.robot_from_record(config, where)
            self._robot = (robot,)
        (robot,) = self._robot
        if robot is None:
            return None, {}, {name: "study.json records no robot" for name in names}
        terrains: dict[str, Terrain] = {}
        problems: dict[str, str] = {}
        for name in names:
            if name not in self._terrains:
                try:
                    self._terrains[name] = study_folder.read_terrain(self.folder, name)
                except TerrainFileError as exc:
                    self._terrains[name] = None if exc.code == "file-missing" else str(exc)
            found = self._terrains[name]
            if isinstance(found, Terrain):
                terrains[name] = found
            elif isinstance(found, str):
                problems[name] = f"its classified copy does not load ({found})"
        return robot, terrains, problems

    def model(self, name: str, terrain: Terrain, robot: Robot) -> Any:
        """The walking model of a terrain, or what building it raised."""
        from planner.model import WalkingModel

        if name not in self._models:
            try:
                self._models[name] = WalkingModel(terrain, robot)
            except TerrainkitError as exc:
                self._models[name] = exc
        return self._models[name]

    def crossings(
        self, name: str, terrain: Terrain, robot: Robot, actions: str, distance: float
    ) -> tuple[Crossing, ...] | TerrainkitError:
        """:func:`walk_crossings` of one walk on the terrain's model (built first with
        :meth:`model`), or what it raised."""
        key = (name, actions, distance)
        if key not in self._crossings:
            try:
                records = self.obstacles(name, terrain, robot, distance)
                self._crossings[key] = walk_crossings(
                    self._models[name], terrain, robot, actions, distance, records
                )
            except TerrainkitError as exc:
                self._crossings[key] = exc
        return self._crossings[key]

    def prefetch(
        self, terrains: Mapping[str, Terrain], robot: Robot, walks: list[tuple[str, str, float]]
    ) -> int:
        """Replay the ``(terrain, actions, distance)`` walks not yet replayed, with a second
        process when they are many (at least :data:`PARALLEL_WALKS`) and this system can fork:
        the terrains are split in two halves of about as many walks, the child process replays
        one half while this one replays the other, and the child's crossings join the cache. The
        same computation either way, so the same crossings; a walk that raised in the child is
        replayed again here (its error is kept as this process raises it). Returns how many
        walks the second process replayed (0: none, all are replayed when asked)."""
        todo: dict[str, list[tuple[str, str, float]]] = {}
        for name, actions, distance in dict.fromkeys(walks):
            if (
                name in terrains
                and (name, actions, distance) not in self._crossings
                and not isinstance(self.model(name, terrains[name], robot), TerrainkitError)
            ):
                todo.setdefault(name, []).append((name, actions, distance))
        if sum(map(len, todo.values())) < PARALLEL_WALKS or not _can_fork():
            return 0
        halves: tuple[list[tuple[str, str, float]], list[tuple[str, str, float]]] = ([], [])
        for name in sorted(todo, key=lambda n: -len(todo[n])):  # greedy: the larger first
            min(halves, key=len).extend(todo[name])
        mine, theirs = halves
        global _FORKED
        _FORKED = (self, terrains, robot, theirs)
        try:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as pool:
                future = pool.submit(_replay_forked)
                for name, actions, distance in mine:
                    self.crossings(name, terrains[name], robot, actions, distance)
                found = future.result()
        except (OSError, RuntimeError):  # no second process after all: replayed when asked
            return 0
        finally:
            _FORKED = None
        for key, crossings in found.items():
            self._crossings.setdefault(key, crossings)
        return len(found)

    def reach(self, name: str, distance: float) -> None:
        """Say that walks of up to ``distance`` mm will be asked of terrain ``name``: its one
        classification is then made at that distance (or farther)."""
        self._farthest[name] = max(float(distance), self._farthest.get(name, float(distance)))

    def obstacles(self, name: str, terrain: Terrain, robot: Robot, distance: float) -> Obstacles:
        """The classification records of a terrain at ``distance``, from one classification
        per terrain at the farthest distance asked for (:meth:`reach`; :meth:`Obstacles.upto`).
        """
        distance = float(distance)
        made = self._obstacles.get(name)
        if made is None or made.distance < distance:
            farthest = max(distance, self._farthest.get(name, distance))
            made = self._obstacles[name] = Obstacles.of(terrain, robot, farthest)
        return made.upto(distance)

    def walk(self, name: str, terrain: Terrain, robot: Robot, actions: str) -> Walk | str:
        """One walk replayed on the terrain's model, or why it could not be (a string)."""
        key = (name, actions)
        if key not in self._walks:
            model = self.model(name, terrain, robot)
            try:
                if isinstance(model, TerrainkitError):
                    raise model
                steps = model.walk(_parsed(actions)) if actions.strip() else []
            except TerrainkitError as exc:
                self._walks[key] = f"the recorded walk replays no more ({exc})"
            else:
                self._walks[key] = Walk(
                    (model.trunk(model.start), *(s.trunk_after for s in steps)),
                    (model.feet(model.start), *(s.feet_after for s in steps)),
                    ((), *(tuple(_name(leg) for leg in s.action) for s in steps)),
                )
        return self._walks[key]


#: :meth:`Replays.prefetch` replays with a second process from this many walks on (fewer are
#: not worth the fork: the paper's study has about 150).
PARALLEL_WALKS = 1000

_FORKED: tuple[Replays, Mapping[str, Terrain], Robot, list[tuple[str, str, float]]] | None = None


def _can_fork() -> bool:
    import multiprocessing
    import os

    return "fork" in multiprocessing.get_all_start_methods() and (os.cpu_count() or 1) > 1


def _replay_forked() -> dict[tuple[str, str, float], tuple[Crossing, ...]]:
    """In the forked child: the crossings of its half of the walks (those that did not raise)."""
    assert _FORKED is not None
    replays, terrains, robot, walks = _FORKED
    out = {}
    for name, actions, distance in walks:
        found = replays.crossings(name, terrains[name], robot, actions, distance)
        if not isinstance(found, TerrainkitError):
            out[name, actions, distance] = found
    return out


def study_crossings(
    folder: Path,
    meta: Mapping[str, Any],
    runs: pd.DataFrame,
    *,
    replays: Replays | None = None,
) -> tuple[dict[Any, tuple[Crossing, ...] | None], dict[str, str]]:
    """:func:`run_crossings` with the robot of ``study.json`` and the study folder's classified
    copies of its terrains (``terrains/<name>.geojson``), read through
    :mod:`planner.study.results`. ``replays``: shared with other calls on the same folder."""
    replays = Replays(folder, meta) if replays is None else replays
    names = list(dict.fromkeys(str(n) for n in runs["terrain"]))
    robot, terrains, problems = replays.inputs(names)
    if robot is None:
        return {label: None for label in runs.index}, problems
    found, more = run_crossings(runs, terrains, robot, replays=replays)
    return found, problems | more


def study_walks(
    folder: Path,
    meta: Mapping[str, Any],
    walks: list[tuple[str, int, str]],
    *,
    replays: Replays | None = None,
) -> tuple[dict[tuple[str, int], Walk], dict[str, str]]:
    """Replay each ``(terrain, m, actions)`` of a study folder on the walking model.

    Returns the walks by ``(terrain, m)`` (missing where a walk could not be replayed) and, per
    terrain that could not be replayed, why. ``replays``: shared with other calls on the folder.
    """
    replays = Replays(folder, meta) if replays is None else replays
    names = list(dict.fromkeys(name for name, _, _ in walks))
    robot, terrains, problems = replays.inputs(names)
    out: dict[tuple[str, int], Walk] = {}
    for name, m, actions in walks:
        if robot is None or name not in terrains or name in problems:
            problems.setdefault(name, "the study folder holds no copy of the terrain")
            continue
        found = replays.walk(name, terrains[name], robot, actions)
        if isinstance(found, str):
            problems[name] = found
            continue
        out[name, m] = found
    return out, problems
