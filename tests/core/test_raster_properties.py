"""Property: boxes and pits of whole cells on any gentle plane become exactly their union as
polygons (no cell more, none less), whatever their place, size, sign and the plane's slope."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from terrainkit import read_heightmap

ROWS, COLS, STEP = 60, 120, 3.0

box = st.tuples(
    st.integers(0, ROWS - 2),  # row
    st.integers(0, COLS - 2),  # column
    st.integers(1, 12),  # rows
    st.integers(1, 12),  # columns
    st.floats(STEP + 0.5, 30.0) | st.floats(-30.0, -STEP - 0.5),  # height over the ground
)


@settings(max_examples=40, deadline=None)
@given(
    boxes=st.lists(box, min_size=1, max_size=4),
    slope=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)),
    level=st.floats(-1e4, 1e4),
)
# found by CI's derandomized run: a box filling the corner block was read as ground, because the
# coarse grid's edges were extended point-symmetrically (2 f(edge) - f(inside)), which raised the
# whole padding around a raised corner block
@example(
    boxes=[(0, 0, 1, 1, 4.0), (0, 0, 1, 1, 4.0), (0, 0, 6, 11, 4.0)], slope=(0.0, 0.0625), level=0.0
)
@example(boxes=[(0, 0, 8, 12, -6.0)], slope=(0.1, -0.1), level=0.0)
def test_boxes_on_a_plane_are_exactly_their_union(boxes, slope, level) -> None:
    y, x = np.mgrid[0:ROWS, 0:COLS].astype(float)
    heights = level + slope[0] * x + slope[1] * y
    mask = np.zeros((ROWS, COLS), dtype=bool)
    for row, col, rows, cols, height in boxes:
        heights[row : row + rows, col : col + cols] += height
        mask[row : row + rows, col : col + cols] = True
    # cells raised and lowered in the same place cancel out: keep the cells that still stand out
    plane = level + slope[0] * x + slope[1] * y
    mask &= np.abs(heights - plane) > STEP
    terrain = read_heightmap(heights, step_height=STEP, cell_size=1.0, origin=(0.0, 0.0))
    got = shapely.union_all(terrain.geometries) if len(terrain) else shapely.Polygon()
    rows_, cols_ = np.nonzero(mask)
    cells = shapely.box(cols_, -rows_ - 1.0, cols_ + 1.0, -rows_)
    want = shapely.union_all(cells) if len(cells) else shapely.Polygon()
    assert got.symmetric_difference(want).area == 0.0
    assert sum(f["properties"]["area"] for f in terrain.features) == float(mask.sum())
