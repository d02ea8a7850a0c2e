"""Benchmark of the exact optimum: time, states and peak memory, before and after a change.

    python benchmarks/optimal.py                       # tests/data/dense-340.geojson, m 30 45 60
    python benchmarks/optimal.py --before 5886f53 -m 30 60 100
    python benchmarks/optimal.py --terrain tests/data/strip.geojson -m 15 20

Each (version, m) runs in a fresh process (peak memory from ``resource.getrusage``), with
``TERRAINKIT_MAX_OPTIMAL_STATES`` raised so that the bound does not stop the measurement.
``--before REV`` also runs ``planner/optimal.py`` as it was at git revision ``REV`` (the same
walking model; only the search differs), and checks that both return the same walk. The floor
is printed beside the figures: the load average of the machine (others may share it) and the
time this process takes to import the planner and build the model, which every run pays.
A benchmark, not a timed test: it prints what it measures and asserts nothing.

Measured on 2026-12-18 against 5886f53 (the search before the terrain-aware bound), on the
shared 2-core machine under a load average of 7-14 (times are inflated; states and memory are
not): m = 30: 103,301 -> 74,733 states, 291 -> 258 MB; m = 60: 393,294 -> 337,714 states,
825 -> 585 MB; m = 100: 485 s -> 188 s, 524,810 -> 417,684 states, 1,506 -> 855 MB; the same
walks. m = 150 passes the optimal-states limit (500,000) and is refused in one line.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DENSE = ROOT / "tests" / "data" / "dense-340.geojson"

_CHILD = r"""
import importlib.util, json, resource, sys, time
sys.path.insert(0, {root!r})
start = time.perf_counter()
from planner.model import WalkingModel
from terrainkit import load_robot, load_terrain
if {module!r}:
    spec = importlib.util.spec_from_file_location("optimal_before", {module!r})
    optimal = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(optimal)
else:
    import planner.optimal as optimal
model = WalkingModel(load_terrain({terrain!r}), load_robot())
floor = time.perf_counter() - start
start = time.perf_counter()
value, actions, advances = optimal.optimal_values(model, {m})
took = time.perf_counter() - start
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({{"value": value, "actions": actions, "s": took, "floor_s": floor,
                  "states": model.n_states, "peak_mb": peak}}))
"""


def _run(terrain: Path, m: int, module: str) -> dict:
    code = _CHILD.format(root=str(ROOT), module=module, terrain=str(terrain), m=m)
    env = {**os.environ, "TERRAINKIT_MAX_OPTIMAL_STATES": str(10**9)}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    if proc.returncode:
        return {"error": (proc.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(proc.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrain", type=Path, default=DENSE)
    parser.add_argument("-m", type=int, nargs="+", default=[30, 45, 60])
    parser.add_argument("--before", metavar="REV", help="also run optimal.py of this revision")
    args = parser.parse_args()
    before = ""
    if args.before:
        source = subprocess.run(
            ["git", "-C", str(ROOT), "show", f"{args.before}:planner/optimal.py"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as handle:
            handle.write(source)
        before = handle.name
    print(f"terrain {args.terrain.name}; load average {os.getloadavg()} on {os.cpu_count()} cores")
    header = ("m", 4), ("version", 8), ("distance", 9), ("s", 8), ("floor s", 8), ("states", 9)
    print(" ".join(f"{name:>{width}}" for name, width in header), f"{'MB':>7}")
    for m in args.m:
        versions = [("before", before)] if before else []
        rows = {}
        for label, module in [*versions, ("now", "")]:
            row = rows[label] = _run(args.terrain, m, module)
            if "error" in row:
                print(f"{m:>4} {label:>8}  {row['error']}")
                continue
            print(
                f"{m:>4} {label:>8} {row['value']:>9} {row['s']:>8.2f} {row['floor_s']:>8.2f} "
                f"{row['states']:>9,} {row['peak_mb']:>7.0f}"
            )
        if before and "error" not in rows["before"] and "error" not in rows["now"]:
            same = rows["before"]["actions"] == rows["now"]["actions"]
            print(f"{'':>4} {'':>8} same walk: {same}")
    if before:
        os.unlink(before)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
