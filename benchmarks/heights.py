"""Benchmark: a heightmap to obstacle polygons and their classification (issue 20's 2,000 x 2,000
cells in at most 5 s).

A gently sloping, noisy grid of N x N cells (0.5 mm) with boxes and pits laid on it. It prints
the seconds of ``heightmap_features`` (local ground, threshold, labelling, polygons), of reading
them with the one reader and classifying the walk along the grid, and, side by side, the *floor*
measured in the same run: thresholding the grid against one global median and labelling the
regions (``scipy.ndimage.label``) — the least any connected-region polygonizer does.

Run: ``python benchmarks/heights.py [--size 2000] [--obstacles 400] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
from scipy import ndimage

import terrainkit
from terrainkit.heights import heightmap_features


def make_grid(size: int, obstacles: int, seed: int = 0) -> np.ndarray:
    """``size`` x ``size`` cells of 0.5 mm: a 1 % slope, 0.3 mm noise, boxes and pits of 3-20 mm."""
    rng = np.random.default_rng(seed)
    x = np.arange(size) * 0.5
    heights = 0.01 * x[None, :] + rng.normal(0.0, 0.3, (size, size))
    for _ in range(obstacles):
        row, col = rng.integers(0, size - 40, 2)
        rows, cols = rng.integers(6, 40, 2)
        heights[row : row + rows, col : col + cols] += rng.choice([-6.0, 6.0])
    return heights


def best(function, repeat: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - started)
    return min(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2000)
    parser.add_argument("--obstacles", type=int, default=400)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    heights = make_grid(args.size, args.obstacles)
    half = args.size * 0.25  # the walk runs along the middle row, from the west edge
    robot = terrainkit.load_robot()

    def floor() -> int:
        mask = np.abs(heights - np.median(heights)) > 3.0
        return ndimage.label(mask)[1]

    def polygons() -> dict:
        return heightmap_features(heights, 0.5, origin=(0.0, half), step_height=3.0)

    floor_s, _ = best(floor, args.repeat)
    polygons_s, doc = best(polygons, args.repeat)
    distance = args.size * 0.5 - 60.0

    def classify() -> object:
        terrain = terrainkit.load_terrain(doc, name="grid", start=(50.0, 0.0, 0.0))
        return terrainkit.classify(terrain, robot, distance=distance)

    classify_s, result = best(classify, args.repeat)
    machine = platform.processor() or platform.machine()
    print(f"machine: {machine}, Python {platform.python_version()}")
    count = len(doc["features"])
    print(f"{args.size} x {args.size} cells, {count} obstacles, best of {args.repeat}")
    print(f"{'step':<34}{'seconds':>9}")
    print(f"{'floor: threshold + label':<34}{floor_s:>9.2f}")
    print(f"{'heightmap_features':<34}{polygons_s:>9.2f}  ({polygons_s / floor_s:.1f}x the floor)")
    print(f"{'load_terrain + classify':<34}{classify_s:>9.2f}")
    total = polygons_s + classify_s
    print(f"{'grid to classification':<34}{total:>9.2f}  (target 5 s)")
    print(f"on the path: {result.obstacle_counts['on_path']} of {result.obstacle_counts['total']}")


if __name__ == "__main__":
    main()
