"""Timing whole processes for the dataset benchmarks (validate, generate): wall seconds and
the CPU seconds of the child and its own children, run after run interleaved with the floor so
that both see the same load, and the machine's load average (it is shared)."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def environment() -> dict[str, str]:
    """The environment of a child: this checkout first on the import path."""
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    return {**os.environ, "PYTHONPATH": path}


def timed(argv: Sequence[str | os.PathLike[str]]) -> tuple[float, float, bytes]:
    """Run ``argv`` to its end: (wall s, CPU s of it and its children, stdout)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    proc = subprocess.run(
        [str(a) for a in argv], capture_output=True, env=environment(), cwd=ROOT, check=False
    )
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):
        sys.exit(f"{argv[:4]}... failed ({proc.returncode}): {proc.stderr.decode()[-400:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stdout


def python(*args: str | os.PathLike[str]) -> list[str | os.PathLike[str]]:
    """``python ARGS`` with this interpreter."""
    return [sys.executable, *args]


def load() -> str:
    """The load average, for the record."""
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f} on {os.cpu_count()} CPUs"


def row(label: str, count: int, runs: list[tuple[float, float]], floor: float | None) -> str:
    """One line of a table: best wall time, items/s, CPU s, ratio to the floor's best wall."""
    wall = min(w for w, _ in runs)
    cpu = min(c for _, c in runs)
    ratio = f"{wall / floor:8.1f}x" if floor else f"{'':>9}"
    return f"{label:<34}{wall:>9.2f}{count / wall:>10.0f}{cpu:>9.2f}{ratio}"


HEADER = f"{'':<34}{'wall s':>9}{'items/s':>10}{'CPU s':>9}{'/ floor':>9}"
