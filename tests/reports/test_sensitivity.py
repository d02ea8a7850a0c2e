"""How the conclusions depend on the model's reading: per-variant tables and claims."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from reports import sensitivity as sv
from reports.build import _kinds, compute_numbers, render_html
from reports.data import StudyData, load_study_output


def _runs(rows: list[tuple[str, str, int, float, float | None, float]]) -> pd.DataFrame:
    return pd.DataFrame(
        rows, columns=["evaluator", "terrain", "m", "distance", "cycles_to_max", "optimal_distance"]
    )


RESULTS = _runs(
    [
        # variant a: best 24 at (paper-2, 3), best 45 at (paper-2, 6); (x, 3) is not in the paper
        ("a", "paper-2", 3, 24.0, 100.0, 24.0),
        ("a", "paper-2", 3, 20.0, 300.0, 24.0),
        ("a", "paper-2", 6, 45.0, 50.0, 45.0),
        ("a", "x", 3, 10.0, 7.0, 12.0),
        # variant b: best 22 and 49
        ("b", "paper-2", 3, 22.0, 400.0, 24.0),
        ("b", "paper-2", 6, 49.0, 800.0, 45.0),
    ]
)
TABLE3 = pd.DataFrame({"terrain": ["paper-2", "paper-2"], "m": [3, 6], "distance": [24, 49]})
TABLE4 = pd.DataFrame({"terrain": ["paper-2", "paper-2"], "m": [3, 6], "median": [200, 200]})


def test_table3_error_by_hand() -> None:
    # a: |24 - 24| + |45 - 49| = 4 over 2 cells (x has no paper value); b: |22 - 24| + 0 = 2
    assert sv.table3_error(RESULTS, TABLE3, "a") == {"error": 4.0, "cells": 2}
    assert sv.table3_error(RESULTS, TABLE3, "b") == {"error": 2.0, "cells": 2}
    assert sv.table3_error(RESULTS, TABLE3, "c") == {"error": None, "cells": 0}
    assert sv.table3_error(RESULTS, pd.DataFrame(), "a") == {"error": None, "cells": 0}


def test_table4_ratio_by_hand() -> None:
    # a: medians 200 (of 100, 300) and 50 -> ratios 1 and 1/4 -> geometric mean 1/2
    assert sv.table4_ratio(RESULTS, TABLE4, "a")["ratio"] == pytest.approx(0.5)
    # b: 400/200 and 800/200 -> sqrt(2 * 4)
    assert sv.table4_ratio(RESULTS, TABLE4, "b") == {
        "ratio": pytest.approx(math.sqrt(8)),
        "cells": 2,
    }


def test_runs_at_the_optimum() -> None:
    assert sv.optimum_runs(RESULTS, "a") == {"reached": 2, "runs": 4, "share": 0.5}
    assert sv.optimum_runs(RESULTS, "b")["reached"] == 1


def test_closest_by_rank_sum() -> None:
    rows = [
        {"variant": "a", "table3_error": 4.0, "table4_ratio": 0.5},  # ranks 2 + 1
        {"variant": "b", "table3_error": 2.0, "table4_ratio": math.sqrt(8)},  # ranks 1 + 2
        {"variant": "c", "table3_error": 9.0, "table4_ratio": 0.9},  # ranks 3 + ...
    ]
    # |log|: a 0.69, b 1.04, c 0.105 -> ranks a 2, b 3, c 1; sums a 4, b 4, c 4: the smaller
    # Table 3 error breaks the tie
    assert sv.closest(rows) == "b"
    rows[2]["table3_error"] = 3.0  # ranks: a 3 + 2, b 1 + 3, c 2 + 1
    assert sv.closest(rows) == "c"
    assert sv.closest([{"variant": "a", "table3_error": None}]) is None
    # without Table 4 ratios, Table 3 alone
    assert (
        sv.closest(
            [
                {"variant": "a", "table3_error": 3.0, "table4_ratio": None},
                {"variant": "b", "table3_error": 1.0, "table4_ratio": None},
            ]
        )
        == "b"
    )


def _with_variant(data: StudyData, name: str) -> StudyData:
    """The study with a copy of its learner's runs under a second variant's name (the cycles
    doubled, so that Table 4's ratio moves and Table 3's does not)."""
    runs = data.results[data.results["evaluator"] == "qlearning"]
    copy = runs.assign(evaluator=name, cycles_to_max=runs["cycles_to_max"] * 2)
    results = pd.concat([data.results, copy], ignore_index=True)
    config = dict(data.meta.config)
    config["evaluators"] = [*config["evaluators"], name]
    config["params"] = dict(config.get("params") or {}) | {name: {"beta": 0.99}}
    specs = dict(data.meta.specs) | {name: dict(data.meta.specs["qlearning"])}
    meta = dataclasses.replace(data.meta, config=config, specs=specs)
    return StudyData(data.folder, meta, results, data.terrains, data.reference)


def test_variants_on_a_real_study(real_out: Path) -> None:
    data = load_study_output(real_out)
    assert sv.sensitivity(data, _kinds(data)) is None  # one learner: no section
    numbers = compute_numbers(data)
    assert numbers["sensitivity"] is None
    assert 'id="sensitivity"' not in render_html(data, numbers)

    twice = _with_variant(data, "qlearning-b")
    result = sv.sensitivity(twice, _kinds(twice))
    first, second = result["variants"]
    assert (first["variant"], second["variant"]) == ("qlearning", "qlearning-b")
    assert second["params"] == {"beta": 0.99}
    assert first["table3_error"] == second["table3_error"] is not None
    assert second["table4_ratio"] == pytest.approx(2 * first["table4_ratio"])
    assert first["at_optimum"] == second["at_optimum"]
    # the primary variant's claims are the report's claims
    verdicts = [c["verdict"] for c in numbers["claims"]]
    assert [c["verdict"] for c in first["claims"]] == verdicts
    assert result["closest"] in {"qlearning", "qlearning-b"}
    page = render_html(twice, compute_numbers(twice))
    assert 'id="sensitivity"' in page and "qlearning-b" in page and "Closest to the paper" in page


def _documented_variants() -> list[dict]:
    """The table of docs/walking-model.md's "The default is the reading closest to the paper"."""
    text = (Path(__file__).parents[2] / "docs" / "walking-model.md").read_text(encoding="utf-8")
    section = text.split("#### The default is the reading closest to the paper", 1)[1]
    rows = []
    for line in section.splitlines():
        cells = [c.strip().strip("*") for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0].startswith("q-"):
            ranks = cells[4].split("=")[0].split("+")
            rows.append(
                {
                    "variant": cells[0].split(" ")[0],
                    "default": "(the default)" in cells[0],
                    "table3_error": float(cells[1]),
                    "table4_ratio": float(cells[3]),
                    "ranks": tuple(float(r) for r in ranks),
                    "sum": float(cells[4].split("=")[1]),
                }
            )
    return rows


def test_documented_default_is_the_closest_variant_by_the_stated_measure() -> None:
    """The doc's table agrees with itself and with the code: its rank sums are the ranks of its
    own numbers, ``closest`` on them names the variant marked as the default, and that variant's
    name spells qlearning's default parameters."""
    import inspect

    from planner.qlearning import QLearningEvaluator

    rows = _documented_variants()
    assert len(rows) == 8
    by_t3 = sorted(rows, key=lambda r: r["table3_error"])
    by_t4 = sorted(rows, key=lambda r: abs(math.log(r["table4_ratio"])))
    for row in rows:
        t3, t4 = row["ranks"]
        assert t3 == 1 + by_t3.index(row) and t4 == 1 + by_t4.index(row)  # no ties in the doc
        assert row["sum"] == t3 + t4
    (default,) = [r["variant"] for r in rows if r["default"]]
    assert sv.closest(rows) == default == "q-m-state-b90"
    defaults = inspect.signature(QLearningEvaluator.__init__).parameters
    unit, schedule, beta = default.split("-")[1:]
    assert defaults["reward_unit"].default == unit
    assert defaults["temperature_schedule"].default == schedule
    assert defaults["beta"].default == int(beta[1:]) / 100


def _two_variant_study(block0: dict[str, float], block1: dict[str, float]) -> Any:
    """A study of variants a and b on paper-2 at m = 3, 4 runs per cell as 2 seed blocks."""
    import types

    rows = []
    for variant in ("a", "b"):
        for run in range(4):
            distance = (block0 if run < 2 else block1)[variant]
            rows.append(
                {
                    "terrain": "paper-2",
                    "evaluator": variant,
                    "m": 3,
                    "run": run,
                    "seed": run,
                    "distance": distance,
                    "optimal_distance": 24.0,
                    "cycles": 100,
                    "cycles_to_max": 10.0 + run,
                    "actions": "L1+R2+L3,R1+L2+R3,L1+R2+L3",
                    "advances": "0.0,12.0,12.0",
                }
                | dict.fromkeys(
                    (
                        "small_left",
                        "large_left",
                        "small_right",
                        "large_right",
                        "impassable_left",
                        "impassable_right",
                        "violations",
                    ),
                    0,
                )
            )
    literal = {"temperature_schedule": "cycle", "reward_unit": "mm"}
    effective = {"a": {"temperature_schedule": "state", "reward_unit": "m"}, "b": literal}
    for params in effective.values():
        params |= sv.paper_parameters()
    meta = types.SimpleNamespace(
        config={"replicates": 2},
        runs=4,
        effective_params=effective,
        params={"a": {}, "b": {}},
        variants={"a": "qlearning", "b": "qlearning"},
        specs={},
    )
    reference = {
        "table3": pd.DataFrame({"terrain": ["paper-2"], "m": [3], "distance": [24]}),
        "table4": pd.DataFrame({"terrain": ["paper-2"], "m": [3], "median": [11]}),
    }
    return types.SimpleNamespace(
        evaluators=["a", "b"],
        is_learner=lambda name: True,
        meta=meta,
        results=pd.DataFrame(rows),
        reference=reference,
        folder=".",
    )


def test_the_default_is_chosen_on_calibration_seeds_and_reported_on_held_out_ones() -> None:
    # block 0 (runs 0-1): a walks Table 3's 24 mm, b 20; block 1 (runs 2-3): the reverse
    data = _two_variant_study({"a": 24.0, "b": 20.0}, {"a": 20.0, "b": 24.0})
    result = sv.sensitivity(data, {"paper-2": "small"}, replay=False)
    assert result["calibration"] == {"seeds": [0], "runs_per_cell": 2, "closest": "a"}
    assert result["closest"] == "a" and result["disjoint"] is True
    assert result["heldout"]["seeds"] == [1]
    assert set(result["calibration"]["seeds"]).isdisjoint(result["heldout"]["seeds"])
    # on the held-out block b is closer: shown, not chosen
    assert result["heldout"]["closest_by_seed"] == {"1": "b"}
    a, b = result["heldout"]["variants"]
    assert (a["table3_error"], b["table3_error"]) == (4.0, 0.0)
    assert [v["table3_error"] for v in result["variants"]] == [0.0, 4.0]  # calibration numbers
    # b takes the literal reading with every parameter the paper states
    assert result["literal"] == "b" and [v["literal"] for v in result["variants"]] == [False, True]


def test_one_seed_block_is_calibration_only() -> None:
    data = _two_variant_study({"a": 24.0, "b": 20.0}, {"a": 24.0, "b": 20.0})
    data.meta.config = {}
    result = sv.sensitivity(data, {"paper-2": "small"}, replay=False)
    assert result["disjoint"] is False and result["heldout"]["seeds"] == []
    assert result["calibration"]["runs_per_cell"] == 4


def test_a_variant_off_a_stated_parameter_is_not_literal() -> None:
    paper = sv.paper_parameters()
    assert paper["beta"] == 0.9 and paper["alpha0"] == 1.0  # data/reference/table1.csv
    params = {**paper, **sv.LITERAL_READING}
    assert sv.is_literal(params, paper)
    assert not sv.is_literal({**params, "beta": 0.99}, paper)
    assert not sv.is_literal({**params, "reward_unit": "m"}, paper)
