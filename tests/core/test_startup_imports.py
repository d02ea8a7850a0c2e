"""``terrainkit --version`` and TAB completion import nothing heavy (issue 21 item 6; their speed
is benchmarks/cli_startup.py's business, not a test's): the modules a real process imports,
read from ``python -X importtime``; and ``import terrainkit`` stays what it was to a user."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: What --version and completion must not import (each costs from 50 ms to a second).
HEAVY = (
    "numpy",
    "pandas",
    "shapely",
    "scipy",
    "matplotlib",
    "orjson",
    "pyogrio",
    "jsonschema",
    "rasterio",
    "jinja2",
)
OURS = ("terrainkit.classify", "terrainkit.io", "terrainkit.cli.classify", "planner", "reports")


def _imported(*args: str, env: dict[str, str] | None = None) -> tuple[set[str], str]:
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "terrainkit", *args],
        cwd=ROOT,
        env={**os.environ, **(env or {})},
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    names = {
        line.split("|")[-1].strip()
        for line in proc.stderr.splitlines()
        if line.startswith("import time:") and "|" in line
    }
    return names, proc.stdout


def _top(names: set[str]) -> set[str]:
    return {n.split(".")[0] for n in names} | names


def test_importtime_is_read() -> None:
    names, _ = _imported("classify", "paper-1")
    assert {"numpy", "terrainkit.classify"} <= names  # the check can see a heavy import


def test_version_imports_nothing_heavy() -> None:
    names, out = _imported("--version")
    assert out.strip().endswith("version " + _version())
    assert not _top(names) & set(HEAVY), sorted(_top(names) & set(HEAVY))
    assert not names & set(OURS)


@pytest.mark.parametrize("words", ["terrainkit cl", "terrainkit ", "terrainkit --ver"])
def test_completing_a_command_name_imports_no_command(words: str) -> None:
    env = {"_TERRAINKIT_COMPLETE": "bash_complete", "COMP_WORDS": words, "COMP_CWORD": "1"}
    names, out = _imported(env=env)
    assert not _top(names) & set(HEAVY)
    assert not names & set(OURS)
    offered = {line.split(",", 1)[1] for line in out.splitlines()}
    incomplete = words.split(" ", 1)[1]
    if incomplete.startswith("-"):
        assert "--version" in offered
    else:
        assert offered >= {c for c in ("classify", "plan", "study") if c.startswith(incomplete)}
        assert all(name.startswith(incomplete) for name in offered)


def _version() -> str:
    from importlib.metadata import version

    return version("terrainkit")


def test_import_terrainkit_is_lazy_and_the_same_api() -> None:
    code = (
        "import sys, terrainkit\n"
        "assert not {'numpy', 'pandas', 'shapely'} & set(sys.modules), 'heavy'\n"
        "import terrainkit.classify as module\n"  # the submodule must not hide the function
        "assert callable(terrainkit.classify) and terrainkit.classify.__module__ == "
        "'terrainkit.classify'\n"
        "assert set(terrainkit.__all__) <= set(dir(terrainkit))\n"
        "for name in terrainkit.__all__: getattr(terrainkit, name)\n"
        "from terrainkit import classify, load_terrain, load_robot, Terrain\n"
        "t = load_terrain('data/terrains/paper-2.geojson')\n"
        "assert isinstance(t, Terrain)\n"
        "print(classify(t, load_robot(), distance=24).counts['small_left'])\n"
        "try:\n    terrainkit.no_such_name\nexcept AttributeError as e:\n    print(e)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [
        "2",
        "module 'terrainkit' has no attribute 'no_such_name'",
    ]


# Completing an option (``terrainkit classify --f`` TAB) imports that command's module: each
# one declares its command with click and light modules, and imports its work when it runs.


def _commands() -> dict[str, str]:
    """Every command of the ``terrainkit.commands`` group, name -> ``module:attribute``, as
    pyproject.toml registers them (a command added there is checked too)."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    return dict(project["entry-points"]["terrainkit.commands"])


COMMANDS = _commands()


def _present(module: str) -> bool:
    from importlib.util import find_spec

    try:
        return find_spec(module) is not None
    except ModuleNotFoundError:
        return False


def test_every_command_is_checked() -> None:
    assert {"classify", "generate", "validate", "plan", "evaluators", "study", "report"} <= set(
        COMMANDS
    )


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_command_module_imports_nothing_heavy(name: str) -> None:
    module, attribute = COMMANDS[name].split(":")
    if not _present(module):
        pytest.skip(f"{module} is registered but not in this checkout")
    code = (
        "import sys, click\n"
        f"import {module} as module\n"
        f"assert isinstance(module.{attribute}, click.Command)\n"
        f"print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] in {HEAVY!r})))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [], f"{module} imports {proc.stdout.split()[:8]}"


def _command(name: str) -> Any:
    from importlib import import_module

    module, attribute = COMMANDS[name].split(":")
    return getattr(import_module(module), attribute)


def _expected_options(name: str, incomplete: str) -> set[str]:
    """What click offers after ``terrainkit NAME INCOMPLETE``, read from the command's own
    declaration in this process: every visible option's spellings that start so."""
    import click

    command = _command(name)
    ctx = click.Context(command, info_name=name)
    return {
        spelling
        for param in command.get_params(ctx)
        if isinstance(param, click.Option) and not param.hidden
        for spelling in (*param.opts, *param.secondary_opts)
        if spelling.startswith(incomplete)
    }


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_completing_an_option_imports_nothing_heavy_and_offers_every_option(name: str) -> None:
    if not _present(COMMANDS[name].split(":")[0]):
        pytest.skip(f"{COMMANDS[name]} is registered but not in this checkout")
    words = f"terrainkit {name} --"
    env = {"_TERRAINKIT_COMPLETE": "bash_complete", "COMP_WORDS": words, "COMP_CWORD": "2"}
    names, out = _imported(env=env)
    assert not _top(names) & set(HEAVY), sorted(_top(names) & set(HEAVY))
    offered = [line.split(",", 1) for line in out.splitlines()]
    assert {kind for kind, _ in offered} == {"plain"}
    assert {value for _, value in offered} == _expected_options(name, "--")
    assert "--help" in {value for _, value in offered}


@pytest.mark.parametrize(
    ("words", "expected"),
    [
        ("terrainkit classify --f", {"--format"}),
        ("terrainkit generate --sh", {"--shapes"}),
        ("terrainkit validate --w", {"--walk"}),
        ("terrainkit study --e", {"--executor"}),
    ],
)
def test_the_issue_example_completes_the_same(words: str, expected: set[str]) -> None:
    env = {"_TERRAINKIT_COMPLETE": "bash_complete", "COMP_WORDS": words, "COMP_CWORD": "2"}
    names, out = _imported(env=env)
    assert not _top(names) & set(HEAVY)
    assert {line.split(",", 1)[1] for line in out.splitlines()} == expected


@pytest.mark.parametrize(
    ("words", "expected"),
    [
        # the choices come from the modules that define them (terrainkit._names)
        ("terrainkit generate --shapes ", ("rect", "convex", "any")),
        ("terrainkit classify --format ", ("table", "json", "csv", "geojson", "gpkg", "fgb")),
    ],
)
def test_completing_a_choice_offers_the_library_s_values(
    words: str, expected: tuple[str, ...]
) -> None:
    env = {"_TERRAINKIT_COMPLETE": "bash_complete", "COMP_WORDS": words, "COMP_CWORD": "3"}
    names, out = _imported(env=env)
    assert not _top(names) & set(HEAVY)
    offered = [line.split(",", 1)[1] for line in out.splitlines()]
    assert set(expected) <= set(offered)


def test_the_light_names_are_the_library_s() -> None:
    # the command modules declare their choices from terrainkit._names; the library uses the
    # same objects (one definition each)
    from terrainkit import _names, _ogr_write, validate
    from terrainkit.generate import COUNT_KEYS, SHAPES

    assert SHAPES is _names.SHAPES and COUNT_KEYS is _names.COUNT_KEYS
    assert _ogr_write.DRIVER_OF_FORMAT is _names.DRIVER_OF_FORMAT
    assert validate.WALK_CHECKS == _names.WALK_CHECKS == "terrainkit.walk_checks"
    choices = _command("classify").params
    fmt = next(p for p in choices if p.name == "fmt")
    assert set(_names.DRIVER_OF_FORMAT) <= set(fmt.type.choices)


def test_import_planner_and_reports_is_lazy_and_the_same_api() -> None:
    code = (
        "import sys, planner, planner.study, reports\n"
        "heavy = {'numpy', 'pandas', 'shapely'} & set(sys.modules)\n"
        "assert not heavy, heavy\n"
        "for package in (planner, planner.study, reports):\n"
        "    assert set(package.__all__) <= set(dir(package))\n"
        "    for name in package.__all__: getattr(package, name)\n"
        "from planner import get_evaluator, WalkingModel\n"
        "from reports import build_report\n"
        "from planner.study import load_study\n"
        "print(type(get_evaluator('tripod')).__name__, WalkingModel.__module__)\n"
        "try:\n    planner.no_such_name\nexcept AttributeError as e:\n    print(e)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [
        "TripodEvaluator planner.model",
        "module 'planner' has no attribute 'no_such_name'",
    ]
