"""examples/heightfield.py: a legged_gym-style heightfield classified for the default robot.

The example prints its layout (the rectangles and stairs it drew, in mm) and the records the
method gave. Here the records are measured again by hand from the layout alone: a block is an
obstacle when it stands more than the step height off the ground (a pyramid: its first square
that does), its part in a lane projects onto its x range, touching projections are one
interval, and the class comes from the robot's max_step and max_crossing.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from terrainkit.robot import default_robot

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "heightfield.py"


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, str(EXAMPLE), *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=True,
    )


@pytest.fixture(scope="module")
def printed() -> dict:
    return json.loads(_run("--json").stdout)


def _expected(layout: dict, step_height: float) -> list[tuple[str, str, float, float]]:
    """(side, class, u_start, u_end) per interval, from the layout alone."""
    robot = default_robot()
    blocks = [b for b in layout["discrete"] if abs(b["height"]) > step_height]
    for pyramid in ("stairs", "inverted"):
        blocks.append(next(b for b in layout[pyramid] if abs(b["height"]) > step_height))
    lanes = {
        "left": (robot.inner, robot.outer),
        "right": (-robot.outer, -robot.inner),
    }
    out = []
    for side, (low, high) in lanes.items():
        spans = sorted(
            (b["x0"], b["x1"]) for b in blocks if min(b["y1"], high) - max(b["y0"], low) > 0
        )
        merged: list[list[float]] = []
        for a, b in spans:
            if merged and a <= merged[-1][1]:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        for a, b in merged:
            length = b - a
            cls = (
                "small"
                if length <= robot.max_step
                else "large"
                if length <= robot.max_crossing
                else "impassable"
            )
            out.append((side, cls, a, b))
    return sorted(out, key=lambda r: (r[2], r[0]))


def test_the_records_are_the_layouts_measured_by_hand(printed):
    expected = _expected(printed["layout"], printed["step_height"])
    got = [(r["side"], r["class"], r["u_start"], r["u_end"]) for r in printed["records"]]
    got = sorted(got, key=lambda r: (r[2], r[0]))
    assert [(s, c) for s, c, _, _ in got] == [(s, c) for s, c, _, _ in expected]
    for (_, _, a, b), (_, _, ea, eb) in zip(got, expected, strict=True):
        assert a == pytest.approx(ea, abs=1e-9) and b == pytest.approx(eb, abs=1e-9)
    # every class occurs, so the test would see a wrong threshold
    assert {c for _, c, _, _ in expected} == {"small", "large", "impassable"}


def test_every_block_is_one_obstacle_and_the_counts_add_up(printed):
    layout = printed["layout"]
    assert printed["obstacles"] == len(layout["discrete"]) + 2  # each pyramid is one region
    counts = printed["counts"]
    for side in ("left", "right"):
        on_side = [r for r in printed["records"] if r["side"] == side]
        for cls in ("small", "large", "impassable"):
            assert counts[f"{cls}_{side}"] == sum(r["class"] == cls for r in on_side)


def test_the_table_is_printed_and_the_run_is_deterministic(printed):
    table = _run().stdout
    assert f"{printed['obstacles']} obstacles" in table
    assert table.count("\n") == len(printed["records"]) + 3
    assert json.loads(_run("--json").stdout) == printed
