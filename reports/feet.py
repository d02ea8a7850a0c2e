"""Where the feet landed: each counted obstacle of a walk, crossed or only reached.

Table 2 counts an obstacle for a walk of distance D when it lies on the path section the leg
workspaces sweep, up to the front of the front workspace at ``u = D + front``. That does not say a
foot got past it: the walk may end with its front foot in front of it. An obstacle is **crossed**
when a foot of its side has landed beyond its far end (``u > u_end``, along the walking direction)
after some action of the walk; otherwise it was only **reached**.

The footholds come from replaying a run's recorded actions on the walking model
(:class:`planner.model.WalkingModel`); the obstacles' extents along the path from the
classification records (``u_start``, ``u_end``) at the walked distance.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from terrainkit.classify import classify
from terrainkit.errors import TerrainFileError, TerrainkitError
from terrainkit.robot import LEGS, Robot
from terrainkit.terrain import Terrain

__all__ = ["Crossing", "Walk", "run_crossings", "study_crossings", "study_walks", "walk_crossings"]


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
        return dataclasses.asdict(self) | {"ids": list(self.ids), "status": self.status}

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


def walk_crossings(
    model: Any,
    terrain: Terrain,
    robot: Robot,
    actions: str,
    distance: float,
    records: pd.DataFrame | None = None,
) -> tuple[Crossing, ...]:
    """Replay ``actions`` (``"R1+L2+R3,L1+R2+L3"``) on ``model`` and mark each obstacle that the
    classification at ``distance`` counts as crossed or only reached.

    ``records``: that classification's records, if already computed.

    Raises
    ------
    TerrainkitError
        An action is not available where the recorded walk took it.
    """
    from planner.actions import parse_actions

    steps = model.walk(parse_actions(actions)) if actions.strip() else []
    feet = steps[-1].feet_after if steps else model.feet(model.start)
    landings = [
        (j, _name(leg), float(landing))
        for j, step in enumerate(steps, start=1)
        for leg, _, landing in step.swings
    ]
    if records is None:
        records = classify(terrain, robot, float(distance)).records
    found = []
    for record in records.to_dict("records"):
        side = str(record["side"])
        letter = "L" if side == "left" else "R"
        u_end = float(record["u_end"])
        beyond = [(j, leg, u) for j, leg, u in landings if leg[0] == letter and u > u_end]
        if beyond:
            j, leg, u = beyond[0]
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
                str(record["class"]),
                tuple(str(i) for i in record["ids"]),
                float(record["u_start"]),
                u_end,
                crossed,
                leg,
                u,
                action,
            )
        )
    return tuple(found)


def run_crossings(
    runs: pd.DataFrame, terrains: Mapping[str, Terrain], robot: Robot
) -> tuple[dict[Any, tuple[Crossing, ...] | None], dict[str, str]]:
    """:func:`walk_crossings` of every run (``terrain, distance, actions``), by row label.

    Returns the crossings (None where a run could not be replayed) and, per terrain that could
    not be replayed, why.
    """
    from planner.model import WalkingModel

    models: dict[str, Any] = {}
    problems: dict[str, str] = {}
    out: dict[Any, tuple[Crossing, ...] | None] = {}
    records: dict[tuple[str, float], pd.DataFrame] = {}
    walks: dict[tuple[str, str, float], tuple[Crossing, ...]] = {}
    for label, row in runs.iterrows():
        name = str(row["terrain"])
        out[label] = None
        if name not in terrains:
            problems.setdefault(name, "the study folder holds no copy of the terrain")
            continue
        if name not in models and name not in problems:
            try:
                models[name] = WalkingModel(terrains[name], robot)
            except TerrainkitError as exc:
                problems[name] = f"the walking model cannot stand on it ({exc})"
        if name in problems:
            continue
        distance, actions = float(row["distance"]), str(row["actions"])
        try:
            if (name, distance) not in records:
                records[name, distance] = classify(terrains[name], robot, distance).records
            if (name, actions, distance) not in walks:
                walks[name, actions, distance] = walk_crossings(
                    models[name], terrains[name], robot, actions, distance, records[name, distance]
                )
            out[label] = walks[name, actions, distance]
        except TerrainkitError as exc:
            problems.setdefault(
                name, f"run {row.get('run')}: the recorded walk replays no more ({exc})"
            )
    return out, problems


def _study_inputs(
    folder: Path, meta: Mapping[str, Any], names: list[str]
) -> tuple[Robot | None, dict[str, Terrain], dict[str, str]]:
    """The robot of ``study.json`` and the study folder's classified copies of the terrains
    ``names`` (``terrains/<name>.geojson``), read through :mod:`planner.study.results`; per
    terrain that cannot be read, why."""
    from planner.study import results as study_folder

    config = (meta.get("config") or {}).get("robot")
    if not config:
        return None, {}, {name: "study.json records no robot" for name in names}
    robot = study_folder.robot_from_record(config, f"{Path(folder) / 'study.json'}: config.robot")
    terrains: dict[str, Terrain] = {}
    problems: dict[str, str] = {}
    for name in names:
        try:
            terrains[name] = study_folder.read_terrain(folder, name)
        except TerrainFileError as exc:
            if exc.code != "file-missing":
                problems[name] = f"its classified copy does not load ({exc})"
    return robot, terrains, problems


def study_crossings(
    folder: Path, meta: Mapping[str, Any], runs: pd.DataFrame
) -> tuple[dict[Any, tuple[Crossing, ...] | None], dict[str, str]]:
    """:func:`run_crossings` with the robot of ``study.json`` and the study folder's classified
    copies of its terrains (``terrains/<name>.geojson``), read through
    :mod:`planner.study.results`."""
    names = list(dict.fromkeys(str(n) for n in runs["terrain"]))
    robot, terrains, problems = _study_inputs(folder, meta, names)
    if robot is None:
        return {label: None for label in runs.index}, problems
    found, more = run_crossings(runs, terrains, robot)
    return found, problems | more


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


def study_walks(
    folder: Path, meta: Mapping[str, Any], walks: list[tuple[str, int, str]]
) -> tuple[dict[tuple[str, int], Walk], dict[str, str]]:
    """Replay each ``(terrain, m, actions)`` of a study folder on the walking model.

    Returns the walks by ``(terrain, m)`` (missing where a walk could not be replayed) and, per
    terrain that could not be replayed, why.
    """
    from planner.actions import parse_actions
    from planner.model import WalkingModel

    names = list(dict.fromkeys(name for name, _, _ in walks))
    robot, terrains, problems = _study_inputs(folder, meta, names)
    out: dict[tuple[str, int], Walk] = {}
    models: dict[str, Any] = {}
    for name, m, actions in walks:
        if robot is None or name not in terrains or name in problems:
            problems.setdefault(name, "the study folder holds no copy of the terrain")
            continue
        try:
            if name not in models:
                models[name] = WalkingModel(terrains[name], robot)
            model = models[name]
            steps = model.walk(parse_actions(actions)) if actions.strip() else []
        except TerrainkitError as exc:
            problems[name] = f"the recorded walk replays no more ({exc})"
            continue
        out[name, m] = Walk(
            (model.trunk(model.start), *(s.trunk_after for s in steps)),
            (model.feet(model.start), *(s.feet_after for s in steps)),
            ((), *(tuple(_name(leg) for leg in s.action) for s in steps)),
        )
    return out, problems
