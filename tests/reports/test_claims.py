"""Each claim of the paper, both ways, on constructed data."""

from __future__ import annotations

import pandas as pd
import pytest

from reports.claims import (
    all_obstacles_overcome,
    check_claims,
    cycles_not_normal,
    flat_linear_and_cyclic,
    large_terrain_acyclic,
    median_cycles_grow,
    obstacles_reduce_distance,
    small_reduce_more_than_large,
)

T1, T2 = "R1+L2+R3", "L1+R2+L3"
KINDS = {"flat": "flat", "small": "small", "large": "large"}


def tripods(m: int) -> str:
    return ",".join(([T1, T2] * m)[:m])


def irregular(m: int) -> str:
    pool = ["R1", T2, "L2", T1, "R3", "L1+R2", "L3", T2, "R1+L3"]
    return ",".join(pool[:m])


def best(spec: dict[str, dict[int, dict]]) -> pd.DataFrame:
    """Rows of best runs: terrain -> m -> {distance, actions?, counts...}."""
    rows = []
    for terrain, cells in spec.items():
        for m, cell in cells.items():
            rows.append(
                {
                    "terrain": terrain,
                    "m": m,
                    "run": 0,
                    "distance": float(cell["distance"]),
                    "actions": cell.get("actions", tripods(m)),
                    "small_left": cell.get("small_left", 0),
                    "large_left": cell.get("large_left", 0),
                    "small_right": cell.get("small_right", 0),
                    "large_right": cell.get("large_right", 0),
                    "impassable_left": cell.get("impassable_left", 0),
                    "impassable_right": 0,
                    "violations": cell.get("violations", 0),
                }
            )
    return pd.DataFrame(rows)


# The paper's own Tables 2 and 3, as constructed input: every distance claim should hold.
PAPERLIKE = best(
    {
        "flat": {3: {"distance": 24}, 6: {"distance": 60}, 9: {"distance": 96}},
        "small": {
            3: {"distance": 24, "small_left": 2},
            6: {"distance": 49, "small_left": 3, "small_right": 2},
            9: {"distance": 64, "small_left": 4, "small_right": 3},
        },
        "large": {
            3: {"distance": 24, "small_left": 2, "actions": irregular(3)},
            6: {"distance": 49, "small_left": 3, "small_right": 1, "actions": irregular(6)},
            9: {
                "distance": 66,
                "small_left": 3,
                "large_left": 1,
                "small_right": 1,
                "large_right": 1,
                "actions": irregular(9),
            },
        },
    }
)


def test_flat_linear_and_cyclic_holds_for_tripods_on_a_line() -> None:
    claim = flat_linear_and_cyclic(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["flat"]["slope_mm_per_action"] == pytest.approx(12.0)
    assert claim.numbers["flat"]["r2"] == pytest.approx(1.0)


def test_flat_claim_fails_on_a_bent_curve_or_an_acyclic_gait() -> None:
    bent = PAPERLIKE.copy()
    bent.loc[(bent.terrain == "flat") & (bent.m == 9), "distance"] = 61.0
    claim = flat_linear_and_cyclic(bent, KINDS)
    assert claim.verdict == "does not hold" and "R²" in claim.reason
    acyclic = PAPERLIKE.copy()
    acyclic.loc[(acyclic.terrain == "flat") & (acyclic.m == 6), "actions"] = irregular(6)
    claim = flat_linear_and_cyclic(acyclic, KINDS)
    assert claim.verdict == "does not hold" and "acyclic gait at m = 6" in claim.reason


def test_flat_claim_needs_a_flat_terrain_and_three_m() -> None:
    assert flat_linear_and_cyclic(PAPERLIKE, {"small": "small"}).verdict == "not testable"
    two = PAPERLIKE[PAPERLIKE.m < 9]
    assert flat_linear_and_cyclic(two, KINDS).verdict == "not testable"


def test_obstacles_reduce_distance_both_ways() -> None:
    claim = obstacles_reduce_distance(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["small"]["deficit_by_m"] == {3: 0.0, 6: 11.0, 9: 32.0}
    farther = PAPERLIKE.copy()
    farther.loc[(farther.terrain == "large") & (farther.m == 9), "distance"] = 100.0
    assert obstacles_reduce_distance(farther, KINDS).verdict == "does not hold"
    equal = PAPERLIKE.copy()
    for m, d in ((6, 60.0), (9, 96.0)):
        equal.loc[(equal.terrain != "flat") & (equal.m == m), "distance"] = d
    claim = obstacles_reduce_distance(equal, KINDS)
    assert claim.verdict == "does not hold" and "as far as" in claim.reason


def test_small_reduce_more_than_large_both_ways() -> None:
    claim = small_reduce_more_than_large(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["small vs large"]["gap_by_m"] == {3: 0.0, 6: 0.0, 9: 2.0}
    swapped = PAPERLIKE.copy()
    swapped.loc[(swapped.terrain == "small") & (swapped.m == 9), "distance"] = 70.0
    claim = small_reduce_more_than_large(swapped, KINDS)
    assert claim.verdict == "does not hold" and "m = [9]" in claim.reason
    assert small_reduce_more_than_large(PAPERLIKE, {"flat": "flat"}).verdict == "not testable"


def test_large_terrain_acyclic_both_ways() -> None:
    claim = large_terrain_acyclic(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["large"]["m_with_large_obstacles_overcome"] == [9]
    cyclic = PAPERLIKE.copy()
    cyclic.loc[(cyclic.terrain == "large") & (cyclic.m == 9), "actions"] = tripods(9)
    claim = large_terrain_acyclic(cyclic, KINDS)
    assert claim.verdict == "does not hold" and "large m=9" in claim.reason
    no_large = PAPERLIKE[PAPERLIKE.m < 9]
    assert large_terrain_acyclic(no_large, KINDS).verdict == "not testable"


def cycles(medians: dict[str, dict[int, list[int]]]) -> pd.DataFrame:
    rows = [
        {"terrain": t, "m": m, "run": i, "cycles_to_max": v}
        for t, cells in medians.items()
        for m, values in cells.items()
        for i, v in enumerate(values)
    ]
    return pd.DataFrame(rows)


def test_median_cycles_grow_both_ways() -> None:
    growing = cycles(
        {
            "small": {3: [100, 155, 200], 6: [300, 331, 400], 9: [500, 564, 600]},
            "large": {3: [100, 167, 300], 6: [200, 310, 400], 9: [400, 519, 700]},
        }
    )
    claim = median_cycles_grow(growing, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["small"]["median_by_m"] == {3: 155.0, 6: 331.0, 9: 564.0}
    falling = cycles(
        {
            "small": {3: [500], 6: [400], 9: [300]},
            "large": {3: [100], 6: [200], 9: [300]},
        }
    )
    claim = median_cycles_grow(falling, KINDS)
    assert claim.verdict == "does not hold" and "small: rho = -1.00" in claim.reason
    assert median_cycles_grow(growing.iloc[0:0], KINDS).verdict == "not testable"


def test_cycles_not_normal_both_ways_and_undefined_cells() -> None:
    jb = pd.DataFrame({"terrain": ["a", "a", "b"], "m": [3, 6, 3], "jb_h": [1, 1, None]})
    claim = cycles_not_normal(jb)
    assert claim.verdict == "holds"
    assert claim.numbers["undefined_cells"] == ["b m=3"] and "(1 undefined)" in claim.reason
    jb.loc[1, "jb_h"] = 0
    claim = cycles_not_normal(jb)
    assert claim.verdict == "does not hold" and claim.numbers["not_rejected_cells"] == ["a m=6"]
    none = pd.DataFrame({"terrain": ["a"], "m": [3], "jb_h": [None]})
    assert cycles_not_normal(none).verdict == "not testable"


def test_all_obstacles_overcome_both_ways() -> None:
    assert all_obstacles_overcome(PAPERLIKE).verdict == "holds"
    blocked = PAPERLIKE.copy()
    blocked.loc[(blocked.terrain == "large") & (blocked.m == 9), "violations"] = 1
    claim = all_obstacles_overcome(blocked)
    assert claim.verdict == "does not hold" and "large m=9" in claim.reason
    stuck = PAPERLIKE.copy()
    stuck.loc[stuck.index[0], "distance"] = 0.0
    assert all_obstacles_overcome(stuck).verdict == "does not hold"


def test_check_claims_lists_all_seven_in_order() -> None:
    jb = pd.DataFrame({"terrain": ["small"], "m": [3], "jb_h": [1]})
    claims = check_claims(PAPERLIKE, cycles({"small": {3: [1, 2, 3]}}), jb, KINDS)
    assert [c.key for c in claims] == [
        "flat_linear_cyclic",
        "obstacles_reduce",
        "small_more_than_large",
        "large_acyclic",
        "median_cycles_grow",
        "cycles_not_normal",
        "all_overcome",
    ]
    assert all(isinstance(c.to_dict()["numbers"], dict) for c in claims)


def test_cycles_not_normal_reports_the_small_sample_decisions_beside() -> None:
    jb = pd.DataFrame({"terrain": ["a", "a"], "m": [3, 6], "jb_h": [1, 0], "jb_h_small": [1, 1]})
    claim = cycles_not_normal(jb)
    assert claim.verdict == "does not hold"  # decided by scipy's test, as the issue asks
    assert claim.numbers["small_sample_rejected_normality"] == 2
    assert "as MATLAB's jbtest) h = 1 in 2 of 2" in claim.reason
