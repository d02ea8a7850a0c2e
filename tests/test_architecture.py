"""Dependency direction: the core imports neither planner nor reports."""

from __future__ import annotations

import subprocess
import sys

CORE = [
    "terrainkit",
    "terrainkit.terrain",
    "terrainkit.robot",
    "terrainkit.classify",
    "terrainkit.validate",
    "terrainkit.generate",
]


def test_core_imports_nothing_from_planner_or_reports():
    code = (
        "import importlib, sys\n"
        f"for name in {CORE!r}:\n"
        "    try:\n"
        "        importlib.import_module(name)\n"
        "    except ModuleNotFoundError as exc:\n"
        "        if exc.name != name: raise\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('planner', 'reports'))\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_planner_does_not_import_reports():
    code = (
        "import sys, planner\n"
        "print(','.join(sorted(m for m in sys.modules if m.split('.')[0] == 'reports')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
