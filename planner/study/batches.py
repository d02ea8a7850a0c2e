"""Batches: the tasks of a study that one worker runs together, and the order they go in.

A batch holds tasks of one terrain (:class:`Batch`): its worker reads and surveys the terrain
once and shares one walking model over all of them (:func:`planner.study.run.execute_batch`),
and the terrain's bytes travel once with it. :func:`plan_batches` forms them: one per terrain,
split by m and then into smaller batches when there are too few terrains to keep every worker
busy, costliest first by a rough estimate (:func:`task_cost`). Neither the grouping nor the
order changes a result: a model only memoises, and each run has its own seed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from planner.study.tasks import Task

__all__ = ["BATCHES_PER_WORKER", "Batch", "plan_batches", "task_cost"]

#: A study aims at this many batches per worker at least, so that the last ones even out. With
#: few terrains, splitting costs nothing: every worker soon holds the models of all of them.
BATCHES_PER_WORKER = 8
#: The expected cost of a run that does not learn (the exact optimum), in learning steps per
#: action: about four learner runs of 2,500 cycles (so the complexity study's optima at m = 12
#: and 15 against its learner runs). Only the grouping and order of runs depend on it.
_OTHER_COST = 10_000
#: Learning cycles assumed for a learner whose cycles neither the study nor its spec gives.
_DEFAULT_CYCLES = 1_000


@dataclass(frozen=True)
class Batch:
    """Tasks of one terrain that one worker runs one after another
    (:func:`planner.study.run.execute_batch`).

    Its tasks share one :class:`~planner.study.tasks.TerrainInput` (pickled once with the
    batch) and, in the worker, one terrain read and one walking model. ``cost`` is the expected
    cost (:func:`task_cost`, summed), by which batches are formed and ordered.
    """

    tasks: tuple[Task, ...]
    cost: float

    @property
    def terrain(self) -> str:
        """The name of the batch's terrain."""
        return self.tasks[0].terrain.name


def task_cost(task: Task, spec: Any) -> float:
    """The expected cost of one run, in learning steps: m x cycles for a learner, m x
    ``_OTHER_COST`` otherwise. A rough guide for grouping and ordering, never a result.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> task = SimpleNamespace(m=6, params={"cycles": 100})
    >>> task_cost(task, SimpleNamespace(learner=True, parameters={}))
    600.0
    """
    if getattr(spec, "learner", False):
        defaults = dict(getattr(spec, "parameters", {}) or {})
        cycles = task.params.get("cycles", defaults.get("cycles", _DEFAULT_CYCLES))
        if isinstance(cycles, int | float) and not isinstance(cycles, bool) and cycles > 0:
            return float(task.m) * float(cycles)
        return float(task.m) * _DEFAULT_CYCLES
    return float(task.m) * _OTHER_COST


def plan_batches(tasks: Sequence[Task], specs: Mapping[str, Any], workers: int) -> list[Batch]:
    """Group ``tasks`` into batches for ``workers`` workers, costliest first.

    One batch per terrain; a terrain costing more than a ``workers x BATCHES_PER_WORKER``-th of
    the whole is split, first by m, then into halves of about equal cost, and so is the
    costliest batch while there are fewer batches than that (a study of three terrains on two
    workers). Tasks keep their plan order within a batch; ties between batches keep the plan's
    order too, so the batches of one list of tasks are always the same.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> spec = NS(learner=True, parameters={"cycles": 10})
    >>> cell = [("a", 3), ("a", 6), ("b", 3), ("b", 6)]
    >>> tasks = [NS(terrain=NS(name=t), evaluator="q", m=m, params={}) for t, m in cell]
    >>> [(b.terrain, [t.m for t in b.tasks]) for b in plan_batches(tasks, {"q": spec}, 1)]
    [('a', [6]), ('b', [6]), ('a', [3]), ('b', [3])]
    """
    costs = {id(task): task_cost(task, specs[task.evaluator]) for task in tasks}
    if not costs:
        return []
    wanted = max(1, int(workers)) * BATCHES_PER_WORKER
    limit = sum(costs.values()) / wanted
    by_terrain: dict[str, list[Task]] = {}
    for task in tasks:
        by_terrain.setdefault(task.terrain.name, []).append(task)
    parts: list[list[Task]] = []
    for part in by_terrain.values():
        if _cost(part, costs) <= limit:
            parts.append(part)
            continue
        by_m: dict[int, list[Task]] = {}
        for task in part:
            by_m.setdefault(task.m, []).append(task)
        for same_m in by_m.values():
            parts.extend(_halves(same_m, costs, limit))
    while len(parts) < wanted:
        splittable = [k for k, part in enumerate(parts) if len(part) > 1]
        if not splittable:
            break
        k = max(splittable, key=lambda k: (_cost(parts[k], costs), -k))
        parts[k : k + 1] = _split(parts[k], costs)
    batches = [Batch(tuple(part), _cost(part, costs)) for part in parts]
    batches.sort(key=lambda batch: -batch.cost)  # stable: equal costs keep the plan's order
    return batches


def _cost(part: Sequence[Task], costs: Mapping[int, float]) -> float:
    return sum(costs[id(task)] for task in part)


def _split(part: list[Task], costs: Mapping[int, float]) -> list[list[Task]]:
    """Two halves of about equal cost (each of one task at least), in order."""
    half, total = 0.0, _cost(part, costs)
    for cut in range(1, len(part)):
        half += costs[id(part[cut - 1])]
        if half >= total / 2:
            break
    return [part[:cut], part[cut:]]


def _halves(part: list[Task], costs: Mapping[int, float], limit: float) -> list[list[Task]]:
    """``part`` halved until no piece costs more than ``limit`` (or is a single task)."""
    if len(part) == 1 or _cost(part, costs) <= limit:
        return [part]
    first, second = _split(part, costs)
    return [*_halves(first, costs, limit), *_halves(second, costs, limit)]
