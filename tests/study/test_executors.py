"""Dask distributed (a real LocalCluster): same results as the local pool, and a killed worker
loses and duplicates nothing."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pandas as pd
import pytest
from study_fakes import SMALL

from planner.study import RESULT_COLUMNS, load_study, plan_tasks, read_results, run_study
from planner.study.executors import DaskExecutor, LocalExecutor

pytest.importorskip("distributed")
pytestmark = pytest.mark.slow


def _results(folder: Path) -> pd.DataFrame:
    return read_results(folder)[list(RESULT_COLUMNS)]


def test_dask_local_cluster_and_local_pool_agree_bit_for_bit(write_study, source, tmp_path) -> None:
    study = load_study(write_study(SMALL))
    with LocalExecutor(workers=2) as pool:
        run_study(study, tmp_path / "local", executor=pool, source=source)
    with DaskExecutor(workers=2) as dask:
        assert dask.client.scheduler.address.startswith("tcp://127.0.0.1:")
        run_study(study, tmp_path / "dask", executor=dask, source=source)
    pd.testing.assert_frame_equal(_results(tmp_path / "local"), _results(tmp_path / "dask"))
    # the stored run files agree too, apart from their timing
    for path in (tmp_path / "local" / "runs").glob("*.json"):
        a = json.loads(path.read_text())
        b = json.loads((tmp_path / "dask" / "runs" / path.name).read_text())
        a.pop("timing"), b.pop("timing")
        assert a == b


def test_a_killed_dask_worker_loses_and_duplicates_nothing(write_study, source, tmp_path) -> None:
    study = load_study(write_study(SMALL + "[evaluators.fake-learner]\ndelay = 0.1\n"))
    with LocalExecutor(workers=2) as pool:
        run_study(study, tmp_path / "local", executor=pool, source=source)
    killed: list[int] = []
    seen: list[str] = []
    with DaskExecutor(workers=2) as dask:

        def progress(done: int, total: int, record) -> None:
            if record is not None:
                seen.append(record["key"])
            if done >= 4 and not killed:
                pids = dask.client.run(os.getpid)
                deadline = time.monotonic() + 5
                busy: list[str] = []
                while not busy and time.monotonic() < deadline:  # a worker between two tasks
                    busy = [a for a, keys in dask.client.processing().items() if keys]
                assert busy, "no worker was running a task"
                killed.append(pids[busy[0]])
                os.kill(pids[busy[0]], signal.SIGKILL)

        outcome = run_study(
            study, tmp_path / "dask", executor=dask, source=source, progress=progress
        )
    assert killed
    keys = [task.key for task in plan_tasks(study, source).tasks]
    assert sorted(seen) == sorted(keys)  # every run arrived exactly once
    assert outcome.ran == len(keys)
    assert len(list((tmp_path / "dask" / "runs").glob("*.json"))) == len(keys)
    pd.testing.assert_frame_equal(_results(tmp_path / "local"), _results(tmp_path / "dask"))


def test_real_planner_on_dask_matches_local(write_study, tmp_path) -> None:
    text = """
[study]
terrains = ["terrains/paper-2.geojson", "terrains/paper-3.geojson"]
actions = [3, 6]
runs = 2
cycles = 300
evaluators = ["qlearning", "tripod"]
seed = 11
"""
    study = load_study(write_study(text))  # the planner's own registry: no fakes
    with LocalExecutor(workers=2) as pool:
        run_study(study, tmp_path / "local", executor=pool)
    with DaskExecutor(workers=2) as dask:
        run_study(study, tmp_path / "dask", executor=dask)
    local = _results(tmp_path / "local")
    assert set(local["evaluator"]) == {"qlearning", "tripod", "optimal"}
    pd.testing.assert_frame_equal(local, _results(tmp_path / "dask"))


def test_a_generated_study_with_variants_on_dask_matches_local(write_study, tmp_path) -> None:
    # the complexity study's kind, small: generated terrains, a variant, the real planner
    text = """
[study]
actions = [3, 6]
runs = 2
cycles = 200
evaluators = ["qlearning", "qlearning-mm"]
seed = 2

[[study.generated]]
name = "gen"
count = 3
seed = 8
small_left = [0, 4]
large_right = [0, 2]

[evaluators.qlearning-mm]
evaluator = "qlearning"
reward_unit = "mm"
"""
    study = load_study(write_study(text))
    with LocalExecutor(workers=2) as pool:
        run_study(study, tmp_path / "local", executor=pool)
    with DaskExecutor(workers=2) as dask:
        run_study(study, tmp_path / "dask", executor=dask)
    local = _results(tmp_path / "local")
    assert set(local["terrain"]) == {"gen-0001", "gen-0002", "gen-0003"}
    assert set(local["evaluator"]) == {"qlearning", "qlearning-mm", "optimal"}
    pd.testing.assert_frame_equal(local, _results(tmp_path / "dask"))
    for name in ("complexity.csv", *(f"terrains/generated/gen-000{n}.geojson" for n in (1, 2, 3))):
        assert (tmp_path / "local" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()
