"""The run file and the study's metadata as typed values: :class:`RunRecord`, :class:`StudyMeta`.

A run file (``runs/<key>.json``) holds one finished run: what the evaluator found (distance,
actions, advances, learning curve), the classification of the walked path (counts,
violations), where a stuck walk stopped and why, and, since study-folder format 3, **the walk
itself**: the trunk and the six feet (mm, trunk at 0 at the start) at the start and after each
action, and per obstacle the classification counts at the walked distance, where it was
crossed or only reached (:class:`Crossing`). The worker records the walk once, from the states
of the run's one rollout on its walking model; a report reads it and never replays a walk.

A run file is read through the core's bounded JSON layer (:mod:`planner.study._files`: the
``input-bytes`` limit, UTF-8, and ``NaN``/``Infinity`` refused, in one line naming the file).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planner.study._files import (
    dumps_plain,
    list_folder,
    load_json,
    read_json,
    remove_file,
    write_file,
)
from planner.study._records import check_meta, check_run
from planner.study.tasks import StudyPlan, Task
from terrainkit.errors import StudyConfigError
from terrainkit.robot import LEG_NAMES

__all__ = [
    "FAILED_RUN",
    "Crossing",
    "RunRecord",
    "StudyMeta",
    "crossings_of",
    "curve_of",
    "runs_of",
    "store_run",
    "stored_keys",
]


#: The ``stop_reason`` of a run whose evaluator failed starts so (the rest is the one line of
#: what it did): the study writes it (:func:`planner.study.run.failed_result`), the report shows
#: every such run (``failed_runs`` in report.json), whatever the terrains.
FAILED_RUN = "the evaluator failed: "


# --------------------------------------------------------------------------------------------
# A learning curve, run-length encoded


def runs_of(curve: Sequence[float]) -> dict[str, list[Any]]:
    """A learning curve (the walked distance of every cycle) as the run file keeps it, run-length
    encoded: ``distance[k]`` was walked in ``cycles[k]`` consecutive cycles (a Q-learner's 2,500
    cycles are a few hundred runs: the file reads several times faster).

    Examples
    --------
    >>> runs_of([0.0, 12.0, 12.0, 24.0])
    {'distance': [0.0, 12.0, 24.0], 'cycles': [1, 2, 1]}
    >>> curve_of(runs_of([0.0, 12.0, 12.0, 24.0]))
    (0.0, 12.0, 12.0, 24.0)
    """
    distance: list[float] = []
    cycles: list[int] = []
    for value in curve:
        value = float(value)
        if distance and distance[-1] == value:
            cycles[-1] += 1
        else:
            distance.append(value)
            cycles.append(1)
    return {"distance": distance, "cycles": cycles}


def curve_of(runs: Mapping[str, Sequence[Any]]) -> tuple[float, ...]:
    """The learning curve of :func:`runs_of`'s runs."""
    return tuple(
        float(value)
        for value, count in zip(runs["distance"], runs["cycles"], strict=True)
        for _ in range(count)
    )


# --------------------------------------------------------------------------------------------
# Where the feet got past the obstacles


@dataclass(frozen=True)
class Crossing:
    """One obstacle counted for a walk, and how far the feet of its side got.

    Counted: the classification at the walked distance records it (``side``, ``cls``,
    ``ids``, ``u_start``, ``u_end`` along the path, mm). ``crossed``: a foot of ``side``
    landed beyond ``u_end``; then ``leg`` is the first such foot, ``action`` the action
    (1-based) it landed in and ``foot_u`` where. Otherwise ``leg`` and ``foot_u`` are the
    foremost foot of that side at the end of the walk (``action`` None).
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
        """The fields in order, ``ids`` a list, and ``status``."""
        return {
            "side": self.side,
            "cls": self.cls,
            "ids": list(self.ids),
            "u_start": self.u_start,
            "u_end": self.u_end,
            "crossed": self.crossed,
            "leg": self.leg,
            "foot_u": self.foot_u,
            "action": self.action,
            "status": self.status,
        }

    def to_json(self) -> list[Any]:
        """The run file's form: the fields in order (compact: a study has thousands)."""
        return [
            self.side,
            self.cls,
            list(self.ids),
            self.u_start,
            self.u_end,
            self.crossed,
            self.leg,
            self.foot_u,
            self.action,
        ]

    @classmethod
    def from_json(cls, value: Sequence[Any]) -> Crossing:
        """The inverse of :meth:`to_json` (checked by :func:`check_run` before)."""
        side, kind, ids, u_start, u_end, crossed, leg, foot_u, action = value
        return cls(
            side,
            kind,
            tuple(ids),
            float(u_start),
            float(u_end),
            crossed,
            leg,
            float(foot_u),
            action,
        )

    def describe(self) -> str:
        """E.g. ``large left obstacle at 95.5–107.7 mm: only reached, L1 ends at 95 mm``."""
        where = f"{self.cls} {self.side} obstacle at {self.u_start:g}–{self.u_end:g} mm"
        if self.crossed:
            landed = f"{self.leg} landed at {self.foot_u:g} mm in action {self.action}"
            return f"{where}: crossed, {landed}"
        return f"{where}: only reached, {self.leg} ends at {self.foot_u:g} mm"


def crossings_of(
    feet: Sequence[Sequence[float]],
    actions: Sequence[Sequence[str]],
    obstacles: Sequence[tuple[str, str, tuple[str, ...], float, float]],
) -> tuple[Crossing, ...]:
    """Each obstacle ``(side, class, ids, u_start, u_end)`` crossed or only reached by a walk.

    ``feet[k]``: the six feet (:data:`terrainkit.robot.LEG_NAMES` order, mm) at the start
    (``k = 0``) and after action ``k``; ``actions[k - 1]``: the legs that swung in action ``k``.
    A foot of the obstacle's side that swung and landed beyond ``u_end`` crossed it (the first
    such landing, in the walk's order and then the legs' order).
    """
    landings = [
        (k, leg, float(feet[k][i]))
        for k, action in enumerate(actions, start=1)
        for i, leg in enumerate(LEG_NAMES)
        if leg in action
    ]
    last = feet[-1]
    found = []
    for side, kind, ids, u_start, u_end in obstacles:
        letter = "L" if side == "left" else "R"
        first = next(
            ((k, leg, u) for k, leg, u in landings if leg[0] == letter and u > u_end), None
        )
        if first is not None:
            k, leg, u = first
            found.append(Crossing(side, kind, tuple(ids), u_start, u_end, True, leg, u, k))
            continue
        leg, u = max(
            ((n, float(f)) for n, f in zip(LEG_NAMES, last, strict=True) if n[0] == letter),
            key=lambda item: item[1],
        )
        found.append(Crossing(side, kind, tuple(ids), u_start, u_end, False, leg, u, None))
    return tuple(found)


# --------------------------------------------------------------------------------------------
# A run file


@dataclass(frozen=True)
class RunRecord:
    """One finished run, as its run file holds it (``runs/<key>.json``, format 3).

    ``counts``: the classification counts at the walked distance (the ``COUNT_COLUMNS``);
    ``trunk[k]`` and ``feet[k]``: the trunk and the six feet (mm) at the start (``k = 0``) and
    after action ``k``; ``crossings``: per obstacle those counts count, how far the feet of its
    side got. ``stopped_at``, ``stop_reason``, ``blockage``: where and why a stuck walk stopped
    (None for a whole walk). ``config_hash``: the study's (empty until stored).
    ``walk_error``: why the walking model cannot take the evaluator's walk (then ``trunk``,
    ``feet`` and ``crossings`` are empty); None for every walk of the built-in evaluators.
    """

    key: str
    terrain: str
    evaluator: str
    m: int
    run: int
    seed: int
    distance: float
    actions: tuple[tuple[str, ...], ...]
    advances: tuple[float, ...]
    counts: Mapping[str, int]
    violations: int
    trunk: tuple[float, ...]
    feet: tuple[tuple[float, ...], ...]
    crossings: tuple[Crossing, ...]
    wall_s: float
    cycles: int | None = None
    cycles_to_max: int | None = None
    stopped_at: int | None = None
    stop_reason: str | None = None
    blockage: Mapping[str, Any] | None = field(default=None, compare=False)
    learning_runs: Mapping[str, tuple[Any, ...]] | None = field(default=None, repr=False)
    params: Mapping[str, Any] = field(default_factory=dict)
    config_hash: str = ""
    walk_error: str | None = None
    #: How many actions the walking model offers in each state of the walk (``available[k]``:
    #: the start, then after action ``k``); None in a run file written before it was recorded.
    available: tuple[int, ...] | None = None

    @property
    def learning_curve(self) -> tuple[float, ...] | None:
        """The walked distance of every learning cycle (expanded from :attr:`learning_runs`,
        the run file's runs of equal distance, :func:`runs_of`)."""
        return None if self.learning_runs is None else curve_of(self.learning_runs)

    def to_json(self) -> dict[str, Any]:
        """Plain JSON data: ``{"config_hash", "key", "result": {...}, "timing": {"wall_s"}}``."""
        result: dict[str, Any] = {
            "terrain": self.terrain,
            "evaluator": self.evaluator,
            "m": self.m,
            "run": self.run,
            "seed": self.seed,
            "distance": self.distance,
            "cycles": self.cycles,
            "cycles_to_max": self.cycles_to_max,
            **self.counts,
            "violations": self.violations,
            "actions": [list(a) for a in self.actions],
            "advances": list(self.advances),
            "stopped_at": self.stopped_at,
            "stop_reason": self.stop_reason,
            "blockage": None if self.blockage is None else dict(self.blockage),
            "learning_curve": None
            if self.learning_runs is None
            else {key: list(values) for key, values in self.learning_runs.items()},
            "params": dict(self.params),
            "trunk": None if self.walk_error is not None else list(self.trunk),
            "feet": None if self.walk_error is not None else [list(f) for f in self.feet],
            "crossings": None
            if self.walk_error is not None
            else [c.to_json() for c in self.crossings],
            "walk_error": self.walk_error,
            "available": None if self.available is None else list(self.available),
        }
        return {
            "config_hash": self.config_hash,
            "key": self.key,
            "result": result,
            "timing": {"wall_s": self.wall_s},
        }

    @classmethod
    def from_json(
        cls, data: Any, where: str = "run", expected: Mapping[str, Any] | None = None
    ) -> RunRecord:
        """The record of a run file's JSON, checked member by member (:func:`check_run`).

        Raises
        ------
        StudyConfigError
            ``where: member: what is wrong`` (one line).
        """
        wrong = check_run(data, expected)
        if wrong is not None:
            raise StudyConfigError(f"{where}: not a whole run ({wrong})")
        return cls.checked(data)

    @classmethod
    def checked(cls, data: Mapping[str, Any]) -> RunRecord:
        """The record of JSON that :func:`check_run` has passed."""
        from planner.study._records import COUNT_COLUMNS

        result = data["result"]
        curve = result.get("learning_curve")
        return cls(
            key=data["key"],
            terrain=result["terrain"],
            evaluator=result["evaluator"],
            m=result["m"],
            run=result["run"],
            seed=result["seed"],
            distance=float(result["distance"]),
            actions=tuple(tuple(a) for a in result["actions"]),
            advances=tuple(float(a) for a in result["advances"]),
            counts={column: result[column] for column in COUNT_COLUMNS},
            violations=result["violations"],
            trunk=tuple(float(t) for t in result["trunk"] or ()),
            feet=tuple(tuple(float(f) for f in feet) for feet in result["feet"] or ()),
            crossings=tuple(Crossing.from_json(c) for c in result["crossings"] or ()),
            wall_s=float(data["timing"]["wall_s"]),
            cycles=result.get("cycles"),
            cycles_to_max=result.get("cycles_to_max"),
            stopped_at=result.get("stopped_at"),
            stop_reason=result.get("stop_reason"),
            blockage=result.get("blockage"),
            learning_runs=None
            if curve is None
            else {"distance": tuple(curve["distance"]), "cycles": tuple(curve["cycles"])},
            params=dict(result.get("params") or {}),
            config_hash=data["config_hash"],
            walk_error=result.get("walk_error"),
            available=None
            if result.get("available") is None
            else tuple(int(a) for a in result["available"]),
        )

    @classmethod
    def read(
        cls, path: Path, expected: Mapping[str, Any] | None = None, *, folder: Path | None = None
    ) -> RunRecord:
        """The run file ``path``, read through :func:`read_json` (a regular file, bounded) and
        checked. With ``folder`` (the study folder ``path`` lies in), every component from
        ``folder`` on is reached without following a link; else the file's own name.

        Raises
        ------
        StudyConfigError
            ``path: ...``: a link or special file, not plain JSON (``NaN`` included), or not a
            whole run.
        """
        path = Path(path)
        if folder is None:
            folder, relative = path.parent, path.name
        else:
            relative = path.relative_to(folder).as_posix()
        return cls.from_json(read_json(folder, relative), str(path), expected)


# --------------------------------------------------------------------------------------------
# study.json


@dataclass(frozen=True)
class StudyMeta:
    """``study.json`` as a typed value: what the report and the study read of it.

    ``config`` is the normalised study (its hash is ``config_hash``); the fields below it are
    read from it: ``name``, ``terrains`` (names, in the study's order), ``digests`` (their
    SHA-256), ``seed``, ``robot`` (the
    ``Robot.to_dict`` record, or None), ``actions`` (the m's), ``runs``, ``cycles``,
    ``evaluators``, ``params`` and ``effective_params`` (per evaluator), ``variants`` (variant
    -> the registered evaluator it runs), ``format`` (the study-folder format). Missing
    members (a bare or an older folder) read as empty.
    """

    config_hash: str | None = None
    study_file: str | None = None
    created: str | None = None
    tasks: int | None = None
    config: Mapping[str, Any] = field(default_factory=dict)
    specs: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    seeds: Mapping[str, Any] = field(default_factory=dict)
    versions: Mapping[str, str] = field(default_factory=dict)
    files: tuple[str, ...] | None = None
    written: Mapping[str, str] = field(default_factory=dict)

    _MEMBERS = (
        "config_hash",
        "study_file",
        "created",
        "tasks",
        "config",
        "specs",
        "seeds",
        "versions",
        "files",
        "written",
    )

    @property
    def name(self) -> str | None:
        return self.config.get("name")

    @property
    def terrains(self) -> tuple[str, ...]:
        return tuple(t["name"] for t in self.config.get("terrains") or ())

    @property
    def robot(self) -> Mapping[str, Any] | None:
        return self.config.get("robot")

    @property
    def actions(self) -> tuple[int, ...]:
        return tuple(self.config.get("actions") or ())

    @property
    def runs(self) -> int | None:
        return self.config.get("runs")

    @property
    def cycles(self) -> int | None:
        return self.config.get("cycles")

    @property
    def seed(self) -> int | None:
        return self.config.get("seed")

    @property
    def digests(self) -> Mapping[str, str]:
        """Terrain name -> the SHA-256 of the file the study read."""
        return {t["name"]: t.get("sha256") for t in self.config.get("terrains") or ()}

    @property
    def evaluators(self) -> tuple[str, ...]:
        return tuple(self.config.get("evaluators") or ())

    @property
    def params(self) -> Mapping[str, Mapping[str, Any]]:
        return self.config.get("params") or {}

    @property
    def effective_params(self) -> Mapping[str, Mapping[str, Any]]:
        return self.config.get("effective_params") or {}

    @property
    def variants(self) -> Mapping[str, str]:
        return self.config.get("variants") or {}

    @property
    def format(self) -> int | None:
        found = self.config.get("format")
        return found if isinstance(found, int) and not isinstance(found, bool) else None

    def to_json(self) -> dict[str, Any]:
        """``study.json``'s members (those set)."""
        out: dict[str, Any] = {}
        for member in self._MEMBERS:
            value = getattr(self, member)
            if member == "files" and value is not None:
                value = list(value)
            if value is not None and not (isinstance(value, Mapping) and not value):
                out[member] = value
        return out

    @classmethod
    def from_json(cls, data: Any, where: str = "study.json") -> StudyMeta:
        """The metadata of ``study.json``'s JSON, checked (:func:`check_meta`).

        Raises
        ------
        StudyConfigError
            ``where: member: what is wrong`` (one line).
        """
        if not isinstance(data, dict):
            raise StudyConfigError(f"{where}: not a JSON object")
        wrong = check_meta(data)
        if wrong is not None:
            raise StudyConfigError(f"{where}: {wrong}")
        values = {member: data[member] for member in cls._MEMBERS if member in data}
        if "files" in values:
            values["files"] = tuple(values["files"])
        return cls(**values)


# --------------------------------------------------------------------------------------------
# Run files: writing, and which are stored


def stored_keys(out: Path, plan: StudyPlan, warn: Callable[[str], None] | None = None) -> set[str]:
    """Keys of the runs of ``plan`` already stored whole in ``out/runs``.

    A run file that is not a whole record of its run (damaged or edited by hand) is run again
    and replaced, with one ``warn`` line naming it; left-over temporary files of a write cut
    short go (call it holding :func:`lock`: no other process is writing).
    """
    runs_dir = out / "runs"
    stored: set[str] = set()
    names = set(list_folder(out, "runs"))  # refused in one line when runs/ is a link
    for task in plan.tasks:
        path = runs_dir / task.filename
        if task.filename not in names:
            continue
        record, why = load_json(out, f"runs/{task.filename}")
        expected = {
            "key": task.key,
            "terrain": task.terrain.name,
            "evaluator": task.evaluator,
            "m": task.m,
            "run": task.run,
            "seed": task.seed,
        }
        wrong = why if record is None else check_run(record, expected)
        if wrong is None and record.get("config_hash") == plan.config_hash:
            stored.add(task.key)
        elif warn is not None:
            reason = wrong or "config_hash: another study's"
            warn(f"{path}: not a stored run of this study ({reason}); running it again")
    for name in names:  # a write cut short by kill -9: a temporary file of ours
        if name.startswith(".") and name.endswith(".tmp"):
            remove_file(out, f"runs/{name}")
    return stored


def store_run(out: Path, task: Task, record: Mapping[str, Any], digest: str) -> bool:
    """Write one finished run (:func:`planner.study.run.execute_task`'s record) atomically.

    RFC 8259 JSON: a non-finite number an evaluator returned is written as null (and the run
    is then refused when read back, so the study names it rather than reporting it). True when
    the record was plain JSON data as it stood, so that reading the file back gives the record
    itself (:func:`write_results` may then take it as it is).
    """
    text, plain = dumps_plain({"config_hash": digest, **record}, sort_keys=True)
    write_file(out, f"runs/{task.filename}", text)  # never through a link
    return plain
