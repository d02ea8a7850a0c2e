"""The report of a study on curved paths draws them: the terrain map in world coordinates with
the path, its s marks, the lanes and workspaces bent along it; the walk strips straightened in
(s, n), saying so on the page.

Expected positions come from the exact curves the example maps were laid on
(``examples/curved-path/make_maps.py``), not from the frame under test: the path's 5 mm chords
stray 0.02 mm from those curves, so 0.1 mm is the slack. The points checked lie away from the
junctions of a map's pieces (straight to arc): within a chord of one, the frame's lines of
constant s follow the polyline's bisectors, not the exact curve's normals.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest
import shapely
from report_cases import run_study_folder

from reports import build_report
from reports.data import load_study_output
from reports.maps import path_line, path_terrain, terrain_map, world_points, world_ring
from reports.walks import _local_obstacles
from terrainkit.robot import Robot

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "curved-path"
_spec = importlib.util.spec_from_file_location("make_maps", EXAMPLES / "make_maps.py")
assert _spec is not None and _spec.loader is not None
make_maps = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_maps)

STUDY = """
[study]
name = "curved paths"
terrains = ["terrains/*.geojson"]
actions = [3, 6]
runs = 2
cycles = 50
evaluators = ["qlearning", "optimal"]
seed = 3
"""
NAMES = ("arc-left", "s-curve")


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    terrains = {f"{n}.geojson": (EXAMPLES / f"{n}.geojson").read_bytes() for n in NAMES}
    return run_study_folder(STUDY, tmp_path_factory.mktemp("curved-report"), terrains)


@pytest.fixture(scope="module")
def documents(out: Path) -> dict:
    return load_study_output(out).terrains


@pytest.fixture(scope="module")
def page(out: Path) -> str:
    return build_report(out).html.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", NAMES)
def test_path_frame_points_lie_on_the_exact_curve(documents, name: str) -> None:
    terrain = path_terrain(documents[name])
    assert terrain is not None
    pieces = make_maps.MAPS[name][0]
    grid = [(s, n) for s in (0.0, 20.0, 150.0, 200.0) for n in (-50.0, -20.0, 0.0, 20.0, 50.0)]
    drawn = np.array(world_points(terrain, grid))
    exact = np.array([make_maps.point(pieces, s, n) for s, n in grid])
    assert np.abs(drawn - exact).max() < 0.1


@pytest.mark.parametrize("name", NAMES)
def test_workspaces_bend_with_the_path(documents, name: str) -> None:
    """A workspace well into the bend is drawn as a band inner..outer from the path, its edges
    cut every 2 mm (so not a four-cornered box), its ends on the constant-s lines."""
    terrain = path_terrain(documents[name])
    pieces = make_maps.MAPS[name][0]
    ring = np.array(world_ring(terrain, 100.0, 130.0, 20.0, 50.0))
    assert len(ring) > 30
    line = shapely.LineString(path_line(documents[name]))
    distance = shapely.distance(line, shapely.points(ring))
    assert distance.min() >= 20.0 - 0.01 and distance.max() <= 50.0 + 0.01
    corners = np.array([make_maps.point(pieces, s, n) for s in (100, 130) for n in (20, 50)])
    for corner in corners:
        assert np.hypot(*(ring - corner).T).min() < 0.1


@pytest.mark.parametrize("name", NAMES)
def test_the_strip_draws_obstacles_at_their_s_and_n(documents, name: str) -> None:
    terrain = path_terrain(documents[name])
    found = {ident: rings for ident, _, rings in _local_obstacles(documents[name], terrain)}
    for ident, s, n, length, width in make_maps.MAPS[name][1]:
        points = np.array([p for ring in found[ident] for p in ring])
        assert points[:, 0].min() == pytest.approx(s - length / 2, abs=0.1)
        assert points[:, 0].max() == pytest.approx(s + length / 2, abs=0.1)
        assert points[:, 1].min() == pytest.approx(n - width / 2, abs=0.1)
        assert points[:, 1].max() == pytest.approx(n + width / 2, abs=0.1)


@pytest.mark.parametrize("name", NAMES)
def test_the_map_draws_the_path_and_its_s_marks(documents, name: str) -> None:
    document = documents[name]
    svg = str(terrain_map(name, document, Robot().to_dict()))
    (points,) = re.findall(r'<polyline class="path" points="([^"]+)"', svg)
    assert len(points.split()) == len(path_line(document))
    length = path_terrain(document).path.length
    marks = int(length // 100)
    assert svg.count('class="path-mark"') == marks
    labels = re.findall(r'class="path-s"[^>]*>s (\d+)<', svg)
    assert labels == [str(100 * k) for k in range(1, marks + 1)]
    assert len(svg) < 200_000  # outlines thinned, not the frame's 1e-4 mm densification


def test_the_page_says_how_a_path_is_drawn(page: str) -> None:
    assert page.count('<polyline class="path"') == len(NAMES)
    assert page.count('class="muted path-note"') == len(NAMES)
    assert page.count("s [mm] along the path (drawn straightened)") >= len(NAMES)
    assert page.count("path (s: arc length from the start, mm)") == len(NAMES)
    assert "The walks below are drawn with the path straightened." in page
