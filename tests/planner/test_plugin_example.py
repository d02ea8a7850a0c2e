"""The example third-party evaluator package (examples/terrainkit-greedy), installed and run.

It is pip-installed (no dependencies) into a temporary target directory that only the
subprocesses of these tests see (``PYTHONPATH``), together with a plugin written to the minimal
protocol, ``evaluate(terrain, robot, m, seed=None)`` (once refused as "wrong"; hosts now pass it
the keywords it takes). ``terrainkit plan`` runs under a pseudo-terminal (``script``), where it
offers evaluators a progress callback: the crash that third-party learners met on a terminal.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shlex
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from planner import get_evaluator
from planner.model import WalkingModel
from terrainkit import load_robot, load_terrain

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "terrainkit-greedy"
PAPER_3 = ROOT / "data" / "terrains" / "paper-3.geojson"
PLAN_GREEDY_9_JSON = ("-m", "9", "--evaluator", "greedy", "--format", "json")

WRONG_PYPROJECT = """\
[build-system]
requires = ["setuptools>=61"]
build-backend = "setuptools.build_meta"

[project]
name = "terrainkit-wrong"
version = "0.1.0"
dependencies = []

[project.entry-points."terrainkit.evaluators"]
wrong = "terrainkit_wrong:WrongEvaluator"
"""

WRONG_MODULE = '''\
"""An evaluator written to the minimal protocol: evaluate() has no model or progress."""

from planner import get_evaluator


class WrongEvaluator:
    """The tripod gait, behind an evaluate() that lacks the protocol's keywords."""

    name = "wrong"
    deterministic = True
    params = {}

    def evaluate(self, terrain, robot, m, seed=None):
        result = get_evaluator("tripod").evaluate(terrain, robot, m, seed)
        return result.__class__(**{**result.__dict__, "evaluator": "wrong"})
'''


@pytest.fixture(scope="module")
def plugins(tmp_path_factory) -> dict[str, str]:
    """The environment of a Python that has both plugins installed (and terrainkit as here)."""
    base = tmp_path_factory.mktemp("plugins")
    greedy = base / "terrainkit-greedy"
    shutil.copytree(EXAMPLE, greedy)  # building writes egg-info beside the sources: not ours
    wrong = base / "terrainkit-wrong"
    (wrong / "terrainkit_wrong").mkdir(parents=True)
    (wrong / "pyproject.toml").write_text(WRONG_PYPROJECT)
    (wrong / "terrainkit_wrong" / "__init__.py").write_text(WRONG_MODULE)
    site = base / "site"
    # Offline when setuptools can build a wheel here (the test extra brings `wheel`).
    offline = importlib.util.find_spec("wheel") is not None
    flags = ["--no-build-isolation", "--no-index"] if offline else []
    pip = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site)]
    done = subprocess.run(
        [*pip, *flags, str(greedy), str(wrong)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), str(ROOT), env.get("PYTHONPATH", "")])
    env["COLUMNS"] = "100"
    return env


def on_terminal(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    """``python -m terrainkit ARGS`` with a pseudo-terminal as stdin, stdout and stderr."""
    command = shlex.join([sys.executable, "-m", "terrainkit", *args])
    return subprocess.run(
        ["script", "-qec", command, "/dev/null"],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        stdin=subprocess.DEVNULL,
    )


def python(env: dict[str, str], code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
    )


def farthest_first(m: int) -> tuple[float, list[str]]:
    """Greedy by hand: at every step the available action that advances most (ties: the
    earlier action), through the model's step() alone."""
    model = WalkingModel(load_terrain(PAPER_3), load_robot())
    sid, distance, actions = model.start, 0.0, []
    for _ in range(m):
        options = [(model.step(sid, a), a) for a in model.available(sid)]
        if not options:
            break
        (nxt, advance), action = max(options, key=lambda o: o[0][1])  # max keeps the first
        sid, distance = nxt, distance + advance
        actions.append("+".join(action))
    return distance, actions


needs_script = pytest.mark.skipif(shutil.which("script") is None, reason="needs util-linux script")


@needs_script
def test_the_example_plugin_plans_on_a_terminal(plugins):
    done = on_terminal(plugins, "plan", str(PAPER_3), "-m", "6", "--evaluator", "greedy")
    assert done.returncode == 0, done.stdout
    assert "Traceback" not in done.stdout
    distance, _ = farthest_first(6)
    assert "paper-3.geojson: greedy, m = 6, robot 'default'" in done.stdout
    assert f"walked {distance:g} mm in 6 actions" in done.stdout


def test_the_example_plugin_gives_the_greedy_walk(plugins):
    done = subprocess.run(
        [sys.executable, "-m", "terrainkit", "plan", str(PAPER_3), *PLAN_GREEDY_9_JSON],
        capture_output=True,
        text=True,
        env=plugins,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    distance, actions = farthest_first(9)
    assert data["distance"] == distance
    assert ["+".join(a) for a in data["actions"]] == actions
    assert data["params"] == {"lookahead": 1}


def tripod_distance(m: int) -> float:
    return get_evaluator("tripod").evaluate(load_terrain(PAPER_3), load_robot(), m).distance


def test_the_conformance_checker_passes_the_example_and_the_minimal_plugin(plugins):
    done = python(
        plugins,
        """
        from planner import ConformanceError, check_evaluator, evaluator_spec
        from terrainkit import load_robot, load_terrain

        terrain, robot = load_terrain("data/terrains/paper-3.geojson"), load_robot()
        print("spec", evaluator_spec("greedy").origin, evaluator_spec("greedy").deterministic)
        for lookahead in (1, 3):
            result = check_evaluator("greedy", terrain, robot, 6, params={"lookahead": lookahead})
            print("greedy", lookahead, result.distance)
        try:
            print("wrong", check_evaluator("wrong", terrain, robot, 6).distance)
        except ConformanceError as exc:
            print("wrong", exc)
        """,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "spec entry point True"
    assert lines[1] == f"greedy 1 {farthest_first(6)[0]}"
    assert lines[2].startswith("greedy 3 ")
    assert lines[3] == f"wrong {tripod_distance(6)}"


@needs_script
def test_the_minimal_plugin_plans_on_a_terminal(plugins):
    done = on_terminal(plugins, "plan", str(PAPER_3), "-m", "6", "--evaluator", "wrong")
    assert done.returncode == 0, done.stdout  # the pseudo-terminal joins stdout and stderr
    assert "Traceback" not in done.stdout
    assert f"walked {tripod_distance(6):g} mm in 6 actions" in done.stdout


def test_the_example_plugin_lists_and_its_command_runs(plugins):
    listed = subprocess.run(
        [sys.executable, "-m", "terrainkit", "evaluators"],
        capture_output=True,
        text=True,
        env=plugins,
        cwd=ROOT,
    )
    assert listed.returncode == 0, listed.stderr
    assert "greedy  (deterministic, entry point)" in listed.stdout
    assert "    parameters: lookahead=1" in listed.stdout
    checked = subprocess.run(
        [sys.executable, "-m", "terrainkit", "greedy-check", str(PAPER_3), "-m", "6"],
        capture_output=True,
        text=True,
        env=plugins,
        cwd=ROOT,
    )
    assert checked.returncode == 0, checked.stderr
    distance, _ = farthest_first(6)
    assert f"greedy (lookahead 1) conforms; walked {distance:g} mm in 6 actions" in checked.stdout
