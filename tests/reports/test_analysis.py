"""The report's statistics against independent computations."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from reports._stats import spearman
from reports.analysis import best_runs, cycle_stats, gait, swing_sets, terrain_kind


def _jarque_bera_by_hand(x: np.ndarray) -> tuple[float, float]:
    n = len(x)
    d = x - x.mean()
    m2, m3, m4 = (d**2).mean(), (d**3).mean(), (d**4).mean()
    skew, kurt = m3 / m2**1.5, m4 / m2**2
    jb = n / 6 * (skew**2 + (kurt - 3) ** 2 / 4)
    return jb, math.exp(-jb / 2)  # chi-square with 2 dof: survival function exp(-x/2)


def test_jarque_bera_and_h_at_5_percent() -> None:
    skewed = np.array([3, 12, 45, 59, 60, 70, 80, 150, 900, 2037], dtype=float)
    stats = cycle_stats(skewed)
    jb, p = _jarque_bera_by_hand(skewed)
    assert stats.jb_statistic == pytest.approx(jb, rel=1e-12)
    assert stats.jb_p == pytest.approx(p, rel=1e-12)
    assert stats.jb_h == int(p < 0.05) == 1
    flat = np.array([10, 11, 12, 13, 14, 15, 16, 17, 18, 19], dtype=float)
    stats = cycle_stats(flat)
    assert stats.jb_h == 0 and stats.jb_p == pytest.approx(_jarque_bera_by_hand(flat)[1])


def test_quartiles_are_matlabs() -> None:
    # MATLAB prctile/quantile: sorted x_i sits at p = (i - 0.5) / n, linear in between.
    # n = 10: Q1 at p = 0.25 -> i = 3 exactly; median between x_5 and x_6; Q3 -> i = 8.
    x = [7, 1, 9, 3, 5, 2, 8, 4, 10, 6]
    stats = cycle_stats(x)
    assert (stats.min, stats.max, stats.q1, stats.median, stats.q3) == (1, 10, 3, 5.5, 8)
    # n = 4: Q1 at position 1.5 -> halfway between x_1 and x_2
    assert cycle_stats([10, 20, 30, 40]).q1 == 15


@pytest.mark.parametrize(
    ("values", "note"),
    [
        ([42] * 10, "undefined: all 10 values are equal"),
        ([1, 2], "undefined: only 2 value(s)"),
        ([], "no values"),
    ],
)
def test_degenerate_samples_are_undefined_not_a_crash(values, note) -> None:
    stats = cycle_stats(values)
    assert (stats.jb_statistic, stats.jb_p, stats.jb_h) == (None, None, None)
    assert stats.jb_note == note
    if values:
        assert stats.median == np.median(values)


def test_missing_cycles_are_ignored() -> None:
    assert cycle_stats(pd.array([5, pd.NA, 7], dtype="Int64")).n == 2


def test_spearman_matches_ranks_and_reports_constant_input() -> None:
    x, y = [1, 2, 3, 4, 5], [5, 6, 7, 8, 7]
    # ranks of y: 1, 2, 3.5, 5, 3.5 -> Pearson correlation of ranks
    ry = np.array([1, 2, 3.5, 5, 3.5])
    expected = np.corrcoef(np.arange(1, 6), ry)[0, 1]
    assert spearman(x, y)["rho"] == pytest.approx(expected)
    assert spearman(x, [3, 3, 3, 3, 3]) == {
        "rho": None,
        "p": None,
        "n": 5,
        "note": "undefined: a variable is constant",
    }
    assert spearman([1, 2], [2, 1])["note"] == "undefined: only 2 pair(s)"


T1, T2 = "R1+L2+R3", "L1+R2+L3"  # the two tripods, A and B


@pytest.mark.parametrize(
    ("actions", "verdict", "period", "start_up"),
    [
        # the example: 1.5 periods of a period-6 pattern is not a cycle
        (f"{T1},{T2},{T1},{T2},R1+L2,L1+R3,{T1},{T2},{T1}", "acyclic", None, None),
        (f"{T1},{T2},{T1},{T2}", "cyclic (period 2)", 2, 0),  # exactly two full periods
        (f"{T1},{T2},{T1},{T2},{T1}", "cyclic (period 2)", 2, 0),  # tail: a prefix of A, B
        (",".join([T1, T2] * 7 + [T1]), "cyclic (period 2)", 2, 0),
        (f"R1,{T1},{T2},{T1},{T2}", "cyclic (period 2 after 1 start-up action)", 2, 1),
        (f"R1,{T1},{T2},{T1}", "acyclic", None, None),  # 1.5 periods after the start-up
        (f"R1,L2,{T1},{T2},{T1},{T2}", "acyclic", None, None),  # two start-up actions
        (f"{T1},{T2},{T1}", "too short to tell (3 actions)", None, None),  # the flat m = 3
        ("R1,R1,R1", "cyclic (period 1)", 1, 0),  # one action repeated: two periods are 2
        ("R1,L2,R3,R1,L2,R3", "cyclic (period 3)", 3, 0),
        ("R1,L2,R3,R1,L2", "acyclic", None, None),  # period 3 needs 6 actions
        ("R1,L2,R3,L1", "acyclic", None, None),
        (f"{T1},{T2},R1,L1,{T2},R2", "acyclic", None, None),
        (f"{T1}", "too short to tell (1 actions)", None, None),
        ("", "too short to tell (0 actions)", None, None),
    ],
)
def test_the_cyclic_rule_on_hand_written_gaits(actions, verdict, period, start_up) -> None:
    g = gait(actions)
    assert g.verdict == verdict
    assert (g.period, g.start_up) == (period, start_up)
    assert g.cyclic == verdict.startswith("cyclic")


def test_cycles_to_the_optimum_with_censoring() -> None:
    from reports.analysis import cycles_to_optimum, optimum_cycle_stats

    # a cell of 6 runs, optimum 64: runs 0, 2, 3 and 5 walked it; 1 and 4 stopped at 61
    runs = pd.DataFrame(
        {
            "distance": [64.0, 61.0, 64.0, 64.0, 61.0, 64.0],
            "optimal_distance": [64.0] * 6,
            "cycles_to_max": [300, 12, 80, 1500, 9, 41],
            "cycles": [2500] * 6,
        }
    )
    out = cycles_to_optimum(runs)
    assert list(out["reached_optimum"]) == [True, False, True, True, False, True]
    assert list(out["cycles_to_optimum"]) == [300.0, None, 80.0, 1500.0, None, 41.0]
    assert list(out["censored_at"]) == [None, 2500.0, None, None, 2500.0, None]
    stats = optimum_cycle_stats(out["cycles_to_optimum"], out["censored_at"])
    assert (stats.n, stats.reached, stats.censored) == (6, 4, 2)
    # sorted with the censored runs last: 41, 80, 300, 1500, >2500, >2500. MATLAB's quartiles sit
    # at positions n*p + 0.5: Q1 = 1.5+0.5 = 2 -> 80; median 3.5 -> (300 + 1500) / 2 = 900;
    # Q3 = 5 -> a censored run: a lower bound, 2500 (as is the maximum)
    assert (stats.min, stats.q1, stats.median) == (41.0, 80.0, 900.0)
    assert (stats.q3, stats.max) == (2500.0, 2500.0)
    assert stats.lower_bounds == ("q3", "max")
    # more than half censored: the median itself is only bounded
    half = optimum_cycle_stats([5.0, None, None, None], [None, 2500.0, 2500.0, 2500.0])
    assert "median" in half.lower_bounds and half.median == 2500.0
    # no optimum known: nothing reached, nothing censored
    unknown = cycles_to_optimum(runs.assign(optimal_distance=float("nan")))
    assert unknown["reached_optimum"].isna().all() and unknown["censored_at"].isna().all()


def test_swing_sets_read_the_plan_syntax() -> None:
    assert swing_sets("R1+L2,-,L3") == (frozenset({"R1", "L2"}), frozenset(), frozenset({"L3"}))


def test_best_run_is_the_farthest_and_ties_take_the_lowest_run() -> None:
    frame = pd.DataFrame(
        {
            "terrain": ["b", "b", "b", "a", "a"],
            "evaluator": ["q", "q", "q", "q", "x"],
            "m": [3, 3, 3, 3, 3],
            "run": [0, 1, 2, 0, 0],
            "distance": [10.0, 12.0, 12.0, 5.0, 99.0],
        }
    )
    best = best_runs(frame, "q")
    assert list(zip(best["terrain"], best["run"], best["distance"], strict=True)) == [
        ("b", 1, 12.0),
        ("a", 0, 5.0),
    ]


@pytest.mark.parametrize(
    ("counts", "kind"),
    [
        ({}, "flat"),
        ({"small_left": 2}, "small"),
        ({"small_left": 2, "large_right": 1}, "large"),
        ({"impassable_left": 1, "small_left": 3}, "impassable"),
    ],
)
def test_terrain_kind(counts, kind) -> None:
    assert terrain_kind(counts) == kind


@pytest.mark.parametrize(
    ("records", "category"),
    [
        ([], "off the path"),
        ([{"side": "left", "class": "small"}], "small, left"),
        ([{"side": "right", "class": "large"}], "large, right"),
        (
            [{"side": "left", "class": "small"}, {"side": "right", "class": "large"}],
            "large, both sides",
        ),
        ([{"side": "left", "class": "small"}, {"side": "left", "class": "large"}], "large, left"),
        ([{"side": "right", "class": "impassable"}], "impassable"),
    ],
)
def test_obstacle_colour_category_by_class_and_side(records, category) -> None:
    from reports.figures import CATEGORY_COLOURS, obstacle_category

    assert obstacle_category({"records": records}) == category
    assert category in CATEGORY_COLOURS


def test_small_sample_jarque_bera_against_an_independent_simulation() -> None:
    from scipy import stats as sps

    from reports._stats import jb_small_sample_p

    # 4000 samples of 10 normal values, tested by scipy itself with another generator
    rng = np.random.default_rng(12345)
    draws = np.array([sps.jarque_bera(rng.standard_normal(10)).statistic for _ in range(4000)])
    critical = float(np.quantile(draws, 0.95))
    assert 2.2 < critical < 2.8  # far below chi-square(2)'s 5.99: the asymptotic test under-rejects
    assert jb_small_sample_p(critical, 10) == pytest.approx(0.05, abs=0.012)
    assert jb_small_sample_p(5.99, 10) < 0.05 / 2
    # monotone in the statistic, None where no small-sample table applies
    ps = [jb_small_sample_p(x, 10) for x in (0.5, 1.0, 2.0, 4.0, 8.0)]
    assert ps == sorted(ps, reverse=True)
    assert jb_small_sample_p(3.0, 2) is None and jb_small_sample_p(3.0, 10_000) is None


def test_cycle_stats_carry_both_jarque_bera_decisions() -> None:
    # a sample the asymptotic test keeps and the small-sample test rejects
    x = np.array([1, 2, 2, 3, 3, 3, 4, 4, 9, 12], dtype=float)
    stats = cycle_stats(x)
    assert stats.jb_h == 0 and stats.jb_p > 0.05
    assert stats.jb_h_small == 1 and stats.jb_p_small < 0.05


def test_the_reports_tests_are_scipys_bit_for_bit() -> None:
    """The Jarque-Bera test, Spearman's rho and average ranks of the report (reports._stats)
    are scipy.stats': the same numbers to the last bit, on cycle counts with ties, on skewed
    samples and on few distinct values."""
    import warnings

    from scipy import stats

    from reports._stats import jarque_bera, rankdata

    rng = np.random.default_rng(20240)
    checked = 0
    for i in range(600):
        n = int(rng.integers(3, 150))
        x = [
            rng.integers(1, 2500, n).astype(float),
            rng.lognormal(4, 1.2, n),
            rng.integers(1, 4, n).astype(float),
        ][i % 3]
        y = rng.integers(0, 7, n).astype(float)
        if np.all(x == x[0]) or np.all(y == y[0]):
            continue
        expected = stats.jarque_bera(x)
        assert jarque_bera(x) == (expected.statistic, expected.pvalue)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rho = stats.spearmanr(x, y)
        got = spearman(x, y)
        assert (got["rho"], got["p"]) == (rho.statistic, rho.pvalue)
        assert np.array_equal(rankdata(x), stats.rankdata(x))
        table = rng.integers(0, 5, (6, n)).astype(float)
        assert np.array_equal(rankdata(table, axis=1), stats.rankdata(table, axis=1))
        assert np.array_equal(rankdata(table, axis=0), stats.rankdata(table, axis=0))
        checked += 1
    assert checked > 500
