"""Stuck walks are results: studies on the hand-drawn barrier and strip maps, where walks end
before m actions, finish, resume, table and report; damaged stuck runs are still refused."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from planner.model import WalkingModel
from planner.study._records import check_run
from planner.study.results import read_results
from planner.study.tasks import FORMAT_VERSION
from terrainkit import load_robot, load_terrain
from tests.core.cli_checks import one_error_line

ROOT = Path(__file__).resolve().parents[2]
MAPS = ROOT / "tests" / "data"
EVALUATORS = ("optimal", "tripod", "qlearning", "random")


def _study(folder: Path, terrain: str, actions: list[int]) -> Path:
    shutil.copy(MAPS / f"{terrain}.geojson", folder / f"{terrain}.geojson")
    path = folder / f"{terrain}.toml"
    path.write_text(
        "[study]\n"
        f'name = "{terrain}"\n'
        f'terrains = ["{terrain}.geojson"]\n'
        f"actions = {actions}\n"
        "runs = 2\n"
        "cycles = 30\n"
        f"evaluators = {json.dumps(list(EVALUATORS))}\n"
    )
    return path


@pytest.fixture(scope="module")
def barrier(tmp_path_factory) -> tuple[Path, Path]:
    from click.testing import CliRunner

    from terrainkit.cli import main

    folder = tmp_path_factory.mktemp("barrier")
    path = _study(folder, "barrier", [6, 15])
    out = folder / "out"
    result = CliRunner().invoke(main, ["study", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output + result.stderr
    return path, out


def test_every_evaluator_stuck_at_m15_is_stored_as_a_result(barrier) -> None:
    _, out = barrier
    results = read_results(out)
    at15 = results[results["m"] == 15]
    assert set(at15["evaluator"]) == set(EVALUATORS)
    model = WalkingModel(load_terrain(MAPS / "barrier.geojson"), load_robot())
    for row in at15.itertuples():
        actions = row.actions.split(",")
        # stuck: fewer than m actions, stopped_at is their number, and the model agrees that
        # no action is available where the replayed walk ends
        assert row.stopped_at == len(actions) < 15
        end = model.replay([a.split("+") for a in actions]).end
        assert model.transitions(end)[0] == ()
        assert row.distance == model.trunk(end) == 1.0
        assert row.stop_reason == str(model.blockage(end))
        assert row.stop_reason.startswith("blocked at u = 1 mm: L1 has no foothold (log, 24 mm")


def test_whole_walks_have_empty_stop_columns(barrier) -> None:
    _, out = barrier
    results = read_results(out)
    whole = results[results["actions"].str.count(",") + 1 == results["m"]]
    assert len(whole) > 0  # at m = 6 some walks use all six actions (0 mm shuffles)
    assert whole["stopped_at"].isna().all()
    assert (whole["stop_reason"] == "").all()
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    at = header.index("advances")
    assert header[at + 1 : at + 3] == ["stopped_at", "stop_reason"]


def test_the_run_record_keeps_the_structured_blockage(barrier) -> None:
    _, out = barrier
    record = json.loads(next((out / "runs").glob("barrier__tripod__m15*.json")).read_text())
    result = record["result"]
    assert result["stopped_at"] == len(result["actions"]) == 3
    legs = {leg["leg"]: leg for leg in result["blockage"]["legs"]}
    assert legs["L1"]["reason"] == "no foothold"
    assert [o["ids"] for o in legs["L1"]["obstacles"]] == [["log"]]
    assert {name for name, leg in legs.items() if leg["reason"] == "held"} == {
        "R1",
        "R2",
        "L2",
        "R3",
        "L3",
    }
    assert all(legs[n]["held_by"] == ["L1"] for n in ("R1", "R2", "L2", "R3", "L3"))


def test_resume_reuses_the_stuck_runs_and_the_report_is_written(cli, barrier, tmp_path) -> None:
    path, out = barrier
    before = read_results(out).drop(columns="wall_s")
    again = cli("study", path, "-o", out)
    assert again.exit_code == 0
    assert f"0 run now, {len(before)} already stored" in again.stdout
    stuck = int(before["stopped_at"].notna().sum())
    assert stuck >= 6  # every evaluator's runs at m = 15
    assert f"; {stuck} of them stuck before m actions (stopped_at, stop_reason)" in again.stdout
    pd.testing.assert_frame_equal(read_results(out).drop(columns="wall_s"), before)
    page = tmp_path / "report"
    report = cli("report", out, "-o", page)
    assert report.exit_code == 0, report.stderr
    assert page.is_file() and "<html" in page.read_text().lower()


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        (lambda r: r.__setitem__("stopped_at", r["stopped_at"] - 1), "stopped_at = 2 actions"),
        (lambda r: r["actions"].pop(), "stopped_at = 3 actions"),
        (lambda r: r.__setitem__("stopped_at", None), "no stopped_at: not a stuck walk"),
        (lambda r: r.__setitem__("stop_reason", ""), "result.stop_reason: missing"),
        (lambda r: r.__setitem__("stopped_at", 15), "result.stopped_at: not a whole number"),
    ],
)
def test_a_tampered_stuck_run_is_refused_in_one_line(cli, barrier, tmp_path, damage, reason):
    path, out = barrier
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    run = next((copy / "runs").glob("barrier__tripod__m15*.json"))
    record = json.loads(run.read_text())
    damage(record["result"])
    run.write_text(json.dumps(record))
    assert reason in (check_run(record) or "")
    again = cli("study", path, "-o", copy)
    assert again.exit_code == 0
    warned = [line for line in again.stderr.splitlines() if str(run) in line]
    assert len(warned) == 1 and reason in warned[0] and "running it again" in warned[0]
    # run again: the stored record is whole once more
    assert check_run(json.loads(run.read_text())) is None


@pytest.mark.parametrize(
    ("column", "value", "wanted"),
    [
        ("stopped_at", "2", "column 'actions': 3 actions where stopped_at is 2"),
        ("stopped_at", "15", "column 'stopped_at': 15 is not below m (15)"),
        ("stopped_at", "", "column 'stop_reason': a reason where stopped_at is empty"),
        ("stop_reason", "", "column 'stop_reason': empty where the walk stopped"),
    ],
)
def test_a_tampered_results_table_is_refused_by_the_report(
    cli, barrier, tmp_path, column, value, wanted
) -> None:
    _, out = barrier
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    frame = pd.read_csv(copy / "results.csv", dtype=str, keep_default_na=False)
    row = frame.index[(frame["evaluator"] == "tripod") & (frame["m"] == "15")][0]
    frame.loc[row, column] = value
    frame.to_csv(copy / "results.csv", index=False)
    line = one_error_line(cli("report", copy, "-o", tmp_path / "page"))
    assert "results.csv: row " in line and wanted in line


def test_an_old_folder_gets_one_line(cli, barrier, tmp_path) -> None:
    path, out = barrier
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    meta = json.loads((copy / "study.json").read_text())
    meta["config"]["format"] = 1
    meta["config_hash"] = "0" * 64  # the hash of its format-1 config differs
    (copy / "study.json").write_text(json.dumps(meta))
    line = one_error_line(cli("study", path, "-o", copy))
    assert "a study folder of format 1" in line and "--force" in line
    frame = pd.read_csv(copy / "results.csv", dtype=str, keep_default_na=False)
    frame.drop(columns=["stopped_at", "stop_reason"]).to_csv(copy / "results.csv", index=False)
    line = one_error_line(cli("report", copy, "-o", tmp_path / "page"))
    assert "format 1" in line and "--force" in line  # its runs record no walks either
    # --force runs the study again there, in the current format
    assert cli("study", path, "-o", copy, "--force").exit_code == 0
    assert json.loads((copy / "study.json").read_text())["config"]["format"] == FORMAT_VERSION
    assert read_results(copy)["stopped_at"].notna().any()


def test_the_strip_study_stores_the_walks_stuck_at_94_mm(cli, tmp_path) -> None:
    path = _study(tmp_path, "strip", [15])
    out = tmp_path / "out"
    result = cli("study", path, "-o", out)
    assert result.exit_code == 0, result.stderr
    results = read_results(out).set_index(["evaluator", "run"])
    tripod = results.loc[("tripod", 0)]
    assert tripod["stopped_at"] == 13 and tripod["distance"] == 94.0
    assert tripod["stop_reason"].startswith("blocked at u = 94 mm: R1 has no foothold (rock-08")
    assert "L1 (rock-07, 11 mm small)" in tripod["stop_reason"]
    optimal = results.loc[("optimal", 0)]  # shuffles its feet with 0 mm advances: 15 actions
    assert pd.isna(optimal["stopped_at"]) and optimal["distance"] == 94.0
    report = cli("report", out, "-o", tmp_path / "page")
    assert report.exit_code == 0, report.stderr


def _walled_start(folder: Path) -> Path:
    """Every foot of the start pose faces a 12 mm (small) wall [f + 0.5, f + 12.5] that covers
    its whole workspace ahead of it (f, f + 12]; every foot is at the rear of its workspace, so
    the trunk cannot move: no action is available at the start."""
    features = [
        {
            "type": "Feature",
            "id": "start",
            "properties": {"kind": "start", "heading": 0.0, "distance": 60.0},
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
        }
    ]
    for side, (v0, v1) in {"left": (25, 45), "right": (-45, -25)}.items():
        for foot in (34, -6, -46):
            u0, u1 = foot + 0.5, foot + 12.5
            ring = [[u0, v0], [u1, v0], [u1, v1], [u0, v1], [u0, v0]]
            features.append(
                {
                    "type": "Feature",
                    "id": f"wall-{side}{foot}",
                    "properties": {"kind": "obstacle"},
                    "geometry": {"type": "Polygon", "coordinates": [ring]},
                }
            )
    path = folder / "walled.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    study = folder / "walled.toml"
    study.write_text(
        '[study]\nname = "walled"\nterrains = ["walled.geojson"]\nactions = [3]\nruns = 1\n'
        f"cycles = 10\nevaluators = {json.dumps(list(EVALUATORS))}\n"
    )
    return study


def test_a_walk_stuck_at_the_start_has_no_actions(cli, tmp_path) -> None:
    study = _walled_start(tmp_path)
    out = tmp_path / "out"
    assert cli("study", study, "-o", out).exit_code == 0
    results = read_results(out)
    assert len(results) == len(EVALUATORS)
    assert (results["stopped_at"] == 0).all() and (results["actions"] == "").all()
    assert (results["distance"] == 0.0).all()
    reason = results["stop_reason"].iloc[0]
    assert reason.startswith("blocked at u = 0 mm: R1 has no foothold (wall-right34, 12 mm small)")
    for side in ("left", "right"):
        for foot in (34, -6, -46):
            assert f"wall-{side}{foot}, 12 mm small" in reason
    assert "wait" not in reason  # no leg is held: each has a window, all wall
    assert cli("report", out, "-o", tmp_path / "page").exit_code == 0
