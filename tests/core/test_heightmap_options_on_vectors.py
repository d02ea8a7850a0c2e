"""The heightmap options given with a vector map are said to be unused (a warning on stderr),
never silently dropped: the verdict and the output are the vector map's own."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _classify(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    command = [sys.executable, "-m", "terrainkit", "classify", *args, "--format", "json"]
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=120)


def test_a_vector_map_with_a_step_height_warns_and_classifies_as_without() -> None:
    plain = _classify("paper-3")
    given = _classify("paper-3", "--step-height", "2", "--ground-window", "50")
    assert plain.returncode == given.returncode == 0
    assert given.stdout == plain.stdout
    assert plain.stderr == ""
    lines = given.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("terrainkit: warning: ")
    assert "paper-3.geojson: a vector map, not a heightmap" in lines[0]
    assert "--step-height" in lines[0]


def test_a_heightmap_gets_no_such_warning() -> None:
    done = _classify("paper-3-heights", "--step-height", "2")
    assert done.returncode == 0, done.stderr
    assert "vector map" not in done.stderr
