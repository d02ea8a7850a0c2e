"""Benchmark: a 2,000 x 2,000-cell GeoTIFF to obstacles and classification (issue 20: at most
5 s on 2 cores).

The grid of ``benchmarks/heights.py`` (a 1 % slope, 0.3 mm noise, 400 boxes and pits; 0.5 mm
cells) is written as a float32 GeoTIFF in UTM metres (EPSG:32633). Timed, best of ``--repeat``:

- the *floor*, measured in the same run: rasterio reading band 1 and labelling the cells beyond
  one global median (``scipy.ndimage.label``), the least any reader and polygonizer does;
- ``load_terrain(DEM.tif, heights=..., start=...)`` + ``classify`` in one process;
- the command a user types, ``terrainkit classify DEM.tif --step-height 3 --start X,Y,0``, as a
  real process (its imports included), wall time and CPU time: on a loaded machine the wall
  time waits for a core, the CPU time is what it takes on an idle one (it runs on one core).

Run: ``python benchmarks/raster.py [--size 2000] [--obstacles 400] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import rasterio
from heights import best, make_grid
from rasterio.transform import Affine
from scipy import ndimage

import terrainkit
from terrainkit import HeightmapOptions

E0, N0 = 500_000.0, 5_500_000.0


def write_tif(path: Path, heights: np.ndarray, cell_m: float) -> None:
    rows, cols = heights.shape
    transform = Affine(cell_m, 0, E0, 0, -cell_m, N0 + rows * cell_m / 2)
    with rasterio.open(
        path, "w", driver="GTiff", height=rows, width=cols, count=1, dtype="float32",
        crs="EPSG:32633", transform=transform,
    ) as dataset:  # fmt: skip
        dataset.write((heights / 1000).astype("float32"), 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2000)
    parser.add_argument("--obstacles", type=int, default=400)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    heights = make_grid(args.size, args.obstacles)
    robot = terrainkit.load_robot()
    start = (E0 + 0.025, N0, 0.0)  # 50 cells in from the west edge, on the middle row
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "dem.tif"
        write_tif(path, heights, 0.0005)

        def floor() -> int:
            with rasterio.open(path) as dataset:
                band = dataset.read(1)
            mask = np.abs(band - np.median(band)) > 0.003
            return ndimage.label(mask)[1]

        def in_process() -> object:
            options = HeightmapOptions(3.0)
            terrain = terrainkit.load_terrain(path, heights=options, start=start)
            return terrainkit.classify(terrain, robot), len(terrain)

        cpu: list[float] = []

        def command() -> int:
            where = f"{start[0]!r},{start[1]!r},0"
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            proc = subprocess.run(
                [sys.executable, "-m", "terrainkit", "classify", str(path), "--step-height", "3",
                 "--start", where],
                capture_output=True, check=False, env=os.environ.copy(),
            )  # fmt: skip
            assert proc.returncode in (0, 1), proc.stderr
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
            return proc.returncode

        floor_s, _ = best(floor, args.repeat)
        load_s, (result, count) = best(in_process, args.repeat)
        command_s, _ = best(command, args.repeat)
    machine = platform.processor() or platform.machine()
    print(f"machine: {machine}, Python {platform.python_version()}, {os.cpu_count()} CPUs")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"load average (1 min) at the end: {load:.1f}")
    print(f"{args.size} x {args.size} cells GeoTIFF, {count} obstacles, best of {args.repeat}")
    print(f"{'step':<44}{'seconds':>9}")
    print(f"{'floor: rasterio read + threshold + label':<44}{floor_s:>9.2f}")
    print(f"{'load_terrain(heights=) + classify':<44}{load_s:>9.2f}  ({load_s / floor_s:.1f}x)")
    print(f"{'terrainkit classify DEM.tif (process)':<44}{command_s:>9.2f}  (target 5 s)")
    label = "  its CPU time (user + sys), least"
    print(f"{label:<44}{min(cpu):>9.2f}  (~ its wall time on an idle core)")
    print(f"obstacles on the path: {len(result.records)}")


if __name__ == "__main__":
    main()
