"""Ctrl-C in a real process (SIGINT sent to its pid, as a terminal does to the foreground
process): every command exits 130 (128 + SIGINT, what a shell reports) with one line on stderr,
never click's "Aborted!" and exit 1, nor a traceback; what was written is whole."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _interrupted(args: list[str], started: Callable[[int], bool], timeout: float = 120) -> tuple:
    """Run ``terrainkit ARGS``, wait until ``started(pid)`` says its work is under way, send it
    SIGINT by its pid and return its exit status and stderr."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "terrainkit", *args],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + timeout
        while not started(proc.pid):
            assert proc.poll() is None, f"ended before it was interrupted: {proc.stderr.read()}"
            assert time.monotonic() < deadline, "never started"
            time.sleep(0.05)
        time.sleep(0.3)  # well inside the work
        assert proc.poll() is None, "finished before it was interrupted"
        os.kill(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, stderr


def _children(pid: int) -> list[str]:
    found = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True, check=False)
    return found.stdout.split()


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_ctrl_c_in_generate_is_130_and_one_line(tmp_path: Path, jobs: str) -> None:
    out = tmp_path / "terrains"
    args = ["generate", "--count", "100000", "-o", str(out), "--small-left", "2", "--seed", "1"]
    status, stderr = _interrupted([*args, "-j", jobs], lambda pid: out.exists())
    assert status == 130, stderr
    assert stderr.splitlines() == ["terrainkit: interrupted: generate stopped by Ctrl-C"]
    written = sorted(out.iterdir())
    assert len(written) < 100000
    for path in written:  # whole files only, no temporary left behind
        assert path.name.startswith("terrain-") and path.suffix == ".geojson", path
        assert json.loads(path.read_text(encoding="utf-8"))["type"] == "FeatureCollection"


def test_ctrl_c_in_plan_is_130_and_one_line_and_ends_the_evaluation() -> None:
    args = ["plan", "paper-3", "-m", "15", "--cycles", "1000000"]
    seen: list[str] = []

    def learning(pid: int) -> bool:  # the evaluation runs as its own process (a guest)
        seen[:] = _children(pid)
        return bool(seen)

    status, stderr = _interrupted(args, learning)
    assert status == 130, stderr
    assert stderr.splitlines() == ["terrainkit: interrupted: plan stopped by Ctrl-C"]
    deadline = time.monotonic() + 30
    while any(_alive(pid) for pid in seen):
        assert time.monotonic() < deadline, f"the evaluation outlived plan: {seen}"
        time.sleep(0.1)


def _alive(pid: str) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "State:\tZ" not in status  # a zombie has ended


def test_ctrl_c_in_a_study_is_130_and_one_line(tmp_path: Path) -> None:
    out = tmp_path / "out"
    status, stderr = _interrupted(
        ["study", "paper", "-o", str(out), "--workers", "2"], lambda pid: (out / "runs").exists()
    )
    assert status == 130, stderr
    (line,) = stderr.splitlines()[-1:]
    assert line.startswith("terrainkit: interrupted: ") and "run the same command again" in line
    assert "Traceback" not in stderr and "Aborted" not in stderr
