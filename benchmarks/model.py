"""Benchmark of the walking model: state discovery and the exact optimum, per terrain and m.

    python benchmarks/model.py                    # every terrain, m = 6, 9, 12, 15
    python benchmarks/model.py --ms 15 --terrains crowded-1 paper-3
    python benchmarks/model.py --discover 3000    # states expanded by the discovery timing
    python benchmarks/model.py --kernel python    # the pure-Python expansion, not the compiled one

Terrains: the bundled paper-1..3 and five generated ones, drawn exactly as the complexity study
(``data/studies/complexity.toml``) draws its "crowded" (seed 1205) and "mixed" (seed 1204) sets,
so the figures are those of the study's slowest cells. For each terrain it prints

* ``discover``: a fresh model expands states breadth-first from the start (every action of every
  state, as an evaluator that meets them does) until ``--discover`` states are expanded; the
  states/s that every evaluator pays when it walks into new states;
* per m: the exact optimum (:func:`planner.optimal.optimal_values`) on a fresh model, its value in
  ticks, the states the model discovered for it and the seconds it took.

``--kernel compiled`` (the default where numba is installed) loads the compiled expansion before
timing, as a study does once its Q-learning kernel runs, so that every model switches to it
after its first states; ``--kernel python`` keeps the pure-Python expansion.

Seconds are CPU seconds of this process (``time.process_time``: the benchmark runs on one core,
and on a shared machine the CPU time moves far less than the wall time); the totals give both.

A benchmark, not a timed test: it prints what it measures and asserts nothing. It uses only the
public interfaces that existed before the model was made faster, so the same file measures the
code before and after a change (run it at both commits and compare).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from planner.model import WalkingModel
from planner.optimal import optimal_values
from terrainkit import load_robot, load_terrain
from terrainkit._data import data_path
from terrainkit.generate import generate_terrains
from terrainkit.terrain import Terrain

MS = (6, 9, 12, 15)
#: The complexity study's sets the benchmark draws from: (name, seed, count, counts).
GENERATED = (
    ("crowded", 1205, 2, {"small_left": (10, 16), "large_left": (2, 3),
                          "small_right": (10, 16), "large_right": (2, 3)}),
    ("mixed", 1204, 3, {"small_left": (0, 10), "large_left": (0, 3),
                        "small_right": (0, 10), "large_right": (0, 3)}),
)  # fmt: skip


def terrains(robot: object) -> Iterator[tuple[str, Terrain]]:
    """The benchmark's terrains, by name (paper-N, crowded-N, mixed-N)."""
    for n in (1, 2, 3):
        yield f"paper-{n}", load_terrain(data_path("terrains", f"paper-{n}.geojson"))
    for name, seed, count, counts in GENERATED:
        drawn = generate_terrains(count, robot, counts=counts, seed=seed)  # type: ignore[arg-type]
        for i, data in enumerate(drawn, start=1):
            yield f"{name}-{i}", load_terrain(data, name=f"{name}-{i}")


def discover(model: WalkingModel, budget: int) -> tuple[int, float]:
    """Expand ``budget`` states breadth-first from the start: ``(states expanded, seconds)``."""
    started = time.process_time()
    frontier, seen, expanded = [model.start], {model.start}, 0
    while frontier and expanded < budget:
        following = []
        for sid in frontier:
            if expanded == budget:
                break
            expanded += 1
            for nxt in model._moves(sid)[1]:
                if nxt not in seen:
                    seen.add(nxt)
                    following.append(nxt)
        frontier = following
    return expanded, time.process_time() - started


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ms", type=int, nargs="+", default=list(MS))
    parser.add_argument("--terrains", nargs="+", help="names to run (default: all)")
    parser.add_argument("--discover", type=int, default=2000, help="states to expand")
    parser.add_argument("--kernel", choices=["compiled", "python"], default="compiled")
    args = parser.parse_args(argv)
    if args.kernel == "python":
        os.environ["TERRAINKIT_MODEL_KERNEL"] = "python"
    elif importlib.util.find_spec("planner._model_kernel") is not None:  # absent before it
        from planner import _model_kernel

        started = time.perf_counter()
        loaded = _model_kernel.compiled_expand() is not None
        print(f"compiled kernel: {loaded} (loaded in {time.perf_counter() - started:.2f} s)")
    robot = load_robot()
    WalkingModel(load_terrain(data_path("terrains", "paper-1.geojson")), robot)  # warm caches
    total_opt = total_disc = 0.0
    wall = time.perf_counter()
    header = "  ".join(f"{'m=' + str(m):>24}" for m in args.ms)
    print(f"{'terrain':<10} {'discover':>22}  {header}")
    for name, terrain in terrains(robot):
        if args.terrains and name not in args.terrains:
            continue
        expanded, seconds = discover(WalkingModel(terrain, robot), args.discover)
        total_disc += seconds
        cells = [f"{expanded:>5} in {seconds:6.3f} s {expanded / seconds:>7.0f}/s"]
        for m in args.ms:
            model = WalkingModel(terrain, robot)
            started = time.process_time()
            value = optimal_values(model, m)[0]
            elapsed = time.process_time() - started
            total_opt += elapsed
            cells.append(f"{value:>4} {model.n_states:>7} st {elapsed:7.3f} s")
        print(f"{name:<10} " + "  ".join(cells), flush=True)
    wall = time.perf_counter() - wall
    print(f"total CPU: discovery {total_disc:.2f} s, optimum {total_opt:.2f} s; wall {wall:.1f} s")


if __name__ == "__main__":
    main()
