"""A legged_gym-style heightfield, classified for the default hexapod.

Reinforcement-learning terrain generators (legged_gym's ``terrain_utils``, Isaac Lab's
``height_field`` terrains) build a terrain as an integer grid ``height_field_raw[i, j]``: cell
``(i, j)`` lies at ``x = i * horizontal_scale``, ``y = j * horizontal_scale`` and stands
``height_field_raw[i, j] * vertical_scale`` high. Their *discrete obstacles* terrain drops
random rectangles of random size, each raised or sunk by one of a few heights, around a flat
platform where the robot starts; their *pyramid stairs* terrain nests squares that step up (or,
inverted, down) by one step height per step width. This script builds both the same way with
NumPy (written here, not copied), turns the grid into terrainkit's convention (rows from the
north edge, columns along x, heights in mm), finds the obstacles with a step height and
classifies them for the bundled default robot walking along +x from ``(0, 0)``.

Run: ``python examples/heightfield.py`` (a table), ``--json`` (the layout and the records).
tests/examples/test_heightfield.py checks the records against the layout, measured by hand.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass

import numpy as np

import terrainkit

#: Grid scales: one cell is 1 mm across; one height unit is 0.5 mm (legged_gym stores int16).
HORIZONTAL_SCALE = 1.0
VERTICAL_SCALE = 0.5
#: The grid's south-west corner (mm) and size (cells): x from -40 to 260, y from -80.5 to 79.5
#: (the half cell keeps the lanes' edges, y = ±20 and ±50, off the cell edges).
X0, Y0 = -40.0, -80.5
NX, NY = 300, 160
#: A cell more than this above or below the local ground is an obstacle (mm).
STEP_HEIGHT = 3.0
SEED = 7


@dataclass(frozen=True)
class Box:
    """An axis-aligned block of the heightfield (mm): x and y ranges, its height (< 0: a pit)."""

    x0: float
    x1: float
    y0: float
    y1: float
    height: float


def _cell(x: float, y: float) -> tuple[int, int]:
    return round((x - X0) / HORIZONTAL_SCALE), round((y - Y0) / HORIZONTAL_SCALE)


def discrete_obstacles(
    raw: np.ndarray,
    rng: np.random.Generator,
    *,
    area: tuple[float, float, float, float],
    max_height: float,
    min_size: int,
    max_size: int,
    count: int,
    gap: int = 2,
) -> list[Box]:
    """Drop ``count`` rectangles of ``min_size``..``max_size`` cells a side in ``area`` (x0, x1,
    y0, y1 mm), each raised or sunk by ``max_height`` or half of it (mm), as legged_gym's
    discrete obstacles terrain does; here a rectangle that would come within ``gap`` cells of
    another is drawn again, so that every rectangle is an obstacle of its own."""
    units = round(max_height / VERTICAL_SCALE)
    choices = [-units, -units // 2, units // 2, units]
    i_lo, j_lo = _cell(area[0], area[2])
    i_hi, j_hi = _cell(area[1], area[3])
    taken = np.zeros_like(raw, dtype=bool)
    boxes = []
    while len(boxes) < count:
        w, h = rng.integers(min_size, max_size + 1, size=2)
        i, j = rng.integers(i_lo, i_hi - w), rng.integers(j_lo, j_hi - h)
        if taken[max(i - gap, 0) : i + w + gap, max(j - gap, 0) : j + h + gap].any():
            continue
        value = int(rng.choice(choices))
        raw[i : i + w, j : j + h] = value
        taken[i : i + w, j : j + h] = True
        x, y = X0 + i * HORIZONTAL_SCALE, Y0 + j * HORIZONTAL_SCALE
        boxes.append(
            Box(x, x + w * HORIZONTAL_SCALE, y, y + h * HORIZONTAL_SCALE, value * VERTICAL_SCALE)
        )
    return boxes


def pyramid_stairs(
    raw: np.ndarray, *, centre: tuple[float, float], side: int, step_width: int, step: float
) -> list[Box]:
    """Nested squares around ``centre`` (mm), ``side`` cells across at the foot, each
    ``step_width`` cells narrower and ``step`` mm higher (lower if ``step < 0``) than the one
    under it, as legged_gym's pyramid stairs terrain does (to a top platform of at least one
    step width). The squares, foot first."""
    units = round(step / VERTICAL_SCALE)
    ci, cj = _cell(*centre)
    boxes, level, width = [], 0, side
    while width >= step_width:
        level += units
        i, j = ci - width // 2, cj - width // 2
        raw[i : i + width, j : j + width] = level
        x, y = X0 + i * HORIZONTAL_SCALE, Y0 + j * HORIZONTAL_SCALE
        span = width * HORIZONTAL_SCALE
        boxes.append(Box(x, x + span, y, y + span, level * VERTICAL_SCALE))
        width -= 2 * step_width
    return boxes


def build(seed: int = SEED) -> tuple[np.ndarray, dict[str, list[Box]]]:
    """The heightfield (int16 units, indexed ``[i, j]`` = ``[x, y]``) and its layout: discrete
    obstacles ahead of the start, then a pyramid of stairs in the left lane and an inverted
    one in the right, on a ground roughened by ±1 unit (±0.5 mm) of uniform noise."""
    rng = np.random.default_rng(seed)
    raw = rng.integers(-1, 2, size=(NX, NY)).astype(np.int16)  # legged_gym's random_uniform
    layout = {
        "discrete": discrete_obstacles(
            raw,
            rng,
            area=(15.0, 130.0, -70.0, 70.0),
            max_height=8.0,
            min_size=4,
            max_size=16,
            count=14,
        ),
        "stairs": pyramid_stairs(raw, centre=(170.0, 35.5), side=36, step_width=4, step=2.0),
        "inverted": pyramid_stairs(raw, centre=(215.0, -35.5), side=28, step_width=3, step=-2.0),
    }
    for boxes in layout.values():  # the noise rides on top of every block, as on the ground
        for box in boxes:
            i0, j0 = _cell(box.x0, box.y0)
            i1, j1 = _cell(box.x1, box.y1)
            raw[i0:i1, j0:j1] += rng.integers(-1, 2, size=(i1 - i0, j1 - j0)).astype(np.int16)
    return raw, layout


def heights_mm(raw: np.ndarray) -> np.ndarray:
    """legged_gym's ``[x, y]`` integer grid as terrainkit's: rows from the north edge (largest
    y), columns along x, heights in mm."""
    return (raw.T[::-1] * VERTICAL_SCALE).astype(float)


def classify(raw: np.ndarray, distance: float = 260.0) -> terrainkit.Classification:
    """The heightfield's obstacles classified for the default robot, from ``(0, 0)`` along +x."""
    terrain = terrainkit.read_heightmap(
        heights_mm(raw),
        step_height=STEP_HEIGHT,
        cell_size=HORIZONTAL_SCALE,
        origin=(X0, Y0 + NY * HORIZONTAL_SCALE),  # the north-west corner
        start=(0.0, 0.0, 0.0),
        name="heightfield",
    )
    return terrainkit.classify(terrain, terrainkit.default_robot(), distance=distance)


def main() -> None:
    parser = argparse.ArgumentParser(description="A legged_gym-style heightfield, classified.")
    parser.add_argument("--json", action="store_true", help="print the layout and the records")
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args()
    raw, layout = build(args.seed)
    result = classify(raw)
    records = [
        {
            "side": row["side"],
            "class": row["class"],
            "u_start": float(row["u_start"]),
            "u_end": float(row["u_end"]),
            "length": float(row["length"]),
            "ids": list(row["ids"]),
        }
        for row in result.records.to_dict("records")
    ]
    if args.json:
        out = {
            "step_height": STEP_HEIGHT,
            "layout": {k: [asdict(b) for b in v] for k, v in layout.items()},
            "obstacles": len(result.terrain),
            "counts": dict(result.counts),
            "records": records,
        }
        print(json.dumps(out, indent=1))
        return
    print(
        f"heightfield {NX} x {NY} cells of {HORIZONTAL_SCALE:g} mm, step height "
        f"{STEP_HEIGHT:g} mm: {len(result.terrain)} obstacles"
    )
    print(f"{'side':6} {'class':11} {'length':>7} {'u_start':>8} {'u_end':>8}")
    for r in records:
        side, cls = r["side"], r["class"]
        print(f"{side:6} {cls:11} {r['length']:7.2f} {r['u_start']:8.2f} {r['u_end']:8.2f}")
    print("counts:", ", ".join(f"{k} {v}" for k, v in result.counts.items()))


if __name__ == "__main__":
    main()
