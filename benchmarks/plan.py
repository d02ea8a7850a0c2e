"""Benchmark of the planner: Q-learning speed and the paper's whole grid on all cores.

    python benchmarks/plan.py                 # steps/s and the 150-run paper grid
    python benchmarks/plan.py --alternatives 1 2  # + Q-learning parameter alternatives
    python benchmarks/plan.py --workers 1     # the grid on one core
    python benchmarks/plan.py --kernel python # the plain-Python learner, not the compiled one

The grid is the paper's: terrains paper-1..3 x m in {3, 6, 9, 12, 15} x 10 runs (seeds 0..9)
x 2500 learning cycles = 150 runs, spread over a process pool. Each worker keeps one walking
model per terrain, so the transitions it has computed are shared by its runs. A benchmark, not
a timed test: it prints what it measures and asserts nothing. benchmarks/learner.py times the
same grid in one process, with and without the compiled kernel, and checks results bit for bit.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from planner.model import WalkingModel
from planner.optimal import optimal_values
from planner.qlearning import QLearningEvaluator, _greedy
from terrainkit import load_robot, load_terrain
from terrainkit._data import data_path

TERRAINS = (1, 2, 3)
MS = (3, 6, 9, 12, 15)
SEEDS = range(10)

_models: dict[int, WalkingModel] = {}


def _model(n: int) -> WalkingModel:
    if n not in _models:
        terrain = load_terrain(data_path("terrains", f"paper-{n}.geojson"))
        _models[n] = WalkingModel(terrain, load_robot())
    return _models[n]


def _run(task: tuple[int, int, int, dict[str, Any]]) -> dict[str, Any]:
    """One learning run: the paper's Table 1 then the greedy walk."""
    n, m, seed, params = task
    model = _model(n)
    evaluator = QLearningEvaluator(**params)
    evaluator.validate()
    l_required = evaluator.required_distance(model)
    started = time.perf_counter()
    q_table, curve, updates = evaluator._learn(model, m, l_required, seed, None)
    _, advances = _greedy(model, q_table, m)
    seconds = time.perf_counter() - started
    return {
        "terrain": n,
        "m": m,
        "seed": seed,
        "distance": sum(advances) * model.resolution,
        "cycles_to_max": curve.index(max(curve)) + 1,
        "updates": updates,
        "seconds": seconds,
    }


def steps_per_second() -> None:
    """Single-core speed of the learning loop, on a warm and on a cold model."""
    for n, m in ((1, 15), (2, 15), (3, 15)):
        warm = _model(n)
        evaluator = QLearningEvaluator()
        evaluator._learn(warm, m, 140.0, 0, None)  # warm the model's transition cache
        started = time.perf_counter()
        _, _, updates = evaluator._learn(warm, m, 140.0, 1, None)
        seconds = time.perf_counter() - started
        cold = WalkingModel(warm.terrain, warm.robot)
        started = time.perf_counter()
        _, _, cold_updates = evaluator._learn(cold, m, 140.0, 1, None)
        cold_seconds = time.perf_counter() - started
        print(
            f"paper-{n} m={m:2}: {updates:6d} Q-updates in {seconds:.3f} s = "
            f"{updates / seconds:9,.0f} steps/s warm, {cold_updates / cold_seconds:9,.0f} "
            f"steps/s cold ({cold.n_states} states discovered)"
        )


def grid(workers: int, params: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """The paper's 150 runs on ``workers`` processes; prints the wall time."""
    params = params or {}
    # Longest first, so that the pool does not end on one slow run.
    tasks = [(n, m, s, params) for m in sorted(MS, reverse=True) for n in TERRAINS for s in SEEDS]
    started = time.perf_counter()
    if workers == 1:
        results = [_run(t) for t in tasks]
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(_run, tasks, chunksize=5))
    wall = time.perf_counter() - started
    updates = sum(r["updates"] for r in results)
    busy = sum(r["seconds"] for r in results)
    print(
        f"paper grid: {len(results)} runs x 2500 cycles on {workers} worker(s): "
        f"{wall:.2f} s wall, {updates:,} Q-updates, {updates / wall:,.0f} steps/s overall "
        f"({updates / busy:,.0f} per busy core)"
    )
    return results


def summary(results: list[dict[str, Any]]) -> None:
    """Per terrain and m: the optimum, how many runs reached it, median cycles to the max."""
    robot = load_robot()
    print()
    print("terrain   m  optimum  reached  median distance  median cycles_to_max  [Q1, Q3]")
    for n in TERRAINS:
        model = WalkingModel(load_terrain(data_path("terrains", f"paper-{n}.geojson")), robot)
        for m in MS:
            best = optimal_values(model, m)[0] * model.resolution
            rows = [r for r in results if r["terrain"] == n and r["m"] == m]
            reached = sum(r["distance"] == best for r in rows)
            ctm = sorted(r["cycles_to_max"] for r in rows)
            q1, _, q3 = statistics.quantiles(ctm, n=4)
            print(
                f"paper-{n} {m:3} {best:8g} {reached:5}/{len(rows)} "
                f"{statistics.median(r['distance'] for r in rows):16g} "
                f"{statistics.median(ctm):21g}  [{q1:g}, {q3:g}]"
            )


ALTERNATIVES: list[tuple[str, dict[str, Any]]] = [
    ("m, state (default)", {}),
    ("m, cycle", {"temperature_schedule": "cycle"}),
    ("mm, state", {"reward_unit": "mm"}),
    ("mm, cycle", {"reward_unit": "mm", "temperature_schedule": "cycle"}),
    ("m, cycle, beta=0.99", {"temperature_schedule": "cycle", "beta": 0.99}),
    ("m, state, beta=0.99", {"beta": 0.99}),
]


def alternatives(workers: int, n: int = 1) -> None:
    """Fraction of 10 seeds whose greedy walk reaches the optimum on paper-n, per variant."""
    model = _model(n)
    best = {m: optimal_values(model, m)[0] * model.resolution for m in MS}
    print()
    print(f"paper-{n}, 10 seeds: runs whose final walk reaches the optimum (median cycles_to_max)")
    print(f"{'reward unit, eq. (3) n counts':30}" + "".join(f"{'m=' + str(m):>15}" for m in MS))
    tasks_of = {
        label: [(n, m, s, params) for m in MS for s in SEEDS] for label, params in ALTERNATIVES
    }
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for label, tasks in tasks_of.items():
            results = list(pool.map(_run, tasks, chunksize=5))
            cells = []
            for m in MS:
                rows = [r for r in results if r["m"] == m]
                reached = sum(r["distance"] == best[m] for r in rows)
                ctm = statistics.median(r["cycles_to_max"] for r in rows)
                cells.append(f"{reached:>2}/10 ({ctm:g})")
            print(f"{label:30}" + "".join(f"{c:>15}" for c in cells))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument(
        "--alternatives",
        type=int,
        nargs="*",
        metavar="N",
        help="also compare the Q-learning parameter alternatives on paper-N (default 1)",
    )
    parser.add_argument("--kernel", choices=("auto", "python"), default="auto")
    args = parser.parse_args()
    os.environ["TERRAINKIT_QLEARNING_KERNEL"] = args.kernel  # inherited by the workers
    from planner import _qkernel

    kernel = "compiled" if _qkernel.available() else "plain Python"
    print(
        f"python {sys.version.split()[0]}, {os.cpu_count()} cores, {args.workers} worker(s), "
        f"{kernel} Q-learning kernel"
    )
    steps_per_second()
    results = grid(args.workers)
    summary(results)
    if args.alternatives is not None:
        for n in args.alternatives or [1]:
            alternatives(args.workers, n)


if __name__ == "__main__":
    main()
