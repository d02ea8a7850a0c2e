"""A map in the wrong frame is a finding, never "passable" with exit 0 (issue 16, item 5).

The hand-drawn strip (tests/data/strip.geojson) is read with a start that misses it: 100 km off
in its own mm frame, and as a UTM GeoPackage given the start of the mm original. Every command
that judges a path says so and exits 1; flat ground (no obstacles) stays passable.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import terrainkit
from tests.core.cli_checks import run

DATA = Path(__file__).resolve().parents[1] / "data"
STRIP = DATA / "strip.geojson"
PAPER_1 = Path(__file__).resolve().parents[2] / "data" / "terrains" / "paper-1.geojson"
FAR = "100000,0,0"  # 100 m ahead along x: every obstacle of the strip lies behind the walk


def test_the_strip_in_its_own_frame_is_judged_passable() -> None:
    result = terrainkit.classify(terrainkit.load_terrain(STRIP), terrainkit.load_robot())
    assert result.passable is True
    assert result.findings == ()
    assert result.obstacle_counts["on_path"] == 16


def test_a_start_far_from_every_obstacle_is_not_judged() -> None:
    terrain = terrainkit.load_terrain(STRIP, start=(100000.0, 0.0, 0.0))
    result = terrainkit.classify(terrain, terrainkit.load_robot())
    assert result.obstacle_counts["on_path"] == 0
    assert result.passable is None
    (finding,) = result.findings
    assert (finding.code, finding.severity) == ("path-misses-map", "error")
    # the numbers in the message are the path section's and the obstacles' extent in local mm:
    # the strip's x from 12.5 to 272 lie 100 km behind, its y from -70 to 75
    assert "u -46 to 306 mm" in finding.message  # rear of LW 3 to front of LW 1 + 260 mm
    assert "u -99987.5 to -99728, v -70 to 75 mm" in finding.message


def test_classify_says_so_on_stderr_and_exits_1() -> None:
    proc = run("classify", STRIP, "--start", FAR, "--format", "json")
    assert proc.returncode == 1
    assert json.loads(proc.stdout)["passable"] is None
    (line,) = proc.stderr.decode().splitlines()
    assert line.startswith(f"terrainkit: error: {STRIP}: the path section from the start at ")
    assert "does not overlap the 20 obstacles" in line
    table = run("classify", STRIP, "--start", FAR)
    assert table.returncode == 1
    assert table.stdout.decode().splitlines()[-1].startswith("nothing judged: the path section")


@pytest.mark.parametrize("command", [("plan", "-m", "6"), ("validate",)])
def test_plan_and_validate_refuse_it_with_exit_1(command: tuple[str, ...]) -> None:
    proc = run(command[0], STRIP, "--start", FAR, *command[1:])
    assert proc.returncode == 1, proc.stderr
    assert b"path-misses-map" in proc.stdout or b"does not overlap" in proc.stderr
    assert b"Traceback" not in proc.stderr


def test_flat_ground_without_obstacles_stays_passable() -> None:
    proc = run("classify", PAPER_1, "--start", FAR, "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["passable"] is True


def test_a_start_conflict_is_not_passable() -> None:
    # the front-left foot stands at u = 34 at the start: a rock over u 30..36 in the left lane
    data = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "id": "rock",
                "properties": {"kind": "obstacle"},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [[[30, 25], [36, 25], [36, 45], [30, 45], [30, 25]]],
                },
            }
        ],
    }
    result = terrainkit.classify(terrainkit.load_terrain(data), terrainkit.load_robot())
    assert [p.code for p in result.findings] == ["start-on-obstacle"]
    assert result.passable is False
    assert result.to_dict()["passable"] is False


def test_a_utm_map_given_a_wrong_start_misses_itself(tmp_path: Path) -> None:
    gpd = pytest.importorskip("geopandas")
    rocks = gpd.read_file(STRIP).query("kind == 'obstacle'")
    rocks.geometry = rocks.geometry.scale(0.001, 0.001, origin=(0, 0)).translate(500000, 5500000)
    path = tmp_path / "strip-utm.gpkg"
    rocks.set_crs("EPSG:32633", allow_override=True).to_file(path)
    right = run("classify", path, "--start", "500000,5500000,0", "--distance", "260")
    assert right.returncode == 0, right.stderr
    # the mm original's start (0, 0) read as metres lies 5,500 km away: over the reader's
    # limit, refused in one line (exit 2); a start 10 km off is within it and misses the map
    far = run("classify", path, "--start", "0,0,0", "--distance", "260")
    assert far.returncode == 2
    assert b"terrains are local maps" in far.stderr
    wrong = run("classify", path, "--start", "510000,5500000,0", "--distance", "260")
    assert wrong.returncode == 1
    (line,) = wrong.stderr.decode().splitlines()
    assert "from the start at (510000, 5500000) in EPSG:32633 (m)" in line
    assert "does not overlap the 20 obstacles" in line
