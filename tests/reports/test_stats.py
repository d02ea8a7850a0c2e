"""The reports' statistics (reports._stats), each against an independent computation: scipy.stats
called directly, numpy by hand, or a small case worked out by hand."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from reports import _stats as st

REPORTS = Path(st.__file__).parent


# --------------------------------------------------------------------------------------------
# The one policy for random numbers


def test_the_same_purpose_and_keys_give_the_same_stream() -> None:
    for purpose in (st.SUPPORT, st.CORRELATIONS, st.BINS, st.JB_TABLE):
        a = st.generator(purpose, 6, 2).integers(0, 1000, 50)
        b = st.generator(purpose, 6, 2).integers(0, 1000, 50)
        np.testing.assert_array_equal(a, b)


def test_different_purposes_and_keys_give_different_streams() -> None:
    purposes = [
        getattr(st, name) for name in st.__all__ if isinstance(getattr(st, name), st.Purpose)
    ]
    # claims, five of the complexity study, the JB table, two jitters, the regression bands
    assert len(purposes) == 10
    assert len({(p.seed, p.words) for p in purposes}) == len(purposes)  # no two share a stream
    streams = {p.name: tuple(st.generator(p, 6).integers(0, 1 << 30, 8)) for p in purposes}
    assert len(set(streams.values())) == len(purposes)
    by_key = {tuple(st.generator(st.SUPPORT, k).integers(0, 1 << 30, 8)) for k in range(20)}
    assert len(by_key) == 20
    # another seed is another stream; the purpose's own seed is the default
    split = st.generator(st.SPLIT).permutation(30)
    assert not np.array_equal(
        split, st.generator(st.SPLIT, seed=st.COMPLEXITY_SEED + 1).permutation(30)
    )
    np.testing.assert_array_equal(
        split, st.generator(st.SPLIT, seed=st.COMPLEXITY_SEED).permutation(30)
    )


def test_a_stream_is_the_seed_sequence_of_seed_words_and_keys() -> None:
    # the policy itself, as numpy defines it: SeedSequence([seed, *words, *keys])
    ours = st.generator(st.BINS, 9, 3).random(5)
    theirs = np.random.default_rng(
        np.random.SeedSequence([st.COMPLEXITY_SEED, *st.BINS.words, 9, 3])
    ).random(5)
    np.testing.assert_array_equal(ours, theirs)
    # a purpose without words and keys is numpy's integer seed
    np.testing.assert_array_equal(
        st.generator(st.JITTER_CENSORED).random(5),
        np.random.default_rng(st.JITTER_CENSORED.seed).random(5),
    )


def test_no_other_module_of_the_reports_makes_random_numbers_or_counts_resamples() -> None:
    pattern = re.compile(r"default_rng\(|SeedSequence\(|RandomState\(|^\s*RESAMPLES\s*=", re.M)
    offenders = [
        str(path.relative_to(REPORTS))
        for path in sorted(REPORTS.rglob("*.py"))
        if path.name != "_stats.py" and pattern.search(path.read_text(encoding="utf-8"))
    ]
    assert offenders == []


# --------------------------------------------------------------------------------------------
# Bootstrap draws


def test_draw_counts_sum_to_n_per_resample_and_count_each_draw() -> None:
    n, resamples = 11, 400
    drawn = st.draws(st.generator(st.SUPPORT, 1), n, resamples)
    assert drawn.shape == (resamples, n) and drawn.min() >= 0 and drawn.max() < n
    counts = st.draw_counts(drawn, n)
    assert counts.shape == (resamples, n)
    np.testing.assert_array_equal(counts.sum(axis=1), np.full(resamples, n))
    for row, d in zip(counts, drawn, strict=True):
        np.testing.assert_array_equal(row, np.bincount(d, minlength=n))


def test_percentile_tails_and_nan_percentiles_against_numpy() -> None:
    assert st.percentile_tails(0.95) == pytest.approx((2.5, 97.5))
    assert st.percentile_tails(0.5) == pytest.approx((25.0, 75.0))
    rng = np.random.default_rng(5)
    values = rng.normal(size=(301, 7))
    values[rng.random(values.shape) < 0.2] = np.nan
    values[:, 3] = np.nan  # a column without a finite value
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpy warns on the all-NaN column
        expected = np.nanpercentile(values, [2.5, 97.5], axis=0)
    for want, got in zip(expected, st.nan_percentiles(values, (2.5, 97.5)), strict=True):
        np.testing.assert_array_equal(got, want)


def test_bootstrap_mean_interval_is_the_percentiles_of_the_drawn_means() -> None:
    y = np.array([3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0])
    low, high = st.bootstrap_mean_interval(y, st.generator(st.BINS, 6, 0), 500, 0.9)
    picked = np.random.default_rng(np.random.SeedSequence([st.COMPLEXITY_SEED, 4, 6, 0]))
    means = [y[picked.integers(0, len(y), len(y))].mean() for _ in range(500)]  # one at a time
    assert (low, high) == pytest.approx(tuple(np.percentile(means, [5, 95])), abs=1e-12)
    assert low < y.mean() < high


# --------------------------------------------------------------------------------------------
# Ranks and rank correlations


def test_rankdata_by_hand() -> None:
    np.testing.assert_array_equal(st.rankdata([10, 30, 20, 20]), [1, 4, 2.5, 2.5])
    np.testing.assert_array_equal(st.rankdata([5, 5, 5]), [2, 2, 2])
    table = np.array([[3, 1, 2], [1, 1, 9]])
    np.testing.assert_array_equal(st.rankdata(table, axis=1), [[3, 1, 2], [1.5, 1.5, 3]])
    np.testing.assert_array_equal(st.rankdata(table, axis=0), [[2, 1.5, 1], [1, 1.5, 2]])


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


def test_spearman_against_scipy_and_pearson_of_ranks() -> None:
    rng = np.random.default_rng(7)
    for n in (3, 5, 20, 77):
        x = rng.integers(0, 6, n).astype(float)  # ties
        y = x + rng.normal(0, 2, n)
        if np.all(x == x[0]):
            continue
        got = st.spearman(x, y)
        expected = stats.spearmanr(x, y)
        assert (got["rho"], got["p"], got["n"]) == (expected.statistic, expected.pvalue, n)
        assert got["rho"] == pytest.approx(_pearson(stats.rankdata(x), stats.rankdata(y)))
    # by hand: one swapped pair of four, 1 - 6 * 2 / (4 * 15) = 0.8
    assert st.spearman([1, 2, 3, 4], [1, 3, 2, 4])["rho"] == pytest.approx(0.8)


def test_spearman_says_undefined_instead_of_a_number() -> None:
    assert st.spearman([1, 2], [2, 1]) == {
        "rho": None,
        "p": None,
        "n": 2,
        "note": "undefined: only 2 pair(s)",
    }
    assert st.spearman([1, 2, 3, 4], [7, 7, 7, 7])["note"] == "undefined: a variable is constant"
    # NaN pairs are dropped before counting
    assert st.spearman([1, 2, np.nan, 4], [1, 2, 3, np.nan])["n"] == 2


def test_bootstrap_mean_interval_of_one_value_is_that_value() -> None:
    assert st.bootstrap_mean_interval(np.array([4.5]), st.generator(st.BINS, 1, 1)) == (4.5, 4.5)


def test_rank_correlation_rows_is_spearmanr_of_each_row() -> None:
    rng = np.random.default_rng(5)
    x = [3, 6, 9, 12, 15]
    rows = np.vstack([rng.integers(0, 8, (200, 5)).astype(float), np.full((1, 5), 2.0)])
    got = st.rank_correlation_rows(rows, x)
    for row, rho in zip(rows[:-1], got[:-1], strict=True):
        if np.all(row == row[0]):
            assert np.isnan(rho)
        else:
            assert rho == pytest.approx(stats.spearmanr(row, x).statistic, abs=1e-12)
    assert np.isnan(got[-1])  # a constant row has no correlation
    # by hand: one swapped pair of five, 1 - 6 * 2 / (5 * 24) = 0.9
    assert st.rank_correlation_rows(np.array([[1.0, 3, 2, 4, 5]]), x)[0] == pytest.approx(0.9)


def test_spearman_matrix_and_rank_correlation_against_pearson_of_ranks() -> None:
    rng = np.random.default_rng(11)
    values = np.column_stack([rng.integers(0, 5, 40), rng.normal(size=40), rng.poisson(3, 40)])
    matrix = st.spearman_matrix(values.astype(float))
    ranks = [stats.rankdata(c) for c in values.T]
    for i in range(3):
        for j in range(3):
            assert matrix[i, j] == pytest.approx(_pearson(ranks[i], ranks[j]), abs=1e-12)
    a, b = values[:, 0].astype(float), values[:, 1]
    assert st.rank_correlation(a, b) == pytest.approx(stats.spearmanr(a, b).statistic)
    assert np.isnan(st.rank_correlation(a[:2], b[:2]))
    assert np.isnan(st.rank_correlation(np.ones(9), b[:9]))


def test_resampled_ranks_equal_ranking_each_drawn_sample() -> None:
    column = np.array([4.0, 1.0, 4.0, 2.0, 9.0])
    # by hand: a resample drawing value 0 twice and value 4 once ranks 4, 4, 9 as 1.5, 1.5, 3
    weights = np.array([[2.0, 0, 0, 0, 1], [1, 1, 1, 1, 1]])
    got = st.resampled_ranks(column, weights)
    assert got[0, 0] == 1.5 and got[0, 4] == 3.0
    np.testing.assert_array_equal(got[1], stats.rankdata(column))


def test_bootstrap_spearman_equals_spearman_of_each_expanded_resample() -> None:
    rng = np.random.default_rng(3)
    x = rng.integers(0, 4, (15, 2)).astype(float)
    y = (x[:, :1] + rng.normal(0, 1, (15, 1))).round()
    drawn = st.draws(st.generator(st.CORRELATIONS, 6), 15, 25)
    boot = st.bootstrap_spearman(x, y, st.draw_counts(drawn, 15))
    assert boot.shape == (25, 2, 1)
    for b, d in enumerate(drawn):
        for i in range(2):
            if np.all(x[d, i] == x[d[0], i]) or np.all(y[d, 0] == y[d[0], 0]):
                assert np.isnan(boot[b, i, 0])
                continue
            expected = stats.spearmanr(x[d, i], y[d, 0]).statistic
            assert boot[b, i, 0] == pytest.approx(expected, abs=1e-12)


# --------------------------------------------------------------------------------------------
# Model fits


def test_bootstrap_least_squares_replicates_are_fits_on_the_drawn_groups() -> None:
    rng = np.random.default_rng(2)
    groups = np.repeat(np.arange(8), 3)
    x = np.column_stack([np.ones(24), rng.integers(0, 6, 24), rng.integers(0, 3, 24)]).astype(float)
    y = x @ [5.0, 2.0, -1.0] + rng.normal(0, 0.5, 24)
    point, coef = st.bootstrap_least_squares(x, y, groups, st.generator(st.COSTS), 30)
    np.testing.assert_allclose(point, np.linalg.lstsq(x, y, rcond=None)[0], atol=1e-12)
    assert coef.shape == (30, 3)
    drawn = st.draws(st.generator(st.COSTS), 8, 30)  # the same stream draws the same groups
    for b in range(0, 30, 7):
        rows = np.concatenate([np.flatnonzero(groups == g) for g in drawn[b]])
        expected = np.linalg.lstsq(x[rows], y[rows], rcond=None)[0]
        np.testing.assert_allclose(coef[b], expected, atol=1e-8)


def test_split_terrains_is_disjoint_seeded_and_order_free() -> None:
    names = [f"t{i:02d}" for i in range(20)]
    train, test = st.split_terrains(names)
    assert sorted(train + test) == names and not set(train) & set(test)
    assert len(test) == round(st.TEST_SHARE * 20)
    assert st.split_terrains(list(reversed(names))) == (train, test)
    assert st.split_terrains(names, seed=st.COMPLEXITY_SEED + 1) != (train, test)
    assert st.split_terrains(["a"]) == (["a"], [])


def test_r2_by_hand() -> None:
    y = np.array([1.0, 2.0, 3.0, 4.0])
    # residuals 0.5, -0.5, 0, 0 over a total of 5: 1 - 0.5 / 5
    assert st.r2(y, np.array([0.5, 2.5, 3.0, 4.0])) == pytest.approx(0.9)
    assert st.r2(y, np.full(4, 2.5)) == 0.0
    assert np.isnan(st.r2(np.ones(3), np.ones(3)))


def test_ridge_without_penalty_is_least_squares_and_its_penalty_is_the_closed_form() -> None:
    rng = np.random.default_rng(9)
    x = rng.normal(size=(30, 3)) * [1.0, 10.0, 0.1]
    y = x @ [1.0, -0.2, 4.0] + rng.normal(0, 0.1, 30)
    design = np.column_stack([np.ones(30), x])
    ols = design @ np.linalg.lstsq(design, y, rcond=None)[0]
    np.testing.assert_allclose(st.predict(st.ridge(x, y, 0.0), x), ols, atol=1e-9)
    # penalised: (Z'Z + λ n I) b = Z'(y - ȳ) on columns standardized by hand
    z = (x - x.mean(axis=0)) / x.std(axis=0)
    b = np.linalg.solve(z.T @ z + 0.1 * 30 * np.eye(3), z.T @ (y - y.mean()))
    np.testing.assert_allclose(st.predict(st.ridge(x, y, 0.1), x), y.mean() + z @ b, atol=1e-9)
    # a constant column gets no weight
    flat = np.column_stack([x, np.full(30, 7.0)])
    np.testing.assert_allclose(st.predict(st.ridge(flat, y, 0.0), flat), ols, atol=1e-9)


def test_fit_ridge_chooses_the_penalty_with_the_least_grouped_cv_error() -> None:
    rng = np.random.default_rng(4)
    groups = np.repeat([f"g{i}" for i in range(10)], 4)
    x = rng.normal(size=(40, 2))
    y = x @ [3.0, -2.0]  # noise-free: the least penalty predicts best
    model, penalty = st.fit_ridge(x, y, groups)
    assert penalty == min(st.PENALTIES)
    np.testing.assert_allclose(st.predict(model, x), st.predict(st.ridge(x, y, penalty), x))
    # by hand: every penalty's error over the same folds, the least one chosen
    unique = np.unique(groups)
    fold_of = dict(zip(unique, st.generator(st.FOLDS).permutation(np.arange(10) % 5), strict=True))
    fold = np.array([fold_of[g] for g in groups])
    noisy = y + rng.normal(0, 3, 40)
    errors = []
    for p in st.PENALTIES:
        error = 0.0
        for f in range(5):
            fitted = st.ridge(x[fold != f], noisy[fold != f], p)
            error += float(np.sum((noisy[fold == f] - st.predict(fitted, x[fold == f])) ** 2))
        errors.append(error)
    assert st.fit_ridge(x, noisy, groups)[1] == st.PENALTIES[int(np.argmin(errors))]
    # fewer than 5 groups: no cross-validation, the first penalty
    assert st.fit_ridge(x[:12], y[:12], groups[:12])[1] == st.PENALTIES[0]


# --------------------------------------------------------------------------------------------
# The Kaplan–Meier median


def test_kaplan_meier_median_of_a_censored_sample_by_hand() -> None:
    # times 2, 3, 3+, 5, 8+, 9 (+: censored). S(2) = 5/6; at 3, 5 at risk, 1 event: 5/6 * 4/5 =
    # 2/3; at 5, 3 at risk (5, 8+, 9), 1 event: 2/3 * 2/3 = 4/9 <= 1/2: the median is 5
    times = [2, 3, 3, 5, 8, 9]
    censored = [False, False, True, False, True, False]
    assert st.kaplan_meier_median(times, censored) == 5.0
    # without censoring the survival reaches one half exactly at the second of four times
    assert st.kaplan_meier_median([4, 1, 3, 2], [False] * 4) == 2.0
    # two of five reach it, three censored later: S falls to 3/5 only
    assert st.kaplan_meier_median([10, 20, 100, 100, 100], [0, 0, 1, 1, 1]) is None
    assert st.kaplan_meier_median([7, 7], [True, True]) is None


def test_kaplan_meier_median_against_the_product_limit_by_hand() -> None:
    rng = np.random.default_rng(17)
    for _ in range(300):
        n = int(rng.integers(1, 12))
        t = rng.integers(1, 25, n).astype(float)
        c = rng.random(n) < rng.random()
        survival, expected = 1.0, None
        for value in np.unique(t[~c]):
            at_risk = int(np.sum(t >= value))
            events = int(np.sum((t == value) & ~c))
            survival *= 1 - events / at_risk
            if survival <= 0.5 + 1e-12:
                expected = float(value)
                break
        assert st.kaplan_meier_median(t, c) == expected


# --------------------------------------------------------------------------------------------
# Jarque–Bera


def test_jarque_bera_against_scipy_and_the_moments_by_hand() -> None:
    rng = np.random.default_rng(21)
    for x in (rng.lognormal(3, 1, 40), rng.integers(1, 500, 9).astype(float), rng.normal(size=200)):
        statistic, p = st.jarque_bera(x)
        expected = stats.jarque_bera(x)
        assert (statistic, p) == (expected.statistic, expected.pvalue)
        d = x - x.mean()
        skew = (d**3).mean() / (d**2).mean() ** 1.5
        kurtosis = (d**4).mean() / (d**2).mean() ** 2
        by_hand = len(x) / 6 * (skew**2 + (kurtosis - 3) ** 2 / 4)
        assert statistic == pytest.approx(by_hand, rel=1e-10)
        assert p == pytest.approx(np.exp(-by_hand / 2), rel=1e-8)  # chi-square(2) tail
        rows = np.stack([x, x[::-1] * 2 + 1])  # the statistic ignores order, scale and shift
        np.testing.assert_allclose(st.jb_statistics(rows), [by_hand, by_hand], rtol=1e-10)
        statistics, ps = st.jarque_bera_rows(rows)
        np.testing.assert_allclose(ps, np.exp(-statistics / 2), rtol=1e-10)  # chi-square(2)
        assert statistics[0] == expected.statistic and ps[0] == pytest.approx(expected.pvalue)
    assert np.isnan(st.jarque_bera_rows(np.ones((1, 6)))[0][0])  # a constant row: undefined


def test_small_sample_p_is_the_share_of_the_table_at_or_above_the_statistic() -> None:
    # (exceeding + 1) / (draws + 1): every draw is >= 0, none exceeds a huge statistic
    assert st.jb_small_sample_p(0.0, 10) == 1.0
    assert st.jb_small_sample_p(1e9, 10) == pytest.approx(1 / (st.MC_DRAWS + 1))
    table = st.jb_statistics(st.generator(st.JB_TABLE, 12).standard_normal((st.MC_DRAWS, 12)))
    for statistic in (0.8, 2.5, 6.0):
        exceed = int(np.sum(table >= statistic))
        assert st.jb_small_sample_p(statistic, 12) == (exceed + 1) / (st.MC_DRAWS + 1)
    assert (
        st.jb_small_sample_p(3.0, 2) is None and st.jb_small_sample_p(3.0, st.MC_MAX_N + 1) is None
    )
    assert st.jb_small_sample_p(float("nan"), 10) is None
