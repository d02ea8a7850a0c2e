"""A start foot on 500 overlapping rocks: every message that names the obstacles names the
first ten and says how many more (terrainkit.problems.listed, the one place), whether it is
plan's one error line, classify's table or the walking model's error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from terrainkit.problems import LISTED_IDS, listed

ROOT = Path(__file__).resolve().parents[2]
#: Under the start foot of leg R1 (u = 34, the rear of its workspace; tests/planner/test_cli.py).
ROCK = [[30, -45], [36, -45], [36, -25], [30, -25], [30, -45]]
COUNT = 500


def _map(tmp_path: Path) -> Path:
    features = [
        {
            "type": "Feature",
            "id": f"rock-{n}",
            "properties": {"kind": "obstacle"},
            "geometry": {"type": "Polygon", "coordinates": [ROCK]},
        }
        for n in range(1, COUNT + 1)
    ]
    path = tmp_path / "rocks.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return path


def _run(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )


def test_listed_caps_at_ten_and_counts_the_rest() -> None:
    names = [f"rock-{n}" for n in range(1, COUNT + 1)]
    assert LISTED_IDS == 10
    assert listed(names) == ", ".join(names[:10]) + ", … and 490 more"
    assert listed(names[:10]) == ", ".join(names[:10])  # ten are all named
    assert listed(names[:11]) == ", ".join(names[:10]) + ", … and 1 more"
    assert listed([]) == ""
    assert listed(map(str, range(5000)), sep=" + ").endswith(" + 9 + … and 4,990 more")


def test_plan_names_ten_rocks_and_how_many_more(tmp_path: Path) -> None:
    path = _map(tmp_path)
    result = _run("plan", path, "-m", "3", "--evaluator", "optimal")
    assert result.returncode == 1
    (line,) = result.stderr.splitlines()
    named = " + ".join(f'"rock-{n}"' for n in range(1, 11))
    assert f"on obstacle {named} + … and 490 more; not walked" in line, line
    assert '"rock-11"' not in line and len(line) < 600


def test_classify_table_names_ten_rocks_and_how_many_more(tmp_path: Path) -> None:
    result = _run("classify", _map(tmp_path))
    assert result.returncode == 1
    lines = [line for line in result.stdout.splitlines() if "stands on" in line]
    named = ", ".join(f"rock-{n}" for n in range(1, 11))
    assert lines == [f"error: at the start, foot R1 stands on {named}, … and 490 more"]


def test_the_walking_model_names_ten_rocks_and_how_many_more(tmp_path: Path) -> None:
    from planner.model import WalkingModel
    from terrainkit import TerrainFileError, load_robot, load_terrain

    terrain = load_terrain(_map(tmp_path))
    with pytest.raises(TerrainFileError) as error:
        WalkingModel(terrain, load_robot())
    message = str(error.value)
    named = ", ".join(f"'rock-{n}'" for n in range(1, 11))
    assert f"stands on obstacle {named}, … and 490 more (move the start" in message, message
