"""The constraints of the fitted paper terrains (tools/fit_paper_terrains.py), on the bundled files.

Everything is computed here from the terrain files with the library (classify, the walking model's
exact optimum) against the paper's tables in data/reference and the robot in data/robots; the
constants below are the fit's documented constraints, written out by hand. The ``check_*``
functions take a terrain and are also run on the files the tool writes
(tests/tools/test_fit_paper_terrains.py).
"""

from __future__ import annotations

import csv
import functools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from planner.model import WalkingModel
from planner.optimal import optimal_values
from terrainkit import Terrain, classify, load_robot, load_terrain
from terrainkit._data import data_path
from tests.core.builders import terrain_of

ROBOT = load_robot()
KEYS = ("small_left", "large_left", "small_right", "large_right")
M_VALUES = (3, 6, 9, 12, 15)
#: Lengths keep 1.5 mm from d_kSmax = 12 (large ones also from l_max = 24).
SMALL_MAX, LARGE_MIN, LARGE_MAX = 10.5, 13.5, 22.5
#: On the walking model's 1 mm grid (free tick before to free tick after): a small obstacle is
#: one step (d_kSmax) at most, a large one needs 2 mm more and a crossing of at most l_max.
SMALL_SPAN_MAX, LARGE_SPAN_MIN, LARGE_SPAN_MAX = 12, 14, 24
#: The one cell of terrain 3 that differs from Table 2: its left large obstacle enters between
#: D = 24 and D = 49 (with the margins, no placement keeps every other cell and the
#: opposite-workspace condition while moving a large obstacle later instead; see
#: test_the_margins_leave_no_room_for_three_large_obstacles_by_d_88).
DEVIATION = {("paper-3", 49): (3, 1, 1, 0)}
#: Table 2 puts one large obstacle per side entering between D = 49 and D = 66 (u in (95, 112]).
UNAVOIDABLE = (95.0, 112.0)
TARGET = 12.0  # mm, total |optimum - paper| over paper-2 and paper-3
REFERENCE = Path(data_path()) / "reference"
TERRAINS = Path(data_path()) / "terrains"
EXACT = Path(__file__).resolve().parent.parent / "data" / "paper-3-table2.geojson"


def _rows(name: str) -> list[dict[str, str]]:
    with open(REFERENCE / name, newline="") as f:
        return list(csv.DictReader(f))


TABLE3 = {(r["terrain"], int(r["m"])): int(r["distance"]) for r in _rows("table3.csv")}
TABLE2 = {
    (r["terrain"], TABLE3[r["terrain"], int(r["m"])]): tuple(int(r[k]) for k in KEYS)
    for r in _rows("table2.csv")
}


def expected_cells(name: str) -> dict[int, tuple[int, ...]]:
    """Table 2's cells (D -> counts) of terrain ``name``; ``paper-3-table2`` is Table 2's 3rd
    terrain exactly, ``paper-3`` with the deviation."""
    row = "paper-3" if name == "paper-3-table2" else name
    cells = {d: counts for (t, d), counts in TABLE2.items() if t == row}
    if name != "paper-3-table2":
        cells |= {d: counts for (t, d), counts in DEVIATION.items() if t == name}
    return cells


def check_counts(terrain: Terrain, name: str) -> None:
    for d, expected in expected_cells(name).items():
        counts = classify(terrain, ROBOT, d).counts
        assert tuple(counts[k] for k in KEYS) == expected, f"{name}, D = {d}"
        assert counts["impassable_left"] == counts["impassable_right"] == 0


def check_margins(terrain: Terrain) -> None:
    records = classify(terrain, ROBOT, 10_000).records  # every obstacle in the lanes
    assert set(records["class"]) <= {"small", "large"}
    spans = np.floor(records["u_end"]) - np.ceil(records["u_start"]) + 2
    small = (records["class"] == "small").to_numpy()
    lengths = records["length"].to_numpy()
    assert (lengths[small] <= SMALL_MAX + 1e-9).all(), lengths[small].max()
    assert (lengths[~small] >= LARGE_MIN - 1e-9).all(), lengths[~small].min()
    assert (lengths[~small] <= LARGE_MAX + 1e-9).all()
    assert (spans[small] <= SMALL_SPAN_MAX).all()
    assert ((spans[~small] >= LARGE_SPAN_MIN) & (spans[~small] <= LARGE_SPAN_MAX)).all()


def check_no_violation(terrain: Terrain) -> None:
    assert classify(terrain, ROBOT, terrain.start.distance).violations == ()


def check_only_the_unavoidable_violation(terrain: Terrain) -> None:
    """Violations only between the left and the right large obstacle Table 2 has entering
    between D = 49 and D = 66 — and there is one."""
    result = classify(terrain, ROBOT, terrain.start.distance)
    records = result.records
    forced = records[
        (records["class"] == "large")
        & (records["u_start"] > UNAVOIDABLE[0])
        & (records["u_start"] <= UNAVOIDABLE[1])
    ]
    assert sorted(forced["side"]) == ["left", "right"]
    pair = {side: ids for side, ids in zip(forced["side"], forced["ids"], strict=True)}
    assert result.violations
    for v in result.violations:
        assert (v.left, v.right) == (pair["left"], pair["right"])


@functools.cache
def optima(path: Path) -> dict[int, tuple[float, int]]:
    """m -> (exact optimum in mm, actions in the optimal walk)."""
    model = WalkingModel(load_terrain(path), ROBOT)
    result = {}
    for m in M_VALUES:
        value, actions, _ = optimal_values(model, m)
        result[m] = (value * model.resolution, len(actions))
    return result


def check_not_stuck(path: Path) -> None:
    """Every optimal walk uses all its m actions and goes farther than the one 3 actions
    shorter."""
    found = optima(path)
    assert all(n == m for m, (_, n) in found.items()), found
    distances = [found[m][0] for m in M_VALUES]
    assert distances == sorted(set(distances)), distances


def total_error(paths: dict[str, Path]) -> float:
    return sum(
        abs(optima(path)[m][0] - TABLE3[name, m]) for name, path in paths.items() for m in M_VALUES
    )


def bundled(name: str) -> Path:
    return EXACT if name == "paper-3-table2" else TERRAINS / f"{name}.geojson"


@pytest.mark.parametrize("name", ["paper-2", "paper-3", "paper-3-table2"])
def test_table_2_cells(name):
    check_counts(load_terrain(bundled(name)), name)


@pytest.mark.parametrize("name", ["paper-2", "paper-3", "paper-3-table2"])
def test_length_margins(name):
    check_margins(load_terrain(bundled(name)))


@pytest.mark.parametrize("name", ["paper-2", "paper-3"])
def test_no_violation(name):
    check_no_violation(load_terrain(bundled(name)))


def test_the_exact_variant_has_only_the_unavoidable_violation():
    check_only_the_unavoidable_violation(load_terrain(EXACT))


@pytest.mark.parametrize("name", ["paper-2", "paper-3"])
def test_not_stuck(name):
    check_not_stuck(bundled(name))


def test_optimum_within_12_mm_of_table_3_in_total():
    assert total_error({n: bundled(n) for n in ("paper-2", "paper-3")}) <= TARGET


def test_total_error_is_summed_over_the_ten_cells():
    """The error of the measure itself, on a hand-checked case: the flat terrain 1 walks 12 mm
    per action after the first, far beyond the paper's terrain 2 and 3 distances."""
    flat = TERRAINS / "paper-1.geojson"
    expected = sum(abs(12 * (m - 1) - TABLE3["paper-2", m]) for m in M_VALUES)
    assert expected == 0 + 11 + 32 + 53 + 74
    assert total_error({"paper-2": flat}) == expected


@settings(max_examples=100, deadline=None)
@given(
    starts=st.lists(st.floats(95.01, 134), min_size=3, max_size=3),
    lengths=st.lists(st.floats(LARGE_MIN, LARGE_MAX), min_size=3, max_size=3),
)
def test_the_margins_leave_no_room_for_three_large_obstacles_by_d_88(starts, lengths):
    """Table 2's D = 88 cell of terrain 3 has one large left and two large right obstacles, none
    on the path at D = 49: all three start in (95, 134]. At least 13.5 mm long, they always put
    two large obstacles in opposite workspaces (this is why the fit deviates at D = 49, not, as
    the old terrain did, at D = 66)."""
    (a_left, a_right_1, a_right_2), (n_left, n_right_1, n_right_2) = starts, lengths
    a_right_1, a_right_2 = sorted((a_right_1, a_right_2))
    if a_right_2 <= a_right_1 + n_right_1:  # the two right ones would merge into one
        a_right_2 = a_right_1 + n_right_1 + 0.01
    assume(a_right_2 <= 134)
    t = terrain_of(
        box(a_left, 25, a_left + n_left, 30),
        box(a_right_1, -30, a_right_1 + n_right_1, -25),
        box(a_right_2, -30, a_right_2 + n_right_2, -25),
    )
    result = classify(t, ROBOT, 88)
    assert (result.counts["large_left"], result.counts["large_right"]) == (1, 2)
    assert classify(t, ROBOT, 140).violations
