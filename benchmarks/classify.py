"""Benchmark: classification of maps with 1k, 10k and 100k obstacles along a long path.

For each map it prints the seconds ``load_terrain`` + ``classify`` take, obstacles per second,
and the *floor* measured on the same file in the same run: parsing the JSON, building the
polygons and one vectorized shapely intersection of all obstacles with the two lanes (along the
path, in map coordinates). terrainkit beats that floor because it intersects only the obstacles
whose bounds cross a lane edge, so the table also shows the *parse floor* (JSON + polygons, no
geometry at all), the least any reader must do. Targets (issue #2): 100k obstacles within 2x the
floor, and the step 10k -> 100k at most 12x the time.

Whole processes (issue 18): ``--process`` runs ``terrainkit classify`` as a user does (one
process per run, imports included, each output format written with ``-o``) beside the *stdlib
parse floor* as a process of its own (``json.load`` of the file and its polygons built with
shapely, nothing else), in the same run: the ratio of their wall times (target <= 1.0) and each
child's peak RSS from ``os.wait4`` (target <= 5x the file size). The load average is printed: the
machine is shared. A process of imports alone is measured beside each (``terrainkit.classify``
and the rest the command imports; numpy and shapely for the floor): the RSS *growth* above it is
what reading and writing the map cost, which the imports (pandas is most of them) do not blur. A
map past the ``input-bytes`` limit (``--sizes 1000000``: about 245 MB) is read with the limit
raised.

Curved-path frame (issue 20): ``--path`` gives each map a path feature along its walking line, a
polyline with a vertex every 50 mm (slightly bent: 0.01 degree a vertex, alternating), so the
obstacles are measured in the path's frame (terrainkit.path) instead of by one rotation; the
same table, to read beside the run without it.

Run: ``python benchmarks/classify.py [--sizes 1000 10000 100000] [--repeat 3] [--process]
[--path]``.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely

import terrainkit
import terrainkit.limits
from terrainkit.robot import Robot


def make_map(n: int, seed: int = 0, path: bool = False) -> dict:
    """``n`` random convex obstacles of 2-20 mm scattered over a 60 mm wide strip around the
    path, at a density that keeps about 4 obstacles per 10 mm of path (``path``: with a path
    feature along it, see the module's docstring)."""
    rng = np.random.default_rng(seed)
    length = n * 2.5
    features = [
        {
            "type": "Feature",
            "properties": {"kind": "start", "heading": 30.0},
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
        }
    ]
    heading = np.radians(30.0)
    rot = np.array([[np.cos(heading), np.sin(heading)], [-np.sin(heading), np.cos(heading)]])
    for i in range(n):
        cu, cv = rng.uniform(0, length), rng.uniform(-60, 60)
        k = int(rng.integers(4, 9))
        size = rng.uniform(1, 10)
        pts = (np.c_[cu, cv] + rng.uniform(-size, size, (k, 2))) @ rot
        hull = shapely.convex_hull(shapely.multipoints(np.round(pts, 3)))
        if hull.geom_type != "Polygon":
            continue
        ring = shapely.get_coordinates(hull.exterior).tolist()
        features.append(
            {
                "type": "Feature",
                "id": f"o{i}",
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            }
        )
    if path:
        s = np.arange(0.0, length + 200.0, 50.0)
        wiggle = np.radians(0.01) * (np.arange(len(s)) % 2)  # a slight zig-zag: a bent frame
        line = np.c_[s, np.cumsum(50.0 * np.sin(wiggle)) - 50.0 * np.sin(wiggle)] @ rot
        line[0] = 0.0
        features[0]["properties"]["heading"] = float(np.degrees(np.arctan2(*line[1, ::-1])))
        features.append(
            {
                "type": "Feature",
                "properties": {"kind": "path"},
                "geometry": {"type": "LineString", "coordinates": line.tolist()},
            }
        )
    return {"type": "FeatureCollection", "features": features}


def lanes_of(data: dict, robot: Robot, length: float) -> shapely.MultiPolygon:
    """Both lanes of ``robot`` along the map's start heading, ``length`` mm long, in map
    coordinates: the regions the obstacles must be intersected with."""
    start = next(f for f in data["features"] if f["geometry"]["type"] == "Point")
    x0, y0 = start["geometry"]["coordinates"]
    heading = np.radians(start["properties"].get("heading", 0.0))
    rear, front = robot.reach
    local = [
        shapely.box(rear, robot.inner, front + length, robot.outer),
        shapely.box(rear, -robot.outer, front + length, -robot.inner),
    ]
    c, s = np.cos(heading), np.sin(heading)
    world = shapely.transform(
        np.array(local), lambda uv: uv @ np.array([[c, s], [-s, c]]) + [x0, y0]
    )
    return shapely.MultiPolygon(list(world))


def floor(path: Path, robot: Robot, *, intersect: bool = True) -> float:
    """JSON parse + polygon construction + one vectorized intersection of all obstacles with
    the lanes (both lanes, along the path, in map coordinates). ``intersect=False``: parsing
    and construction alone, the least any reader must do."""
    gc.disable()  # as terrainkit does while parsing: the fastest floor, not a strawman
    t0 = time.perf_counter()
    data = json.loads(path.read_text())
    rings = [
        np.asarray(f["geometry"]["coordinates"][0], dtype=float)
        for f in data["features"]
        if f["geometry"]["type"] == "Polygon"
    ]
    coords = np.concatenate(rings)
    index = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
    polygons = shapely.polygons(shapely.linearrings(coords, indices=index))
    if intersect:
        shapely.intersection(polygons, lanes_of(data, robot, 2.5 * len(rings) + 100))
    elapsed = time.perf_counter() - t0
    gc.enable()
    return elapsed


def ours(path: Path, robot: Robot) -> tuple[float, terrainkit.Classification]:
    t0 = time.perf_counter()
    terrain = terrainkit.load_terrain(path)
    result = terrainkit.classify(terrain, robot, distance=None)
    len(result.records)
    return time.perf_counter() - t0, result


#: The stdlib parse floor as a process: the least a reader of the file must do.
FLOOR_PROCESS = """
import json, sys
import numpy as np, shapely
with open(sys.argv[1], "rb") as handle:
    data = json.load(handle)
rings = [np.asarray(f["geometry"]["coordinates"][0], dtype=float)
         for f in data["features"] if f["geometry"]["type"] == "Polygon"]
index = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
shapely.polygons(shapely.linearrings(np.concatenate(rings), indices=index))
"""


#: The imports of each side alone: the RSS baseline of the growth columns.
FLOOR_IMPORTS = "import json, sys; import numpy, shapely"
#: What ``terrainkit classify`` imports before it reads a byte (the command module itself is light:
#: its work is imported when it runs).
OUR_IMPORTS = (
    "import terrainkit.cli, terrainkit.cli.classify, terrainkit.classify, terrainkit.io, "
    "terrainkit._classified_geojson, terrainkit._ogr_write, terrainkit._csv_cells"
)


#: Runs one command and prints its wall seconds and peak RSS (KiB) from
#: ``resource.getrusage(RUSAGE_CHILDREN)``. A launcher of its own, small (``python -S``): a child
#: forked from this process would count this process's pages in its peak.
LAUNCHER = """
import resource, subprocess, sys, time
t0 = time.perf_counter()
code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
elapsed = time.perf_counter() - t0
print(code, elapsed, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
"""


def child(command: list[str]) -> tuple[float, int]:
    """Wall seconds and peak RSS (bytes) of one child process."""
    done = subprocess.run(
        [sys.executable, "-S", "-c", LAUNCHER, *command], capture_output=True, text=True
    )
    code, elapsed, rss = done.stdout.split()
    if int(code) not in (0, 1):  # 1: a path finding, a result like any other
        raise SystemExit(f"{' '.join(command)}: exit status {code}")
    return float(elapsed), int(rss) * 1024


def processes(path: Path, repeat: int, formats: list[str]) -> None:
    """``terrainkit classify`` and the floor as processes, interleaved run by run so that both
    see the same load; best of ``repeat``."""
    size = path.stat().st_size
    if size > terrainkit.limits.LIMITS["input-bytes"].value():
        os.environ["TERRAINKIT_MAX_INPUT_BYTES"] = str(size)
    floor_runs, ours = [], {fmt: [] for fmt in formats}
    floor_base = max(child([sys.executable, "-c", FLOOR_IMPORTS])[1] for _ in range(repeat))
    our_base = max(child([sys.executable, "-c", OUR_IMPORTS])[1] for _ in range(repeat))
    for _ in range(repeat):
        floor_runs.append(child([sys.executable, "-c", FLOOR_PROCESS, str(path)]))
        for fmt in formats:
            out = path.with_suffix(f".out.{fmt}")
            command = [sys.executable, "-m", "terrainkit", "classify", str(path)]
            ours[fmt].append(child([*command, "--format", fmt, "-o", str(out)]))
    base = min(t for t, _ in floor_runs)
    base_rss = max(r for _, r in floor_runs)
    print(
        f"  {path.name}: {size / 1e6:.1f} MB; floor process {base:.2f} s, "
        f"peak RSS {base_rss / 1e6:.0f} MB ({base_rss / size:.1f}x the file; "
        f"{(base_rss - floor_base) / size:.1f}x above its imports' {floor_base / 1e6:.0f} MB)"
    )
    print(f"  terrainkit's imports alone: peak RSS {our_base / 1e6:.0f} MB")
    for fmt, runs in ours.items():
        best = min(t for t, _ in runs)
        rss = max(r for _, r in runs)
        print(
            f"  classify --format {fmt:8} {best:7.2f} s  {best / base:5.2f}x floor  "
            f"peak RSS {rss / 1e6:5.0f} MB  {rss / size:5.1f}x the file, "
            f"{(rss - our_base) / size:5.1f}x above the imports"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument(
        "--process", action="store_true", help="whole processes against the floor process"
    )
    parser.add_argument("--formats", nargs="+", default=["table", "json", "csv", "geojson"])
    parser.add_argument("--path", action="store_true", help="maps walked along a path feature")
    args = parser.parse_args()
    robot = Robot()
    print(
        f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, {os.cpu_count()} "
        f"cores, python {platform.python_version()}, shapely {shapely.__version__}"
    )
    print("load average (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
    if args.process:
        with tempfile.TemporaryDirectory() as tmp:
            for n in args.sizes:
                path = Path(tmp) / f"map-{n}.geojson"
                path.write_text(json.dumps(make_map(n)))
                processes(path, args.repeat, args.formats)
        print("load average after: " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
        return
    print(
        f"{'obstacles':>10} {'seconds':>9} {'obst/s':>10} {'floor s':>9} {'x floor':>8} "
        f"{'parse s':>9} {'x parse':>8}  records"
    )
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            path = Path(tmp) / f"map-{n}.geojson"
            path.write_text(json.dumps(make_map(n, path=args.path)))
            best = min(ours(path, robot)[0] for _ in range(args.repeat))
            base = min(floor(path, robot) for _ in range(args.repeat))
            parse = min(floor(path, robot, intersect=False) for _ in range(args.repeat))
            _, result = ours(path, robot)
            times[n] = best
            print(
                f"{n:>10} {best:>9.3f} {n / best:>10.0f} {base:>9.3f} {best / base:>8.2f} "
                f"{parse:>9.3f} {best / parse:>8.2f}  {len(result.records)}"
            )
    if 10_000 in times and 100_000 in times:
        print(f"10k -> 100k: {times[100_000] / times[10_000]:.1f}x the time")
    print("load average after: " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
