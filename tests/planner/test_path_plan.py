"""The exact optimum along a curved path: the paper's terrains and lane obstacles laid along a
left arc, a right arc and an S-curve walk exactly as on the straight path (the same optimum,
the same actions, the same advances), in the library and through ``terrainkit plan``."""

from __future__ import annotations

import json

import pytest

from planner.model import WalkingModel
from planner.optimal import optimal_values
from terrainkit import load_terrain
from tests.core.path_layouts import PATHS, laid_along

M = (3, 6, 10)


def _straight_maps(paper_terrain_path, make_terrain):
    maps = [load_terrain(paper_terrain_path(k)) for k in (1, 2, 3)]
    # obstacles that block (longer than max_crossing) and obstacles on both lanes at once
    maps.append(make_terrain([("left", 40, 70), ("right", 90, 100), ("right", 130, 132)]))
    maps.append(make_terrain([("left", 60, 75), ("right", 62, 74)]))
    return maps


@pytest.mark.parametrize("name", sorted(PATHS))
def test_the_exact_optimum_along_a_curve_is_the_straight_one(
    name, paper_terrain_path, make_terrain, robot
):
    for straight in _straight_maps(paper_terrain_path, make_terrain):
        curved = load_terrain(laid_along(straight, PATHS[name]), name=straight.source)
        on_line, on_curve = WalkingModel(straight, robot), WalkingModel(curved, robot)
        for m in M:
            assert optimal_values(on_curve, m) == optimal_values(on_line, m), (straight.source, m)


def test_plan_walks_a_curved_map_as_the_straight_one(paper_terrain_path, cli, tmp_path):
    straight = load_terrain(paper_terrain_path(3))
    source = tmp_path / "s-curve.geojson"
    source.write_text(json.dumps(laid_along(straight, PATHS["s-curve"])))
    args = ("--evaluator", "optimal", "-m", "12", "--format", "json")
    curved = json.loads(cli("plan", str(source), *args).output)
    plain = json.loads(cli("plan", "paper-3", *args).output)
    for key in ("distance", "actions", "advances"):
        if key in plain:
            assert curved[key] == plain[key], key
    assert curved.get("distance") == plain.get("distance")
