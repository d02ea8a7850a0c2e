"""Benchmark of ``terrainkit validate``: files/s on a folder of 1,000 generated terrains.

Run from the repository root::

    python benchmarks/validate.py [--files 1000] [--jobs N]

It generates the terrains (0-6 small and 0-2 large obstacles per side, 140 mm, any shapes) into
a temporary folder, then validates the folder serially (one process) and in parallel (a process
pool, ``--jobs`` workers, default one per CPU), checks that both give the same reports, and
prints files/s for each. This is a benchmark, not a timed test.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from terrainkit._io import write_atomic
from terrainkit.context import MapContext
from terrainkit.datasets import find_terrain_files, validate_paths
from terrainkit.generate import dumps_terrain, generate_terrains
from terrainkit.robot import default_robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--files", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    robot = default_robot()
    counts = {
        "small_left": (0, 6),
        "large_left": (0, 2),
        "small_right": (0, 6),
        "large_right": (0, 2),
    }
    with tempfile.TemporaryDirectory(prefix="terrainkit-bench-") as tmp:
        folder = Path(tmp)
        started = time.perf_counter()
        terrains = generate_terrains(args.files, robot, counts=counts, distance=140, seed=2026)
        for number, data in enumerate(terrains, start=1):
            write_atomic(folder / f"terrain-{number:04d}.geojson", dumps_terrain(data))
        generated = time.perf_counter() - started
        files = find_terrain_files([folder])
        size = sum(f.stat().st_size for f in files) / len(files)
        print(
            f"{len(files)} generated terrains, {size / 1024:.1f} KiB each on average, "
            f"generated and verified in {generated:.2f} s ({len(files) / generated:.0f} files/s)"
        )
        print(f"{'mode':<22}{'seconds':>10}{'files/s':>10}{'invalid':>9}")
        results = {}
        for label, jobs in (("serial", 1), (f"parallel ({args.jobs} jobs)", args.jobs)):
            started = time.perf_counter()
            reports = list(validate_paths(files, MapContext(robot), jobs=jobs))
            seconds = time.perf_counter() - started
            invalid = sum(not r.valid() for r in reports)
            results[label] = reports
            print(f"{label:<22}{seconds:>10.2f}{len(files) / seconds:>10.0f}{invalid:>9}")
        serial, parallel = results.values()
        assert serial == parallel, "parallel validation must give the serial reports, in order"
    print(f"({os.cpu_count()} CPUs; Python {sys.version.split()[0]})")


if __name__ == "__main__":
    main()
