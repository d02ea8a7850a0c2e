"""A study killed with SIGKILL mid-way resumes and ends with exactly the uninterrupted results."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
from study_fakes import SMALL

from planner.study import RESULT_COLUMNS, load_study, read_results, run_study
from planner.study.executors import LocalExecutor

DRIVER = Path(__file__).with_name("drive_study.py")
ROOT = Path(__file__).resolve().parents[2]


def _without_timing(folder: Path) -> dict[str, dict]:
    records = {}
    for path in (folder / "runs").glob("*.json"):
        record = json.loads(path.read_text())
        record.pop("timing")
        records[path.name] = record
    return records


def test_kill_9_mid_study_then_resume_gives_the_uninterrupted_results(
    write_study, source, tmp_path: Path
) -> None:
    text = SMALL + "[evaluators.fake-learner]\ndelay = 0.15\n"
    path = write_study(text)
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(
        [sys.executable, str(DRIVER), str(path), str(out), "2"],
        env=env,
        start_new_session=True,  # its own process group, so its workers can be cleaned up
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            stored = list((out / "runs").glob("*.json")) if (out / "runs").is_dir() else []
            if len(stored) >= 6:
                break
            assert process.poll() is None, process.communicate()
            time.sleep(0.02)
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=10)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)  # the orphaned pool workers of that process
    assert process.returncode == -signal.SIGKILL
    kept = len(list((out / "runs").glob("*.json")))
    assert 6 <= kept < 24, kept
    assert not (out / "results.csv").exists()

    study = load_study(path)
    with LocalExecutor(workers=2) as pool:
        outcome = run_study(study, out, executor=pool, source=source)
        assert outcome.ran == 24 - kept and outcome.reused == kept
        run_study(study, tmp_path / "whole", executor=pool, source=source)
    pd.testing.assert_frame_equal(
        read_results(out)[list(RESULT_COLUMNS)],
        read_results(tmp_path / "whole")[list(RESULT_COLUMNS)],
    )
    assert _without_timing(out) == _without_timing(tmp_path / "whole")
