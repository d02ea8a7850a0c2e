"""Table 4 as the paper measures it (reports.table4), on constructed learning curves with
hand-computed answers."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from reports.table4 import cycles_to_reach, table4_gap, table4_paper


def test_cycles_to_reach_is_the_first_cycle_at_the_distance() -> None:
    assert cycles_to_reach([0, 12, 24, 24], 24) == 3
    assert cycles_to_reach([0, 12, 36, 24], 24) == 3  # beyond counts too
    assert cycles_to_reach([0, 12, 23.9], 24) is None
    assert cycles_to_reach(None, 24) is None


#: The exact optimum of each constructed cell (mm).
OPTIMA = {("t", 3): 36.0, ("t", 6): 60.0, ("u", 3): 20.0}


def _runs(cells: dict[tuple[str, int], list[tuple[float, float, list[float]]]]) -> pd.DataFrame:
    """terrain, m -> per run (distance, cycles_to_max, learning curve); 10 cycles each."""
    rows = []
    for (terrain, m), runs in cells.items():
        for run, (distance, to_max, curve) in enumerate(runs):
            rows.append(
                {
                    "terrain": terrain,
                    "evaluator": "q",
                    "m": m,
                    "run": run,
                    "distance": distance,
                    "optimal_distance": OPTIMA[terrain, m],
                    "cycles": 10,
                    "cycles_to_max": to_max,
                    "curve": curve,
                }
            )
    return pd.DataFrame(rows)


RUNS = _runs(
    {
        # t, m = 3: Table 3 says 36; run 0 first walks 36 in cycle 2, run 1 in cycle 4, run 2 never
        # (it settles on 24 at cycle 1): reached 2, censored 1 at its 10 cycles
        ("t", 3): [
            (36.0, 2, [24, 36, 36]),
            (36.0, 4, [0, 12, 24, 36]),
            (24.0, 1, [24, 24, 24]),
        ],
        # t, m = 6: Table 3 says 60, beyond the 48 mm cut: not measurable
        ("t", 6): [(60.0, 3, [12, 48, 48])],
        # u, m = 3: Table 3 says 24, beyond u's optimum of 20: every run censored
        ("u", 3): [(20.0, 5, [20, 20]), (20.0, 2, [12, 20])],
    }
)
TABLE3 = pd.DataFrame({"terrain": ["t", "t", "u"], "m": [3, 6, 3], "distance": [36, 60, 24]})
CURVES = dict(zip(RUNS.index, RUNS["curve"], strict=True))


def test_table4_paper_counts_to_table3_with_censoring_and_the_cut() -> None:
    cells = {(c["terrain"], c["m"]): c for c in table4_paper(RUNS, CURVES, TABLE3, {"t": 48.0})}
    t3 = cells["t", 3]
    assert (t3["measurable"], t3["above_optimum"], t3["target_mm"]) == (True, False, 36.0)
    s = t3["to_table3"]
    # values 2, 4 and one censored at 10: MATLAB-style median of (2, 4, 10) = 4
    assert (s["n"], s["reached"], s["censored"], s["median"]) == (3, 2, 1, 4.0)
    assert "max" in s["lower_bounds"] and "median" not in s["lower_bounds"]
    cut = cells["t", 6]
    assert cut["measurable"] is False and cut["to_table3"] is None
    assert "48 mm cut" in cut["note"] and "cycles to the cut" in cut["note"]
    beyond = cells["u", 3]
    assert beyond["cut_mm"] is None  # u has no cut: inf, shown as none
    assert beyond["above_optimum"] and beyond["to_table3"]["censored"] == 2
    assert "beyond this terrain's exact optimum (20 mm)" in beyond["note"]


def test_table4_gap_in_numbers() -> None:
    cells = table4_paper(RUNS, CURVES, TABLE3, {"t": 48.0})
    table4 = [
        {"terrain": "t", "m": 3, "ours": {"median": 2.0}, "paper": {"median": 8, "min": 3}},
        {"terrain": "t", "m": 6, "ours": {"median": 3.0}, "paper": {"median": 30, "min": 5}},
        {"terrain": "u", "m": 3, "ours": {"median": 3.5}, "paper": {"median": 7, "min": 1}},
    ]
    gap = table4_gap(table4, cells, RUNS)
    # t m=6 is not measurable; t m=3: 2/8, u m=3: 3.5/7 -> geometric mean sqrt(0.25 * 0.5)
    assert gap["cells"] == 2 and gap["ratio"] == pytest.approx(math.sqrt(0.25 * 0.5))
    assert (gap["below_paper_median"], gap["below_paper_min"]) == (2, 1)
    assert (gap["runs"], gap["never_reach"]) == (5, 3)
    # runs whose evaluation is short of Table 3: t run 2 (24 < 36; settled at 1), u's two runs
    # (20 < 24; at 5 and 2): median of 1, 5, 2 = 2
    assert gap["evaluation_short_of_table3"] == 3 and gap["settled_at_median"] == 2.0
    assert gap["not_measurable"] == ["t m=6"] and gap["target_above_optimum"] == ["u m=3"]
    assert "3 of 5 runs never walk Table 3's distance" in gap["reason"]
