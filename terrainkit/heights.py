"""Heightmaps to obstacle polygons: an elevation grid becomes a terrain the method can classify.

An obstacle is a connected region (4-neighbourhood, raster order) of cells that stand more than
``step_height`` above, or lie more than it below, the *local ground*; NoData cells are obstacles
too (unknown ground). The local ground is the median of the heights over a window wider than the
largest obstacle the method passes (default :data:`GROUND_WINDOW_FACTOR` times ``max_crossing``),
so that a sloping ground with sensor noise well under ``step_height`` yields no obstacle, while a
rock, a box or a pit narrower than half the window stands out of it. For speed the median is taken
on a grid a few cells coarse (about :data:`GROUND_CELLS` cells a window) and interpolated back
bilinearly: a planar slope is reproduced exactly, to the raster's edges (beyond them the
coarse grid goes on as its least-squares plane, its deviations from it mirrored), a curved one to
within its curvature over a window.

Each region becomes one polygon with exact cell edges (the union of its cells, holes kept), with
the properties ``height_max`` and ``height_min`` (of the cells' heights, NoData left out; ``null``
for a region of NoData only) and ``area`` (mm²). Row 0 of the array is the north edge (largest
y), as in GDAL rasters; ``origin`` is the outer corner of cell (0, 0), the north-west corner.

Examples
--------
>>> import numpy as np
>>> ground = np.zeros((40, 120))
>>> ground[5:15, 50:60] = 5.0  # a 10 x 10 mm box, 5 mm high, 1 mm cells
>>> doc = heightmap_features(ground, 1.0, origin=(0.0, 40.0), step_height=2.0)
>>> [(f["id"], f["properties"]["height_max"], f["properties"]["area"]) for f in doc["features"]]
[('cell-obstacle-1', 5.0, 100.0)]
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from scipy import ndimage

from terrainkit import _validation
from terrainkit._heightmap import GROUND_WINDOW_FACTOR
from terrainkit.errors import ParameterError
from terrainkit.robot import Robot, default_robot

__all__ = [
    "GROUND_CELLS",
    "GROUND_WINDOW_FACTOR",
    "ground_height",
    "heightmap_features",
]
#: Cells across a ground window on the coarse grid the median is taken on.
GROUND_CELLS = 9
#: A coarse cell's median is over at most this many rows and columns of its cells.
_SAMPLE = 11
#: The id prefix of the polygons, numbered in raster order from 1.
ID_PREFIX = "cell-obstacle-"

_POSITIVE = _validation.Real(0.0, math.inf, "neither")


def ground_height(heights: np.ndarray, cell_size: float, window: float) -> np.ndarray:
    """The local ground under every cell: the median of the finite heights over a ``window``
    mm wide (on a coarse grid of about :data:`GROUND_CELLS` cells a window, interpolated back
    bilinearly). NaN cells do not count; a window of NaN only takes the overall median."""
    heights = np.asarray(heights, dtype=float)
    finite = np.isfinite(heights)
    rows, cols = heights.shape
    # a window wider than the raster is the raster (and a cell of 1e-300 mm no overflow)
    across = min(window / cell_size, 2.0 * max(rows, cols))
    step = max(1, round(across / GROUND_CELLS))
    pad_r, pad_c = (-rows) % step, (-cols) % step
    # the last, partial blocks are filled point-symmetrically too: their median sits at their
    # centre on a slope (NaN padding would shift it by up to half a block)
    padded = np.pad(heights, ((0, pad_r), (0, pad_c)), mode="reflect", reflect_type="odd")
    blocks = padded.reshape(padded.shape[0] // step, step, padded.shape[1] // step, step)
    # a block's median over at most SAMPLE x SAMPLE of its cells, spread evenly and centred:
    # as robust, and a quarter of the time on a 2,000 x 2,000 grid
    sub = -(-step // _SAMPLE)
    first = ((step - 1) % sub) // 2
    blocks = blocks[:, first::sub, :, first::sub]
    blocks = blocks.transpose(0, 2, 1, 3).reshape(blocks.shape[0], blocks.shape[2], -1)
    if finite.all():
        coarse = np.median(blocks, axis=2)
    else:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # blocks of NoData only: see below
            coarse = np.nanmedian(blocks, axis=2)
    if not np.isfinite(coarse).all():  # blocks of NoData only: the overall median
        overall = float(np.median(heights[finite])) if finite.any() else 0.0
        coarse = np.where(np.isfinite(coarse), coarse, overall)
    size = max(3, round(across / step) | 1)
    # Beyond the edges the grid goes on as its least-squares plane plus its own deviations from
    # that plane mirrored: a planar ground stays planar to the raster's edge and corner (where a
    # repeated edge would bend the median), and an obstacle in an edge block is mirrored as
    # itself, not amplified (a point-symmetric 2 f(edge) - f(inside) turned one raised corner
    # block into a raised padding, and a box in the corner into ground).
    pad = size // 2 + 1
    plane = _plane(coarse)
    deviations = np.pad(coarse - plane(0, 0, *coarse.shape), pad, mode="symmetric")
    coarse = plane(-pad, -pad, *deviations.shape) + deviations
    coarse = ndimage.median_filter(coarse, size=size, mode="nearest")
    # block centres sit at (i + 0.5) * step - 0.5 cells: map every cell onto that grid
    r = (np.arange(rows) + 0.5) / step - 0.5 + pad
    c = (np.arange(cols) + 0.5) / step - 0.5 + pad
    # bilinear, one axis at a time (the cells form a tensor grid): a tenth of map_coordinates'
    # time on a 2,000 x 2,000 grid, the same values to rounding
    return _linear(_linear(coarse, r, axis=0), c, axis=1)


def _plane(grid: np.ndarray) -> Any:
    """The least-squares plane through ``grid`` (by index), as a function of a block of indices:
    ``plane(row0, col0, rows, cols)`` is its values at rows ``row0...`` and columns ``col0...``."""
    rows, cols = grid.shape
    r, c = np.mgrid[0:rows, 0:cols]
    design = np.column_stack([np.ones(grid.size), r.ravel(), c.ravel()])
    (a, b, d), *_ = np.linalg.lstsq(design, grid.ravel(), rcond=None)

    def values(row0: int, col0: int, n_rows: int, n_cols: int) -> np.ndarray:
        rr = np.arange(row0, row0 + n_rows, dtype=float)[:, None]
        cc = np.arange(col0, col0 + n_cols, dtype=float)[None, :]
        return a + b * rr + d * cc

    return values


def _linear(values: np.ndarray, at: np.ndarray, axis: int) -> np.ndarray:
    """``values`` linearly interpolated at the fractional indices ``at`` along ``axis`` (held
    to the first and last index beyond them)."""
    size = values.shape[axis]
    at = np.clip(at, 0.0, size - 1)
    low = np.minimum(np.floor(at).astype(np.intp), max(size - 2, 0))
    high = np.minimum(low + 1, size - 1)
    weight = at - low
    shape = [1, 1]
    shape[axis] = len(at)
    weight = weight.reshape(shape)
    first, second = np.take(values, low, axis=axis), np.take(values, high, axis=axis)
    return first + (second - first) * weight


def heightmap_features(
    heights: np.ndarray | Sequence[Sequence[float]],
    cell_size: float,
    *,
    step_height: float,
    origin: tuple[float, float] = (0.0, 0.0),
    ground_window: float | None = None,
    nodata: float | None = None,
    robot: Robot | None = None,
) -> dict[str, Any]:
    """The obstacles of a heightmap as a GeoJSON FeatureCollection (mm), ready for
    :func:`terrainkit.load_terrain` (which adds the start).

    Parameters
    ----------
    heights
        Heights (mm), row 0 the north edge. NaN, and cells equal to ``nodata``, are NoData.
    cell_size
        Side of a cell (mm).
    step_height
        A cell more than this above or below the local ground is an obstacle (mm).
    origin
        ``(x, y)`` of the north-west corner of cell (0, 0) (mm).
    ground_window
        Width of the window the local ground is the median over (mm); default
        :data:`GROUND_WINDOW_FACTOR` × the robot's ``max_crossing``.
    nodata
        The raster's NoData value, if it has one.
    robot
        For the default ground window; default: the default robot.
    """
    owner = "heightmap_features"
    for name, value in (("cell_size", cell_size), ("step_height", step_height)):
        _validation.check(owner, name, value, _POSITIVE)
    if ground_window is not None:
        _validation.check(owner, "ground_window", ground_window, _POSITIVE)
    grid = np.asarray(heights, dtype=float)
    if grid.ndim != 2 or 0 in grid.shape:
        raise ParameterError(
            _validation.message(owner, "heights", "a 2-D array of at least one cell", grid.shape),
            parameter="heights",
        )
    missing = ~np.isfinite(grid)
    if nodata is not None:
        missing |= grid == nodata
    robot = default_robot() if robot is None else robot
    window = GROUND_WINDOW_FACTOR * robot.max_crossing if ground_window is None else ground_window
    labels, count, grid = _labelled(grid, missing, cell_size, step_height, float(window))
    return {
        "type": "FeatureCollection",
        "features": _polygons(labels, count, grid, cell_size, origin),
    }


def _labelled(
    grid: np.ndarray, missing: np.ndarray, cell_size: float, step_height: float, window: float
) -> tuple[np.ndarray, int, np.ndarray]:
    """The obstacle regions of ``grid`` (NaN where ``missing``): labels (raster order), their
    count and the grid with NoData as NaN."""
    grid = np.where(missing, np.nan, grid) if missing.any() else grid
    window = max(window, 3.0 * cell_size)
    ground = ground_height(grid, cell_size, window)
    with np.errstate(invalid="ignore"):
        mask = missing | (np.abs(grid - ground) > step_height)
    labels, count = ndimage.label(mask)  # 4-neighbourhood, numbered in raster order
    return labels, int(count), grid


def _polygons(
    labels: np.ndarray,
    count: int,
    grid: np.ndarray,
    cell_size: float,
    origin: tuple[float, float],
    cell_area: float | None = None,
) -> list[dict[str, Any]]:
    """One Feature per label: the union of its cells' rows of runs, exact cell edges
    (``cell_size`` and ``origin`` in the coordinates' units; ``cell_area`` in mm², default
    ``cell_size`` squared)."""
    if count == 0:
        return []
    x0, y0 = float(origin[0]), float(origin[1])
    # runs of one label along each row: [start, end) columns
    padded = np.pad(labels, ((0, 0), (1, 1)))
    change = np.flatnonzero(np.diff(padded, axis=1).ravel() != 0)
    width = labels.shape[1] + 1
    row, col = np.divmod(change, width)
    starts_label = padded[row, col + 1]
    keep = starts_label > 0
    run_row, run_start, run_label = row[keep], col[keep], starts_label[keep]
    ends = np.empty(len(change), dtype=np.int64)
    ends[:-1] = col[1:]
    ends[-1] = col[-1]
    same_row = np.append(row[1:] == row[:-1], False)
    ends = np.where(same_row, ends, labels.shape[1])
    run_end = ends[keep]
    boxes = shapely.box(
        x0 + run_start * cell_size,
        y0 - (run_row + 1) * cell_size,
        x0 + run_end * cell_size,
        y0 - run_row * cell_size,
    )
    order = np.argsort(run_label, kind="stable")
    bounds = np.searchsorted(run_label[order], np.arange(1, count + 2))
    inside = labels > 0  # the statistics over the obstacles' cells only
    flat = labels[inside]
    values = grid[inside]
    finite = np.isfinite(values)
    high = np.full(count + 1, -np.inf)
    low = np.full(count + 1, np.inf)
    np.maximum.at(high, flat[finite], values[finite])
    np.minimum.at(low, flat[finite], values[finite])
    high, low = high[1:], low[1:]
    cells = np.bincount(flat, minlength=count + 1)[1:]
    features = []
    for k in range(count):
        parts = boxes[order[bounds[k] : bounds[k + 1]]]
        polygon = shapely.union_all(parts, grid_size=None)
        # the runs' corners along a straight edge are collinear: dropped (exactly, tolerance 0)
        polygon = shapely.normalize(shapely.simplify(polygon, 0.0))
        features.append(
            {
                "type": "Feature",
                "id": f"{ID_PREFIX}{k + 1}",
                "properties": {
                    "kind": "obstacle",
                    "height_max": float(high[k]) if math.isfinite(high[k]) else None,
                    "height_min": float(low[k]) if math.isfinite(low[k]) else None,
                    "area": float(cells[k]) * cell_size * cell_size
                    if cell_area is None
                    else float(cells[k]) * cell_area,
                },
                "geometry": shapely.geometry.mapping(polygon),
            }
        )
    return features
