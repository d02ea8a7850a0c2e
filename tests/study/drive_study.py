"""Run a study with the fake evaluators in a process of its own (for the kill -9 test).

Usage: python drive_study.py STUDY.toml OUT WORKERS
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from study_fakes import FakeSource

from planner.study import load_study, run_study
from planner.study.executors import LocalExecutor

if __name__ == "__main__":
    study_file, out, workers = sys.argv[1], sys.argv[2], int(sys.argv[3])
    with LocalExecutor(workers=workers) as pool:
        run_study(load_study(study_file), out, executor=pool, source=FakeSource())
