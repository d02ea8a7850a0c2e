"""Draw held-out terrains like the paper's 2nd and 3rd: the fit's constraints, not its selection.

``tools/fit_paper_terrains.py`` chose the bundled paper-2 and paper-3 by their exact optimum
(annealing towards Table 3). This tool draws, for each of the two terrains, ``--count``
placements that meet the same geometric constraints as the fit, each independently and with no
look at any walk, so that Table 3 can be compared with an ensemble it did not shape
(``data/studies/reproduction.toml``). The slots, the length classes, the tick-to-endpoint rule
and the fast filter are the fit's own (imported, not copied), and the library decides:

* Table 2's counts at Table 3's distances by :func:`terrainkit.classify` (an obstacle is on the
  path of a walk of D mm from its ``enters_at``), with the fit's one deviation on terrain 3
  (``DEVIATION``: the left large obstacle enters between D = 24 and D = 49; Table 2's exact
  cells force an opposite-workspace violation, see the fit's docstring);
* no opposite-workspace violation (``classify(terrain, robot, 140).violations == ()``);
* every small obstacle 3 to ``max_step - 1.5`` mm long, every large one ``max_step + 1.5`` to
  ``max_crossing - 1.5`` mm (the fit's ``MARGIN``), each start in the window of Table 3
  distances in which its count goes up, two small obstacles per side beyond the last distance;
* neighbouring obstacles of a side at least ``MIN_GAP`` mm and one free grid tick apart, and no
  obstacle under a start foot.

**Not kept: "never stuck".** The fit also required every optimal walk to use all m actions and
to walk farther than the one with three actions fewer. That is a condition on the walk, i.e. a
selection by the optimum, which is what a held-out ensemble must not have; it is dropped, and
a sampled terrain may hold the walker back (the study reports what it walks). Nothing else is
selected: a draw that meets the constraints is kept, the first one per seed.

A draw: every slot independently gets a first blocked grid tick uniform over the ticks whose
endpoints may start in its window and a number of blocked ticks uniform over its class; a slot
whose endpoints (the fit's :func:`endpoints`) miss its window or class is drawn again, then the
whole placement is kept if it passes the fit's filter (:func:`placement_problem`) and the
library's classification, else drawn again whole. Terrain ``N``'s ``k``-th file (``k`` from 1)
is drawn from ``numpy.random.default_rng([seed, N, k])``, so each file depends on its seed alone
(written in its description with :data:`VERSION`); the same seed gives the same bytes.

Run::

    python tools/sample_paper_terrains.py                       # check: print the figures
    python tools/sample_paper_terrains.py --write data/terrains/reproduction

It writes ``paper-2-NN.geojson`` and ``paper-3-NN.geojson`` (NN = 01 ... count), drawn as the
bundled ones are (``tools/paper_terrains.py``).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import sys
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

import terrainkit
from terrainkit._io import write_atomic
from terrainkit.errors import TerrainkitError

HERE = Path(__file__).resolve().parent
#: The sampler's version, written in every file's description; raise it when a draw changes.
VERSION = 1
DEFAULT_SEED = 19
DEFAULT_COUNT = 40
TERRAINS = (2, 3)
#: Draws of one file before giving up (a constraint that cannot be met).
MAX_DRAWS = 200_000


def _fit() -> ModuleType:
    """``tools/fit_paper_terrains.py``, whose constraints and placement code this tool uses."""
    name = "fit_paper_terrains"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, HERE / "fit_paper_terrains.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look the module up by name
    spec.loader.exec_module(module)
    return module


fit = _fit()


def draw_slot(slot: Any, rng: np.random.Generator) -> tuple[int, int]:
    """First and last blocked tick of one slot (the fit's ``Slot``), drawn until its endpoints
    meet the slot."""
    ticks = range(slot.lo // fit.TENTH - 1, slot.hi // fit.TENTH + 2)
    for _ in range(MAX_DRAWS):
        first = int(rng.integers(ticks.start, ticks.stop))
        last = first + int(rng.integers(slot.min_ticks, slot.max_ticks + 1)) - 1
        if fit.endpoints(slot, first, last) is not None:
            return first, last
    raise RuntimeError(f"no endpoints for slot {slot}")


def passes(spec: Any, placement: tuple[tuple[int, int], ...], robot: terrainkit.Robot) -> bool:
    """Whether a placement meets every kept constraint: the fit's filter, then the library's
    counts at Table 3's distances and no violation."""
    if fit.placement_problem(spec, placement) is not None:
        return False
    data = fit.document(spec, placement, "")
    try:
        terrain = terrainkit.load_terrain(data, name=data["name"])
        whole = terrainkit.classify(terrain, robot, terrain.start.distance)
    except TerrainkitError:
        return False
    counts = fit.counts_by_distance(whole, sorted(spec.counts))
    return counts == spec.counts and not whole.violations


def sample(number: int, index: int, seed: int, robot: terrainkit.Robot) -> tuple[dict, int]:
    """The ``index``-th held-out terrain like the paper's ``number``-th, and the draws it took."""
    base = fit.fitted_spec(number, robot)
    name = f"paper-{number}-{index:02d}"
    spec = dataclasses.replace(base, name=name)
    rng = np.random.default_rng([seed, number, index])
    for draws in range(1, MAX_DRAWS + 1):
        placement = tuple(draw_slot(slot, rng) for slot in spec.slots)
        if passes(spec, placement, robot):
            description = (
                f"Held out like the paper's {number}{'nd' if number == 2 else 'rd'} terrain: "
                f"Table 2's counts at Table 3's distances, not selected by its walk; "
                f"tools/sample_paper_terrains.py version {VERSION}, seed "
                f"[{seed}, {number}, {index}], draw {draws}."
            )
            return fit.document(spec, placement, description), draws
    raise RuntimeError(f"{name}: no placement in {MAX_DRAWS} draws")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    parser.add_argument("--count", type=int, default=DEFAULT_COUNT, help="files per terrain")
    parser.add_argument("--write", type=Path, metavar="DIR", help="write the files here")
    args = parser.parse_args(argv)
    if args.count < 1:
        parser.error("--count must be >= 1")
    started = time.perf_counter()
    robot = terrainkit.load_robot()
    lines = [f"sampler version {VERSION}, seed {args.seed}, {args.count} per terrain"]
    documents = {}
    for number in TERRAINS:
        used = []
        for index in range(1, args.count + 1):
            data, draws = sample(number, index, args.seed, robot)
            documents[data["name"]] = data
            used.append(draws)
        lines.append(
            f"paper-{number}: {args.count} terrains, {sum(used)} draws "
            f"({min(used)}-{max(used)} per file)"
        )
    if args.write is not None:
        args.write.mkdir(parents=True, exist_ok=True)
        size = 0
        for name, data in documents.items():
            text = json.dumps(data) + "\n"  # one line: 80 files in about 350 kB
            write_atomic(args.write / f"{name}.geojson", text)
            size += len(text.encode())
        lines.append(f"wrote {len(documents)} files, {size / 1000:.0f} kB, to {args.write}")
    lines.append(f"run time {time.perf_counter() - started:.1f} s")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
