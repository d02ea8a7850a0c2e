"""``terrainkit study`` with the real planner: output, resume, refusals, Ctrl-C."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from planner.study import RESULT_COLUMNS, read_results
from planner.study.executors import DaskExecutor
from terrainkit.errors import StudyConfigError

REAL = """
[study]
name = "cli"
terrains = ["terrains/paper-*.geojson"]
robot = "{robot}"
actions = [3, 6]
runs = 2
cycles = 200
evaluators = ["qlearning"]
seed = 3

[evaluators.qlearning]
gamma = 0.9
"""
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def real_study(write_study) -> Path:
    return write_study(REAL.format(robot=str(ROOT / "data" / "robots" / "default.toml")))


def test_study_command_runs_and_resumes(cli, real_study: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = cli("study", real_study, "-o", out, "--workers", "2")
    assert result.exit_code == 0, result.stderr
    assert "18 runs (18 run now, 0 already stored)" in result.stdout
    assert "[18/18]" in result.stderr  # plain log lines when stderr is no terminal
    frame = read_results(out)
    assert sorted(frame["evaluator"].unique()) == ["optimal", "qlearning"]
    assert set(frame[frame.evaluator == "qlearning"]["cycles"]) == {200}
    optimum = frame[frame.evaluator == "optimal"].set_index(["terrain", "m"])["distance"]
    for row in frame.itertuples():
        assert row.optimal_distance == optimum[(row.terrain, row.m)]
        assert row.distance <= row.optimal_distance
    flat = frame[(frame.terrain == "paper-1") & (frame.evaluator == "optimal")]
    assert list(flat.sort_values("m")["distance"]) == [24.0, 60.0]  # the paper's Table 3, row 1
    again = cli("study", real_study, "-o", out)
    assert again.exit_code == 0 and "(0 run now, 18 already stored)" in again.stdout


def test_changed_study_file_is_refused_by_the_cli(cli, real_study: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert cli("study", real_study, "-o", out).exit_code == 0
    real_study.write_text(real_study.read_text().replace("gamma = 0.9", "gamma = 0.8"))
    result = cli("study", real_study, "-o", out)
    assert result.exit_code == 2
    assert "different study" in result.stderr and "--force" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert cli("study", real_study, "-o", out, "--force").exit_code == 0


def test_executor_options_are_checked(cli, real_study, tmp_path) -> None:
    result = cli("study", real_study, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:1")
    assert result.exit_code == 2 and "--scheduler needs --executor dask" in result.stderr


def test_an_unreachable_scheduler_is_a_clear_error() -> None:
    pytest.importorskip("distributed")
    executor = DaskExecutor(scheduler="tcp://127.0.0.1:1", timeout=0.5)
    with pytest.raises(
        StudyConfigError, match=r"cannot reach a Dask scheduler at tcp://127\.0\.0\.1:1"
    ):
        executor.client  # noqa: B018


def test_bad_study_files_exit_2_with_one_line(cli, write_study, tmp_path: Path) -> None:
    robot = str(ROOT / "data" / "robots" / "default.toml")
    path = write_study(REAL.format(robot=robot).replace("runs = 2", "runs = -2"))
    result = cli("study", path, "-o", tmp_path / "out")
    assert result.exit_code == 2
    assert result.stderr.startswith("terrainkit: error: ") and "study.runs" in result.stderr
    path = write_study(REAL.format(robot=robot).replace("gamma = 0.9", "gamma = 1.5"))
    result = cli("study", path, "-o", tmp_path / "out")
    assert result.exit_code == 2 and "evaluators.qlearning: " in result.stderr
    assert "gamma" in result.stderr


@pytest.fixture(scope="module")
def whole_interrupt_study(tmp_path_factory) -> tuple[str, pd.DataFrame]:
    """The study the interruption tests interrupt, and its uninterrupted results."""
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    folder = tmp_path_factory.mktemp("whole")
    (folder / "terrains").mkdir()
    for n in (1, 2, 3):
        (folder / "terrains" / f"paper-{n}.geojson").write_bytes(
            (ROOT / "data" / "terrains" / f"paper-{n}.geojson").read_bytes()
        )
    text = REAL.format(robot=str(ROOT / "data" / "robots" / "default.toml"))
    text = text.replace("actions = [3, 6]", "actions = [6, 9]")
    text = text.replace("cycles = 200", "cycles = 2500").replace("runs = 2", "runs = 3")
    (folder / "study.toml").write_text(text)
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(folder / "study.toml"), folder / "out", executor=pool)
    return text, read_results(folder / "out")[list(RESULT_COLUMNS)]


@pytest.mark.parametrize("how", ["ctrl-c", "kill-9"])
def test_interrupted_cli_study_resumes_to_the_uninterrupted_results(
    how: str, write_study, whole_interrupt_study, tmp_path: Path
) -> None:
    text, whole = whole_interrupt_study
    study = write_study(text)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "terrainkit", "study", str(study), "-o", str(out)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(
        command,
        env=env,
        start_new_session=True,  # its own process group: the group a terminal signals
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if (out / "runs").is_dir() and len(list((out / "runs").glob("*.json"))) >= 4:
            break
        time.sleep(0.02)
    # Ctrl-C: SIGINT to the foreground group; kill -9: SIGKILL to the CLI and its workers
    os.killpg(process.pid, signal.SIGINT if how == "ctrl-c" else signal.SIGKILL)
    _, stderr = process.communicate(timeout=30)
    if process.returncode == 0:
        pytest.skip("the study finished before it could be interrupted")
    if how == "ctrl-c":
        assert process.returncode == 130, stderr
        assert "interrupted:" in stderr and "run the same command again" in stderr
        assert "Traceback" not in stderr
    else:
        assert process.returncode == -signal.SIGKILL
    kept = len(list((out / "runs").glob("*.json")))
    assert 4 <= kept < 24
    assert not (out / "results.csv").exists()
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert f"({24 - kept} run now, {kept} already stored)" in done.stdout
    pd.testing.assert_frame_equal(read_results(out)[list(RESULT_COLUMNS)], whole)


def test_a_run_the_evaluator_refuses_is_one_clear_line(
    cli, write_study, study_dir, tmp_path
) -> None:
    # an obstacle under the rear left foot at the start (u = -40 - 12/2, inside the left lane)
    import json

    document = json.loads((study_dir / "terrains" / "paper-1.geojson").read_text())
    ring = [[-48.0, 25.0], [-44.0, 25.0], [-44.0, 35.0], [-48.0, 35.0], [-48.0, 25.0]]
    document["features"].append(
        {
            "type": "Feature",
            "id": "under-foot",
            "properties": {"kind": "obstacle"},
            "geometry": {"type": "Polygon", "coordinates": [ring]},
        }
    )
    (study_dir / "terrains" / "paper-1.geojson").write_text(json.dumps(document))
    robot = str(ROOT / "data" / "robots" / "default.toml")
    path = write_study(REAL.format(robot=robot).replace("paper-*", "paper-1"))
    result = cli("study", path, "-o", tmp_path / "out", "--workers", "1")
    # a path finding of severity error refuses the terrain before any run (docs/verdicts.md)
    terrain = (study_dir / "terrains" / "paper-1.geojson").resolve()
    assert result.exit_code == 1
    assert result.stderr.startswith(f"terrainkit: error: {terrain}: ")
    assert "under-foot" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out" / "runs").exists()
