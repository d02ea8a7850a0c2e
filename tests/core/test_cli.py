"""The ``terrainkit`` group: commands found through the entry-point group, errors in one line."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from importlib.metadata import entry_points
from pathlib import Path

import click
import pytest

import terrainkit.cli as tk_cli
from terrainkit.cli import COMMAND_GROUP
from terrainkit.cli._common import error_line, option_flag
from terrainkit.errors import ParameterError, TerrainFileError

ROOT = Path(__file__).resolve().parents[2]

PLUGIN_MODULE = '''
import click

from terrainkit.errors import ParameterError


@click.command()
@click.argument("who")
@click.option("--times", type=int, default=1)
def hello(who, times):
    """Say hello (a third-party command)."""
    if times < 1:
        raise ParameterError(
            f"The 'times' parameter of hello must be an int in [1, inf); got {times} instead.",
            parameter="times",
        )
    click.echo(" ".join([f"hello {who}"] * times))


not_a_command = 42
'''


def _forget_discovered_commands() -> None:
    tk_cli._own_entry_points.cache_clear()
    tk_cli._command_entry_points.cache_clear()
    tk_cli._load.cache_clear()


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    """Install a third-party distribution with three commands: one good, two broken."""
    (tmp_path / "tk_hello_plugin.py").write_text(PLUGIN_MODULE, encoding="utf-8")
    dist_info = tmp_path / "tk_hello_plugin-1.0.dist-info"
    dist_info.mkdir()
    (dist_info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: tk-hello-plugin\nVersion: 1.0\n", encoding="utf-8"
    )
    (dist_info / "entry_points.txt").write_text(
        f"[{COMMAND_GROUP}]\n"
        "hello = tk_hello_plugin:hello\n"
        "missing = tk_no_such_module:command\n"
        "notcommand = tk_hello_plugin:not_a_command\n"
        # a plugin cannot take over a command of terrainkit's own
        "classify = tk_hello_plugin:hello\n",
        encoding="utf-8",
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    _forget_discovered_commands()
    yield
    monkeypatch.delitem(sys.modules, "tk_hello_plugin", raising=False)
    _forget_discovered_commands()


def test_every_command_is_an_entry_point_of_the_group_and_loads():
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    in_pyproject = declared["project"]["entry-points"][COMMAND_GROUP]
    installed = {ep.name: ep.value for ep in entry_points(group=COMMAND_GROUP)}
    # metadata stale? run `python -m pip install -e . --no-deps`
    assert {k: installed.get(k) for k in in_pyproject} == in_pyproject
    assert set(in_pyproject) == {
        "classify", "validate", "generate", "obstacles", "plan", "evaluators", "study", "report"
    }  # fmt: skip
    for name, value in in_pyproject.items():
        command = tk_cli.main.get_command(click.Context(tk_cli.main), name)
        assert isinstance(command, click.Command), value
        assert not isinstance(command, tk_cli._BrokenCommand), command.help


def test_the_core_registers_no_command_outside_the_group():
    assert tk_cli.main.commands == {}


def test_help_lists_every_command(cli):
    result = cli("--help")
    assert result.exit_code == 0
    listed = result.stdout.split("Commands:")[1].split()
    for name in ("classify", "evaluators", "generate", "plan", "report", "study", "validate"):
        assert name in listed
    assert result.stderr == ""


def test_an_unknown_command_is_a_usage_error_with_a_hint(cli):
    result = cli("clasify", "map.geojson")
    assert result.exit_code == 2
    assert "Error: No such command 'clasify'. Did you mean 'classify'?" in result.stderr
    assert "Did you mean" not in cli("zzzz").stderr


def test_a_plugin_command_shows_in_help_and_runs(cli, plugin):
    result = cli("--help")
    assert result.exit_code == 0
    assert "hello" in result.stdout
    assert "Say hello (a third-party command)." in result.stdout
    ran = cli("hello", "world", "--times", "2")
    assert ran.exit_code == 0, ran.stderr
    assert ran.stdout == "hello world hello world\n"


def test_a_plugin_cannot_replace_a_command_of_terrainkit(cli, plugin, paper_terrain_path):
    help_text = cli("classify", "--help").stdout
    assert "Say hello" not in help_text
    assert "--distance" in help_text


def test_broken_plugins_cost_one_warning_line_each_and_nothing_else(cli, plugin):
    result = cli("--help")
    assert result.exit_code == 0
    warnings = result.stderr.strip().splitlines()
    assert len(warnings) == 2, result.stderr
    missing, notcommand = warnings
    assert missing.startswith("terrainkit: warning: command 'missing' could not be loaded from ")
    assert "tk_no_such_module:command" in missing
    assert "ModuleNotFoundError" in missing
    assert "command 'notcommand'" in notcommand
    assert "it is a int, not a click command" in notcommand
    for name in ("classify", "plan", "hello", "missing"):
        assert name in result.stdout
    assert cli("hello", "again").stdout == "hello again\n"  # the good ones still work


def test_running_a_broken_plugin_is_one_error_line_exit_2(cli, plugin):
    result = cli("missing", "some", "--args")
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("terrainkit: error: command 'missing' could not be loaded from ")
    assert "Traceback" not in result.stderr


def test_a_plugins_parameter_error_names_its_flag(cli, plugin):
    result = cli("hello", "world", "--times", "0")
    assert result.exit_code == 2
    assert result.stderr == (
        "terrainkit: error: --times must be an int in [1, inf); got 0 instead.\n"
    )


def test_classify_loads_no_other_command(paper_terrain_path):
    # lazily imported: classify pays neither for the planner nor for the report machinery
    code = (
        "import sys\n"
        "from terrainkit.cli import main\n"
        "try:\n"
        f"    main(['classify', {str(paper_terrain_path(1))!r}])\n"
        "except SystemExit as exc:\n"
        "    assert exc.code == 0, exc.code\n"
        "loaded = [m for m in sys.modules if m.split('.')[0] in ('planner', 'reports')]\n"
        "loaded += [m for m in sys.modules if m.startswith('terrainkit.cli.') and m not in\n"
        "           ('terrainkit.cli._common', 'terrainkit.cli.classify')]\n"
        "print('loaded:', sorted(loaded))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "loaded: []"


# --- library parameter names -> the running command's flags ---------------------------------

_COMMAND = click.Command(
    "walk",
    params=[
        click.Option(["-d", "--distance", "distance"], type=float),
        click.Option(["-m", "m"], type=int),
        click.Option(["--seed"], type=int),
        click.Argument(["map_path"]),
    ],
)


def _parameter_error(message: str, parameter: str | None) -> ParameterError:
    return ParameterError(message, parameter=parameter)


@pytest.mark.parametrize(
    ("parameter", "flag"),
    [("distance", "--distance"), ("m", "-m"), ("seed", "--seed"), ("map_path", None), ("x", None)],
)
def test_option_flag_is_the_longest_spelling_of_an_option(parameter, flag):
    assert option_flag(_COMMAND, parameter) == flag
    assert option_flag(None, parameter) is None


@pytest.mark.parametrize(
    ("message", "parameter", "line"),
    [
        (
            "The 'distance' parameter of classify must be a float in [0, inf); got nan instead.",
            "distance",
            "--distance must be a float in [0, inf); got nan instead.",
        ),
        (
            "The 'm' parameter of WalkingModel.walk must be an int in [1, inf); got 0 instead.",
            "m",
            "-m must be an int in [1, inf); got 0 instead.",
        ),
        # None is not something to type: leaving the flag out asks for the default
        (
            "The 'distance' parameter of classify must be None or a float in [0, inf); got -1.0"
            " instead.",
            "distance",
            "--distance must be a float in [0, inf); got -1.0 instead.",
        ),
        # a message in another wording is prefixed with the flag
        ("seed must be below 2**63", "seed", "--seed: seed must be below 2**63"),
        # a parameter the command has no option for, or no parameter at all: unchanged
        (
            "The 'gamma' parameter of qlearning must be a float in [0, 1); got 1.5 instead.",
            "gamma",
            "The 'gamma' parameter of qlearning must be a float in [0, 1); got 1.5 instead.",
        ),
        (
            "The 'distance' parameter of classify must be a float; got 'x' instead.",
            None,
            "The 'distance' parameter of classify must be a float; got 'x' instead.",
        ),
        # only the sentence about that parameter is rewritten
        (
            "The 'map_path' parameter of f must be a str;\ngot 3 instead.",
            "map_path",
            "The 'map_path' parameter of f must be a str; got 3 instead.",
        ),
    ],
)
def test_error_line_names_the_flag_of_the_library_parameter(message, parameter, line):
    error = _parameter_error(message, parameter)
    assert error_line(error, _COMMAND) == f"terrainkit: error: {line}"


def test_error_line_leaves_other_errors_alone():
    error = TerrainFileError("a.geojson", "ring is not closed", feature=4, feature_id="rock-2")
    error.parameter = "distance"  # only a ParameterError names a parameter
    assert error_line(error, _COMMAND) == (
        'terrainkit: error: a.geojson: feature 4 ("rock-2"): ring is not closed'
    )


@pytest.mark.parametrize(
    ("args", "start"),
    [
        (("classify", "{paper1}", "--distance", "nan"), "--distance must be "),
        (("classify", "{paper1}", "--distance", "-1"), "--distance must be a float in [0, "),
        (("plan", "{paper1}", "-m", "0", "--evaluator", "optimal"), "-m must be "),
        (("plan", "{paper1}", "-m", "3", "--cycles", "0"), "--cycles must be "),
        # the same parameter, the same wording, whichever command takes it
        (("generate", "-o", "{out}", "--distance", "-1"), "--distance must be a float in [0, "),
        (("generate", "-o", "{out}", "--seed", "-1"), "--seed must be an int in [0, inf); got -1"),
    ],
)
def test_the_library_check_names_the_flag_of_the_running_command(
    cli, paper_terrain_path, tmp_path, args, start
):
    out = tmp_path / "t.geojson"
    result = cli(*(a.format(paper1=paper_terrain_path(1), out=out) for a in args))
    assert not out.exists()
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"terrainkit: error: {start}"), lines[0]
    assert "parameter of" not in lines[0]


def test_the_examples_in_the_cli_helpers_run():
    import doctest

    import terrainkit.cli._common as common

    result = doctest.testmod(common, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0
