"""The overlap check's early answer (``terrainkit._overlaps._boxes_meet``): a map of a few
obstacles whose bounding boxes are all apart has no overlap, and the check says so without the
tree; wherever the boxes meet, or any does not, the full check runs. Both answers are the full
check's, on maps of squares and triangles apart, touching, overlapping, nested and copied."""

from __future__ import annotations

from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from terrainkit import _overlaps
from terrainkit._overlaps import overlap_problems
from terrainkit.io import load_terrain


def _feature(x: float, y: float, side: float, triangle: bool) -> dict:
    y += 100.0  # a map no reader takes for degrees
    if triangle:
        ring = [[x, y], [x + side, y], [x, y + side], [x, y]]
    else:
        ring = [[x, y], [x + side, y], [x + side, y + side], [x, y + side], [x, y]]
    return {
        "type": "Feature",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }


SHAPES = st.tuples(
    st.integers(0, 12).map(float),
    st.integers(0, 12).map(float),
    st.sampled_from([1.0, 2.0, 3.0, 0.5]),
    st.booleans(),
)


@settings(max_examples=150, deadline=None)
@given(st.lists(SHAPES, min_size=2, max_size=8), st.integers(0, 3))
def test_the_early_answer_is_the_full_checks(shapes: list, copies: int) -> None:
    features = [_feature(*shape) for shape in shapes]
    features += features[:copies]  # exact copies overlap their originals
    terrain = load_terrain({"type": "FeatureCollection", "features": features}, name="t")
    fast = overlap_problems(terrain)
    with mock.patch.object(_overlaps, "_boxes_meet", lambda bounds: True):
        full = overlap_problems(terrain)
    assert fast == full


def test_boxes_apart_touching_and_unknown() -> None:
    apart = np.array([[0, 0, 1, 1], [2, 0, 3, 1], [0, 2, 1, 3]], dtype=float)
    assert not _overlaps._boxes_meet(apart)
    touching = np.array([[0, 0, 1, 1], [1, 1, 2, 2]], dtype=float)  # a shared corner
    assert _overlaps._boxes_meet(touching)
    unknown = np.array([[0, 0, 1, 1], [np.nan] * 4], dtype=float)
    assert _overlaps._boxes_meet(unknown)


def test_a_map_whose_boxes_are_apart_needs_no_tree() -> None:
    features = [_feature(3.0 * k, 0.0, 2.0, k % 2 == 1) for k in range(10)]
    terrain = load_terrain({"type": "FeatureCollection", "features": features}, name="t")
    with mock.patch.object(_overlaps.shapely, "STRtree", side_effect=AssertionError("tree built")):
        assert overlap_problems(terrain) == []
