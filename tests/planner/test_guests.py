"""Plugins are guests (issue 22 items 5 and 8): an evaluator that raises, returns junk, fails in
``__init__`` or at import, dies, prints, hangs or leaves processes behind costs one line naming
it (``plan`` exit 1), and its processes end with it. Each kind runs as a real process, with
plugins registered at run time (the way tests/planner/test_plugin_contract.py does it)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import ClassVar

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner.evaluation import Evaluation, result_problem
from planner.guest import descendants, run_guarded
from planner.model import WalkingModel
from terrainkit import load_robot, load_terrain
from terrainkit.errors import EvaluatorError

ROOT = Path(__file__).resolve().parents[2]
PAPER_1 = ROOT / "data" / "terrains" / "paper-1.geojson"

PLUGINS = '''
import os, subprocess, sys, time

from planner import get_evaluator


class Tripod:
    """Walks the tripod gait; subclasses break one thing."""

    name = "tripod-guest"
    deterministic = True
    params = {}

    def evaluate(self, terrain, robot, m, seed=None):
        return get_evaluator("tripod").evaluate(terrain, robot, m, seed)


class Raiser(Tripod):
    name = "raiser"

    def evaluate(self, terrain, robot, m, seed=None):
        raise RuntimeError("boom\\nsecond line")


class Junk(Tripod):
    name = "junk"

    def evaluate(self, terrain, robot, m, seed=None):
        return 42


class BadInit(Tripod):
    name = "badinit"

    def __init__(self):
        raise ValueError("no config")


class Exiter(Tripod):
    name = "exiter"

    def evaluate(self, terrain, robot, m, seed=None):
        sys.exit(3)


class Dier(Tripod):
    name = "dier"

    def evaluate(self, terrain, robot, m, seed=None):
        os.kill(os.getpid(), 9)


class Printer(Tripod):
    name = "printer"

    def evaluate(self, terrain, robot, m, seed=None):
        print("chatter on stdout")
        return super().evaluate(terrain, robot, m, seed)


def _spawn():
    """Two sleepers: a child, and a grandchild in a session of its own (orphaned at once)."""
    child = subprocess.Popen(["sleep", "1000"])
    lost = subprocess.Popen(
        ["sh", "-c", "setsid sleep 1000 & echo $!"], stdout=subprocess.PIPE, text=True
    )
    grandchild = int(lost.stdout.readline())
    lost.wait()
    with open(os.environ["GUEST_PIDS"], "w") as handle:
        handle.write(f"{child.pid} {grandchild}")


class Hanger(Tripod):
    name = "hanger"

    def evaluate(self, terrain, robot, m, seed=None):
        _spawn()
        while True:
            time.sleep(1)


class Leaver(Tripod):
    name = "leaver"

    def evaluate(self, terrain, robot, m, seed=None):
        _spawn()
        return super().evaluate(terrain, robot, m, seed)
'''

DRIVER = """\
import sys
sys.path.insert(0, {site!r})
import planner
import guest_plugins
for name, target in {registrations!r}:
    planner.register(name, getattr(guest_plugins, target, target))
from terrainkit.cli import main
main({args!r}, prog_name="terrainkit")
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("guests")
    (folder / "guest_plugins.py").write_text(PLUGINS)
    (folder / "guest_broken.py").write_text("x = 1 / 0\n")
    return folder


def terrainkit(site: Path, registrations, *args: str, env=None, timeout=120):
    code = DRIVER.format(site=str(site), registrations=registrations, args=list(args))
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


def plan(site: Path, name: str, target: str, *args: str, env=None):
    return terrainkit(
        site, [(name, target)], "plan", str(PAPER_1), "-m", "6", "--evaluator", name, *args, env=env
    )


def one_line(done) -> str:
    assert "Traceback" not in done.stderr, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize(
    ("name", "target", "said"),
    [
        ("raiser", "Raiser", "raised RuntimeError: boom second line"),
        ("junk", "Junk", "returned a bad result: int, not a planner.Evaluation"),
        ("exiter", "Exiter", "raised SystemExit: 3"),
        ("dier", "Dier", "died of signal SIGKILL"),
    ],
)
def test_an_evaluator_that_fails_is_one_line_and_exit_1(site, name, target, said):
    done = plan(site, name, target)
    assert done.returncode == 1, done.stderr
    assert done.stdout == ""
    assert (
        one_line(done) == f"terrainkit: error: evaluator {name!r} (guest_plugins:{target}) {said}"
    )


def test_an_evaluator_that_fails_in_init_is_one_line_and_exit_1(site):
    done = plan(site, "badinit", "BadInit")
    assert done.returncode == 1
    assert one_line(done) == (
        "terrainkit: error: evaluator 'badinit' (guest_plugins:BadInit) failed in __init__: "
        "ValueError: no config"
    )


def test_an_evaluator_that_fails_at_import_is_one_line_and_exit_1(site):
    done = plan(site, "broken", "guest_broken:Thing")
    assert done.returncode == 1
    assert one_line(done) == (
        "terrainkit: error: evaluator 'broken' (guest_broken:Thing) failed at import: "
        "ZeroDivisionError: division by zero"
    )


def test_one_unimportable_plugin_costs_evaluators_one_warning(site):
    done = terrainkit(site, [("broken", "guest_broken:Thing"), ("junk", "Junk")], "evaluators")
    assert done.returncode == 0
    assert one_line(done) == (
        "terrainkit: warning: evaluator 'broken' (guest_broken:Thing) failed at import: "
        "ZeroDivisionError: division by zero; not listed"
    )
    listed = [line.split()[0] for line in done.stdout.splitlines() if not line.startswith(" ")]
    assert "junk" in listed and "qlearning" in listed and "broken" not in listed


def test_what_a_plugin_prints_stays_out_of_the_json(site):
    done = plan(site, "printer", "Printer", "--format", "json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["evaluator"] == "tripod"  # the stdout is the JSON alone
    assert "chatter on stdout" in done.stderr


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"  # a zombie has ended (its parent has not reaped it yet)


def _gone(pids: list[int], within: float = 10.0) -> bool:
    end = time.monotonic() + within
    while time.monotonic() < end:
        if not any(_alive(p) for p in pids):
            return True
        time.sleep(0.1)
    return False


def test_a_run_past_its_timeout_ends_with_every_process_it_started(site, tmp_path):
    pids = tmp_path / "pids"
    began = time.monotonic()
    done = plan(site, "hanger", "Hanger", "--timeout", "3", env={"GUEST_PIDS": str(pids)})
    took = time.monotonic() - began
    assert done.returncode == 1
    assert one_line(done) == (
        "terrainkit: error: evaluator 'hanger' (guest_plugins:Hanger) did not return within "
        "3 s (ended, with its processes)"
    )
    assert took < 60
    started = [int(p) for p in pids.read_text().split()]
    assert len(started) == 2
    assert _gone(started), [p for p in started if _alive(p)]


def test_processes_a_plugin_leaves_behind_end_when_it_returns(site, tmp_path):
    pids = tmp_path / "pids"
    done = plan(site, "leaver", "Leaver", env={"GUEST_PIDS": str(pids)})
    assert done.returncode == 0, done.stderr
    started = [int(p) for p in pids.read_text().split()]
    assert _gone(started), [p for p in started if _alive(p)]


def test_descendants_finds_children_and_grandchildren():
    shell = subprocess.Popen(["sh", "-c", "sleep 30 & sleep 30 & wait"])
    try:
        deadline = time.monotonic() + 10
        while len(descendants(shell.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert len(descendants(shell.pid)) == 2
        assert shell.pid in descendants(os.getppid()) or shell.pid in descendants(os.getpid())
    finally:
        for pid in descendants(shell.pid):
            os.kill(pid, 9)
        shell.kill()
        shell.wait()


# ---------------------------------------------------------------- fuzzing what comes back


@pytest.fixture(scope="module")
def walk():
    terrain, robot = load_terrain(PAPER_1), load_robot()
    model = WalkingModel(terrain, robot)
    from planner import get_evaluator

    return model, get_evaluator("tripod").evaluate(terrain, robot, 6, model=model)


junk = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats()
    | st.text(max_size=5)
    | st.sampled_from([("R1", "L2", "R3"), ("L1", "R2", "L3"), ("R1",), ("X9",)]),
    lambda inner: st.lists(inner, max_size=4) | st.tuples(inner, inner),
    max_leaves=8,
)


def _evaluations(real: Evaluation):
    numbers = st.floats() | st.integers(-(10**6), 10**6)
    return st.builds(
        Evaluation,
        evaluator=st.just("fuzz"),
        m=st.sampled_from([6, 5, 0, -1]) | st.integers(),
        seed=st.none(),
        distance=st.sampled_from([real.distance]) | numbers,
        actions=st.sampled_from([real.actions, real.actions[:-1], real.actions[::-1]]) | junk,
        advances=st.sampled_from([real.advances, real.advances[:-1]]) | junk,
    )


FUZZ = settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


@FUZZ
@given(data=st.data())
def test_the_host_check_answers_every_result_with_a_sentence_or_none(walk, data):
    model, real = walk
    result = data.draw(_evaluations(real) | junk)
    problem = result_problem(result, model, 6)
    assert problem is None or (isinstance(problem, str) and "\n" not in problem)
    if problem is None:  # accepted: it is the walk the model takes
        assert result.actions == real.actions[: len(result.actions)]
        assert math.isclose(result.distance, sum(model.replay(result.actions).advances))


class _Stub:
    name = "stub"
    params: ClassVar[dict] = {}

    def __init__(self, value):
        self.value = value

    def evaluate(self, terrain, robot, m, seed=None):
        return self.value


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data())
def test_a_guest_returning_junk_is_refused_in_one_line(walk, data):
    model, real = walk
    value = data.draw(_evaluations(real) | junk)
    try:
        got = run_guarded(_Stub(value), model.terrain, model.robot, 6, model=model, timeout=30)
    except EvaluatorError as exc:
        assert str(exc).startswith("evaluator 'stub' (")
        assert "\n" not in str(exc)
    else:
        assert result_problem(got, model, 6) is None
