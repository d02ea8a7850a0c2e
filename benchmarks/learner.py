"""Benchmark of the Q-learner on the paper grid, in this process or on a few workers.

    python benchmarks/learner.py                      # the 150-run grid, in-process
    python benchmarks/learner.py --kernel python      # ... with the plain-Python reference
    python benchmarks/learner.py --workers 2          # ... on 2 worker processes
    python benchmarks/learner.py --save a.json        # keep every run's result
    python benchmarks/learner.py --compare a.json     # ... and check them bit for bit later

The grid is the paper's (data/studies/paper.toml): terrains paper-1..3 x m in {3, 6, 9, 12, 15}
x seeds 0..9 x 2,500 learning cycles, each run the full ``qlearning`` evaluation (learning and
the greedy walk). Every terrain gets one fresh walking model, so the figures include the
discovery of the model's states; a second pass over the now warm models shows the learning
alone. With workers, each one takes whole terrains so no model is built twice. Wall and CPU
seconds are printed; on a shared machine the CPU figure is the steadier one. A benchmark, not a
timed test: it prints what it measures and asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

TERRAINS = (1, 2, 3)
MS = (3, 6, 9, 12, 15)
SEEDS = range(10)


def _runs(terrains: tuple[int, ...], warm_pass: bool) -> dict[str, Any]:
    """The grid's runs on ``terrains``: their results and the seconds they took."""
    from planner.model import WalkingModel
    from planner.qlearning import QLearningEvaluator
    from terrainkit import load_robot, load_terrain
    from terrainkit._data import data_path

    robot = load_robot()
    results: list[list[Any]] = []
    seconds = {"cold": 0.0, "cold_cpu": 0.0, "warm": 0.0, "warm_cpu": 0.0}
    for n in terrains:
        terrain = load_terrain(data_path("terrains", f"paper-{n}.geojson"))
        model = WalkingModel(terrain, robot)
        for label in ("cold", "warm") if warm_pass else ("cold",):
            wall, cpu = time.perf_counter(), time.process_time()
            for m in MS:
                for seed in SEEDS:
                    run = QLearningEvaluator().evaluate(terrain, robot, m, seed=seed, model=model)
                    if label == "cold":
                        actions = [list(a) for a in run.actions]
                        results.append([n, m, seed, run.distance, actions, run.cycles_to_max])
            seconds[label] += time.perf_counter() - wall
            seconds[label + "_cpu"] += time.process_time() - cpu
    return {"results": results, "seconds": seconds}


def _warm_up() -> tuple[float, float]:
    """Import the planner and load the compiled kernel (if any): wall and CPU seconds."""
    started, cpu = time.perf_counter(), time.process_time()
    from planner import _qkernel
    from planner.model import WalkingModel
    from planner.qlearning import QLearningEvaluator
    from terrainkit import load_robot, load_terrain
    from terrainkit._data import data_path

    terrain = load_terrain(data_path("terrains", "paper-1.geojson"))  # its own model, not _runs'
    model = WalkingModel(terrain, load_robot())
    compiled = _qkernel.compiled_kernel() is not None  # the learner would load it in its 2nd run
    QLearningEvaluator(cycles=2)._learn(model, 3, 100.0, 0, None, compiled=compiled)
    return time.perf_counter() - started, time.process_time() - cpu


def _worker(terrains: tuple[int, ...]) -> dict[str, Any]:
    warm_up = _warm_up()
    out = _runs(terrains, warm_pass=False)
    out["warm_up"] = warm_up
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kernel", choices=("auto", "python"), default="auto")
    parser.add_argument("--workers", type=int, default=0, help="0: in this process")
    parser.add_argument("--save", type=Path, help="write every run's result (JSON)")
    parser.add_argument("--compare", type=Path, help="compare every run with a saved file")
    args = parser.parse_args()
    os.environ["TERRAINKIT_QLEARNING_KERNEL"] = args.kernel  # inherited by the workers

    from planner import _qkernel

    kernel = "compiled (numba)" if _qkernel.available() else "plain Python"
    print(
        f"python {platform.python_version()}, {os.cpu_count()} cores "
        f"({platform.processor() or platform.machine()}), kernel: {kernel}"
    )
    started = time.perf_counter()
    if args.workers:
        # Whole terrains per worker (paper-1 is the cheapest): no model is discovered twice.
        shares = [tuple(TERRAINS[i :: args.workers]) for i in range(args.workers)]
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            parts = list(pool.map(_worker, shares))
        wall = time.perf_counter() - started
        results = sorted(r for part in parts for r in part["results"])
        busy = sum(p["seconds"]["cold_cpu"] for p in parts)
        warm_ups = ", ".join(f"{w:.2f} s ({c:.2f} CPU s)" for w, c in (p["warm_up"] for p in parts))
        slowest = max(p["seconds"]["cold"] for p in parts)
        print(
            f"paper grid: {len(results)} runs x 2500 cycles on {args.workers} workers: "
            f"{wall:.2f} s wall from start to end; imports and kernel load per worker: "
            f"{warm_ups}; the runs: {slowest:.2f} s wall on the slowest worker, "
            f"{busy:.2f} CPU s in all"
        )
    else:
        warm_up, warm_up_cpu = _warm_up()
        out = _runs(TERRAINS, warm_pass=True)
        results = out["results"]
        s = out["seconds"]
        print(f"imports and kernel load: {warm_up:.2f} s wall, {warm_up_cpu:.2f} CPU s")
        print(
            f"paper grid: {len(results)} runs x 2500 cycles in-process: {s['cold']:.2f} s wall, "
            f"{s['cold_cpu']:.2f} CPU s with fresh models; {s['warm']:.2f} s wall, "
            f"{s['warm_cpu']:.2f} CPU s again on the warm models (learning alone)"
        )
    if args.save:
        args.save.write_text(json.dumps(results))
    if args.compare:
        saved = [list(r) for r in json.loads(args.compare.read_text())]
        different = sum(a != b for a, b in zip(sorted(saved), results, strict=False))
        different += abs(len(saved) - len(results))
        print(f"compared with {args.compare}: {different} of {len(results)} runs differ")


if __name__ == "__main__":
    main()
