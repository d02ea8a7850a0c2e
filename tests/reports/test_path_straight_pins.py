"""The report's drawings of a straight walk stay byte-identical now that a walk may follow a
curved path: the terrain map and a walk strip of paper-3 and of tests/data/strip.geojson hash as
they did before paths (SHA-256 pinned from main at d4b1c00, where neither module knew of
paths). A change that alters them on purpose updates the pins in the same commit, saying why:
the strips' pins changed once since, when the strip's clip-path id became a hash of what it draws
instead of a process-wide counter (the same bytes with ``walk-clip-0``/``-1`` put back)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from planner.study.meta import classified_geojson
from reports.feet import Walk
from reports.maps import path_terrain, terrain_map
from reports.walks import walk_strip
from terrainkit._data import data_path
from terrainkit.io import load_terrain
from terrainkit.robot import Robot

DATA = Path(__file__).resolve().parents[1] / "data"
MAPS = {"paper-3": data_path("terrains", "paper-3.geojson"), "strip": DATA / "strip.geojson"}
#: A walk of two tripod actions (trunk 0 -> 12 -> 24 mm), feet as LEG_NAMES orders them.
WALK = Walk(
    trunk=(0.0, 12.0, 24.0),
    feet=(
        (40.0, 0.0, -40.0, 40.0, 0.0, -40.0),
        (52.0, 0.0, -28.0, 40.0, 12.0, -40.0),
        (52.0, 24.0, -28.0, 64.0, 12.0, -16.0),
    ),
    swung=((), ("L1", "L3", "R2"), ("L2", "R1", "R3")),
)
PINS = {
    "paper-3": (
        "c62425cc037ea1e15f7453f23dc8841d756d3ab50c64607293966fada7fe92f7",
        "499b48544f3f99334ebb80fef1442d2a5723bfaac7f9f056bf1f420a1e087903",
    ),
    "strip": (
        "186540426cfbc04a2f458fa7ee19b5092343e95b712ddaa9d4dacfcc6e92472c",
        "edd0befd08e9bd2c651acfa4c83e0147ca66f804ae6a6c0c6b3d6333f4225bbc",
    ),
}


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


@pytest.mark.parametrize("name", sorted(MAPS))
def test_straight_drawings_are_pinned(name: str) -> None:
    robot = Robot()
    document = classified_geojson(load_terrain(MAPS[name]), robot)
    assert path_terrain(document) is None  # no path feature: the straight drawing
    svg = terrain_map("t", document, robot.to_dict())
    strip = walk_strip("m = 2", document, robot.to_dict(), WALK, (-60.0, 120.0))
    assert (_sha(str(svg)), _sha(str(strip))) == PINS[name]
    # the same strip drawn again in the same process is the same bytes (no counter in it)
    assert str(walk_strip("m = 2", document, robot.to_dict(), WALK, (-60.0, 120.0))) == strip
    assert 'class="path"' not in svg and "along the path" not in strip


def test_a_straight_study_page_says_nothing_of_paths(real_out: Path, tmp_path: Path) -> None:
    from reports import build_report

    page = build_report(real_out, tmp_path / "r.html").html.read_text(encoding="utf-8")
    assert 'class="path"' not in page and "path-note" not in page
    assert "path (s: arc length" not in page and "on a curved path" not in page
    assert "u [mm] along the walking direction" in page  # the strips' own axis
