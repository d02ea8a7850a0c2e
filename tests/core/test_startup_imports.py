"""``terrainkit --version`` and TAB completion import nothing heavy (issue 21 item 6; their speed
is benchmarks/cli_startup.py's business, not a test's): the modules a real process imports,
read from ``python -X importtime``; and ``import terrainkit`` stays what it was to a user."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: What --version and completion must not import (each costs from 50 ms to a second).
HEAVY = ("numpy", "pandas", "shapely", "scipy", "matplotlib", "orjson", "pyogrio", "jsonschema")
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
