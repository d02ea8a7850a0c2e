"""The complexity study read as a referee would (issue 19 item 6): every correlation cell with a
multiplicity-adjusted p, held-out R² over repeated splits, the best measure chosen on training
terrains only, and the generator's dependence -- on constructed data with known answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from reports import complexity as cx


def _frame(n: int = 40, seed: int = 0) -> pd.DataFrame:
    """Terrains t000... at m = 6 and 9 with two measures: ``signal`` drives ``outcome``,
    ``noise`` does not."""
    rng = np.random.default_rng(seed)
    rows = []
    for t in range(n):
        for m in (6, 9):
            signal, noise = rng.uniform(), rng.uniform()
            rows.append(
                {
                    "terrain": f"t{t:03d}",
                    "m": m,
                    "signal": signal,
                    "noise": noise,
                    "outcome": 3 * signal + 0.1 * m + rng.normal(0, 0.2),
                }
            )
    return pd.DataFrame(rows)


def _bh(p: np.ndarray) -> np.ndarray:
    """Benjamini–Hochberg by hand: p_(i) * N / i, made monotone from the largest down."""
    order = np.argsort(p)
    scaled = p[order] * len(p) / np.arange(1, len(p) + 1)
    monotone = np.minimum.accumulate(scaled[::-1])[::-1]
    out = np.empty_like(p)
    out[order] = np.minimum(monotone, 1.0)
    return out


def test_every_correlation_cell_has_spearmans_p_and_the_bh_adjusted_p() -> None:
    frame = _frame()
    table = cx.correlations(frame, ["signal", "noise"], ["outcome"], resamples=0)
    assert len(table) == 4 and table["p_adjusted"].notna().all()
    for row in table.itertuples():
        part = frame[frame["m"] == row.m]
        expected = stats.spearmanr(part[row.measure], part["outcome"])
        assert row.rho == pytest.approx(expected.statistic)
        assert row.p == pytest.approx(expected.pvalue, rel=1e-9, abs=1e-300)
    assert table["p_adjusted"].to_numpy() == pytest.approx(_bh(table["p"].to_numpy()))
    assert (table["p_adjusted"] >= table["p"] - 1e-15).all()


def test_an_undefined_cell_gets_no_p_and_does_not_count_in_the_adjustment() -> None:
    table = pd.DataFrame({"rho": [0.5, np.nan, 0.2], "n": [30, 30, 30]})
    out = cx.with_p_values(table)
    assert np.isnan(out["p"][1]) and np.isnan(out["p_adjusted"][1])
    defined = out["p"].to_numpy()[[0, 2]]
    assert out["p_adjusted"].to_numpy()[[0, 2]] == pytest.approx(_bh(defined))


def test_heldout_r2_over_repeated_splits() -> None:
    frame = _frame(n=40)
    (found,) = cx.heldout_r2(frame, ["signal", "noise"], ["outcome"], splits=8)
    assert found["outcome"] == "outcome" and found["splits"] == 8
    assert found["low"] <= found["r2"] <= found["high"]
    # the outcome is 3 * signal + noise of sd 0.2 (signal's sd 0.29): R² about 0.85 everywhere
    assert found["low"] > 0.7 and found["high"] < 0.97
    # the splits differ: not one split repeated
    assert found["high"] > found["low"]
    assert cx.heldout_r2(frame, ["signal", "noise"], ["outcome"], splits=8) == [found]


def test_the_best_measure_is_chosen_on_the_training_terrains_only() -> None:
    # "leak" tracks the outcome on the test terrains only, "signal" on the training ones only:
    # chosen on every terrain "leak" could win; on the training terrains "signal" must
    frame = _frame(n=40)
    train = [f"t{t:03d}" for t in range(10)]  # 10 training terrains, 30 test ones
    on_train = frame["terrain"].isin(train)
    frame["leak"] = np.where(on_train, np.random.default_rng(1).uniform(size=len(frame)), 0.0)
    frame.loc[~on_train, "leak"] = frame.loc[~on_train, "outcome"] * 10
    frame.loc[~on_train, "signal"] = np.random.default_rng(2).uniform(size=(~on_train).sum())
    everywhere = cx.correlations(frame, ["signal", "leak"], ["outcome"], resamples=0)
    strength = everywhere.assign(a=everywhere["rho"].abs()).groupby("measure")["a"].mean()
    assert strength.idxmax() == "leak"  # what choosing on every terrain would pick
    chosen = cx.chosen_on_training(frame, ["signal", "leak"], ["outcome"], train)
    assert chosen["outcome"]["measure"] == "signal"
    assert chosen["outcome"]["rho_train"] > 0.8 and abs(chosen["outcome"]["rho_test"]) < 0.5


def test_the_generators_dependence_is_stated() -> None:
    frame = pd.DataFrame(
        {
            "terrain": ["crowded-0001", "crowded-0002", "small-0001", "small-0002"],
            "m": [6, 6, 6, 6],
            "small": [10, 12, 3, 5],
            "large": [2, 3, 0, 0],
        }
    )
    found = cx.generator_dependence(frame)
    # small and large rise together across the sets (scipy computes the same rho independently)
    expected = stats.spearmanr(frame["small"], frame["large"]).statistic
    assert found["rho_small_large"] == pytest.approx(expected)
    assert found["sets"]["crowded"] == {"terrains": 2, "small": [10, 12], "large": [2, 3]}
    assert found["sets"]["small"]["large"] == [0, 0]
