"""reports.reproduction on constructed results whose medians, intervals and ranks are worked out
by hand below (linear interpolation: the q-th percentile of n sorted values sits at position
(n - 1) q / 100; the rank is (share below + share at or below) / 2)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from reports.reproduction import ensemble_of, paper_position, reproduction, summarise

TABLE3 = pd.DataFrame(
    {"terrain": ["paper-2", "paper-2", "paper-3"], "m": [6, 9, 6], "distance": [49, 100, 10]}
)


def rows(terrain, evaluator, m, distances, stopped=None):
    """One row per run of ``distances`` (runs 0, 1, ...)."""
    return [
        {
            "terrain": terrain,
            "evaluator": evaluator,
            "m": m,
            "run": run,
            "distance": float(d),
            "stopped_at": pd.NA if stopped is None or run not in stopped else 2,
        }
        for run, d in enumerate(distances)
    ]


def results() -> pd.DataFrame:
    """paper-2 at m = 6: optima 40, 45, 50, 55, 60 on five terrains (listed out of order); the
    learner's runs per terrain, best 30, 45, 50, 52, 60 (its other runs lower). The bundled
    paper-2 (not an ensemble terrain) walks 999 and must not count. paper-2 at m = 9: optima 80
    and 90 on two terrains, no learner. paper-3 at m = 6: optima 12, 12, 14, 20, one of them
    stopped early."""
    data = []
    for number, optimum, learner in [
        ("03", 50, [10, 50, 20]),
        ("01", 40, [30, 5]),
        ("05", 60, [60]),
        ("02", 45, [45, 44, 0]),
        ("04", 55, [52, 52]),
    ]:
        data += rows(f"paper-2-{number}", "optimal", 6, [optimum])
        data += rows(f"paper-2-{number}", "qlearning", 6, learner)
    data += rows("paper-2", "optimal", 6, [999]) + rows("paper-2", "qlearning", 6, [999])
    data += rows("paper-2-01", "optimal", 9, [80]) + rows("paper-2-02", "optimal", 9, [90])
    for number, d in [("01", 12), ("02", 12), ("03", 14), ("04", 20)]:
        data += rows(f"paper-3-{number}", "optimal", 6, [d], stopped={0} if d == 14 else None)
        data += rows(f"paper-3-{number}", "qlearning", 6, [d, d - 1])
    data += rows("paper-4-01", "optimal", 3, [24])  # no Table 3 cell
    return pd.DataFrame(data)


@pytest.fixture(scope="module")
def cells():
    out = reproduction(results(), TABLE3)
    return {(c["terrain"], c["m"]): c for c in out["cells"]}


def test_ensemble_names():
    assert ensemble_of("paper-3-07") == "paper-3"
    assert ensemble_of("paper-2-40") == "paper-2"
    assert ensemble_of("paper-3") is None
    assert ensemble_of("paper-3-table2") is None


def test_the_cells_in_order(cells):
    assert list(cells) == [("paper-2", 6), ("paper-2", 9), ("paper-3", 6), ("paper-4", 3)]


def test_optimum_median_interval_and_rank_by_hand(cells):
    """40 45 50 55 60: median 50; 5th at position 0.2: 40 + 0.2 x 5 = 41; 95th at 3.8: 55 + 0.8 x
    5 = 59. Paper 49: inside; 2 of 5 below, 2 of 5 at or below: rank 40. The bundled paper-2's
    999 is not among them."""
    cell = cells["paper-2", 6]
    assert cell["paper"] == 49
    o = cell["optimum"]
    assert (o["median"], o["low"], o["high"], o["n"]) == (50, 41, 59, 5)
    assert (o["position"], o["paper_rank"], o["stuck"]) == ("inside", 40, 0)
    assert cell["paper_rank"] == 40


def test_the_fitted_terrain_is_placed_in_its_ensemble(cells):
    """The bundled paper-2 walks 999 at m = 6: above 40 ... 60, rank 100; it is not in the
    ensemble (n = 5 above). No fitted paper-3 ran: ``None``."""
    assert cells["paper-2", 6]["fitted"] == {"optimum": 999, "position": "above", "rank": 100}
    assert cells["paper-2", 9]["fitted"] is None
    assert cells["paper-3", 6]["fitted"] is None


def test_learner_is_the_best_of_its_runs_per_terrain(cells):
    """Bests 30 45 50 52 60: median 50; 5th 30 + 0.2 x 15 = 33; 95th 52 + 0.8 x 8 = 58.4. Paper 49:
    2 below, 2 at or below: rank 40, inside."""
    learner = cells["paper-2", 6]["learner"]
    assert learner["median"] == 50 and learner["n"] == 5
    assert learner["low"] == pytest.approx(33) and learner["high"] == pytest.approx(58.4)
    assert (learner["position"], learner["paper_rank"]) == ("inside", 40)


def test_above_the_interval_and_no_learner(cells):
    """80 and 90: median 85, 5th 80.5, 95th 89.5; paper 100 above them all: rank 100. No learner
    ran: n = 0 and nothing to place."""
    cell = cells["paper-2", 9]
    o = cell["optimum"]
    assert (o["median"], o["low"], o["high"], o["n"]) == (85, 80.5, 89.5, 2)
    assert (o["position"], o["paper_rank"]) == ("above", 100)
    assert cell["learner"] == {
        "median": None,
        "low": None,
        "high": None,
        "n": 0,
        "stuck": 0,
        "position": None,
        "paper_rank": None,
    }


def test_below_the_interval_ties_and_stuck(cells):
    """12 12 14 20: median 13, 5th 12, 95th 14 + 0.85 x 6 = 19.1; paper 10 below all: rank 0; one
    terrain stopped before m actions. The learner's bests are the same distances."""
    cell = cells["paper-3", 6]
    o = cell["optimum"]
    assert (o["median"], o["low"], o["n"], o["stuck"]) == (13, 12, 4, 1)
    assert o["high"] == pytest.approx(19.1)
    assert (o["position"], o["paper_rank"]) == ("below", 0)
    assert cell["learner"]["median"] == 13 and cell["learner"]["stuck"] == 0


def test_a_cell_the_paper_lacks(cells):
    cell = cells["paper-4", 3]
    assert cell["paper"] is None and cell["paper_rank"] is None
    assert cell["optimum"]["median"] == 24 and cell["optimum"]["position"] is None


def test_rank_with_ties_by_hand():
    """1 2 2 3, paper 2: 1 of 4 below (25 %), 3 of 4 at or below (75 %): rank 50; interval
    1.15 .. 2.85 (positions 0.15 and 2.85), inside."""
    assert paper_position([1, 2, 2, 3], 2) == ("inside", 50)
    s = summarise([3, 2, 1, 2])
    assert s["median"] == 2 and s["n"] == 4
    assert s["low"] == pytest.approx(1.15) and s["high"] == pytest.approx(2.85)


def test_the_interval_is_inclusive_at_its_ends():
    """A value equal to the 5th percentile is inside; one just below it is below."""
    assert paper_position([0, 10, 20, 30, 40], 2)[0] == "inside"  # low = 0 + 0.2 x 10 = 2
    assert paper_position([0, 10, 20, 30, 40], 1.9)[0] == "below"
    assert paper_position([0, 10, 20, 30, 40], 38)[0] == "inside"  # high = 30 + 0.8 x 10
    assert paper_position([0, 10, 20, 30, 40], 38.1)[0] == "above"


def test_no_values():
    assert summarise([]) == {"median": None, "low": None, "high": None, "n": 0}
    assert paper_position([], 5) == (None, None)


def test_the_output_states_its_interval_and_rank():
    out = reproduction(results(), TABLE3)
    assert out["interval"]["percentiles"] == [5.0, 95.0]
    assert out["interval"]["coverage"] == 0.9
    assert "kind='mean'" in out["rank"]


def test_two_optima_on_one_terrain_are_refused():
    data = pd.DataFrame(rows("paper-2-01", "optimal", 6, [40, 41]))
    with pytest.raises(ValueError, match="more than one run"):
        reproduction(data, TABLE3)


def test_on_a_study_folder_the_optimum_is_the_walking_models(tmp_path):
    """A small study of two held-out terrains, read back by the study's reader: each cell's
    optimum median is the mean of the two exact optima (computed here by the walking model), the
    learner's n counts the terrains, and its best is at most the optimum's high end."""
    import subprocess

    from planner.model import WalkingModel
    from planner.optimal import optimal_values
    from planner.study.results import read_results
    from reports.data import load_reference
    from terrainkit import load_robot, load_terrain

    root = Path(__file__).resolve().parents[2]
    files = [root / "data" / "terrains" / "reproduction" / f"paper-3-0{k}.geojson" for k in (1, 2)]
    study = tmp_path / "study.toml"
    study.write_text(
        "[study]\n"
        'name = "tiny"\n'
        f"terrains = {json.dumps([str(p) for p in files])}\n"
        f'robot = "{root / "data" / "robots" / "default.toml"}"\n'
        "actions = [3, 6]\nruns = 2\ncycles = 50\nseed = 0\n"
        'evaluators = ["qlearning", "optimal"]\n'
    )
    out = tmp_path / "out"
    command = ["terrainkit", "study", str(study), "-o", str(out), "--workers", "1"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    cells = reproduction(read_results(out), load_reference()["table3"])["cells"]
    assert [(c["terrain"], c["m"]) for c in cells] == [("paper-3", 3), ("paper-3", 6)]
    robot = load_robot()
    for cell in cells:
        optima = []
        for path in files:
            model = WalkingModel(load_terrain(path), robot)
            optima.append(optimal_values(model, cell["m"])[0] * model.resolution)
        assert cell["optimum"]["median"] == pytest.approx(sum(optima) / 2)
        assert cell["optimum"]["n"] == cell["learner"]["n"] == 2
        assert cell["learner"]["high"] <= cell["optimum"]["high"] + 1e-9
        assert cell["paper"] == {3: 24, 6: 49}[cell["m"]]
