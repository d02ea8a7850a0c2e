"""The paper's own criteria (issue 19), on constructed walks and study data with known answers:
cyclic on (action, advance) pairs, and verdicts counted across replicate studies."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from reports.analysis import ADVANCE_TOLERANCE, gait
from reports.claims import (
    INCONCLUSIVE,
    flat_linear_and_cyclic,
    large_terrain_acyclic,
    replicate_counts,
    with_replicates,
)
from reports.claims.claim import Claim
from reports.claims.replicates import replicate_claims, replicate_index
from tests.core import cli_checks

A, B = "R1+L2+R3", "L1+R2+L3"


def tripods(m: int) -> str:
    return ",".join(([B, A] * m)[:m])


def advances(*values: float) -> str:
    return ",".join(f"{v!r}" for v in values)


# -- cyclic on (action, advance) pairs ---------------------------------------------------------


def test_a_tripod_gait_whose_advance_changes_is_acyclic_on_pairs_cyclic_in_labels() -> None:
    # paper-3's walk in the issue: tripods in labels, advances 0, 12, 12, 12, 12, 2
    walk = tripods(6)
    assert gait(walk).verdict == "cyclic (period 2)"
    assert gait(walk, advances(0, 12, 12, 12, 12, 2)).verdict == "acyclic"
    # the first action walks 0 from the start posture: one start-up action, then period 2
    flat = gait(walk, advances(0, 12, 12, 12, 12, 12))
    assert (flat.cyclic, flat.period, flat.start_up) == (True, 2, 1)
    assert flat.reading == "pairs" and gait(walk).reading == "labels"


def test_advances_equal_within_the_tolerance() -> None:
    walk = tripods(6)
    near = 12 + ADVANCE_TOLERANCE * 0.9
    far = 12 + ADVANCE_TOLERANCE * 2
    assert gait(walk, advances(0, 12, 12, near, 12, 12)).cyclic
    assert not gait(walk, advances(0, 12, 12, far, 12, 12)).cyclic


def test_two_start_up_actions_or_fewer_than_two_periods_are_not_cyclic() -> None:
    walk = tripods(6)
    # advances 0, 0 then 12s: the pairs repeat only after two start-up actions
    assert gait(walk, advances(0, 0, 12, 12, 12, 12)).verdict == "acyclic"
    # one slow step: no period fits the 5 pairs after the start-up twice
    assert gait(walk, advances(0, 12, 12, 3, 12, 12)).verdict == "acyclic"
    # a slow step every 4 actions repeats: period 4 after the start-up (2 full periods + 1)
    long = gait(tripods(10), advances(0, 12, 3, 12, 12, 12, 3, 12, 12, 12))
    assert (long.cyclic, long.period, long.start_up) == (True, 4, 1)


def test_a_gait_and_its_advances_must_be_as_long() -> None:
    with pytest.raises(ValueError, match="3 actions but 2 advances"):
        gait(tripods(3), advances(0, 12))


def _best(cells: dict[tuple[str, int], tuple[str, str | None, int]]) -> pd.DataFrame:
    rows = []
    for (terrain, m), (actions, adv, large) in cells.items():
        rows.append(
            {
                "terrain": terrain,
                "m": m,
                "run": 0,
                "distance": 12.0 * (m - 1),
                "actions": actions,
                "advances": adv if adv is not None else float("nan"),
                "small_left": 0,
                "large_left": large,
                "small_right": 0,
                "large_right": 0,
                "impassable_left": 0,
                "impassable_right": 0,
                "violations": 0,
            }
        )
    return pd.DataFrame(rows)


def test_claim_4_is_judged_on_pairs_and_reports_the_label_reading_apart() -> None:
    kinds = {"big": "large"}
    best = _best(
        {
            ("big", 6): (tripods(6), advances(0, 12, 12, 12, 12, 2), 1),
            ("big", 9): (tripods(9), advances(0, 12, 12, 12, 12, 2, 2, 12, 3), 1),
            ("big", 12): (tripods(12), advances(0, *[12] * 11), 0),  # no large obstacle
        }
    )
    claim = large_terrain_acyclic(best, kinds)
    assert claim.verdict == "holds"
    assert claim.numbers["gait_reading"] == "pairs"
    assert claim.numbers["labels_only"]["judged"] == 2
    assert claim.numbers["labels_only"]["cyclic"] == 2
    assert "on the action labels alone, 2 of 2 best walks" in claim.reason
    # one large-section walk cyclic on its pairs: the claim fails on the paper's criterion
    best.loc[best.m == 6, "advances"] = advances(0, 12, 12, 12, 12, 12)
    claim = large_terrain_acyclic(best, kinds)
    assert claim.verdict == "does not hold"
    assert "big at m = 6 (cyclic (period 2 after 1 start-up action))" in claim.reason


def test_claim_1_on_pairs_fails_where_the_flat_walk_changes_its_advance() -> None:
    kinds = {"flat": "flat"}
    cells = {("flat", m): (tripods(m), advances(0, *[12] * (m - 1)), 0) for m in (3, 6, 9)}
    best = _best(cells)
    assert flat_linear_and_cyclic(best, kinds).verdict == "holds"
    best.loc[best.m == 9, "advances"] = advances(0, 12, 12, 12, 0, 12, 12, 12, 12)
    claim = flat_linear_and_cyclic(best, kinds)
    assert claim.verdict == "does not hold" and "acyclic gait at m = 9" in claim.reason


# -- verdicts across replicate studies ---------------------------------------------------------


def test_replicate_index_blocks_the_runs() -> None:
    assert replicate_index([0, 4, 5, 9, 10], 5).tolist() == [0, 0, 1, 1, 2]
    with pytest.raises(ValueError):
        replicate_index([0], 0)


def test_replicate_counts_hold_fail_and_flip() -> None:
    def claims(*verdicts: str) -> list[Claim]:
        return [Claim(f"c{i}", "s", v, "r") for i, v in enumerate(verdicts)]

    decided = [
        claims("holds", "holds", "not testable", "does not hold"),
        claims("holds", "does not hold", "not testable", "does not hold"),
        claims("holds", "holds", "not testable", "not testable"),
    ]
    counts = replicate_counts(decided, 10)
    assert [counts[f"c{i}"]["verdict"] for i in range(4)] == [
        "holds",
        INCONCLUSIVE,
        "not testable",
        "does not hold",
    ]
    assert counts["c1"] | {} == {
        "studies": 3,
        "holds": 2,
        "does_not_hold": 1,
        "not_testable": 0,
        "runs_per_replicate": 10,
        "verdict": INCONCLUSIVE,
    }
    assert (counts["c3"]["does_not_hold"], counts["c3"]["not_testable"]) == (2, 1)


def _runs(distances: dict[str, list[float]], m: int = 9) -> pd.DataFrame:
    rows = []
    for terrain, values in distances.items():
        for run, d in enumerate(values):
            rows.append(
                {
                    "terrain": terrain,
                    "evaluator": "q",
                    "m": m,
                    "run": run,
                    "seed": run,
                    "distance": float(d),
                    "optimal_distance": float("nan"),
                    "cycles_to_max": float(10 + run),
                    "actions": tripods(m),
                    "advances": advances(0, *[12] * (m - 1)),
                    "small_left": 2 if terrain == "small" else 0,
                    "large_left": 1 if terrain == "large" else 0,
                    "small_right": 0,
                    "large_right": 0,
                    "impassable_left": 0,
                    "impassable_right": 0,
                    "violations": 0,
                }
            )
    return pd.DataFrame(rows)


def test_a_claim_that_holds_in_one_replicate_and_fails_in_the_other_is_inconclusive() -> None:
    # claim 3, small walks no farther than large: replicate 0 (runs 0-2) holds (best small 60 <
    # best large 66); replicate 1 (runs 3-5) fails (small's best 70 > 66); pooled it fails
    runs = _runs({"small": [60, 58, 60, 70, 50, 50], "large": [66, 66, 60, 66, 66, 60]})
    kinds = {"small": "small", "large": "large"}
    decided = replicate_claims(runs, "q", kinds, 2, 3)
    assert [next(c for c in d if c.key == "small_more_than_large").verdict for d in decided] == [
        "holds",
        "does not hold",
    ]
    pooled = [Claim("small_more_than_large", "s", "does not hold", "small walks farther")]
    (claim,) = with_replicates(pooled, runs, "q", kinds, 2, 3)
    assert claim.verdict == INCONCLUSIVE
    assert claim.replicates["holds"] == 1 and claim.replicates["studies"] == 2
    assert claim.reason.startswith("holds in 1 of 2 replicate studies of 3 runs per cell; ")
    assert claim.how_sure == "holds in 1 of 2 replicate studies"
    # one replicate: the study itself, counted from its own verdict
    (alone,) = with_replicates(pooled, runs, "q", kinds, 1, 6)
    assert alone.verdict == "does not hold" and alone.replicates["studies"] == 1
    assert alone.replicates["holds"] == 0
    assert alone.how_sure == "one study, no replicates (data/studies/replicates.toml has ten)"


def test_study_replicates_must_divide_the_runs(tmp_path) -> None:
    terrain = Path(__file__).resolve().parents[2] / "data" / "terrains" / "paper-1.geojson"
    study = tmp_path / "s.toml"
    study.write_text(
        f'[study]\nterrains = ["{terrain.as_posix()}"]\nactions = [3]\nruns = 10\n'
        'replicates = 3\nevaluators = ["qlearning"]\n',
        encoding="utf-8",
    )
    line = cli_checks.one_process_error_line(cli_checks.run("study", study, "-o", tmp_path / "out"))
    assert "study.replicates: must divide study.runs = 10; got 3" in line
    assert "s.toml" in line
    assert not (tmp_path / "out").exists()


# -- actions available per state, recorded by the study ---------------------------------------


def test_the_study_records_the_actions_available_in_each_state(real_out) -> None:
    import json

    from reports import complexity as cx
    from reports.data import load_study_output

    data = load_study_output(real_out)
    flat = [p for p in (real_out / "runs").glob("paper-1__*.json")]
    assert flat
    for path in flat:
        result = json.loads(path.read_text())["result"]
        available = result["available"]
        # one count per state: the start and after each action
        assert len(available) == len(result["actions"]) + 1
        # from the start posture (every foot at the rear) on flat ground every one of the 16
        # swing sets in which no two neighbouring legs swing is possible
        assert available[0] == 16
        # an action was taken in every state but the last: at least one was available there
        assert min(available[:-1]) >= 1
    # the complexity section's measure: the mean over the best walk's states, per (terrain, m)
    means = cx.available_actions(data, "qlearning")
    results = data.results[data.results["evaluator"] == "qlearning"]
    for (terrain, m), row in means.iterrows():
        cell = results[(results["terrain"] == terrain) & (results["m"] == m)]
        best = cell.sort_values(["distance", "run"], ascending=[False, True]).iloc[0]
        name = f"{terrain}__qlearning__m{m}__r{int(best['run'])}-"
        (path,) = [p for p in (real_out / "runs").glob(f"{name}*.json")]
        counts = json.loads(path.read_text())["result"]["available"]
        assert row["available_actions"] == pytest.approx(sum(counts) / len(counts))
