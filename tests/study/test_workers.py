"""Workers die with their parent: killing only the study process leaves no worker alive."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from study_fakes import SMALL

from planner.study import RESULT_COLUMNS, load_study, read_results, run_study
from planner.study.executors import LocalExecutor

DRIVER = Path(__file__).with_name("drive_study.py")
ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, ppid) of a process, None once it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return fields[0], int(fields[1])


def _descendants(root: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            found = _stat(int(entry.name))
            if found is not None:
                children.setdefault(found[1], []).append(int(entry.name))
    seen, stack = set(), [root]
    while stack:
        for child in children.get(stack.pop(), []):
            if child not in seen:
                seen.add(child)
                stack.append(child)
    return seen


def _alive(pid: int) -> bool:
    found = _stat(pid)
    return found is not None and found[0] not in ("Z", "X")  # a zombie has ended


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_only_the_parent_ends_every_worker_and_the_study_resumes(
    write_study, source, tmp_path: Path, sig: signal.Signals
) -> None:
    path = write_study(SMALL + "[evaluators.fake-learner]\ndelay = 0.4\n")
    out = tmp_path / "killed"
    process = subprocess.Popen(
        [sys.executable, str(DRIVER), str(path), str(out), "2"],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    workers: set[int] = set()
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            stored = list((out / "runs").glob("*.json")) if (out / "runs").is_dir() else []
            workers |= _descendants(process.pid)
            if len(stored) >= 2 and len(workers) >= 2:
                break
            assert process.poll() is None
            time.sleep(0.05)
        workers |= _descendants(process.pid)
        assert len(workers) >= 2, workers  # the fork server and its two workers, at least
        os.kill(process.pid, sig)  # the parent alone, not its process group
        process.wait(timeout=20)
        deadline = time.monotonic() + 8
        while time.monotonic() < deadline and any(_alive(pid) for pid in workers):
            time.sleep(0.1)
        assert [pid for pid in workers if _alive(pid)] == []
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
    assert not (out / "results.csv").exists()

    study = load_study(path)
    with LocalExecutor(workers=2) as pool:
        outcome = run_study(study, out, executor=pool, source=source)
        assert outcome.reused >= 2
        run_study(study, tmp_path / "whole", executor=pool, source=source)
    pd.testing.assert_frame_equal(
        read_results(out)[list(RESULT_COLUMNS)],
        read_results(tmp_path / "whole")[list(RESULT_COLUMNS)],
    )


def test_sigterm_to_the_cli_stops_cleanly_with_a_line(cli, write_study, tmp_path: Path) -> None:
    """``terrainkit study`` turns SIGTERM into an orderly stop: exit 143 and one line."""
    path = write_study(
        "[study]\nterrains = ['terrains/paper-1.geojson']\nactions = [9, 12, 15]\nruns = 20\n"
        "cycles = 2000\nevaluators = ['qlearning']\n"
    )
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "terrainkit", "study", str(path), "-o", str(out), "--workers", "2"],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        # once a run is stored, the pool is up (a SIGTERM while the fork server is still
        # forking the workers can make it print its own traceback as it loses its parent)
        while time.monotonic() < deadline and not list(out.glob("runs/*.json")):
            time.sleep(0.05)
        workers = _descendants(process.pid)
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=30)
    finally:
        with contextlib.suppress(ProcessLookupError):
            process.kill()
    assert process.returncode == 143, stderr
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1].startswith("terrainkit: terminated: ")
    assert "study study: 63 runs x 2,000 learning cycles each" in stderr  # its size, first
    deadline = time.monotonic() + 8
    while time.monotonic() < deadline and any(_alive(pid) for pid in workers):
        time.sleep(0.1)
    assert [pid for pid in workers if _alive(pid)] == []
