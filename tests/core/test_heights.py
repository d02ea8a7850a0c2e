"""Heightmaps to obstacles (terrainkit.heights): boxes and pits on a sloping, noisy grid classify
as the polygon map of the same boxes; flat noisy slopes give no obstacle; NoData is an obstacle.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import shapely

import terrainkit
from terrainkit.errors import ParameterError
from terrainkit.heights import heightmap_features

ROOT = Path(__file__).resolve().parents[2]
ROBOT = terrainkit.load_robot()
#: (u0, u1, v0, v1, height) of boxes in the walking frame (mm); negative heights are pits.
BOXES = (
    (50.3, 60.7, 25.0, 45.0, 5.0),  # left, 10.4 mm: small
    (70.2, 84.6, -44.5, -26.0, 6.0),  # right, 14.4 mm: large
    (100.0, 108.0, 22.0, 40.0, -5.0),  # left pit, 8 mm: small
    (118.4, 131.9, 30.0, 48.0, 4.0),  # left, 13.5 mm: large
    (150.0, 160.0, -10.0, 10.0, 8.0),  # between the lanes: off the path
)


def _grid(cell: float, slope: tuple[float, float], noise: float, seed: int = 0):
    """Cell centres ``(X, Y)`` over u in [-60, 300), v in [-80, 80) and a sloping noisy ground."""
    xs = -60 + (np.arange(int(360 / cell)) + 0.5) * cell
    ys = 80 - (np.arange(int(160 / cell)) + 0.5) * cell
    x, y = np.meshgrid(xs, ys)
    ground = slope[0] * x + slope[1] * y + np.random.default_rng(seed).normal(0, noise, x.shape)
    return x, y, ground


def _with_boxes(x, y, ground, boxes=BOXES):
    heights = ground.copy()
    for u0, u1, v0, v1, dz in boxes:
        heights[(x > u0) & (x < u1) & (y > v0) & (y < v1)] += dz
    return heights


def _polygon_map(boxes=BOXES) -> dict:
    features = [
        {
            "type": "Feature",
            "id": f"box-{k}",
            "properties": {"kind": "obstacle"},
            "geometry": shapely.geometry.mapping(shapely.box(u0, v0, u1, v1)),
        }
        for k, (u0, u1, v0, v1, _) in enumerate(boxes)
    ]
    return {"type": "FeatureCollection", "features": features}


def _rows(result) -> list[tuple[str, str, float, float]]:
    records = result.records.sort_values(["u_start", "side"])
    return [
        (row["side"], row["class"], row["u_start"], row["length"])
        for row in records.to_dict("records")
    ]


@pytest.mark.parametrize("slope", [(0.0, 0.0), (0.03, -0.02), (-0.05, 0.04)])
@pytest.mark.parametrize("cell", [1.0, 0.5])
def test_flat_noisy_slopes_have_no_obstacle(slope, cell):
    # a 5 % slope over a 96 mm ground window rises 4.8 mm: more than the step, yet no obstacle
    _, _, ground = _grid(cell, slope, noise=0.3)
    assert heightmap_features(ground, cell, origin=(-60.0, 80.0), step_height=2.0) == {
        "type": "FeatureCollection",
        "features": [],
    }


@pytest.mark.parametrize("cell", [1.0, 0.5])
@pytest.mark.parametrize("slope", [(0.0, 0.0), (0.03, -0.02)])
def test_boxes_and_pits_classify_as_the_polygon_map(cell, slope):
    x, y, ground = _grid(cell, slope, noise=0.3)
    doc = heightmap_features(_with_boxes(x, y, ground), cell, origin=(-60.0, 80.0), step_height=2.0)
    assert len(doc["features"]) == len(BOXES)
    raster = terrainkit.classify(terrainkit.load_terrain(doc, name="raster"), ROBOT, distance=140)
    exact = terrainkit.classify(terrainkit.load_terrain(_polygon_map(), name="map"), ROBOT, 140)
    assert raster.counts == exact.counts
    assert raster.obstacle_counts == exact.obstacle_counts
    got, want = _rows(raster), _rows(exact)
    assert [(s, c) for s, c, _, _ in got] == [(s, c) for s, c, _, _ in want]
    for (_, _, u_got, l_got), (_, _, u_want, l_want) in zip(got, want, strict=True):
        assert abs(u_got - u_want) <= cell and abs(l_got - l_want) <= cell


def test_turned_by_90_degrees_the_raster_classifies_the_same():
    x, y, ground = _grid(1.0, (0.02, 0.01), noise=0.3)
    heights = _with_boxes(x, y, ground)
    straight = heightmap_features(heights, 1.0, origin=(-60.0, 80.0), step_height=2.0)
    # rotated a quarter turn counter-clockwise: (u, v) -> (-v, u); the walk heads north (90)
    turned = heightmap_features(np.rot90(heights), 1.0, origin=(-80.0, 300.0), step_height=2.0)
    a = terrainkit.classify(terrainkit.load_terrain(straight, name="a"), ROBOT, distance=140)
    b = terrainkit.classify(
        terrainkit.load_terrain(turned, name="b", start=(0.0, 0.0, 90.0)), ROBOT, distance=140
    )
    assert a.counts == b.counts
    assert [r[:2] for r in _rows(a)] == [r[:2] for r in _rows(b)]
    for ra, rb in zip(_rows(a), _rows(b), strict=True):
        assert ra[2:] == pytest.approx(rb[2:], abs=1e-9)


def test_polygons_have_exact_cell_edges_holes_and_raster_order():
    heights = np.zeros((30, 40))
    heights[2:12, 5:15] = 6.0  # a ring: a 10 x 10 block with a 4 x 4 hole
    heights[5:9, 8:12] = 0.0
    heights[20:25, 30:32] = -7.0  # a pit
    doc = heightmap_features(heights, 0.5, origin=(100.0, 200.0), step_height=3.0)
    ring, pit = (shapely.geometry.shape(f["geometry"]) for f in doc["features"])
    assert [f["id"] for f in doc["features"]] == ["cell-obstacle-1", "cell-obstacle-2"]
    assert ring.is_valid and len(ring.interiors) == 1
    assert ring.area == (100 - 16) * 0.25 == doc["features"][0]["properties"]["area"]
    assert ring.bounds == (102.5, 194.0, 107.5, 199.0)  # columns 5..15, rows 2..12 at 0.5 mm
    assert pit.bounds == (115.0, 187.5, 116.0, 190.0)
    assert doc["features"][1]["properties"]["height_min"] == -7.0


def test_nodata_cells_are_obstacles_of_unknown_height():
    heights = np.zeros((30, 40))
    heights[10:14, 10:20] = -9999.0
    heights[20:22, 5:7] = np.nan
    doc = heightmap_features(heights, 1.0, step_height=3.0, nodata=-9999.0)
    assert [f["properties"]["area"] for f in doc["features"]] == [40.0, 4.0]
    assert all(f["properties"]["height_max"] is None for f in doc["features"])
    json.dumps(doc, allow_nan=False)  # RFC 8259: no NaN in what is written


def test_paper_3_rasterised_classifies_as_its_polygon_map():
    paper = json.loads((ROOT / "data" / "terrains" / "paper-3.geojson").read_text())
    rocks = [f for f in paper["features"] if f["properties"].get("kind") == "obstacle"]
    cell = 0.5
    x, y, ground = _grid(cell, (0.01, -0.01), noise=0.2, seed=3)
    heights = ground.copy()
    for rock in rocks:
        inside = shapely.contains_xy(shapely.geometry.shape(rock["geometry"]), x, y)
        heights[inside] += rock["properties"]["height"]
    doc = heightmap_features(heights, cell, origin=(-60.0, 80.0), step_height=1.5)
    start = next(f for f in paper["features"] if f["properties"].get("kind") == "start")
    doc["features"].append(start)
    for distance in (66, 114, 140):
        raster = terrainkit.classify(terrainkit.load_terrain(doc, name="r"), ROBOT, distance)
        exact = terrainkit.classify(terrainkit.load_terrain(paper, name="p"), ROBOT, distance)
        assert raster.counts == exact.counts, distance


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"heights": np.zeros(5), "cell_size": 1.0, "step_height": 1.0}, "heights"),
        ({"heights": np.zeros((0, 3)), "cell_size": 1.0, "step_height": 1.0}, "heights"),
        ({"heights": np.zeros((3, 3)), "cell_size": 0.0, "step_height": 1.0}, "cell_size"),
        ({"heights": np.zeros((3, 3)), "cell_size": 1.0, "step_height": -1.0}, "step_height"),
        (
            {"heights": np.zeros((3, 3)), "cell_size": 1.0, "step_height": 1.0, "ground_window": 0},
            "ground_window",
        ),
    ],
)
def test_bad_parameters_are_named(kwargs, parameter):
    heights = kwargs.pop("heights")
    with pytest.raises(ParameterError) as caught:
        heightmap_features(heights, **kwargs)
    assert caught.value.parameter == parameter


def test_cells_touching_at_a_corner_are_two_obstacles():
    # 4-neighbourhood: a region's polygon is one valid polygon, never two squares joined at a
    # point
    heights = np.zeros((20, 20))
    heights[5:8, 5:8] = 5.0
    heights[8:11, 8:11] = 5.0
    doc = heightmap_features(heights, 1.0, step_height=2.0)
    assert [f["properties"]["area"] for f in doc["features"]] == [9.0, 9.0]
