"""Running a study: every task not yet stored in the folder, on an executor, stored as it ends.

:func:`run_study` plans the study (:mod:`planner.study.tasks`), prepares the output folder and
skips the runs it already holds (:mod:`planner.study.results`), groups the rest into batches
(:func:`planner.study.batches.plan_batches`: the tasks of one terrain, split when there are too
few terrains to keep every worker busy), runs each batch with :func:`execute_batch` on an executor
(:mod:`planner.study.executors`), stores each of its runs on its own, and assembles
``results.csv`` and ``complexity.csv`` (:func:`complexity_rows`).

A batch is what makes a study of hundreds of terrains cheap: its worker reads and surveys the
terrain once and shares one walking model over all its runs (every m, evaluator and run), and
the terrain's bytes travel once per batch, not once per run. Which runs share a batch, and in
which order batches run, changes no result (a model only memoises; each run has its own seed).

An interrupted study (Ctrl-C or ``kill -9``) loses only the runs in flight (those of the
batches running); rerunning it ends with exactly the results of an uninterrupted one.
"""

from __future__ import annotations

import functools
import json
import os
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner.evaluation import call_evaluator, shared_model, stop_of, stop_reason
from planner.guest import run_guarded
from planner.study import results as folder
from planner.study.batches import Batch, plan_batches
from planner.study.config import OPTIMUM, RUN_TIMEOUT, Study
from planner.study.executors import DaskExecutor, LocalExecutor
from planner.study.records import FAILED_RUN, crossings_of, runs_of
from planner.study.results import COUNT_COLUMNS, robot_from_record
from planner.study.tasks import EvaluatorSource, StudyPlan, Task, plan_tasks, read_terrain_bytes
from terrainkit._io import plain_json
from terrainkit.errors import EvaluatorError, ParameterError, StudyConfigError, TerrainkitError

__all__ = [
    "FAILED",
    "StudyOutcome",
    "StudyProgress",
    "complexity_rows",
    "execute_batch",
    "execute_task",
    "failed_result",
    "flat_distances",
    "run_study",
]


# --------------------------------------------------------------------------------------------
# The worker side

#: Per worker process: the last few terrains read (each keeps its surveys,
#: :func:`terrainkit.classify.survey`) and evaluators made. Bounded, so that a study over many
#: large maps does not keep them all in memory.
_CACHE_SIZE = 16
_TERRAINS: OrderedDict[str, Any] = OrderedDict()
_EVALUATORS: OrderedDict[str, Any] = OrderedDict()


#: Per worker process: the counts and violations of a terrain classified at a walked distance
#: (by terrain, robot and distance), for the runs that walk the same distance.
_DESCRIPTIONS: OrderedDict[Any, tuple[dict[str, int], int]] = OrderedDict()
_DESCRIPTIONS_SIZE = 4096


def _cached(
    cache: OrderedDict[Any, Any], key: Any, make: Callable[[], Any], size: int = _CACHE_SIZE
) -> Any:
    """``cache[key]``, made by ``make()`` if missing; the cache keeps its ``size`` most recent."""
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    value = cache[key] = make()
    while len(cache) > size:
        cache.popitem(last=False)
    return value


def _described(description: Any) -> tuple[dict[str, int], int, tuple[Any, ...]]:
    """What a run record keeps of a classification: the counts, the number of violations and
    the counted obstacles ``(side, class, ids, u_start, u_end)`` (whose crossings it records)."""
    counts = {key: int(description.counts[key]) for key in COUNT_COLUMNS}
    records = description.records
    obstacles = tuple(
        zip(
            (str(s) for s in records["side"].tolist()),
            (str(c) for c in records["class"].tolist()),
            (tuple(str(i) for i in ids) for ids in records["ids"].tolist()),
            (float(u) for u in records["u_start"].tolist()),
            (float(u) for u in records["u_end"].tolist()),
            strict=True,
        )
    )
    return counts, len(description.violations), obstacles


def execute_task(task: Task, timeout: float = RUN_TIMEOUT) -> dict[str, Any]:
    """Run one task and return its record: ``{"key", "result", "timing"}`` (plain JSON data).

    Runs in a worker process; terrains and evaluators are cached per process. A plugin (an
    evaluator from outside ``planner``) runs as a guest (:func:`planner.guest.run_guarded`,
    ended after ``timeout`` seconds with its processes); a plugin that fails there gives a
    *failed run*: a record of no actions whose ``walk_error`` and ``stop_reason`` say what it
    did (:func:`failed_result`), and the study goes on.

    Raises
    ------
    StudyConfigError
        The evaluator or the classification refused the terrain, robot or parameters; the message
        names the run.
    """
    try:
        return _execute(task, timeout)
    except TerrainkitError as exc:
        # Re-raised as a plain StudyConfigError: it names the run, and it survives the trip back
        # from a worker process (pickling), which not every error class with a richer __init__ does.
        raise StudyConfigError(f"run {task.key}: {exc}") from None


def _is_guest(evaluator: Any) -> bool:
    """Whether ``evaluator`` comes from outside the planner (a plugin: run as a guest)."""
    return not type(evaluator).__module__.startswith("planner.")


def _execute(task: Task, timeout: float = RUN_TIMEOUT) -> dict[str, Any]:
    from terrainkit.classify import survey

    start = time.perf_counter()
    robot = robot_from_record(task.robot, f"run {task.key}")
    terrain_key = f"{task.terrain.digest}:{task.terrain.source}"
    terrain = _cached(
        _TERRAINS,
        terrain_key,
        lambda: read_terrain_bytes(task.terrain.content, task.terrain.source),
    )
    params = plain_json(task.params, nonfinite="repr")
    # a variant is its base evaluator with its own parameters: cached by what it creates
    evaluator_key = task.registered + json.dumps(params, sort_keys=True)
    try:
        evaluator = _cached(
            _EVALUATORS, evaluator_key, lambda: task.source.create(task.registered, task.params)
        )
    except EvaluatorError as exc:  # a plugin that fails at import or in __init__
        return _failed_record(task, str(exc), start)
    # the one way every host calls an evaluator (planner.evaluation.call_evaluator)
    model = shared_model(terrain, robot)
    # (check=False: a study keeps what an evaluator returns, a walk the model cannot take with
    # its walk_error below, instead of refusing the run)
    if _is_guest(evaluator):
        try:
            # checked by the host (a legal walk whose advances and distance replay: never
            # beyond the optimum); a bad result is a failed run, like a raise
            evaluation = run_guarded(
                evaluator, terrain, robot, task.m, seed=task.seed, model=model, timeout=timeout
            )
        except EvaluatorError as exc:  # raised, returned junk, timed out, died: a failed run
            return _failed_record(task, str(exc), start)
    else:
        try:
            evaluation = call_evaluator(
                evaluator, terrain, robot, task.m, seed=task.seed, model=model, check=False
            )
        except ParameterError as exc:
            # a learner's work limit at this m (learning-updates): a failed run, the others go
            # on; the optimum's bound stays the study's error (it fills optimal_distance)
            if task.registered == OPTIMUM:
                raise
            return _failed_record(task, f"evaluator {task.evaluator!r}: {exc}", start)
    # the walk's one rollout on the model: its states give the footholds the record keeps
    # (an evaluator's walk that the model cannot take is stored without it, and its error)
    try:
        rollout, walk_error = model.replay(evaluation.actions), None
    except TerrainkitError as exc:
        rollout, walk_error = None, str(exc)
    stopped = stop_of(evaluation, model, rollout)  # a stuck walk is a result: where and why
    # the survey lives on the cached terrain: measured once per worker, shared with the evaluator;
    # runs that walk the same distance share its classification (most do: a batch's runs of one m)
    distance = float(evaluation.distance)
    counts, violations, obstacles = _cached(
        _DESCRIPTIONS,
        (terrain_key, robot, distance),
        lambda: _described(survey(terrain, robot).classify(distance)),
        _DESCRIPTIONS_SIZE,
    )
    curve = evaluation.learning_curve
    actions = [list(action) for action in evaluation.actions]
    states = () if rollout is None else rollout.states
    feet = [list(model.feet(sid)) for sid in states]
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
        "violations": violations,
        "actions": actions,
        "advances": [float(a) for a in evaluation.advances],
        "stopped_at": None if stopped is None else stopped[0],
        "stop_reason": None if stopped is None else stop_reason(stopped[1]),
        "blockage": None if stopped is None or stopped[1] is None else stopped[1].to_dict(),
        "learning_curve": None if curve is None else runs_of(curve),
        "params": params,
        "trunk": None if rollout is None else [model.trunk(sid) for sid in states],
        "feet": None if rollout is None else feet,
        # how many actions the model offers in each state of the walk (the paper's "number of
        # actions" that a more complex terrain decreases; the report's complexity verdict)
        "available": None if rollout is None else [len(model.available(sid)) for sid in states],
        "crossings": (
            None
            if rollout is None
            else [c.to_json() for c in crossings_of(feet, actions, obstacles)]
        ),
        "walk_error": walk_error,
    }
    return {
        "key": task.key,
        "result": result,
        "timing": {"wall_s": time.perf_counter() - start},
    }


#: The ``stop_reason`` of a failed run starts so: what the report shows of it.
FAILED = FAILED_RUN


def failed_result(task: Task, error: str) -> dict[str, Any]:
    """The result of a run whose evaluator failed (``error``, its one line): no actions, no
    distance, ``stopped_at`` 0, ``stop_reason`` :data:`FAILED` + ``error`` and ``walk_error``
    ``error`` (no walk is recorded). A study keeps it so that it is reported, and goes on."""
    return {
        "terrain": task.terrain.name,
        "evaluator": task.evaluator,
        "m": task.m,
        "run": task.run,
        "seed": task.seed,
        "distance": 0.0,
        "cycles": None,
        "cycles_to_max": None,
        **dict.fromkeys(COUNT_COLUMNS, 0),
        "violations": 0,
        "actions": [],
        "advances": [],
        "stopped_at": 0,
        "stop_reason": FAILED + error,
        "blockage": None,
        "learning_curve": None,
        "params": plain_json(task.params, nonfinite="repr"),
        "trunk": None,
        "feet": None,
        "crossings": None,
        "walk_error": error,
    }


def _failed_record(task: Task, error: str, start: float) -> dict[str, Any]:
    return {
        "key": task.key,
        "result": failed_result(task, error),
        "timing": {"wall_s": time.perf_counter() - start},
    }


def execute_batch(batch: Batch, timeout: float = RUN_TIMEOUT) -> list[dict[str, Any]]:
    """Run the tasks of ``batch`` one after another; their records, in the batch's order.

    Each record is :func:`execute_task`'s, its ``wall_s`` the time of that run alone. The
    batch's terrain is read once and its walking model shared by every run (the caches of
    :func:`execute_task` and :func:`planner.evaluation.shared_model`).

    Raises
    ------
    StudyConfigError
        As :func:`execute_task`, for the first run that fails.
    """
    return [execute_task(task, timeout) for task in batch.tasks]


# --------------------------------------------------------------------------------------------
# Running a study


@dataclass(frozen=True)
class StudyOutcome:
    """What :func:`run_study` did: where, how many runs in all, how many it ran now, how many
    of all got stuck before m actions (their rows have ``stopped_at``) and how many of those it
    ran now failed (their evaluator raised, returned junk, ran past ``run_timeout`` or died)."""

    out: Path
    config_hash: str
    total: int
    ran: int
    reused: int
    stuck: int = 0
    #: Runs of this invocation whose evaluator failed (recorded as failed runs, stuck at 0).
    failed: int = 0


#: ``progress(done, total, record)``: called after each stored run, and with None at the start
#: (a study's progress; an evaluator's is :data:`planner.evaluation.Progress`).
StudyProgress = Callable[[int, int, Mapping[str, Any] | None], None]


def run_study(
    study: Study,
    out: str | Path,
    *,
    executor: Any = None,
    force: bool = False,
    source: EvaluatorSource | None = None,
    progress: StudyProgress | None = None,
    warn: Callable[[str], None] | None = None,
) -> StudyOutcome:
    """Run every task of ``study`` not yet stored in ``out``; write ``out/results.csv``.

    Parameters
    ----------
    study
        From :func:`~planner.study.config.load_study`.
    out
        The output folder; created if missing. Runs already stored there are kept.
    executor
        From :mod:`planner.study.executors` (``map_unordered(fn, items)``); default a local
        process pool. It is given batches (:func:`~planner.study.batches.plan_batches`, for its
        ``capacity`` workers if it says, else this machine's cores) and :func:`execute_batch`.
    force
        Discard the stored runs of a different study instead of refusing.
    source
        Where evaluators come from; default the planner's registry.
    progress
        Called as ``progress(done, total, record)`` after each run is stored (and once at the start
        with ``record=None``).
    warn
        Called with each warning of the terrain reader (one line naming the file), before any
        run; ``terrainkit study`` prints them as ``classify`` does.

    Raises
    ------
    StudyConfigError
        ``out`` holds results of a different study (config hash) and ``force`` is false, or ``out``
        is not a study folder.
    TerrainFileError
        A terrain file cannot be read (the core reader's message).
    """
    owned = executor is None
    executor = LocalExecutor() if owned else executor
    try:
        return _run(study, out, executor, force, source, progress, warn)
    finally:
        if owned:
            executor.close()


def _run(
    study: Study,
    out: str | Path,
    executor: Any,
    force: bool,
    source: EvaluatorSource | None,
    progress: StudyProgress | None,
    warn: Callable[[str], None] | None,
) -> StudyOutcome:
    warm = getattr(executor, "warm", None)
    if warm is not None:
        warm()  # the workers start (imports, compiled kernel) while this process plans
    plan = plan_tasks(study, source)
    if warn is not None:
        for line in plan.warnings:
            warn(line)
    out = Path(out)
    # One writer per folder: a second study on it is refused while this one runs (the lock
    # also keeps anyone else from touching this study's temporary files).
    with folder.lock(out):
        folder.prepare(out, plan, force)
        stored = folder.stored_keys(out, plan, warn)
        pending = [task for task in plan.tasks if task.key not in stored]
        total = len(plan.tasks)
        done = total - len(pending)
        if progress is not None:
            progress(done, total, None)
        # The terrains' complexity is this process's own work: done while the workers run (in
        # a thread only beside workers of their own: runs in this process have it to themselves)
        measured = _Background(
            complexity_rows, plan, threaded=isinstance(executor, LocalExecutor | DaskExecutor)
        )
        stored_now: dict[str, Mapping[str, Any]] = {}
        failed = 0
        if pending:
            # Costliest first, so that no long batch starts last and idles the other workers;
            # the grouping and order of execution change nothing in the results.
            batches = plan_batches(pending, plan.specs, _capacity(executor))
            run = functools.partial(execute_batch, timeout=plan.study.run_timeout)
            for batch, records in executor.map_unordered(run, batches):
                for task, record in zip(batch.tasks, records, strict=True):
                    error = record["result"]["walk_error"]
                    if error is not None and not record["result"]["actions"]:
                        failed += 1  # a failed run: said once, stored like any other
                        if warn is not None:
                            warn(f"run {task.key}: {error}")
                    if folder.store_run(out, task, record, plan.config_hash):
                        stored_now[task.key] = _row_record(record, plan.config_hash)
                    done += 1
                    if progress is not None:
                        progress(done, total, record)
        stuck = folder.write_results(out, plan, stored_now)
        folder.write_complexity(out, measured.result())
    return StudyOutcome(
        out=out,
        config_hash=plan.config_hash,
        total=total,
        ran=len(pending),
        reused=total - len(pending),
        stuck=stuck,
        failed=failed,
    )


def _row_record(record: Mapping[str, Any], digest: str) -> dict[str, Any]:
    """A stored run as ``results.csv`` takes it: the run file's record, its learning curve left
    out (kept in memory for :func:`~planner.study.results.write_results`)."""
    result = {k: v for k, v in record["result"].items() if k != "learning_curve"}
    return {"config_hash": digest, **record, "result": result}


class _Background:
    """``function(*args)``, computed in a daemon thread when ``threaded`` (else when asked
    for); :meth:`result` waits for it, or raises what it raised. An interrupted study abandons
    the thread."""

    def __init__(self, function: Callable[..., Any], *args: Any, threaded: bool) -> None:
        self._outcome: list[Any] = []
        self._call = (function, args)
        self._thread: threading.Thread | None = None
        if threaded:
            self._thread = threading.Thread(target=self._work, name="terrainkit-study", daemon=True)
            self._thread.start()

    def _work(self) -> None:
        function, args = self._call
        try:
            self._outcome.append((True, function(*args)))
        except BaseException as exc:  # handed to the caller of result()
            self._outcome.append((False, exc))

    def result(self) -> Any:
        if self._thread is None:
            self._work()
        else:
            self._thread.join()
        ok, value = self._outcome[0]
        if not ok:
            raise value
        return value


def _capacity(executor: Any) -> int:
    """How many runs ``executor`` computes at once (its ``capacity``), else this machine's cores."""
    capacity = getattr(executor, "capacity", None)
    if isinstance(capacity, int) and not isinstance(capacity, bool) and capacity > 0:
        return capacity
    return os.cpu_count() or 1


# --------------------------------------------------------------------------------------------
# The terrains' complexity


def flat_distances(robot: Any, actions: Any) -> dict[int, float]:
    """m -> the exact optimum of m actions on flat ground [mm] (the section a walk of m sweeps).

    Computed with the walking model (:func:`planner.optimal.optimal_values` on an empty terrain)
    for ``robot``, on the model's default grid.

    Examples
    --------
    >>> from terrainkit import load_robot
    >>> flat_distances(load_robot(), [3, 6])
    {3: 24.0, 6: 60.0}
    """
    from planner.model import WalkingModel
    from planner.optimal import optimal_values
    from terrainkit.io import load_terrain

    flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat ground")
    model = WalkingModel(flat, robot)
    return {int(m): float(optimal_values(model, int(m))[0] * model.resolution) for m in actions}


def complexity_rows(plan: StudyPlan) -> list[dict[str, Any]]:
    """One row per terrain × m of the study: ``terrain, m, section, flat_distance`` and every
    measure of :data:`terrainkit.complexity.MEASURES`.

    ``section`` is the path section a walk of m actions sweeps on flat ground, the flat-ground
    optimum (``flat_distance``, the same number: the distance the terrain's obstacles cost
    against); the measures are :func:`terrainkit.complexity.complexity` of the terrain classified
    at that distance.
    """
    from terrainkit.classify import survey
    from terrainkit.complexity import complexity

    flat = flat_distances(plan.robot, plan.study.actions)
    rows: list[dict[str, Any]] = []
    for terrain in plan.terrains:
        measured = survey(plan.parsed[terrain.name], plan.robot)
        for m in plan.study.actions:
            section = flat[m]
            rows.append(
                {
                    "terrain": terrain.name,
                    "m": int(m),
                    "section": section,
                    "flat_distance": section,
                    **complexity(measured.classify(section)),
                }
            )
    return rows
