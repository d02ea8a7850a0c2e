"""Fit the obstacle placements of the paper's terrains 2 and 3 to its Tables 2 and 3.

The paper publishes the obstacle counts of its terrains (Table 2) and the distances its walker
reached (Table 3), not the terrains. This tool searches, seeded and deterministically, for
obstacle placements that

* keep Table 2's counts (small/large per side on the path at each of Table 3's distances, by
  :func:`terrainkit.classify`), with one documented deviation on terrain 3 (below);
* have no opposite-workspace violation (``classify(terrain, robot, 140).violations == ()``);
* never leave the walker stuck: for m = 3, 6, 9, 12, 15 the exact optimal walk uses all m
  actions and walks farther than the one with three actions fewer;
* keep every small obstacle at most ``max_step - MARGIN`` and every large one at least
  ``max_step + MARGIN`` (and at most ``max_crossing - MARGIN``) long, ``MARGIN = 1.5`` mm. On
  the walking model's 1 mm grid a foot travels from the free tick before an obstacle to the
  free tick after it (its *span*): small ones span at most 12 mm (one step, d_kSmax), large
  ones at least 14 mm;
* leave at least ``MIN_GAP`` mm with a free grid tick between neighbouring obstacles of one side
  (touching obstacles would merge into one, and without a free tick the walker would see one
  longer obstacle where the classification sees two);

and minimise the total ``|optimum - paper|`` over the ten cells of Table 3 for terrains 2 and 3,
the optimum being the walking model's exact one (:func:`planner.optimal.optimal_values`). Both
the classification and the optimum are computed from the same terrain document, the one written;
there is no second model of the terrain.

The search is simulated annealing (Metropolis acceptance, geometric cooling) with
:func:`numpy.random.default_rng` seeded from ``--seed`` and the terrain's number, starting from
:data:`START` (the placements bundled before, cut to the margins). An obstacle is the run of
1 mm grid ticks it blocks, and a move shifts one obstacle or one of its ends by whole ticks; its
endpoints (0.1 mm) are then the ones nearest the middle of the free ticks around it that meet
its window and length class. Each obstacle keeps a side and a class, and its start stays inside
the window of Table 3 distances in which Table 2's count for it goes up. A candidate's error is
summed over increasing m and abandoned as soon as it passes the acceptance threshold (drawn
before the evaluation), so the expensive m = 12 and 15 optima are computed only for candidates
that may still be accepted. Terrains 2 and 3 are searched in two processes; the result does not
depend on the number of processes.

Terrain 3's deviation from Table 2. Table 2 puts one large obstacle per side on the path between
D = 49 and D = 66; both then start in u in (95, 112], closer than ``max_step``: an
opposite-workspace violation (docs/method.md). The old bundled terrain moved the right-hand one
back (cell D = 66 read large-right 0). With the 1.5 mm margins that is no longer possible: the
D = 88 cell needs one large left and two large right obstacles starting in (95, 134], each at
least 13.5 mm long, the two right ones disjoint and the left one more than 12 mm from both,
which in any order needs the last one to start after 95 + 13.5 + 12 + 13.5 = 134 — no room. The
one cell that can deviate is D = 49: the left large obstacle enters between D = 24 and D = 49
(that cell reads large-left 1 instead of 0); every other cell is Table 2's.
``paper-3-table2.geojson`` is the fitted terrain 3 with that obstacle moved (same length) to
the nearest start in Table 2's window: every cell is Table 2's, with exactly the unavoidable
violation (that obstacle and the first large right-hand one).

Run::

    nice -n 10 python tools/fit_paper_terrains.py                  # check: print the figures
    nice -n 10 python tools/fit_paper_terrains.py --write DIR      # and write the three files

With the defaults (seed 2016, 80 and 240 proposals) the exact optima are 24, 43, 64, 79, 95 mm
on terrain 2 and 24, 50, 67, 91, 114 mm on terrain 3 (paper: 24, 49, 64, 79, 94 and 24, 49,
66, 88, 114): 7 + 5 = 12 mm in total, in about 4.5 minutes of CPU (2.5 minutes on 2 idle cores).
The exact-Table-2 variant reaches 24, 49, 67, 91, 107 mm.

``--write`` writes ``paper-2.geojson``, ``paper-3.geojson`` and ``paper-3-table2.geojson`` into
``DIR``, never into the repository's data by itself; the documents are drawn as
``tools/paper_terrains.py`` draws them (varied outlines, off-lane distractors). One file of
about 600 lines, so that it runs as a script with nothing but the installed package.
"""

from __future__ import annotations

import argparse
import csv
import functools
import importlib.util
import itertools
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

import terrainkit
from planner.model import WalkingModel
from planner.optimal import optimal_values
from terrainkit._io import write_atomic
from terrainkit.errors import TerrainkitError

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = ROOT / "data" / "reference"
KEYS = ("small_left", "large_left", "small_right", "large_right")
SIDES = {"left": +1, "right": -1}
M_VALUES = (3, 6, 9, 12, 15)
#: Obstacle lengths keep this far (mm) from max_step, large ones also from max_crossing.
MARGIN = 1.5
#: Shortest small obstacle (mm).
MIN_SMALL = 3.0
#: Least free ground (mm) between neighbouring obstacles of one side.
MIN_GAP = 1.0
#: Starts of the first window begin here; the obstacles past the last counted distance start
#: within this many mm of it (mm, along u).
FIRST_START = 0.0
BEYOND = 50.0
#: Obstacles per side past the last counted distance (they bound the longest walks).
EXTRA_PER_SIDE = 2
#: Terrain 3's deviation from Table 2 (see the module docstring): D -> counts.
DEVIATION = {3: {49: (3, 1, 1, 0)}}
#: Where the search starts (grid ticks first..last, in slot order: small left, large left, small
#: right, large right by window, then two extras per side, left first): the placements of the
#: terrains bundled before this fit (tools/paper_terrains.py at commit 77cfb38, found by an
#: earlier search under Table 2's counts without margins), cut to the margins; on terrain 3 the
#: large obstacles rearranged for the deviation at D = 49.
START = {
    2: (
        *((5, 15), (38, 45), (74, 84), (99, 108), (121, 131), (134, 144)),
        *((73, 82), (91, 100), (102, 111), (121, 131)),
        *((147, 155), (184, 193), (145, 155), (178, 186)),
    ),
    3: (
        *((7, 12), (39, 49), (88, 95), (154, 159)),
        (71, 84),
        *((91, 95), (154, 159)),
        *((98, 111), (134, 146)),
        *((185, 192), (200, 205), (171, 175), (185, 190)),
    ),
}
DEFAULT_SEED = 2016
#: Proposals per terrain: about equal time, paper-2's optima cost about 4 times paper-3's.
DEFAULT_ITERATIONS = {2: 80, 3: 240}
#: Annealing temperature (mm of error), geometric from the first proposal to the last.
T_START, T_END = 1.0, 0.05
TENTH = 10  # endpoints are integers in tenths of a mm; grid ticks are whole mm
DESCRIPTIONS = {
    "paper-2": "The paper's 2nd terrain: small obstacles only.",
    "paper-3": "The paper's 3rd terrain: small and large obstacles.",
    "paper-3-table2": (
        "Every cell of the paper's Table 2 for its 3rd terrain; violates the opposite-workspace "
        "condition, as any such placement must."
    ),
}


@functools.cache
def _drawing() -> ModuleType:
    """``tools/paper_terrains.py``, which draws placements as terrain documents."""
    path = ROOT / "tools" / "paper_terrains.py"
    spec = importlib.util.spec_from_file_location("paper_terrains", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# ------------------------------------------------------------------------------ the paper


def paper_tables() -> tuple[dict[int, dict[int, tuple[int, ...]]], dict[int, dict[int, int]]]:
    """Table 2 (terrain -> D -> counts in :data:`KEYS` order) at Table 3's distances, and
    Table 3 (terrain -> m -> distance), read from ``data/reference``."""
    with open(REFERENCE / "table3.csv", newline="") as f:
        table3: dict[int, dict[int, int]] = {}
        for row in csv.DictReader(f):
            table3.setdefault(int(row["terrain"][-1]), {})[int(row["m"])] = int(row["distance"])
    with open(REFERENCE / "table2.csv", newline="") as f:
        table2: dict[int, dict[int, tuple[int, ...]]] = {}
        for row in csv.DictReader(f):
            n, m = int(row["terrain"][-1]), int(row["m"])
            table2.setdefault(n, {})[table3[n][m]] = tuple(int(row[k]) for k in KEYS)
    return table2, table3


# ------------------------------------------------------------------------------ placements


@dataclass(frozen=True)
class Slot:
    """One obstacle of the search: its side and class, the window of its start (tenths of a mm,
    ``lo < start <= hi``, window number ``window``), its lengths (tenths) and the number of grid
    ticks it may block."""

    side: str
    kind: str
    window: int
    lo: int
    hi: int
    min_len: int
    max_len: int
    min_ticks: int
    max_ticks: int


@dataclass(frozen=True)
class Spec:
    """What a placement of one terrain must satisfy."""

    name: str
    counts: dict[int, tuple[int, ...]]  # D -> counts (Table 2, deviation applied)
    paper: dict[int, int]  # m -> Table 3's distance
    slots: tuple[Slot, ...]
    allowed_violations: frozenset[tuple[int, int]] = field(default=frozenset())
    step: int = 120  # max_step, tenths
    feet: tuple[int, ...] = ()  # start foot positions (whole mm)


def _tenths(mm: float) -> int:
    return round(mm * TENTH)


def make_spec(
    name: str,
    counts: dict[int, tuple[int, ...]],
    paper: dict[int, int],
    robot: terrainkit.Robot,
) -> Spec:
    """The slots of a terrain: per side and class, as many obstacles starting in each window
    ``(front + D_prev, front + D]`` as the count goes up there, and :data:`EXTRA_PER_SIDE` small
    ones per side beyond the last distance. Large obstacles that the counts themselves put in
    the same window on opposite sides may violate the opposite-workspace condition."""
    front = max(robot.centers) + robot.max_step / 2
    # n blocked ticks hold a length in [n - 1, n + 1) mm
    small = (
        _tenths(MIN_SMALL),
        _tenths(robot.max_step - MARGIN),
        math.ceil(MIN_SMALL),
        math.floor(robot.max_step - MARGIN) + 1,
    )
    large = (
        _tenths(robot.max_step + MARGIN),
        _tenths(robot.max_crossing - MARGIN),
        math.floor(robot.max_step + MARGIN),
        math.floor(robot.max_crossing - MARGIN) + 1,
    )
    distances = sorted(counts)
    slots: list[Slot] = []
    windows: dict[tuple[str, str, int], list[int]] = {}
    for key_index, key in enumerate(KEYS):
        kind, side = key.split("_")
        limits = small if kind == "small" else large
        before, lo = 0, _tenths(FIRST_START) - 1
        for window, d in enumerate(distances, start=1):
            hi = _tenths(front + d)
            for _ in range(counts[d][key_index] - before):
                windows.setdefault((side, kind, window), []).append(len(slots))
                slots.append(Slot(side, kind, window, lo, hi, *limits))
            before, lo = counts[d][key_index], hi
    last = _tenths(front + distances[-1])
    for side in SIDES:
        for _ in range(EXTRA_PER_SIDE):
            slots.append(
                Slot(side, "small", len(distances) + 1, last, last + _tenths(BEYOND), *small)
            )
    allowed = frozenset(
        (i, j)
        for (side, kind, window), members in windows.items()
        if side == "left" and kind == "large"
        for i in members
        for j in windows.get(("right", "large", window), [])
    )
    feet = tuple(round(c - robot.max_step / 2) for c in robot.centers)
    return Spec(name, counts, paper, tuple(slots), allowed, _tenths(robot.max_step), feet)


#: Per slot, the first and last grid tick (whole mm) the obstacle blocks.
Placement = tuple[tuple[int, int], ...]


@functools.cache
def endpoints(slot: Slot, first: int, last: int) -> tuple[int, int] | None:
    """Endpoints (tenths of a mm) of an obstacle blocking ticks ``first..last``: in
    ``(first - 1, first]`` and ``[last, last + 1)``, nearest the middle of the free ticks around
    it, with the start in the slot's window and the length in its class; ``None`` if none."""
    if not slot.min_ticks <= last - first + 1 <= slot.max_ticks:
        return None
    options = [
        (abs(da - 5) + abs(db - 5), da, db)
        for da in range(10)
        for db in range(10)
        if slot.lo < first * TENTH - da <= slot.hi
        and slot.min_len <= (last * TENTH + db) - (first * TENTH - da) <= slot.max_len
    ]
    if not options:
        return None
    _, da, db = min(options)
    return first * TENTH - da, last * TENTH + db


def placement_problem(spec: Spec, placement: Placement) -> str | None:
    """Why a placement cannot meet the spec, by arithmetic on its intervals (a fast filter
    before the library's classification, which decides); ``None`` when it may."""
    ends = []
    for slot, (first, last) in zip(spec.slots, placement, strict=True):
        e = endpoints(slot, first, last)
        if e is None:
            return "start outside its window or length outside its class"
        if any(first <= f <= last for f in spec.feet):
            return "on a start foot"
        ends.append(e)
    for side in SIDES:
        runs = sorted(
            (tick, e)
            for s, tick, e in zip(spec.slots, placement, ends, strict=True)
            if s.side == side
        )
        for ((_, last), (_, b)), ((first, _), (a, _)) in itertools.pairwise(runs):
            if first - last < 2 or a - b < _tenths(MIN_GAP):
                return "too close to its neighbour"
    big = [
        (i, slot.side, e)
        for i, (slot, e) in enumerate(zip(spec.slots, ends, strict=True))
        if slot.kind == "large"
    ]
    for i, side_i, (ai, bi) in big:
        for j, side_j, (aj, bj) in big:
            if side_i != "left" or side_j != "right" or (i, j) in spec.allowed_violations:
                continue
            if aj <= bi + spec.step and ai <= bj + spec.step:
                return "opposite-workspace violation"
    return None


def document(spec: Spec, placement: Placement, description: str | None = None) -> dict:
    """The terrain document of a placement, drawn by ``tools/paper_terrains.py``; its
    description is ``description``, by default the bundled terrain's."""
    placed = []
    for slot, (first, last) in zip(spec.slots, placement, strict=True):
        ends = endpoints(slot, first, last)
        assert ends is not None
        placed.append((SIDES[slot.side], ends[0] / TENTH, ends[1] / TENTH))
    text = DESCRIPTIONS[spec.name] if description is None else description
    return _drawing().terrain(spec.name, text, placed, True)


# ------------------------------------------------------------------------------ evaluation


def counts_by_distance(
    classification: terrainkit.Classification, distances: list[int]
) -> dict[int, tuple[int, ...] | None]:
    """Table 2's counts at each distance from one classification of a longer path (an obstacle
    is on the path of a walk of D mm from its ``enters_at`` on); ``None`` with impassable ones."""
    records = classification.records
    rows = list(zip(records["enters_at"].tolist(), records["class"], records["side"], strict=True))
    result: dict[int, tuple[int, ...] | None] = {}
    for d in distances:
        keys = [f"{kind}_{side}" for enters, kind, side in rows if enters <= d]
        impassable = any(k.startswith("impassable") for k in keys)
        result[d] = None if impassable else tuple(keys.count(k) for k in KEYS)
    return result


class Evaluator:
    """Scores placements of one spec; remembers optima and failed placements."""

    def __init__(self, spec: Spec, robot: terrainkit.Robot) -> None:
        self.spec = spec
        self.robot = robot
        self.optima: dict[Placement, dict[int, int | None]] = {}
        self.failed: set[Placement] = set()
        self.evaluations = 0
        self.slowest = (0.0, 0)  # (seconds, m) of the slowest optimum computed

    def error(self, placement: Placement, ms: tuple[int, ...], threshold: float) -> float:
        """``sum |optimum - paper|`` over ``ms`` (mm), ``inf`` when a constraint fails. Stops
        summing once the sum exceeds ``threshold`` (the value returned is then a lower bound)."""
        if placement in self.failed:
            return math.inf
        known = self.optima.get(placement)
        model = None
        if known is None:
            if placement_problem(self.spec, placement) is not None:
                self.failed.add(placement)
                return math.inf
            self.evaluations += 1
            data = document(self.spec, placement)
            try:
                terrain = terrainkit.load_terrain(data, name=data["name"])
                whole = terrainkit.classify(terrain, self.robot, terrain.start.distance)
                counts = counts_by_distance(whole, sorted(self.spec.counts))
                if counts != self.spec.counts or whole.violations:
                    self.failed.add(placement)
                    return math.inf
                model = WalkingModel(terrain, self.robot)
            except TerrainkitError:
                self.failed.add(placement)
                return math.inf
            known = self.optima[placement] = {}
        total, previous = 0.0, -math.inf
        for m in ms:
            if m not in known:
                if model is None:
                    data = document(self.spec, placement)
                    terrain = terrainkit.load_terrain(data, name=data["name"])
                    model = WalkingModel(terrain, self.robot)
                clock = time.perf_counter()
                value, actions, _ = optimal_values(model, m)
                self.slowest = max(self.slowest, (time.perf_counter() - clock, m))
                known[m] = value if len(actions) == m else None
            value = known[m]
            if value is None or value <= previous:  # stuck
                self.failed.add(placement)
                return math.inf
            previous = value
            total += abs(value - self.spec.paper[m])
            if total > threshold:
                return total
        return total


def propose(placement: Placement, movable: list[int], rng: np.random.Generator) -> Placement:
    """Move one obstacle by whole ticks: shift it, or move its first or its last tick."""
    i = movable[int(rng.integers(len(movable)))]
    size = 3 if rng.random() < 0.7 else 10
    delta = int(rng.integers(1, size + 1)) * (1 if rng.random() < 0.5 else -1)
    first, last = placement[i]
    how = int(rng.integers(3))
    if how == 0:
        moved = (first + delta, last + delta)
    elif how == 1:
        moved = (first + delta, last)
    else:
        moved = (first, last + delta)
    return (*placement[:i], moved, *placement[i + 1 :])


@dataclass(frozen=True)
class FitResult:
    name: str
    placement: Placement
    error: float
    evaluations: int
    seconds: float


def fitted_spec(number: int, robot: terrainkit.Robot) -> Spec:
    """The spec of the bundled terrain ``number`` (2 or 3): Table 2 with :data:`DEVIATION`."""
    table2, table3 = paper_tables()
    counts = dict(table2[number]) | DEVIATION.get(number, {})
    return make_spec(f"paper-{number}", counts, table3[number], robot)


def fit(number: int, seed: int, iterations: int, verbose: bool = False) -> FitResult:
    """Anneal terrain ``number``'s placement from :data:`START`: ``iterations`` proposals that
    pass the fast filter, temperature geometric from :data:`T_START` to :data:`T_END`."""
    started = time.perf_counter()
    robot = terrainkit.load_robot()
    spec = fitted_spec(number, robot)
    rng = np.random.default_rng([seed, number])
    evaluator = Evaluator(spec, robot)
    current = START[number]
    problem = placement_problem(spec, current)
    if problem is not None:
        raise RuntimeError(f"{spec.name}: the start placement fails: {problem}")
    current_error = evaluator.error(current, M_VALUES, math.inf)
    if not math.isfinite(current_error):
        raise RuntimeError(f"{spec.name}: the start placement fails the library's checks")
    best, best_error = current, current_error
    movable = list(range(len(spec.slots)))
    done = 0
    while done < iterations and best_error > 0:
        candidate = propose(current, movable, rng)
        if placement_problem(spec, candidate) is not None:
            continue
        done += 1
        temperature = T_START * (T_END / T_START) ** (done / iterations)
        threshold = current_error - temperature * math.log(1.0 - rng.random())
        error = evaluator.error(candidate, M_VALUES, threshold)
        if error <= threshold:
            current, current_error = candidate, error
            if error < best_error:
                best, best_error = candidate, error
        if verbose and done % 25 == 0:
            print(
                f"{spec.name}: {done} proposals, error {current_error:g} mm (best "
                f"{best_error:g}), {evaluator.evaluations} evaluations, "
                f"{time.perf_counter() - started:.0f} s (slowest optimum "
                f"{evaluator.slowest[0]:.1f} s, m = {evaluator.slowest[1]})",
                file=sys.stderr,
                flush=True,
            )
    seconds = time.perf_counter() - started
    return FitResult(spec.name, best, best_error, evaluator.evaluations, seconds)


def exact_variant(placement: Placement, robot: terrainkit.Robot) -> tuple[Spec, Placement]:
    """Terrain 3 with every cell of Table 2: each obstacle outside its Table 2 window is shifted
    (same ticks blocked) to the nearest start in it that passes the filter (the unavoidable
    violation allowed) — if need be with one other obstacle shifted by up to 30 mm too."""
    table2, table3 = paper_tables()
    spec = make_spec("paper-3-table2", table2[3], table3[3], robot)
    # same slots in the same order as the fitted spec's: only the deviating one's window differs
    moved = list(placement)
    for i, slot in enumerate(spec.slots):
        first, last = moved[i]
        if endpoints(slot, first, last) is not None:
            continue
        starts = range(slot.lo // TENTH - 1, slot.hi // TENTH + 2)
        shifts = sorted(range(-30, 31), key=lambda s: (abs(s), s))
        for start in sorted(starts, key=lambda s: (abs(s - first), s)):
            trial = [*moved[:i], (start, start + last - first), *moved[i + 1 :]]
            if placement_problem(spec, tuple(trial)) is None:
                moved = trial
                break
            found = None
            for j in range(len(trial)):
                for shift in shifts if j != i else ():
                    other = list(trial)
                    other[j] = (trial[j][0] + shift, trial[j][1] + shift)
                    if placement_problem(spec, tuple(other)) is None:
                        found = other
                        break
                if found:
                    break
            if found:
                moved = found
                break
    result = tuple(moved)
    problem = placement_problem(spec, result)
    if problem is not None:
        raise RuntimeError(f"paper-3-table2: {problem}")
    return spec, result


# ------------------------------------------------------------------------------ report


def describe(data: dict, spec: Spec, robot: terrainkit.Robot) -> tuple[list[str], float]:
    """The figures of one document, computed from it alone: Table 2's cells (by
    :func:`terrainkit.classify` at each distance), violations, the exact optima and the
    obstacles' lengths and spans."""
    terrain = terrainkit.load_terrain(data, name=data["name"])
    lines = [f"{spec.name}:"]
    for d in sorted(spec.counts):
        c = terrainkit.classify(terrain, robot, d).counts
        got = tuple(c[k] for k in KEYS)
        note = "" if got == spec.counts[d] else f"  <- expected {spec.counts[d]}"
        lines.append(f"  D = {d:3d}: small/large left, small/large right {got}{note}")
    violations = terrainkit.classify(terrain, robot, terrain.start.distance).violations
    lines.append(
        "  violations: "
        + (", ".join(f"pair {v.pair} {v.left}/{v.right} at {v.at:g}" for v in violations) or "none")
    )
    model = WalkingModel(terrain, robot)
    error = 0.0
    for m in M_VALUES:
        value, actions, _ = optimal_values(model, m)
        distance = value * model.resolution
        error += abs(distance - spec.paper[m])
        lines.append(
            f"  m = {m:2d}: optimum {distance:5.1f} mm ({len(actions)} actions), paper "
            f"{spec.paper[m]:3d} mm, |difference| {abs(distance - spec.paper[m]):4.1f}"
        )
    lines.append(f"  error {error:.1f} mm")
    records = terrainkit.classify(terrain, robot, 10_000).records
    for kind in ("small", "large"):
        rows = records[records["class"] == kind]
        if not len(rows):
            continue
        lengths = rows["length"]
        spans = np.floor(rows["u_end"]) - np.ceil(rows["u_start"]) + 2
        margin = (
            robot.max_step - lengths.max() if kind == "small" else lengths.min() - robot.max_step
        )
        lines.append(
            f"  {kind} obstacles: {len(rows)}, {lengths.min():.1f}-{lengths.max():.1f} mm long "
            f"(margin {margin:.1f} mm to d_kSmax = {robot.max_step:g}), grid spans "
            f"{spans.min():.0f}-{spans.max():.0f} mm"
        )
    return lines, error


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    parser.add_argument(
        "--iterations",
        type=int,
        help="proposals per terrain (default: "
        + ", ".join(f"{n} for paper-{t}" for t, n in DEFAULT_ITERATIONS.items())
        + ")",
    )
    parser.add_argument("--jobs", type=int, default=2, help="processes, 1 or 2 (default 2)")
    parser.add_argument("--verbose", action="store_true", help="progress on stderr")
    parser.add_argument("--write", type=Path, metavar="DIR", help="write the three files here")
    args = parser.parse_args(argv)
    if (args.iterations is not None and args.iterations < 0) or args.jobs < 1:
        parser.error("--iterations must be >= 0 and --jobs >= 1")
    started = time.perf_counter()
    robot = terrainkit.load_robot()
    iterations = {
        t: n if args.iterations is None else args.iterations for t, n in DEFAULT_ITERATIONS.items()
    }
    jobs = (2, 3), (args.seed,) * 2, (iterations[2], iterations[3]), (args.verbose,) * 2
    if args.jobs == 1:
        results = list(map(fit, *jobs))
    else:
        with ProcessPoolExecutor(max_workers=2) as pool:
            results = list(pool.map(fit, *jobs))
    specs = {r.name: fitted_spec(int(r.name[-1]), robot) for r in results}
    placements = {r.name: r.placement for r in results}
    exact_spec, placements["paper-3-table2"] = exact_variant(placements["paper-3"], robot)
    specs["paper-3-table2"] = exact_spec
    documents = {name: document(specs[name], p) for name, p in placements.items()}
    lines = [f"seed {args.seed}, proposals: {iterations[2]} on paper-2, {iterations[3]} on paper-3"]
    total = 0.0
    for name, data in documents.items():
        text, error = describe(data, specs[name], robot)
        lines += text
        if name != "paper-3-table2":
            total += error
            r = next(r for r in results if r.name == name)
            lines.append(f"  search: {r.evaluations} evaluations, {r.seconds:.1f} s")
    lines.append(f"total error, paper-2 and paper-3: {total:.1f} mm")
    if args.write is not None:
        args.write.mkdir(parents=True, exist_ok=True)
        for name, data in documents.items():
            write_atomic(args.write / f"{name}.geojson", json.dumps(data, indent=1) + "\n")
        lines.append(f"wrote {', '.join(f'{n}.geojson' for n in documents)} to {args.write}")
    lines.append(f"run time {time.perf_counter() - started:.1f} s")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
