"""A study folder has one writer at a time: a second study on it exits 2 naming the holder."""

from __future__ import annotations

import contextlib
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
from planner.study.results import LOCK_NAME, lock
from terrainkit.errors import StudyConfigError

DRIVER = Path(__file__).with_name("drive_study.py")
ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def test_the_lock_names_its_holder_and_is_dropped_after(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with lock(out):
        assert (out / LOCK_NAME).read_text().strip() == str(os.getpid())
        holder = subprocess.run(
            [
                sys.executable,
                "-c",
                "import sys; from pathlib import Path; from planner.study.results import lock\n"
                "try:\n    with lock(Path(sys.argv[1])): pass\n"
                "except Exception as exc: print(exc)",
                str(out),
            ],
            env=ENV,
            capture_output=True,
            text=True,
            check=True,
        )
        assert f"another study is writing into this folder (pid {os.getpid()})" in holder.stdout
    with lock(out):  # released: taken again
        pass


def test_two_real_studies_on_one_folder(write_study, source, tmp_path: Path) -> None:
    """The second `terrainkit study`-like process is refused at once; the first finishes whole."""
    # slow enough that the first still runs (~5 s of runs after its first file) while the
    # second starts up (interpreter, imports, plan: seconds on a busy machine)
    path = write_study(SMALL + "[evaluators.fake-learner]\ndelay = 0.6\n")
    out = tmp_path / "shared"
    first = subprocess.Popen(
        [sys.executable, str(DRIVER), str(path), str(out), "2"],
        env=ENV,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not list(out.glob("runs/*.json")):
            assert first.poll() is None, first.communicate()
            time.sleep(0.02)
        second = subprocess.run(
            [sys.executable, str(DRIVER), str(path), str(out), "2"],
            env=ENV,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert second.returncode != 0
        assert f"another study is writing into this folder (pid {first.pid})" in second.stderr
        _, stderr = first.communicate(timeout=120)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(first.pid, signal.SIGKILL)
    assert first.returncode == 0, stderr
    study = load_study(path)
    with LocalExecutor(workers=2) as pool:
        run_study(study, tmp_path / "alone", executor=pool, source=source)
    pd.testing.assert_frame_equal(
        read_results(out)[list(RESULT_COLUMNS)],
        read_results(tmp_path / "alone")[list(RESULT_COLUMNS)],
    )


def test_the_cli_refuses_a_held_folder_with_one_line(cli, write_study, tmp_path: Path) -> None:
    path = write_study(
        "[study]\nterrains = ['terrains/paper-1.geojson']\nactions = [3]\nevaluators = ['tripod']\n"
    )
    out = tmp_path / "out"
    with lock(out):
        result = cli("study", path, "-o", out)
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert f"(pid {os.getpid()})" in result.stderr
    assert cli("study", path, "-o", out).exit_code == 0  # free again


def test_a_held_folder_is_refused_by_python_too(write_study, source, tmp_path: Path) -> None:
    study = load_study(write_study(SMALL))
    with lock(tmp_path / "out"):
        try:
            run_study(study, tmp_path / "out", source=source)
        except StudyConfigError as exc:
            assert "another study is writing" in str(exc)
        else:  # pragma: no cover - the assertion
            raise AssertionError("a held folder was written")
    assert not (tmp_path / "out" / "runs").exists()
