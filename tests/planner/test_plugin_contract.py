"""The plugin contract as hosts apply it (planner.evaluation.call_evaluator), through
``terrainkit plan`` run as a process.

Each plugin below is registered at run time (``planner.register``) in the process that runs the
CLI. A minimal plugin, ``evaluate(terrain, robot, m, seed=None)``, is called with the seed alone
and works; deliberately broken ones are refused with exit 1 and one stderr line naming the
plugin, never a traceback. The expected lines are built from the model's own replay of the
tripod walk (``WalkingModel.replay``), not copied from a run.
"""

from __future__ import annotations

import json
import shlex
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from planner import WalkingModel, get_evaluator
from planner.evaluation import TOLERANCE_MM, call_evaluator, result_problem
from terrainkit import load_robot, load_terrain
from terrainkit.errors import EvaluatorError

ROOT = Path(__file__).resolve().parents[2]
PAPER_1 = ROOT / "data" / "terrains" / "paper-1.geojson"
STRIP = ROOT / "tests" / "data" / "strip.geojson"
M = 6

PLUGINS = '''\
"""Plugins for test_plugin_contract: the minimal protocol, and results that break the contract."""

from dataclasses import replace

from planner import get_evaluator


def tripod(terrain, robot, m, seed):
    return get_evaluator("tripod").evaluate(terrain, robot, m, seed)


class Minimal:
    """The tripod gait behind the minimal protocol: no model, no progress."""

    name = "minimal"
    deterministic = True
    params = {}

    def evaluate(self, terrain, robot, m, seed=None):
        return replace(tripod(terrain, robot, m, seed), evaluator=self.name)


class Broken(Minimal):
    """Changes the tripod's result (``change``) before returning it."""

    def evaluate(self, terrain, robot, m, seed=None):
        return self.change(super().evaluate(terrain, robot, m, seed))


class NotAnEvaluation(Broken):
    name = "dict"

    def change(self, result):
        return result.to_dict()


class Lists(Broken):
    name = "lists"

    def change(self, result):
        return replace(result, actions=tuple(list(a) for a in result.actions))


class Wobbly(Broken):
    name = "wobbly"

    def change(self, result):
        return replace(result, actions=(("R1", "L1"), *result.actions[1:]))


class Teleporter(Broken):
    name = "teleporter"

    def change(self, result):
        advances = (result.advances[0] + 0.5, *result.advances[1:])
        return replace(result, advances=advances, distance=result.distance + 0.5)


class Infinite(Broken):
    name = "infinite"

    def change(self, result):
        return replace(result, distance=float("inf"))


class Cheater(Broken):
    name = "cheater"

    def change(self, result):
        return replace(result, distance=result.distance + 1)


class Short(Broken):
    name = "short"

    def change(self, result):
        return replace(
            result,
            actions=result.actions[:-1],
            advances=result.advances[:-1],
            distance=sum(result.advances[:-1]),
        )


class Indices(Minimal):
    """Returns Rollout.actions (indices) instead of leg-name tuples."""

    name = "indices"

    def evaluate(self, terrain, robot, m, seed=None, *, model=None):
        result = super().evaluate(terrain, robot, m, seed)
        return replace(result, actions=model.replay(result.actions).actions)
'''

DRIVER = """\
import sys
sys.path.insert(0, {site!r})
import planner
import contract_plugins
planner.register({name!r}, contract_plugins.{cls})
from terrainkit.cli import main
main({args!r}, prog_name="terrainkit")
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("contract")
    (folder / "contract_plugins.py").write_text(PLUGINS)
    return folder


def plan(site: Path, name: str, cls: str, *args: str) -> subprocess.CompletedProcess[str]:
    """``terrainkit plan ARGS --evaluator NAME`` in a process where NAME is ``cls``."""
    code = DRIVER.format(
        site=str(site), name=name, cls=cls, args=["plan", *args, "--evaluator", name]
    )
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120
    )


@pytest.fixture(scope="module")
def tripod_walk():
    """The tripod walk of paper-1 at m = 6 and the model's replay of it."""
    terrain, robot = load_terrain(PAPER_1), load_robot()
    model = WalkingModel(terrain, robot)
    result = get_evaluator("tripod").evaluate(terrain, robot, M, model=model)
    return result, model.replay(result.actions)


def test_a_minimal_plugin_plans_with_the_seed_alone(site, tripod_walk):
    done = plan(site, "minimal", "Minimal", str(PAPER_1), "-m", str(M), "--format", "json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    walk, _ = tripod_walk
    assert data["evaluator"] == "minimal"
    assert data["distance"] == walk.distance
    assert data["actions"] == [list(a) for a in walk.actions]


@pytest.mark.skipif(shutil.which("script") is None, reason="needs util-linux script")
def test_a_minimal_plugin_plans_on_a_terminal_without_a_progress_bar(site, tripod_walk):
    code = DRIVER.format(
        site=str(site), name="minimal", cls="Minimal",
        args=["plan", str(PAPER_1), "-m", str(M), "--evaluator", "minimal"],
    )  # fmt: skip
    command = shlex.join([sys.executable, "-c", code])
    done = subprocess.run(
        ["script", "-qec", command, "/dev/null"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        stdin=subprocess.DEVNULL,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout
    assert "Traceback" not in done.stdout
    assert f"walked {tripod_walk[0].distance:g} mm in {M} actions" in done.stdout


def test_a_stuck_walk_may_be_short(site):
    # strip.geojson: the tripod is stuck after 13 of 15 actions, at 94 mm (tests/data).
    done = plan(site, "minimal", "Minimal", str(STRIP), "-m", "15", "--format", "json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert (len(data["actions"]), data["distance"], data["stopped_at"]) == (13, 94.0, 13)


def broken_cases(walk, rollout) -> list[tuple[str, str, str]]:
    """(name, class, the problem the host must name), computed from the tripod walk."""
    first = walk.actions[0]
    total = sum(walk.advances)
    return [
        ("dict", "NotAnEvaluation", "dict, not a planner.Evaluation"),
        (
            "indices",
            "Indices",
            f"action 1 is {rollout.actions[0]}, not a tuple of leg names such as ('R1', 'L2', "
            "'R3'); an index i into the model's action set is model.actions[i]",
        ),
        (
            "lists",
            "Lists",
            f"action 1 is {list(first)}, not a tuple of leg names such as ('R1', 'L2', 'R3'); "
            "an index i into the model's action set is model.actions[i]",
        ),
        ("wobbly", "Wobbly", "action 1 ('R1', 'L1') is not static-stable (not in model.actions)"),
        (
            "teleporter",
            "Teleporter",
            f"action 1 advanced {walk.advances[0] + 0.5}, the model says {rollout.advances[0]}",
        ),
        ("infinite", "Infinite", "distance is inf, not a finite number of mm"),
        ("cheater", "Cheater", f"advances sum to {total}, distance is {total + 1}"),
        ("short", "Short", f"walk ended after {M - 1} of {M} actions with actions still available"),
    ]


@pytest.mark.parametrize("case", range(8))
def test_a_bad_result_is_one_line_naming_the_plugin(site, tripod_walk, case):
    name, cls, problem = broken_cases(*tripod_walk)[case]
    done = plan(site, name, cls, str(PAPER_1), "-m", str(M))
    assert done.returncode == 1, done.stdout + done.stderr  # exit 1: the plugin failed
    assert done.stdout == ""
    assert done.stderr.splitlines() == [
        f"terrainkit: error: evaluator {name!r} (contract_plugins:{cls}) returned a bad result: "
        f"{problem}"
    ]


def test_advances_are_compared_within_the_tolerance(tripod_walk):
    walk, rollout = tripod_walk
    model = WalkingModel(load_terrain(PAPER_1), load_robot())
    nudged = (walk.advances[0] + TOLERANCE_MM / 10, *walk.advances[1:])
    assert result_problem(replace(walk, advances=nudged, distance=sum(nudged)), model, M) is None
    pushed = (walk.advances[0] + TOLERANCE_MM * 10, *walk.advances[1:])
    assert result_problem(replace(walk, advances=pushed, distance=sum(pushed)), model, M) == (
        f"action 1 advanced {pushed[0]}, the model says {rollout.advances[0]}"
    )


def test_call_evaluator_passes_only_the_keywords_evaluate_takes(tripod_walk):
    seen: list[dict] = []

    class SeedOnly:
        name = "seed-only"

        def evaluate(self, terrain, robot, m, seed=None):
            seen.append({"seed": seed})
            return replace(get_evaluator("tripod").evaluate(terrain, robot, m), seed=seed)

    class Everything:
        name = "everything"

        def evaluate(self, terrain, robot, m, **host):
            seen.append(host)
            return get_evaluator("tripod").evaluate(terrain, robot, m, host["seed"])

    terrain, robot = load_terrain(PAPER_1), load_robot()
    model, progress = WalkingModel(terrain, robot), print
    for evaluator in (SeedOnly(), Everything()):
        call_evaluator(evaluator, terrain, robot, M, seed=7, model=model, progress=progress)
    assert seen == [{"seed": 7}, {"seed": 7, "model": model, "progress": progress}]


def test_a_bad_result_raises_the_error_hierarchy_s_class(tripod_walk):
    class Wrong:
        name = "wrong"

        def evaluate(self, terrain, robot, m, seed=None):
            return 42

    terrain, robot = load_terrain(PAPER_1), load_robot()
    with pytest.raises(EvaluatorError, match=r"^evaluator 'wrong' \(.*Wrong\) returned a bad "):
        call_evaluator(Wrong(), terrain, robot, M)


def test_check_false_keeps_what_comes_back(tripod_walk):
    # A host that stores results as data (the study) may skip the checks.
    walk, _ = tripod_walk

    class Cheater:
        name = "cheater"

        def evaluate(self, terrain, robot, m, seed=None):
            return replace(walk, distance=walk.distance + 1)

    terrain, robot = load_terrain(PAPER_1), load_robot()
    kept = call_evaluator(Cheater(), terrain, robot, M, check=False)
    assert kept.distance == walk.distance + 1
    with pytest.raises(EvaluatorError, match="advances sum to"):
        call_evaluator(Cheater(), terrain, robot, M)
