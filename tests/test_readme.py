"""The README's tour runs as written: every ``console`` and ``python`` block, in order.

A ``console`` block is ``$ command`` lines, each followed by what it prints (standard output and
standard error); ``...`` stands for any text (doctest's ELLIPSIS), and a line ``...`` alone for
any lines. A ``python`` block runs in one namespace shared by the README's blocks; an expression
statement with a trailing comment that starts like a Python value (``{``, ``[``, ``(``, a digit,
a quote) is checked: the value's ``repr`` must match the comment up to a `` — `` or ``;``
(ellipsis allowed). Commands run in a temporary folder that holds the bundled ``data/``, so the
files they write stay there.
"""

from __future__ import annotations

import ast
import doctest
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"^```(console|python)\n(.*?)^```", re.S | re.M)
VALUE_START = re.compile(r"""^[\[{(0-9'"-]""")


def _blocks() -> list[tuple[str, str, int]]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return [
        (m.group(1), m.group(2), text.count("\n", 0, m.start()) + 1) for m in BLOCK.finditer(text)
    ]


def _matches(expected: str, got: str) -> bool:
    checker = doctest.OutputChecker()
    return checker.check_output(expected, got, doctest.ELLIPSIS)


def _console(block: str, cwd: Path) -> list[str]:
    """Run each ``$`` command of a block; the mismatches, described."""
    failures = []
    commands: list[tuple[str, list[str]]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            commands.append((line[2:], []))
        else:
            commands[-1][1].append(line)
    for command, expected_lines in commands:
        argv = shlex.split(command)
        assert argv[0] == "terrainkit", command
        done = subprocess.run(
            [sys.executable, "-m", "terrainkit", *argv[1:]],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=300,
            env={**os.environ, "COLUMNS": "100"},
            check=False,
        )
        got = done.stdout + done.stderr
        expected = "\n".join(expected_lines).rstrip("\n")
        expected = (expected + "\n") if expected else ""
        if expected.endswith("...\n"):
            expected = expected[: -len("...\n")] + "..."
        if not _matches(expected, got):
            failures.append(f"$ {command}\n--- README\n{expected}\n--- got\n{got}")
    return failures


def _python(block: str, namespace: dict) -> list[str]:
    """Run a block; the mismatches between checked comments and the values."""
    failures = []
    lines = block.splitlines()
    for node in ast.parse(block).body:
        source = "\n".join(lines[node.lineno - 1 : node.end_lineno])
        comment = lines[node.end_lineno - 1].partition("  # ")[2].strip()
        if isinstance(node, ast.Expr) and comment and VALUE_START.match(comment):
            value = eval(compile(ast.Expression(node.value), "<README>", "eval"), namespace)
            expected = re.split(r" — |; ", comment)[0]
            if not _matches(expected + "\n", repr(value) + "\n"):
                failures.append(f"{source}\n--- README\n{expected}\n--- got\n{value!r}")
        else:
            exec(compile(ast.Module([node], []), "<README>", "exec"), namespace)
    return failures


def test_the_readme_finds_its_blocks() -> None:
    kinds = [kind for kind, _, _ in _blocks()]
    assert kinds.count("console") >= 3 and kinds.count("python") >= 3
    assert _matches("a ...\n", "a b c\n") and not _matches("a 1\n", "a 2\n")


def test_the_readme_tour_runs_as_written(tmp_path: Path, monkeypatch) -> None:
    pytest.importorskip("geopandas")  # the GIS round trip of the tour
    (tmp_path / "data").symlink_to(ROOT / "data")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    failures = []
    for kind, block, line in _blocks():
        found = _console(block, tmp_path) if kind == "console" else _python(block, namespace)
        failures += [f"README.md:{line}:\n{failure}" for failure in found]
    assert not failures, "\n\n".join(failures)
