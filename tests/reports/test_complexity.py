"""The complexity study's answer: outcomes, censoring, correlations, held-out models, verdicts."""

from __future__ import annotations

import json
import types
import warnings

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from reports import _stats as st
from reports import complexity as cx
from reports import expectations as ex
from reports import heldout
from reports.figures import complexity_study_figure
from terrainkit.complexity import MEASURES

RESAMPLES = 300  # enough for the intervals' signs, quick in tests


def synthetic(
    n_terrains: int = 60,
    ms: tuple[int, ...] = (6, 9, 12),
    small_cost: float = 2.0,
    large_cost: float = 0.5,
    noise: float = 0.5,
    seed: int = 0,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """results.csv and complexity.csv of a study where the optimum's deficit is
    ``small_cost * small + large_cost * large + noise`` and the learner hits it 60 % of the time."""
    rng = np.random.default_rng(seed)
    complexity, results = [], []
    for t in range(n_terrains):
        name = f"gen-{t:03d}"
        density_small, density_large = rng.uniform(0, 0.1), rng.uniform(0, 0.05)
        for m in ms:
            flat = 12.0 * m
            sl, sr = rng.poisson(density_small * flat, 2)
            ll, lr = rng.poisson(density_large * flat, 2)
            small, large = int(sl + sr), int(ll + lr)
            row = {"terrain": name, "m": m, "section": flat + 92, "flat_distance": flat}
            row |= {x.name: float(rng.uniform()) for x in MEASURES}  # noise measures
            row |= {"small_left": sl, "small_right": sr, "large_left": ll, "large_right": lr}
            row |= {"small": small, "large": large, "obstacles": small + large}
            complexity.append(row)
            deficit = small_cost * small + large_cost * large + rng.normal(0, noise)
            optimum = max(0.0, flat - deficit)
            base = {"terrain": name, "m": m, "optimal_distance": optimum, "cycles": 500}
            results.append(
                base
                | {"evaluator": "optimal", "run": 0, "distance": optimum, "cycles_to_max": None}
                | {"advances": ""}
            )
            for run in range(5):
                hit = rng.uniform() < 0.6
                stalled = int(rng.integers(0, 1 + small // 2))
                results.append(
                    base
                    | {"evaluator": "qlearning", "run": run}
                    | {"distance": optimum if hit else optimum - rng.uniform(1, 10)}
                    | {"cycles_to_max": float(rng.integers(10, 500))}
                    | {"advances": ",".join(["1.0"] * (m - stalled) + ["0.0"] * stalled)}
                )
    return pd.DataFrame(results), pd.DataFrame(complexity)


def _study(**kwargs) -> types.SimpleNamespace:
    results, complexity = synthetic(**kwargs)
    return types.SimpleNamespace(results=results, complexity=complexity, folder=".")


# --------------------------------------------------------------------------------------------
# Censoring and outcomes on hand-made runs


def test_kaplan_meier_median_by_hand() -> None:
    # 3 of 5 reach at 10, 20, 40; S = 4/5, then 4/5 * 3/4 = 0.6, then 0.6 * 2/3 = 0.4 -> 40
    assert st.kaplan_meier_median([10, 40, 20, 100, 100], [0, 0, 0, 1, 1]) == 40.0
    # one censored early (at 5): S(10) = 1 - 1/3, S(20) = 2/3 * 1/2 = 1/3 -> 20
    assert st.kaplan_meier_median([5, 10, 20, 30], [1, 0, 0, 0]) == 20.0
    # 2 of 5 reached: the survival never falls to one half
    assert st.kaplan_meier_median([10, 20, 100, 100, 100], [0, 0, 1, 1, 1]) is None
    assert st.kaplan_meier_median([100, 100], [1, 1]) is None


def test_outcomes_of_hand_made_runs() -> None:
    complexity = pd.DataFrame(
        {"terrain": ["a", "b"], "m": [6, 6], "section": [164, 164], "flat_distance": [72, 72]}
    )
    runs = []
    for terrain, optimum, distances, cycles in (
        ("a", 60.0, [60, 60, 55, 50, 60], [10, 40, 5, 7, 20]),
        ("b", 50.0, [50, 40, 40, 45, 30], [30, 8, 9, 3, 2]),
    ):
        for run, (d, c) in enumerate(zip(distances, cycles, strict=True)):
            runs.append(
                {"terrain": terrain, "m": 6, "evaluator": "qlearning", "run": run}
                | {"distance": float(d), "optimal_distance": optimum, "cycles_to_max": c}
                | {"cycles": 100, "advances": "12.0,0.0,12.0" if run == 0 else "0.0"}
            )
    out = cx.outcomes(pd.DataFrame(runs), complexity, "qlearning").set_index("terrain")
    a, b = out.loc["a"], out.loc["b"]
    assert (a["deficit"], a["gap_median"], a["gap_best"]) == (12.0, 0.0, 0.0)
    assert (a["runs_at_optimum"], a["share_at_optimum"], a["cycles_to_max"]) == (3, 0.6, 10.0)
    assert a["cycles_to_optimum"] == 40.0 and not a["cycles_to_optimum_censored"]
    assert a["advancing_actions"] == 2.0  # the best run is run 0 (ties: the lowest run)
    assert (b["deficit"], b["gap_median"], b["gap_best"]) == (22.0, 10.0, 0.0)
    # one of five reached the optimum: censored, entered at the cycles budget
    assert b["cycles_to_optimum_censored"] and b["cycles_to_optimum"] == 100.0
    assert b["share_at_optimum"] == 0.2


def test_without_a_learner_only_the_deficit() -> None:
    results, complexity = synthetic(n_terrains=4)
    out = cx.outcomes(results[results["evaluator"] == "optimal"], complexity, None)
    assert out["deficit"].notna().all() and out["gap_median"].isna().all()


# --------------------------------------------------------------------------------------------
# Correlations


def test_resampled_ranks_are_the_ranks_of_the_drawn_sample() -> None:
    rng = np.random.default_rng(3)
    column = rng.integers(0, 5, 12).astype(float)  # many ties
    draws = rng.integers(0, 12, (20, 12))
    weights = np.stack([np.bincount(d, minlength=12) for d in draws]).astype(float)
    ranks = st.resampled_ranks(column, weights)
    for d, r in zip(draws, ranks, strict=True):
        expected = stats.rankdata(column[d])
        np.testing.assert_allclose(r[d], expected)


def test_bootstrap_correlations_match_one_by_one() -> None:
    rng = np.random.default_rng(4)
    x, y = rng.normal(size=(15, 2)), rng.normal(size=(15, 1))
    draws = rng.integers(0, 15, (10, 15))
    weights = np.stack([np.bincount(d, minlength=15) for d in draws]).astype(float)
    boot = st.bootstrap_spearman(x, y, weights)
    for b, d in enumerate(draws):
        for i in range(2):
            expected = stats.spearmanr(x[d, i], y[d, 0]).statistic
            assert boot[b, i, 0] == pytest.approx(expected, abs=1e-12)


def test_batched_percentiles_equal_nanpercentile_bit_for_bit() -> None:
    rng = np.random.default_rng(5)
    for trial in range(50):
        values = rng.normal(size=(int(rng.integers(1, 40)), 3, 2))
        values[rng.uniform(size=values.shape) < rng.uniform(0, 0.9)] = np.nan
        values[:, 0, 0] = np.nan if trial % 3 == 0 else 0.25  # all NaN / constant
        with warnings.catch_warnings():  # all-NaN columns warn
            warnings.simplefilter("ignore", RuntimeWarning)
            expected = np.nanpercentile(values, [2.5, 97.5], axis=0)
        for want, got in zip(expected, st.nan_percentiles(values, (2.5, 97.5)), strict=True):
            assert np.array_equal(want, got, equal_nan=True)


def test_draw_counts_are_the_bincount_of_each_resample() -> None:
    draws = np.random.default_rng(6).integers(0, 9, (40, 9))
    expected = np.stack([np.bincount(d, minlength=9) for d in draws]).astype(float)
    np.testing.assert_array_equal(st.draw_counts(draws, 9), expected)


def test_correlations_have_the_known_sign_and_are_deterministic() -> None:
    study = _study()
    frame = cx.outcomes(study.results, study.complexity, "qlearning")
    names = ["small", "large_share"]
    table = cx.correlations(frame, names, ["deficit", "best_distance"], RESAMPLES)
    again = cx.correlations(frame, names, ["deficit", "best_distance"], RESAMPLES)
    pd.testing.assert_frame_equal(table, again)
    at = table.set_index(["outcome", "measure", "m"])
    for m in (6, 9, 12):
        deficit = at.loc[("deficit", "small", m)]
        assert deficit["low"] > 0.5 and deficit["low"] <= deficit["rho"] <= deficit["high"]
        assert at.loc[("best_distance", "small", m)]["high"] < 0
        noise = at.loc[("deficit", "large_share", m)]  # a uniform random measure
        assert noise["low"] < 0 < noise["high"]
    # per m, not pooled: the growth of the deficit with m does not enter
    assert set(table["m"]) == {6, 9, 12}


def test_a_constant_measure_is_undefined() -> None:
    study = _study(n_terrains=10)
    frame = cx.outcomes(study.results, study.complexity, "qlearning").assign(flat=1.0)
    table = cx.correlations(frame, ["flat"], ["deficit"], 50)
    assert table["rho"].isna().all() and table["low"].isna().all()


# --------------------------------------------------------------------------------------------
# Held-out models


def test_split_by_terrain_is_disjoint_and_deterministic() -> None:
    names = [f"t{i}" for i in range(50)]
    train, test = st.split_terrains(names)
    assert set(train).isdisjoint(test) and set(train) | set(test) == set(names)
    assert len(test) == 15
    assert st.split_terrains(list(reversed(names))) == (train, test)  # order does not matter
    assert st.split_terrains(names, seed=st.COMPLEXITY_SEED + 1) != (train, test)
    assert st.split_terrains(["a", "b"]) in ((["a"], ["b"]), (["b"], ["a"]))


def test_held_out_models_score_on_unseen_terrains() -> None:
    study = _study()
    frame = cx.outcomes(study.results, study.complexity, "qlearning")
    measures = [x.name for x in MEASURES]
    result = cx.held_out_models(frame, measures, ["deficit", "gap_median"])
    assert set(result["train"]).isdisjoint(result["test"])
    test_rows = frame["terrain"].isin(result["test"]).sum()
    deficit = next(m for m in result["models"] if m["outcome"] == "deficit")
    assert deficit["test_rows"] == test_rows
    assert deficit["train_rows"] == len(frame) - test_rows
    # the deficit is a linear function of small and large: predicted well on unseen terrains
    assert deficit["r2"] > 0.95 and deficit["rho"] > 0.95
    assert deficit["r2"] > deficit["r2_m_only"]
    assert deficit["single"][0]["measure"] in {"small", "small_left", "small_right", "obstacles"}
    gap = next(m for m in result["models"] if m["outcome"] == "gap_median")
    assert gap["r2"] < 0.3  # noise: nothing to predict
    again = cx.held_out_models(frame, measures, ["deficit", "gap_median"])
    assert json.dumps(again) == json.dumps(result)  # deterministic under the seed


def test_no_test_terrain_reaches_a_fit(monkeypatch) -> None:
    # Every row's deficit is unique: each fit (the cross-validated penalty's folds included)
    # must see only training terrains' values, and the scores only test terrains' rows.
    study = _study(n_terrains=30)
    frame = cx.outcomes(study.results, study.complexity, "qlearning")
    frame["deficit"] = np.arange(len(frame), dtype=float) + frame["deficit"]
    train, test = st.split_terrains(frame["terrain"])
    values_of = {name: set(part["deficit"]) for name, part in frame.groupby("terrain", sort=False)}
    train_values = set().union(*(values_of[t] for t in train))
    test_values = set().union(*(values_of[t] for t in test))
    fitted, scored = [], []
    ridge, r2 = st.ridge, st.r2
    for module in (heldout, st):  # the held-out models and the folds of st.fit_ridge
        monkeypatch.setattr(
            module, "ridge", lambda x, y, p: fitted.append(set(y)) or ridge(x, y, p)
        )
    monkeypatch.setattr(heldout, "r2", lambda y, f: scored.append(set(y)) or r2(y, f))
    result = cx.held_out_models(frame, ["small", "large"], ["deficit"])
    assert (result["train"], result["test"]) == (train, test)
    assert fitted and all(values <= train_values for values in fitted)
    assert scored and all(values == test_values for values in scored)


# --------------------------------------------------------------------------------------------
# Verdicts


def _table(rows: dict[str, list[tuple[float, float, float]]]) -> pd.DataFrame:
    """A correlation table of obstacles with each outcome: (rho, low, high) at m = 6, 9, ..."""
    return pd.DataFrame(
        [
            {"outcome": o, "measure": "obstacles", "m": 6 + 3 * i, "rho": r, "low": lo, "high": hi}
            for o, cells in rows.items()
            for i, (r, lo, hi) in enumerate(cells)
        ]
    )


@pytest.mark.parametrize(
    ("cells", "expected"),
    [
        ([(-0.6, -0.8, -0.3), (-0.5, -0.7, -0.05)], "holds"),  # every interval below 0
        ([(-0.6, -0.8, -0.3), (-0.05, -0.09, 0.2)], "does not hold"),  # m = 9 rules out -0.1
        ([(-0.6, -0.8, -0.3), (0.4, 0.2, 0.6)], "does not hold"),  # an increase
        ([(-0.6, -0.8, -0.3), (-0.2, -0.5, 0.1)], "cannot tell"),  # includes 0, not -0.1 ruled out
        ([(-0.6, -0.8, -0.3), (np.nan, np.nan, np.nan)], "cannot tell"),  # constant at m = 9
    ],
)
def test_decrease_verdict_on_constructed_intervals(cells, expected) -> None:
    verdict = ex._decrease_verdict(_table({"best_distance": cells}), "best_distance", "distance")
    assert verdict["verdict"] == expected
    assert sorted(verdict["cells"]) == [6, 9]


def test_distance_and_available_actions_are_separate_verdicts() -> None:
    cells = {"holds": [(-0.6, -0.8, -0.3)] * 2, "does not hold": [(0.3, 0.1, 0.5)] * 2}
    frame = cx.outcomes(*synthetic(n_terrains=12), "qlearning")
    table = _table(
        {
            "best_distance": cells["holds"],
            "available_actions": cells["does not hold"],
            "advancing_actions": cells["holds"],
        }
    )
    found = {v["key"]: v for v in ex.verdicts(frame, table, resamples=50)}
    assert found["distance_decreases"]["verdict"] == "holds"
    assert found["available_actions_decrease"]["verdict"] == "does not hold"
    # without actions available per state the study cannot tell, whatever the advancing actions
    table = _table({"best_distance": cells["holds"], "advancing_actions": cells["holds"]})
    found = {v["key"]: v for v in ex.verdicts(frame, table, resamples=50)}
    assert found["available_actions_decrease"]["verdict"] == "cannot tell"
    assert "not measured" in found["available_actions_decrease"]["reason"]
    assert found["distance_decreases"]["verdict"] == "holds"


def _verdict(study: types.SimpleNamespace, key: str) -> dict:
    numbers = cx.answer(study, "qlearning", resamples=RESAMPLES)
    return next(v for v in numbers["verdicts"] if v["key"] == key)


def _pairs_frame(cells: list[tuple[str, int, int, float]]) -> pd.DataFrame:
    """(terrain, small, large, deficit) at m = 6."""
    return pd.DataFrame(
        [{"terrain": t, "m": 6, "small": s, "large": b, "deficit": d} for t, s, b, d in cells]
    )


def test_count_conditioned_pairs_by_hand() -> None:
    frame = _pairs_frame(
        [
            ("s1", 4, 0, 10.0),  # small only, 4 obstacles
            ("s2", 2, 0, 3.0),  # small only, 2
            ("l1", 0, 1, 5.0),  # large only, 1
            ("l2", 0, 3, 1.0),  # large only, 3: fewer than s1 only
            ("mix", 2, 2, 50.0),  # both classes: in no pair
        ]
    )
    pairs = ex.small_versus_large_pairs(frame, resamples=200)
    # pairs with more small than large obstacles: (s1, l1) 10 > 5, (s1, l2) 10 > 1, (s2, l1) 3 < 5
    assert pairs["pairs"] == 3 and pairs["share"] == pytest.approx(2 / 3)
    assert (pairs["n_small"], pairs["n_large"]) == (2, 2)
    assert pairs["low"] <= pairs["share"] <= pairs["high"]
    # a tie counts half
    tie = ex.small_versus_large_pairs(
        _pairs_frame([("s", 2, 0, 5.0), ("l", 0, 1, 5.0)]), resamples=50
    )
    assert tie["pairs"] == 1 and tie["share"] == 0.5
    none = ex.small_versus_large_pairs(
        _pairs_frame([("s", 1, 0, 5.0), ("l", 0, 2, 1.0)]), resamples=50
    )
    assert none["pairs"] == 0 and "note" in none


def split_study(small_cost: float, large_cost: float, n: int = 40) -> types.SimpleNamespace:
    """A study whose terrains hold one class each (even: small only; odd: large only)."""
    results, complexity = synthetic(n_terrains=n, small_cost=small_cost, large_cost=large_cost)
    odd = complexity["terrain"].str[-3:].astype(int) % 2 == 1
    complexity.loc[odd, ["small", "small_left", "small_right"]] = 0
    complexity.loc[~odd, ["large", "large_left", "large_right"]] = 0
    complexity["obstacles"] = complexity["small"] + complexity["large"]
    deficit = small_cost * complexity["small"] + large_cost * complexity["large"]
    optimum = (complexity["flat_distance"] - deficit).clip(lower=0)
    key = dict(zip(zip(complexity["terrain"], complexity["m"], strict=True), optimum, strict=True))
    cell = list(zip(results["terrain"], results["m"], strict=True))
    results["optimal_distance"] = [key[c] for c in cell]
    results["distance"] = np.minimum(results["distance"], results["optimal_distance"])
    return types.SimpleNamespace(results=results, complexity=complexity, folder=".")


def test_small_obstacles_cost_more_holds_when_they_do() -> None:
    verdict = _verdict(split_study(2.0, 0.5), "small_cost_more")
    assert verdict["verdict"] == "holds"
    # more small obstacles at 2 mm each always cost more than fewer large ones at 0.5 mm
    assert verdict["numbers"]["pairwise"]["share"] == 1.0
    assert verdict["numbers"]["pairs"] == verdict["numbers"]["pairwise"]["pairs"] > 0


def test_small_obstacles_cost_more_does_not_hold_in_reverse() -> None:
    verdict = _verdict(split_study(0.25, 3.0), "small_cost_more")
    assert verdict["verdict"] == "does not hold"
    assert verdict["numbers"]["pairwise"]["high"] < 0.5


def test_small_obstacles_cost_more_cannot_tell_on_an_even_split() -> None:
    frame = _pairs_frame(
        [("s1", 3, 0, 10.0), ("s2", 3, 0, 2.0), ("l1", 0, 1, 5.0), ("l2", 0, 1, 5.0)]
    )
    table = _table({"best_distance": [(-0.6, -0.8, -0.3)] * 2})
    found = {v["key"]: v for v in ex.verdicts(frame.assign(flat_distance=72), table, 200)}
    assert found["small_cost_more"]["numbers"]["pairwise"]["share"] == 0.5
    assert found["small_cost_more"]["verdict"] == "cannot tell"


def test_distance_decreases_with_complexity() -> None:
    verdict = _verdict(_study(), "distance_decreases")
    assert verdict["verdict"] == "holds"
    assert all(c["high"] < 0 for c in verdict["numbers"]["distance"].values())


def test_distance_that_grows_with_complexity_does_not_hold() -> None:
    study = _study()
    table = cx.correlations(
        cx.outcomes(study.results, study.complexity, "qlearning").assign(
            best_distance=lambda f: f["obstacles"] + 0.01 * f["m"]
        ),
        ["obstacles"],
        ["best_distance", "advancing_actions"],
        RESAMPLES,
    )
    verdict = ex._decrease_verdict(table, "best_distance", "distance")
    assert verdict["verdict"] == "does not hold"


def test_the_answer_is_json_and_deterministic() -> None:
    study = _study(n_terrains=30)
    first = cx.answer(study, "qlearning", resamples=RESAMPLES)
    assert json.dumps(first, allow_nan=False) == json.dumps(
        cx.answer(study, "qlearning", resamples=RESAMPLES), allow_nan=False
    )
    assert first["terrains"] == 30 and first["actions"] == [6, 9, 12]
    assert first["best_measure"]["deficit"] in {"small", "small_left", "small_right", "obstacles"}
    svg = complexity_study_figure(first)
    assert str(svg).startswith("<svg") and "deficit" in str(svg)


def test_no_complexity_csv_no_answer(tmp_path) -> None:
    study = types.SimpleNamespace(results=pd.DataFrame(), folder=tmp_path)
    assert cx.answer(study, "qlearning") is None


def test_the_section_renders_from_its_numbers() -> None:
    from reports.render import environment

    numbers = cx.answer(_study(n_terrains=20), "qlearning", resamples=50)
    template = environment().get_template("_complexity.html.j2")
    page = template.render(numbers={"complexity_study": numbers}, complexity_study_svg=None)
    assert 'id="complexity-study"' in page and 'id="complexity-model-table"' in page
    assert page.count('class="verdict') == len(numbers["verdicts"]) == 3
    assert "does not hold" in page or "holds" in page or "cannot tell" in page
    empty = template.render(numbers={"complexity_study": None}, complexity_study_svg=None)
    assert "complexity-study" not in empty
