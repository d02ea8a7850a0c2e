"""Run seeds: derived from (seed, terrain, m, run) in the documented, process-independent way."""

from __future__ import annotations

import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
from study_fakes import SMALL

from planner.study import derive_seed, load_study, plan_tasks

ROOT = Path(__file__).resolve().parents[2]


def test_seed_is_the_documented_seed_sequence() -> None:
    crc = zlib.crc32(b"paper-2")
    expected = np.random.SeedSequence([5, crc, 9, 4]).generate_state(1, dtype=np.uint32)[0]
    assert derive_seed(5, "paper-2", 9, 4) == int(expected)


def test_seeds_differ_per_cell_and_repeat_per_call() -> None:
    seeds = {
        derive_seed(0, t, m, r) for t in ("paper-1", "paper-2") for m in (3, 6) for r in range(10)
    }
    assert len(seeds) == 40
    assert derive_seed(0, "paper-1", 3, 0) == derive_seed(0, "paper-1", 3, 0)
    assert derive_seed(1, "paper-1", 3, 0) != derive_seed(0, "paper-1", 3, 0)


def test_seeds_do_not_depend_on_the_process() -> None:
    # Python's hash() of a str changes with PYTHONHASHSEED; the derived seed must not.
    code = "from planner.study import derive_seed; print(derive_seed(3, 'paper-3', 12, 7))"
    outputs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={"PYTHONHASHSEED": str(h), "PYTHONPATH": str(ROOT)},
        ).stdout.strip()
        for h in (1, 2)
    }
    assert outputs == {str(derive_seed(3, "paper-3", 12, 7))}


def test_tasks_carry_the_derived_seeds(write_study, source) -> None:
    plan = plan_tasks(load_study(write_study(SMALL)), source)
    for task in plan.tasks:
        assert task.seed == derive_seed(7, task.terrain.name, task.m, task.run)
