"""A report of hundreds of terrains: the fast paths give what the slow ones gave, and what the
claims bound (pairs, obstacles, reasons) follows its stated rule."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
import pytest

from reports import support
from reports._stats import SUPPORT, generator
from reports.claims import (
    all_obstacles_overcome,
    large_terrain_acyclic,
    small_reduce_more_than_large,
)
from reports.claims.walks import SHOWN_FAILURES
from reports.feet import Crossing

T1, T2 = "R1+L2+R3", "L1+R2+L3"


def tripods(m: int) -> str:
    return ",".join(([T1, T2] * m)[:m])


def random_runs(seed: int, terrains: int = 6, ms=(3, 6, 9), runs: int = 4) -> pd.DataFrame:
    """Runs whose distances often tie and whose terrain order usually, not always, holds."""
    rng = np.random.default_rng(seed)
    rows = []
    for t in range(terrains):
        for m in ms:
            for run in range(runs):
                distance = float(10 * m - 3 * t + rng.integers(-4, 5))
                rows.append({"terrain": f"t{t}", "m": m, "run": run, "distance": distance})
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------------------------
# The bootstrap's fast paths against the computations they replace


def old_resample_cells(runs: pd.DataFrame, resamples: int, stream: int):
    """resample_cells as it was: one scan of the runs per cell."""
    rng = generator(SUPPORT, stream)
    order = {name: i for i, name in enumerate(dict.fromkeys(runs["terrain"]))}
    keys = sorted(
        {(str(t), int(m)) for t, m in zip(runs["terrain"], runs["m"], strict=True)},
        key=lambda key: (order[key[0]], key[1]),
    )
    terrain = runs["terrain"].astype(str).to_numpy()
    m = runs["m"].astype(int).to_numpy()
    draws = []
    for name, actions in keys:
        positions = np.flatnonzero((terrain == name) & (m == actions))
        draws.append(positions[rng.integers(0, len(positions), (resamples, len(positions)))])
    return keys, draws


def old_best_rows(runs: pd.DataFrame, resamples: int, stream: int):
    """best_rows as it was: one cell at a time."""
    ranked = np.lexsort((runs["run"].to_numpy(), -runs["distance"].astype(float).to_numpy()))
    rank = np.empty(len(runs), dtype=np.int64)
    rank[ranked] = np.arange(len(runs))
    keys, draws = old_resample_cells(runs, resamples, stream)
    return keys, np.column_stack([ranked[rank[d].min(axis=1)] for d in draws])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_resampled_cells_and_best_draws_are_those_of_one_cell_at_a_time(seed: int) -> None:
    runs = random_runs(seed)
    # cells of different sizes: drop some runs
    runs = runs.drop(index=runs.index[::7]).sample(frac=1, random_state=seed)
    runs = runs.reset_index(drop=True)
    keys, draws = support.resample_cells(runs, 50, seed)
    old_keys, old_draws = old_resample_cells(runs, 50, seed)
    assert keys == old_keys
    assert all(np.array_equal(a, b) for a, b in zip(draws, old_draws, strict=True))
    assert {d.shape[1] for d in draws} != {4}  # the cells differ in size
    keys, best = support.best_rows(runs, 50, seed)
    old_keys, old_best = old_best_rows(runs, 50, seed)
    assert keys == old_keys and np.array_equal(best, old_best)


def no_farther_support_by_pair(
    runs: pd.DataFrame, pairs: Sequence[tuple[str, str]], resamples: int, stream: int
) -> float | None:
    """:func:`reports.support.no_farther_support` one pair at a time, as it was computed before
    the blocks: the reference they are tested against (slow for thousands of pairs)."""
    if runs.empty or resamples <= 0:
        return None
    runs = runs.reset_index(drop=True)
    keys, best = support.best_rows(runs, resamples, stream)
    distance = runs["distance"].astype(float).to_numpy()[best]
    column = {key: j for j, key in enumerate(keys)}
    holds = np.ones(resamples, dtype=bool)
    for near, far in pairs:
        shared = sorted({m for t, m in keys if t == near} & {m for t, m in keys if t == far})
        if not shared:
            return 0.0
        gap = np.column_stack(
            [distance[:, column[near, m]] - distance[:, column[far, m]] for m in shared]
        )
        holds &= (gap >= 0).all(axis=1) & (gap > 0).any(axis=1)
    return float(holds.mean())


@pytest.mark.parametrize("block", [1, 2, 3, 128])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_no_farther_support_in_blocks_is_that_of_one_pair_at_a_time(
    block: int, seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(support, "PAIR_BLOCK", block)
    runs = random_runs(seed)
    names = [f"t{t}" for t in range(6)]
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]
    found = {}
    for chosen in (pairs[:1], pairs[:3], pairs[::2], pairs):
        fast = support.no_farther_support(runs, chosen, 200, seed)
        slow = no_farther_support_by_pair(runs, chosen, 200, seed)
        assert fast == slow
        found[len(chosen)] = fast
    assert any(0 < v < 1 for v in found.values())  # the comparison was not trivial
    # a pair with no m in common: 0, as before
    other = pd.concat([runs, runs[runs.terrain == "t0"].assign(terrain="t9", m=12)])
    assert support.no_farther_support(other, [("t0", "t9")], 100, seed) == 0.0


# --------------------------------------------------------------------------------------------
# What the claims list in full, and what they count


def walks_frame() -> pd.DataFrame:
    rows = []
    for terrain in ("a", "b", "c"):
        for m in (3, 6):
            rows.append(
                {
                    "terrain": terrain,
                    "m": m,
                    "run": 0,
                    "distance": 12.0 * m,
                    "actions": tripods(m),
                    "small_left": 2,
                    "large_left": 0,
                    "small_right": 0,
                    "large_right": 0,
                    "impassable_left": 0,
                    "impassable_right": 0,
                    "violations": 0,
                }
            )
    frame = pd.DataFrame(rows)
    frame["crossings"] = [
        (
            Crossing("left", "small", ("x",), 5.0, 10.0, True, "L1", 20.0, 1),
            Crossing(
                "left",
                "small",
                ("y",),
                30.0,
                40.0,
                m == 6,
                "L1",
                36.0 if m == 3 else 50.0,
                2 if m == 6 else None,
            ),
        )
        for m in frame["m"]
    ]
    return frame


def test_claim_7_lists_every_obstacle_of_the_listed_terrains_only() -> None:
    frame = walks_frame()
    everything = all_obstacles_overcome(frame)
    assert everything == all_obstacles_overcome(frame, listed={"a", "b", "c"})
    assert "walks_listed_in_full" not in everything.numbers
    bounded = all_obstacles_overcome(frame, listed={"b"})
    assert (bounded.verdict, bounded.reason) == (everything.verdict, everything.reason)
    walks = {(w["terrain"], w["m"]): w for w in bounded.numbers["walks"]}
    assert len(walks) == 6  # every cell keeps its entry
    assert (
        walks["b", 3] == {w["terrain"]: w for w in everything.numbers["walks"] if w["m"] == 3}["b"]
    )
    assert [o["status"] for o in walks["b", 3]["obstacles"]] == ["crossed", "reached"]
    short = walks["a", 3]
    assert short["listed"] == "only reached"
    assert (short["obstacles_counted"], short["obstacles_crossed"]) == (2, 1)
    assert [o["ids"] for o in short["obstacles"]] == [["y"]]  # the one only reached
    assert walks["c", 6]["obstacles"] == [] and walks["c", 6]["obstacles_crossed"] == 2
    assert "2 terrains" in bounded.numbers["walks_listed_in_full"]
    assert "1 terrains (b)" in bounded.numbers["walks_listed_in_full"]
    # the counts of both readings agree
    assert bounded.numbers["obstacles_crossed"] == everything.numbers["obstacles_crossed"] == 9


def many_terrains(smalls: int, larges: int, small_farther: bool) -> tuple[pd.DataFrame, dict]:
    rows, kinds = [], {}
    for kind, count in (("small", smalls), ("large", larges)):
        for k in range(count):
            name = f"{kind}{k:02d}"
            kinds[name] = kind
            for m in (3, 6, 9):
                gap = (k + 1) if (kind == "small") == small_farther else 0
                rows.append(
                    {
                        "terrain": name,
                        "m": m,
                        "run": 0,
                        "distance": float(10 * m + gap),
                        "actions": tripods(m),
                        "small_left": 1 if kind == "small" else 0,
                        "small_right": 0,
                        "large_left": 1 if kind == "large" and m == 9 else 0,
                        "large_right": 0,
                    }
                )
    return pd.DataFrame(rows), kinds


def test_claim_3_lists_the_pairs_of_listed_terrains_and_counts_every_pair() -> None:
    best, kinds = many_terrains(12, 2, small_farther=True)
    full = small_reduce_more_than_large(best, kinds)
    assert full.verdict == "does not hold"
    assert len(full.numbers) == 24 and "all_pairs" not in full.numbers
    # the reason names SHOWN_FAILURES pairs and says how many more
    assert full.reason.count("walks farther than") == SHOWN_FAILURES
    assert full.reason.endswith(f"; and {24 - SHOWN_FAILURES} more pairs")
    bounded = small_reduce_more_than_large(best, kinds, listed={"small00", "large00", "large01"})
    assert (bounded.verdict, bounded.reason) == (full.verdict, full.reason)
    assert set(bounded.numbers) == {"small00 vs large00", "small00 vs large01", "all_pairs"}
    assert bounded.numbers["small00 vs large00"] == full.numbers["small00 vs large00"]
    counted = bounded.numbers["all_pairs"]
    assert (counted["pairs"], counted["pairs_listed"]) == (24, 2)
    assert counted["pairs_by_outcome"] == {
        "small_walks_farther": 24,
        "equal_at_every_m": 0,
        "no_shared_m": 0,
        "holds": 0,
    }
    # the largest reversals first: small11 is 12 mm farther than each large terrain
    assert list(counted["largest_reversals"])[:2] == ["small11 vs large00", "small11 vs large01"]
    assert len(counted["largest_reversals"]) == SHOWN_FAILURES
    # it holds: the reason still names at most SHOWN_FAILURES pairs
    best, kinds = many_terrains(12, 1, small_farther=False)
    holds = small_reduce_more_than_large(best, kinds, listed=set())
    assert holds.verdict == "holds"
    assert holds.reason.count("never farther") == SHOWN_FAILURES
    assert holds.numbers["all_pairs"]["pairs_by_outcome"]["holds"] == 12


def test_claim_4_names_at_most_shown_failures_cyclic_gaits() -> None:
    best, kinds = many_terrains(0, 12, small_farther=False)
    claim = large_terrain_acyclic(best, kinds)
    assert claim.verdict == "does not hold"
    assert claim.reason.count("(cyclic (period 2))") == SHOWN_FAILURES
    assert claim.reason.endswith(", and 2 more (numbers: gait_by_m)")
    terrains = [v for k, v in claim.numbers.items() if k in kinds]  # not the readings' notes
    assert all(v["m_with_large_obstacles_overcome"] == [9] for v in terrains)
