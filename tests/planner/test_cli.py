"""``terrainkit plan`` and ``terrainkit evaluators``."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

CHECKS = Path(__file__).resolve().parents[1] / "data" / "checks"


def _one_error_line(result) -> str:
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("terrainkit: error: ")
    assert "Traceback" not in result.stderr
    return lines[0]


def test_plan_json_optimal(cli, paper_terrain_path):
    result = cli(
        "plan", paper_terrain_path(1), "-m", "9", "--evaluator", "optimal", "--format", "json"
    )
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["evaluator"] == "optimal"
    assert data["m"] == 9
    assert data["distance"] == 96.0
    assert data["cycles_to_max"] is None
    assert data["actions"][:2] == [["R1", "L2", "R3"], ["L1", "R2", "L3"]]
    assert data["advances"] == [0.0] + [12.0] * 8
    assert sum(data["advances"]) == data["distance"]


def test_plan_json_qlearning_is_seeded(cli, paper_terrain_path):
    args = ("plan", paper_terrain_path(1), "-m", "6", "--seed", "1", "--cycles", "300")
    one = json.loads(cli(*args, "--format", "json").stdout)
    two = json.loads(cli(*args, "--format", "json").stdout)
    assert one == two
    assert one["evaluator"] == "qlearning"
    assert one["seed"] == 1
    assert one["cycles"] == 300
    assert 1 <= one["cycles_to_max"] <= 300
    assert len(one["learning_curve"]) == 300


def test_plan_without_seed_reports_the_drawn_seed(cli, paper_terrain_path):
    data = json.loads(
        cli(
            "plan", paper_terrain_path(1), "-m", "3", "--evaluator", "random", "--format", "json"
        ).stdout
    )
    assert isinstance(data["seed"], int)
    again = cli(
        "plan", paper_terrain_path(1), "-m", "3", "--evaluator", "random",
        "--seed", str(data["seed"]), "--format", "json",
    )  # fmt: skip
    assert json.loads(again.stdout)["actions"] == data["actions"]


def test_plan_table_has_a_gait_diagram(cli, paper_terrain_path):
    result = cli("plan", paper_terrain_path(1), "-m", "4", "--evaluator", "tripod")
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert "walked 36 mm in 4 actions" in result.stdout
    rows = {
        line.split()[0]: line.split()[1:]
        for line in lines
        if line[:2] in ("R1", "L1", "R2", "L2", "R3", "L3")
    }
    assert rows["R1"] == ["^", ".", "^", "."]
    assert rows["L1"] == [".", "^", ".", "^"]
    advance = next(line for line in lines if line.startswith("advance")).split()[1:]
    assert advance == ["0", "12", "12", "12"]


def test_plan_table_learning_summary(cli, paper_terrain_path):
    result = cli("plan", paper_terrain_path(1), "-m", "3", "--seed", "0", "--cycles", "100")
    assert result.exit_code == 0
    assert "learning: 100 cycles" in result.stdout
    assert "first reached in cycle" in result.stdout


def test_plan_replays_actions(cli, paper_terrain_path):
    result = cli(
        "plan", paper_terrain_path(1), "--actions", "R1+L2+R3,L1+R2+L3,R1+L2+R3", "--format", "json"
    )
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["evaluator"] == "replay"
    assert data["m"] == 3
    assert data["distance"] == 24.0


def test_plan_param_option(cli, paper_terrain_path):
    result = cli(
        "plan", paper_terrain_path(1), "-m", "3", "--seed", "0", "--cycles", "20",
        "--param", "temperature_schedule=cycle", "--param", "gamma=0.5", "--format", "json",
    )  # fmt: skip
    assert result.exit_code == 0, result.stderr
    params = json.loads(result.stdout)["params"]
    assert params["temperature_schedule"] == "cycle"
    assert params["gamma"] == 0.5


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("--actions", "R1+L2+R3,L1+R2+L3", "-m", "3"),
            "-m 3: does not match --actions, which has 2",
        ),
        (("--actions", "R1+L1"), "R1+L1) is not a static-stable action"),
        (("--actions", "R1+L2+R3,R1+L2+R3"), "action 2 (R1+L2+R3) is not available"),
        (("--actions", "R1+Q7"), "unknown leg 'Q7'"),
        (("--actions", "R1,,R2"), "action 2 '': empty leg name"),
        (("--actions", "R1", "--evaluator", "optimal"), "cannot be used with --evaluator optimal"),
        ((), "-m: missing"),
        (
            ("-m", "0", "--evaluator", "optimal"),
            "terrainkit: error: -m must be an int in [1, inf); got 0 instead.",
        ),
        (
            ("-m", "3", "--evaluator", "optimum"),
            "no evaluator named 'optimum'. Did you mean 'optimal'?",
        ),
        (
            ("-m", "3", "--evaluator", "optimal", "--cycles", "5"),
            "--cycles: evaluator 'optimal' does not learn",
        ),
        (
            ("-m", "3", "--cycles", "0"),
            "terrainkit: error: --cycles must be an int in [1, inf); got 0 instead.",
        ),
        (
            ("-m", "3", "--param", "gamma=2"),
            # no flag of its own: the evaluator's parameter name, as given to --param
            "The 'gamma' parameter of qlearning must be a float in [0, 1); got 2 instead.",
        ),
        (("-m", "3", "--param", "gamma"), "--param 'gamma': write NAME=VALUE"),
        (("-m", "3", "--param", "gama=0.5"), "Did you mean 'gamma'?"),
    ],
)
def test_plan_bad_parameters_exit_2_with_one_line(cli, paper_terrain_path, args, message):
    line = _one_error_line(cli("plan", paper_terrain_path(1), *args))
    assert message in line


def test_plan_missing_map(cli, tmp_path):
    line = _one_error_line(cli("plan", tmp_path / "nope.geojson", "-m", "3"))
    assert "nope.geojson" in line


def test_plan_bad_map(cli, tmp_path):
    bad = tmp_path / "bad.geojson"
    bad.write_text("{not json")
    line = _one_error_line(cli("plan", bad, "-m", "3"))
    assert "bad.geojson" in line


def test_plan_map_with_start_on_a_rock(cli, tmp_path):
    rock = [[30, -45], [36, -45], [36, -25], [30, -25], [30, -45]]
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "id": "rock", "properties": {"kind": "obstacle"},
         "geometry": {"type": "Polygon", "coordinates": [rock]}}]}  # fmt: skip
    path = tmp_path / "rock.geojson"
    path.write_text(json.dumps(doc))
    result = cli("plan", path, "-m", "3", "--evaluator", "optimal")
    # a path finding (docs/verdicts.md): exit 1, one line, no walk
    assert result.exit_code == 1 and result.stdout == ""
    assert result.stderr.splitlines() == [
        f'terrainkit: error: {path}: feature 0 ("rock"): the start pose puts the foot of leg R1 '
        '(u = 34, the rear of its workspace) on obstacle "rock"; not walked'
    ]


@pytest.mark.parametrize(
    ("check", "words"),
    [
        ("start-on-obstacle", "the start pose puts the foot of leg L1"),
        ("impassable-on-path", 'impassable obstacle "rock-3" on the left side'),
        ("opposite-workspace", "are in the workspaces of both legs of pair 1"),
    ],
)
def test_plan_does_not_walk_a_path_with_an_error_finding(cli, check, words):
    # the one judge of a path decides, as for classify and validate (docs/verdicts.md)
    from terrainkit import load_robot, load_terrain, survey
    from terrainkit.io import describe
    from terrainkit.validate import path_problems

    path = CHECKS / f"{check}.fail.geojson"
    first = path_problems(survey(load_terrain(path), load_robot()).classify())[0]
    assert first.code == check
    result = cli("plan", path, "-m", "3", "--evaluator", "tripod")
    assert result.exit_code == 1 and result.stdout == ""
    [line] = result.stderr.splitlines()
    assert line.startswith(f"terrainkit: error: {describe(first, str(path))}; not walked")
    assert words in line
    assert cli("plan", CHECKS / f"{check}.pass.geojson", "-m", "3").exit_code == 0


def test_plan_bad_robot(cli, paper_terrain_path, tmp_path):
    robot = tmp_path / "robot.toml"
    robot.write_text("max_step = 12.0\nmax_crossing = 40.0\n")
    line = _one_error_line(cli("plan", paper_terrain_path(1), "-m", "3", "--robot", robot))
    assert "max_crossing" in line


def test_plan_other_robot(cli, paper_terrain_path, tmp_path):
    robot = tmp_path / "robot.toml"
    robot.write_text(
        'name = "long"\nmax_step = 20.0\nmax_crossing = 40.0\n'
        "[workspace]\ncenters = [50.0, 0.0, -50.0]\n"
    )
    result = cli(
        "plan",
        paper_terrain_path(1),
        "-m",
        "3",
        "--evaluator",
        "optimal",
        "--robot",
        robot,
        "--format",
        "json",
    )
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["robot"] == "long"
    assert data["distance"] == 40.0  # 0 + 20 + 20


def test_evaluators_lists_every_builtin_with_parameters(cli):
    result = cli("evaluators")
    assert result.exit_code == 0
    for name in ("qlearning", "optimal", "tripod", "random", "replay"):
        assert name in result.stdout
    assert "gamma=0.9" in result.stdout
    data = json.loads(cli("evaluators", "--format", "json").stdout)
    by_name = {d["name"]: d for d in data}
    assert by_name["qlearning"]["parameters"]["cycles"] == 2500
    assert by_name["qlearning"]["learner"] is True
    assert by_name["optimal"]["deterministic"] is True


# ---------------------------------------------------------------- the host call and CLI polish


class _Recorder:
    """A plugin that records how the host called it, then walks the tripod gait."""

    name = "recorder"
    deterministic = True
    calls: list = []  # noqa: RUF012

    @property
    def params(self):
        return {}

    def evaluate(self, terrain, robot, m, seed=None, *, model=None, progress=None):
        from planner import get_evaluator
        from planner.model import WalkingModel

        call = {"seed": seed, "model": model, "progress": progress}
        type(self).calls.append(call)
        if progress is not None:
            progress(3, 10)  # a short total shows no bar and does not fail
        # plan runs its evaluator in a guest process (planner.guest): what it saw, as a file
        seen = {"seed": seed, "model": isinstance(model, WalkingModel) and model.terrain.name}
        type(self).log.write_text(json.dumps({**seen, "progress": callable(progress)}))
        result = get_evaluator("tripod").evaluate(terrain, robot, m, seed)
        return result.__class__(**{**result.__dict__, "evaluator": self.name})


@pytest.fixture
def recorder(monkeypatch, tmp_path):
    import planner.registry as registry
    from planner import evaluator_names, register

    evaluator_names()
    monkeypatch.setattr(registry, "_registry", dict(registry._registry))
    register("recorder", _Recorder)
    _Recorder.calls = []
    _Recorder.log = tmp_path / "recorder.json"
    return _Recorder


@pytest.mark.parametrize("terminal", [False, True])
def test_plan_passes_every_protocol_keyword_on_and_off_a_terminal(
    cli, paper_terrain_path, recorder, monkeypatch, terminal
):
    import planner.cli

    monkeypatch.setattr(planner.cli, "_on_terminal", lambda: terminal)
    result = cli("plan", paper_terrain_path(1), "-m", "3", "--evaluator", "recorder")
    assert result.exit_code == 0, result.stderr
    call = json.loads(recorder.log.read_text())
    assert call["seed"] is None  # deterministic: no seed drawn
    assert call["model"] == "paper-1"  # a WalkingModel of the terrain
    assert call["progress"] is terminal


def test_plan_refuses_an_evaluator_without_the_protocol_keywords(
    cli, paper_terrain_path, monkeypatch
):
    import planner.registry as registry
    from planner import evaluator_names, register

    class Old(_Recorder):
        name = "old"

        def evaluate(self, terrain, robot):  # no m: it cannot be called as hosts call it
            raise AssertionError("never called")

    evaluator_names()
    monkeypatch.setattr(registry, "_registry", dict(registry._registry))
    register("old", Old)
    line = _one_error_line(cli("plan", paper_terrain_path(1), "-m", "3", "--evaluator", "old"))
    assert line == (
        "terrainkit: error: evaluator 'old' (tests.planner.test_cli:"
        "test_plan_refuses_an_evaluator_without_the_protocol_keywords.<locals>.Old) cannot be "
        "used: evaluate(terrain, robot, m) must work with every keyword left out (too many "
        "positional arguments)"
    )


MARKUP = ("``", ":func:", ":class:", ":meth:", ":data:", "**", "`")


def test_evaluators_lists_plain_text(cli):
    table = cli("evaluators").stdout
    data = json.loads(cli("evaluators", "--format", "json").stdout)
    for mark in MARKUP:
        assert mark not in table, mark
        assert all(mark not in d["description"] for d in data), mark
    assert "Executes a given sequence of actions; m must be its length." in table
    assert max(len(line) for line in table.splitlines()) <= 88


def test_top_level_help_shows_whole_summaries(cli):
    import click

    from terrainkit.cli import main

    text = cli("--help").stdout
    commands = text.split("Commands:")[1]
    assert not re.search(r"\w\.\.\.$", commands, re.MULTILINE)  # click's cut: "word..."
    context = click.Context(main)
    for name in main.list_commands(context):
        first = main.get_command(context, name).get_short_help_str(limit=300)
        assert "".join(first.split()) in "".join(text.split()), name  # wrapped, whole


def test_shell_completion_script_and_completions(monkeypatch):
    from click.testing import CliRunner

    from terrainkit.cli import main

    runner = CliRunner()
    for shell, marker in (("bash", "_terrainkit_completion()"), ("zsh", "#compdef terrainkit"),
                          ("fish", "function _terrainkit_completion")):  # fmt: skip
        script = runner.invoke(main, [], prog_name="terrainkit",
                               env={"_TERRAINKIT_COMPLETE": f"{shell}_source"})  # fmt: skip
        assert script.exit_code == 0 and marker in script.stdout, shell
    env = {
        "_TERRAINKIT_COMPLETE": "bash_complete",
        "COMP_WORDS": "terrainkit pl",
        "COMP_CWORD": "1",
    }
    assert runner.invoke(main, [], prog_name="terrainkit", env=env).stdout.split() == ["plain,plan"]
    env |= {"COMP_WORDS": "terrainkit plan MAP --evaluator o", "COMP_CWORD": "4"}
    assert runner.invoke(main, [], prog_name="terrainkit", env=env).stdout.split() == [
        "plain,optimal"
    ]
