"""Batches: the tasks of one terrain run together (split when too few terrains keep the workers
busy), every task exactly once, with the results of running each task on its own."""

from __future__ import annotations

import json
import pickle
from collections import Counter
from pathlib import Path

import pandas as pd
import pytest
from study_fakes import SMALL

from planner import evaluation
from planner.study import RESULT_COLUMNS, load_study, plan_tasks, read_results, run_study
from planner.study import run as study_run
from planner.study.batches import BATCHES_PER_WORKER, Batch, plan_batches
from planner.study.executors import LocalExecutor
from planner.study.run import execute_batch, execute_task

#: Ten generated terrains of the fake evaluators: more terrains than one worker needs batches.
MANY = """
[study]
name = "many"
actions = [3, 6]
runs = 2
cycles = 20
evaluators = ["fake-learner"]
seed = 4

[[study.generated]]
name = "gen"
count = 10
seed = 3
distance = 60
small_left = [0, 3]
"""

#: The real planner on two paper terrains: runs share walking models across m and evaluators.
REAL = """
[study]
terrains = ["terrains/paper-2.geojson", "terrains/paper-3.geojson"]
actions = [3, 6, 9]
runs = 2
cycles = 200
evaluators = ["qlearning", "tripod"]
seed = 5
"""


class Recording:
    """Runs the items in this process, last first, and keeps what it was given."""

    def __init__(self) -> None:
        self.items: list = []

    def map_unordered(self, fn, items):
        self.items = list(items)
        for item in reversed(self.items):
            yield item, fn(item)

    def close(self) -> None:
        pass


def without_timing(records) -> list[dict]:
    return [{k: v for k, v in record.items() if k != "timing"} for record in records]


def stored_runs(folder: Path) -> dict[str, dict]:
    runs = {}
    for path in (folder / "runs").glob("*.json"):
        record = json.loads(path.read_text())
        assert record.pop("timing")["wall_s"] >= 0
        runs[path.name] = record
    return runs


def forget_models() -> None:
    """Empty this process's caches of terrains, evaluators and walking models."""
    study_run._TERRAINS.clear()
    study_run._EVALUATORS.clear()
    if hasattr(evaluation._shared, "models"):
        evaluation._shared.models.clear()


def test_with_enough_terrains_a_batch_is_all_tasks_of_one_terrain(write_study, source) -> None:
    plan = plan_tasks(load_study(write_study(MANY)), source)
    batches = plan_batches(plan.tasks, plan.specs, workers=1)
    assert len(plan.terrains) == 10 > BATCHES_PER_WORKER
    assert len(batches) == 10
    for batch in batches:
        expected = [task for task in plan.tasks if task.terrain.name == batch.terrain]
        assert list(batch.tasks) == expected  # all of them, in the plan's order
        assert len(expected) == 2 * 2 + 2  # m x runs of the learner, and the optimum per m
    assert sorted(b.terrain for b in batches) == sorted(t.name for t in plan.terrains)


def test_with_too_few_terrains_batches_are_split_by_m_then_by_runs(write_study, source) -> None:
    plan = plan_tasks(load_study(write_study(SMALL)), source)  # 3 terrains, m = 3 and 6
    batches = plan_batches(plan.tasks, plan.specs, workers=2)
    assert len(batches) >= 2 * BATCHES_PER_WORKER > len(plan.terrains)
    for batch in batches:
        assert {(t.terrain.name, t.m) for t in batch.tasks} == {(batch.terrain, batch.tasks[0].m)}
    # one m, one terrain, ten runs: halved (in runs) until there are enough batches
    one_cell = plan_tasks(
        load_study(write_study(SMALL.replace("actions = [3, 6]", "actions = [6]"), "one.toml")),
        source,
    )
    single = [t for t in one_cell.tasks if t.terrain.name == "paper-1"]
    halves = plan_batches(single, one_cell.specs, workers=1)
    assert len(halves) >= 2
    assert [t.key for b in sorted(halves, key=lambda b: b.tasks[0].key) for t in b.tasks] == [
        t.key for t in sorted(single, key=lambda t: t.key)
    ]


@pytest.mark.parametrize("workers", [1, 2, 3, 8])
def test_every_task_is_in_exactly_one_batch_costliest_first(write_study, source, workers) -> None:
    plan = plan_tasks(load_study(write_study(SMALL)), source)
    batches = plan_batches(plan.tasks, plan.specs, workers=workers)
    keys = Counter(task.key for batch in batches for task in batch.tasks)
    assert keys == Counter(task.key for task in plan.tasks)
    assert all(count == 1 for count in keys.values())
    costs = [batch.cost for batch in batches]
    assert costs == sorted(costs, reverse=True)
    # the same tasks always give the same batches
    again = plan_batches(plan.tasks, plan.specs, workers=workers)
    assert [[t.key for t in b.tasks] for b in again] == [[t.key for t in b.tasks] for b in batches]


def test_a_batch_carries_its_terrain_bytes_once(write_study, source) -> None:
    plan = plan_tasks(load_study(write_study(SMALL)), source)
    tasks = [task for task in plan.tasks if task.terrain.name == "paper-3"]
    batch = Batch(tuple(tasks), 0.0)
    content = tasks[0].terrain.content
    assert len(batch.tasks) == 8
    assert pickle.dumps(batch).count(content) == 1
    assert pickle.dumps(tasks[0]).count(content) == 1


def test_the_study_runs_every_task_once_in_batches(write_study, source, tmp_path) -> None:
    study = load_study(write_study(SMALL))
    executor = Recording()
    outcome = run_study(study, tmp_path / "out", executor=executor, source=source)
    executed = [task.key for batch in executor.items for task in batch.tasks]
    keys = [task.key for task in plan_tasks(study, source).tasks]
    assert sorted(executed) == sorted(keys) and len(set(executed)) == len(keys)
    assert outcome.ran == len(keys) == len(list((tmp_path / "out" / "runs").glob("*.json")))
    # a resumed study batches only what is missing
    removed = sorted((tmp_path / "out" / "runs").glob("*.json"))[::4]
    for path in removed:
        path.unlink()
    again = Recording()
    assert run_study(study, tmp_path / "out", executor=again, source=source).ran == len(removed)
    assert sum(len(batch.tasks) for batch in again.items) == len(removed)


def test_a_batch_gives_the_records_of_each_task_run_on_its_own(write_study) -> None:
    """One model shared over every m, evaluator and run of a terrain (largest m first) gives
    exactly the records of each task run with a fresh terrain and model."""
    plan = plan_tasks(load_study(write_study(REAL)))
    tasks = sorted(
        (task for task in plan.tasks if task.terrain.name == "paper-3"), key=lambda t: -t.m
    )
    assert {task.evaluator for task in tasks} == {"qlearning", "tripod", "optimal"}
    alone = []
    for task in tasks:
        forget_models()
        alone.append(execute_task(task))
    forget_models()
    shared = execute_batch(Batch(tuple(tasks), 0.0))
    assert without_timing(shared) == without_timing(alone)
    assert all(record["timing"]["wall_s"] >= 0 for record in shared)


def test_one_worker_and_two_give_the_same_results(write_study, tmp_path) -> None:
    study = load_study(write_study(REAL))
    with LocalExecutor(workers=1) as one:
        run_study(study, tmp_path / "one", executor=one)
    with LocalExecutor(workers=2) as two:
        run_study(study, tmp_path / "two", executor=two)
    run_study(study, tmp_path / "serial", executor=Recording())  # last batch first, in process
    expected = read_results(tmp_path / "one")[list(RESULT_COLUMNS)]
    for name in ("two", "serial"):
        pd.testing.assert_frame_equal(read_results(tmp_path / name)[list(RESULT_COLUMNS)], expected)
        assert stored_runs(tmp_path / name) == stored_runs(tmp_path / "one")


#: Evaluated in a worker (``eval`` is importable anywhere, unlike a function of this module):
#: whether the compiled kernel is loaded, and how many action sets are known, before any run.
WARM_STATE = (
    "(__import__('planner._qkernel', fromlist=['_']).loaded(),"
    " __import__('planner.actions', fromlist=['_']).action_set.cache_info().currsize)"
)


def test_forked_workers_inherit_the_compiled_kernel_and_the_actions() -> None:
    pytest.importorskip("numba")
    from planner import _qkernel

    if not _qkernel.available():
        pytest.skip("the compiled kernel is switched off here")
    with LocalExecutor(workers=1) as pool:
        pool.warm()
        ((_, (loaded, actions)),) = list(pool.map_unordered(eval, [WARM_STATE]))
    assert loaded and actions >= 1


def test_results_assembled_from_memory_equal_those_read_back(write_study, source, tmp_path) -> None:
    from planner.study import results as folder

    study = load_study(write_study(SMALL))
    with LocalExecutor(workers=2) as pool:
        run_study(study, tmp_path / "out", executor=pool, source=source)
    assembled = (tmp_path / "out" / "results.csv").read_bytes()
    complexity = (tmp_path / "out" / "complexity.csv").read_bytes()
    plan = plan_tasks(study, source)
    folder.write_results(tmp_path / "out", plan)  # every run read back from its file
    assert (tmp_path / "out" / "results.csv").read_bytes() == assembled
    folder.write_complexity(tmp_path / "out", study_run.complexity_rows(plan))
    assert (tmp_path / "out" / "complexity.csv").read_bytes() == complexity


def test_the_examples_of_the_batches_module_run() -> None:
    import doctest

    from planner.study import batches

    result = doctest.testmod(batches)
    assert result.attempted > 0 and result.failed == 0
