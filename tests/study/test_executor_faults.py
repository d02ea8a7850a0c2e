"""Dask addresses and dying workers (issue 22 item 7), as real processes: an address whose
protocol cannot work, a listener that never answers, a port nobody listens on, a scheduler
without workers and a worker that dies each give one line and exit 2 within a bounded time,
never a traceback."""

from __future__ import annotations

import importlib.util
import shutil
import socket
import subprocess
import time
from pathlib import Path

import pytest

from tests.study.test_guest_runs import _site, terrainkit

ROOT = Path(__file__).resolve().parents[2]
PAPER_1 = ROOT / "data" / "terrains" / "paper-1.geojson"


def _study(tmp_path: Path, evaluators: str = '"tripod"') -> Path:
    study = tmp_path / "s.toml"
    study.write_text(
        f"[study]\nterrains = [{str(PAPER_1)!r}]\nactions = [3]\nevaluators = [{evaluators}]\n"
    )
    return study


def _one_line(done: subprocess.CompletedProcess[str]) -> str:
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("terrainkit: error")]
    assert len(errors) == 1, done.stderr
    # beside the banner and the progress lines: no other message
    assert sum(line.startswith("terrainkit:") for line in done.stderr.splitlines()) == 1
    return errors[0]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _dask_study(tmp_path: Path, address: str, env=None) -> tuple[str, float]:
    began = time.monotonic()
    done = terrainkit(
        tmp_path,
        "study",
        str(_study(tmp_path)),
        "-o",
        str(tmp_path / "out"),
        "--executor",
        "dask",
        "--scheduler",
        address,
        env=env,
    )
    return _one_line(done), time.monotonic() - began


@pytest.mark.parametrize(
    ("protocol", "said"),
    [
        ("tls", "tls:// needs TLS certificates in Dask's configuration"),
        ("ucx", "ucx:// needs ucx-py (the ucp module), which is not installed"),
        ("inproc", "inproc:// reaches a scheduler inside the same process"),
    ],
)
def test_a_protocol_that_cannot_work_is_one_line(tmp_path, protocol, said):
    if protocol == "ucx" and importlib.util.find_spec("ucp") is not None:
        pytest.skip("ucx-py is installed here")
    line, _ = _dask_study(tmp_path, f"{protocol}://127.0.0.1:{_free_port()}")
    assert line.startswith(f"terrainkit: error: --scheduler '{protocol}://127.0.0.1:")
    assert said in line


def test_a_listener_that_never_answers_is_one_line_after_the_timeout(tmp_path):
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        port = listener.getsockname()[1]
        line, took = _dask_study(tmp_path, f"tcp://127.0.0.1:{port}")
    assert line == (
        f"terrainkit: error: --scheduler: cannot reach a Dask scheduler at tcp://127.0.0.1:{port}: "
        "something listens there but does not answer as a Dask scheduler within 10 s"
    )
    assert took < 100  # the documented 10 s, plus starting Python and planning


def test_a_port_nobody_listens_on_is_one_line(tmp_path):
    port = _free_port()
    line, _ = _dask_study(tmp_path, f"tcp://127.0.0.1:{port}")
    assert line.startswith(
        f"terrainkit: error: --scheduler: cannot reach a Dask scheduler at tcp://127.0.0.1:{port} ("
    )


@pytest.mark.skipif(shutil.which("dask") is None, reason="the dask command is not installed")
def test_a_scheduler_without_workers_is_one_line_after_the_wait(tmp_path):
    port = _free_port()
    scheduler = subprocess.Popen(
        [
            str(shutil.which("dask")),
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            f"{port}",
            *NO_UI,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.2)
        address = f"tcp://127.0.0.1:{port}"
        line, _ = _dask_study(tmp_path, address, env={"TERRAINKIT_DASK_WORKER_WAIT": "3"})
        assert line == (
            f"terrainkit: error: --scheduler: the Dask scheduler at {address} has no workers "
            f"(waited 3 s); start some with: dask worker {address}"
        )
    finally:
        scheduler.kill()
        scheduler.wait()


NO_UI = ("--no-dashboard",)

KILLER = """

class WorkerKiller(Raiser):
    \"\"\"Kills the process that hosts its run (the study's worker), then itself.\"\"\"

    name = "worker-killer"

    def evaluate(self, terrain, robot, m, seed=None):
        os.kill(os.getppid(), 9)
        os.kill(os.getpid(), 9)
"""


def test_a_dying_local_worker_is_one_line(tmp_path):
    site = _site(tmp_path)
    plugins = site / "study_guests.py"
    plugins.write_text(plugins.read_text() + KILLER)
    entry = site / "study_guests-0.1.dist-info" / "entry_points.txt"
    entry.write_text(entry.read_text() + "worker-killer = study_guests:WorkerKiller\n")
    study = _study(tmp_path, '"tripod", "worker-killer"')
    done = terrainkit(site, "study", str(study), "-o", str(tmp_path / "out"), "--workers", "1")
    assert _one_line(done) == (
        "terrainkit: error: a worker process died (killed, or out of memory); the runs stored so "
        "far are kept: run the same command again to continue"
    )


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="needs dask")
def test_dask_workers_that_die_are_one_line(tmp_path):
    site = _site(tmp_path)
    plugins = site / "study_guests.py"
    plugins.write_text(plugins.read_text() + KILLER)
    entry = site / "study_guests-0.1.dist-info" / "entry_points.txt"
    entry.write_text(entry.read_text() + "worker-killer = study_guests:WorkerKiller\n")
    study = _study(tmp_path, '"worker-killer"')
    out = str(tmp_path / "out")
    done = terrainkit(site, "study", str(study), "-o", out, "--executor", "dask", "--workers", "1")
    assert _one_line(done) == (
        "terrainkit: error: Dask workers died running a study task as often as Dask allows "
        "(distributed.scheduler.allowed-failures); the runs stored so far are kept: run the same "
        "command again to continue"
    )
