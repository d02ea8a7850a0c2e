"""The Dask recipe of docs/study.md and docs/complexity.md, as written: a cluster started from the
command line (``dask scheduler``, ``dask worker``) runs ``terrainkit study --executor dask
--scheduler ADDRESS`` to the local pool's results, bit for bit but ``wall_s``."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("distributed")
pytestmark = pytest.mark.slow

#: The complexity study's kind, small: generated sets, the learner and the exact optimum.
STUDY = """
[study]
name = "dask-cli"
actions = [3, 6]
runs = 2
cycles = 60
evaluators = ["qlearning", "optimal"]
seed = 4

[[study.generated]]
name = "small"
count = 2
seed = 11
small_left = [0, 4]
small_right = [0, 4]

[[study.generated]]
name = "large"
count = 2
seed = 12
large_left = [1, 3]
large_right = [1, 3]
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(*args: str) -> list[str]:
    return [str(shutil.which("dask")), *args]


def _wait_for_workers(address: str, workers: int, timeout: float = 60.0) -> None:
    from distributed import Client

    with Client(address, timeout=timeout) as client:
        client.wait_for_workers(workers, timeout=timeout)


def _study(*args: str | Path) -> None:
    command = [sys.executable, "-m", "terrainkit", "study", *map(str, args)]
    subprocess.run(command, check=True, capture_output=True, timeout=300)


@pytest.mark.skipif(shutil.which("dask") is None, reason="the dask command is not installed")
def test_a_cluster_started_from_the_command_line_matches_the_local_pool(tmp_path: Path) -> None:
    study = tmp_path / "study.toml"
    study.write_text(STUDY, encoding="utf-8")
    address = f"tcp://127.0.0.1:{_free_port()}"
    port = address.rsplit(":", 1)[1]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen(
        _dask("scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"), **quiet
    )
    worker = None
    try:
        worker = subprocess.Popen(
            _dask("worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard"),
            **quiet,
        )
        _wait_for_workers(address, 2)
        _study(study, "-o", tmp_path / "dask", "--executor", "dask", "--scheduler", address)
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
        for process in (worker, scheduler):
            if process is not None:
                try:
                    process.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    process.kill()
    _study(study, "-o", tmp_path / "local", "--workers", "2")

    def results(name: str) -> pd.DataFrame:
        return pd.read_csv(tmp_path / name / "results.csv").drop(columns="wall_s")

    local = results("local")
    assert len(local) == 4 * 2 * (2 + 1)  # terrains × m × (learner runs + the optimum)
    pd.testing.assert_frame_equal(local, results("dask"))
    generated = sorted(p.name for p in (tmp_path / "local" / "terrains" / "generated").iterdir())
    assert len(generated) == 4
    for name in ("complexity.csv", *(f"terrains/generated/{n}" for n in generated)):
        assert (tmp_path / "local" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()
