"""The run file carries the walk (format 3), and every byte of a study goes through the bounded
reader: RunRecord / StudyMeta round trips and tampered members; the recorded footholds and
crossings against an independent replay on the walking model (the paper's terrains and the
strip); a map past the input-bytes limit refused in a study; NaN in a run file."""

from __future__ import annotations

import itertools
import json
import shutil
from pathlib import Path

import pytest

from planner.model import WalkingModel
from planner.study import results as folder
from planner.study.records import Crossing, RunRecord, StudyMeta
from planner.study.tasks import FORMAT_VERSION, run_filename
from terrainkit import load_robot, load_terrain
from terrainkit._data import data_path
from terrainkit.classify import classify
from terrainkit.errors import StudyConfigError

ROOT = Path(__file__).resolve().parents[2]
TERRAINS = ("paper-1", "paper-2", "paper-3", "strip")
EVALUATORS = ("optimal", "tripod", "qlearning")


def _path(name: str) -> Path:
    return (
        ROOT / "tests" / "data" / f"{name}.geojson"
        if name == "strip"
        else data_path("terrains", f"{name}.geojson")
    )


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    """A study of tripod, optimal and a short qlearning over the paper's terrains and the strip
    (where tripod and qlearning get stuck at 94 mm)."""
    from click.testing import CliRunner

    from terrainkit.cli import main

    where = tmp_path_factory.mktemp("records")
    for name in TERRAINS:
        shutil.copy(_path(name), where / f"{name}.geojson")
    path = where / "study.toml"
    path.write_text(
        "[study]\n"
        'name = "records"\n'
        f"terrains = {json.dumps([f'{n}.geojson' for n in TERRAINS])}\n"
        "actions = [3, 9, 15]\n"
        "runs = 2\n"
        "cycles = 40\n"
        f"evaluators = {json.dumps(list(EVALUATORS))}\n"
    )
    out = where / "out"
    result = CliRunner().invoke(main, ["study", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output + result.stderr
    return out


def _records(out: Path) -> list[RunRecord]:
    return [RunRecord.read(p) for p in sorted((out / "runs").glob("*.json"))]


# --------------------------------------------------------------------------------------------
# Round trips


def test_a_run_record_round_trips_through_its_json(study: Path) -> None:
    records = _records(study)
    assert len(records) == len(TERRAINS) * 3 * (1 + 1 + 2)  # optimal, tripod: 1 run; qlearning: 2
    for path, record in zip(sorted((study / "runs").glob("*.json")), records, strict=True):
        stored = json.loads(path.read_text())
        assert record.to_json() == stored  # every member, the walk included
        assert RunRecord.from_json(record.to_json()) == record
        assert path.name == run_filename(record.key)
        assert record.config_hash == json.loads((study / "study.json").read_text())["config_hash"]


@pytest.mark.parametrize(
    ("member", "tamper"),
    [
        ("result.feet[1]", lambda r: r["feet"][1].pop()),
        ("result.trunk", lambda r: r["trunk"].append(1.0)),
        ("result.crossings[0]", lambda r: r["crossings"][0].__setitem__(5, "yes")),
        ("result.crossings[0]", lambda r: r["crossings"][0].__setitem__(6, "X1")),  # no such side
        ("result.feet", lambda r: r.pop("feet")),
        ("result.walk_error", lambda r: r.__setitem__("walk_error", "no")),
        (
            "result.learning_curve",
            lambda r: r.__setitem__("learning_curve", {"distance": [12.0], "cycles": [0]}),
        ),
        ("result.learning_curve", lambda r: r.__setitem__("learning_curve", [12.0, 24.0])),
    ],
)
def test_a_tampered_run_record_is_refused_in_one_line(study: Path, member: str, tamper) -> None:
    path = next(
        p
        for p in sorted((study / "runs").glob("*.json"))
        if json.loads(p.read_text())["result"]["crossings"]
    )
    data = json.loads(path.read_text())
    tamper(data["result"])
    with pytest.raises(StudyConfigError) as caught:
        RunRecord.from_json(data, str(path))
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{path}: not a whole run ({member}")


def test_a_learning_curve_is_kept_run_length_encoded(study: Path) -> None:
    record = folder.read_run(study, "paper-2", "qlearning", 9, 1)
    stored = json.loads((study / "runs" / run_filename("paper-2/qlearning/m9/r1")).read_text())[
        "result"
    ]["learning_curve"]
    assert len(record.learning_curve) == record.cycles == 40
    distance, cycles = stored["distance"], stored["cycles"]
    assert sum(cycles) == 40 and len(distance) == len(cycles) < 40
    expanded = [value for value, count in zip(distance, cycles, strict=True) for _ in range(count)]
    assert tuple(expanded) == record.learning_curve
    assert all(a != b for a, b in itertools.pairwise(distance))  # runs of equal distance merged


def test_study_meta_round_trips_and_refuses_a_tampered_member(study: Path) -> None:
    stored = json.loads((study / "study.json").read_text())
    meta = folder.read_study_meta(study)
    assert meta.to_json() == stored
    assert StudyMeta.from_json(meta.to_json()) == meta
    assert meta.format == FORMAT_VERSION
    assert meta.terrains == TERRAINS
    assert meta.evaluators == EVALUATORS
    assert meta.robot == load_robot().to_dict()
    assert meta.actions == (3, 9, 15) and meta.runs == 2 and meta.cycles == 40
    assert meta.specs["tripod"]["deterministic"] is True
    stored["config"]["runs"] = -1
    with pytest.raises(StudyConfigError, match=r"^study\.json: config\.runs: must be"):
        StudyMeta.from_json(stored)


# --------------------------------------------------------------------------------------------
# The recorded walk = an independent replay


def _replayed(record: RunRecord):
    """The walk replayed on a fresh model of the original terrain, and each obstacle the
    classification at the walked distance counts, crossed or reached, computed from the
    model's Steps (swinging legs and their landings) apart from the worker's code."""
    terrain, robot = load_terrain(_path(record.terrain)), load_robot()
    model = WalkingModel(terrain, robot)
    steps = model.walk(record.actions)
    trunk = (model.trunk(model.start), *(s.trunk_after for s in steps))
    feet = (model.feet(model.start), *(s.feet_after for s in steps))
    landings = [(j, leg, u) for j, s in enumerate(steps, 1) for leg, _, u in s.swings]
    found = []
    records = classify(terrain, robot, record.distance).records
    columns = (records[c].tolist() for c in ("side", "class", "ids", "u_start", "u_end"))
    for side, kind, ids, start, end in zip(*columns, strict=True):
        side, end = str(side), float(end)
        mine = [(j, leg, u) for j, leg, u in landings if leg[0] == side[0].upper() and u > end]
        if mine:
            j, leg, u = mine[0]
            crossed = (True, leg, u, j)
        else:
            names = ("R1", "L1", "R2", "L2", "R3", "L3")
            mine = [(f, n) for n, f in zip(names, feet[-1], strict=True) if n[0] == side[0].upper()]
            u, leg = max(mine, key=lambda item: item[0])  # the first of equals, in leg order
            crossed = (False, leg, u, None)
        ids = tuple(str(i) for i in ids)
        found.append(Crossing(side, str(kind), ids, float(start), end, *crossed))
    return trunk, feet, tuple(found)


def test_the_recorded_walks_and_crossings_are_an_independent_replay(study: Path) -> None:
    counted = crossed = stuck = 0
    for record in _records(study):
        trunk, feet, crossings = _replayed(record)
        assert record.trunk == trunk and record.feet == feet, record.key
        assert record.crossings == crossings, record.key
        assert record.trunk[-1] == pytest.approx(record.distance)
        counted += len(crossings)
        crossed += sum(c.crossed for c in crossings)
        stuck += record.stopped_at is not None
    assert crossed and counted - crossed  # both kinds occur
    assert stuck  # the strip's stuck walks are recorded too


def test_the_strip_records_where_the_stuck_tripod_stands(study: Path) -> None:
    record = folder.read_run(study, "strip", "tripod", 15, 0)
    assert record.stopped_at == 13 and record.distance == 94.0
    assert len(record.feet) == 14 and record.trunk[-1] == 94.0
    by_id = {c.ids: c for c in record.crossings}
    # rock-07 (left, 130.5-141.5) and rock-08 (right, 128.5-143.5) block the walker: reached
    assert not by_id[("rock-07",)].crossed and by_id[("rock-07",)].leg == "L1"
    assert not by_id[("rock-08",)].crossed and by_id[("rock-08",)].leg == "R1"
    assert by_id[("rock-08",)].foot_u == 128.0  # R1 at 128 holds the trunk at 94


# --------------------------------------------------------------------------------------------
# Every byte through the bounded reader


def _one_error_line(result) -> str:
    assert result.exit_code == 2, (result.exit_code, result.output, result.stderr)
    assert "Traceback" not in result.output + result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def test_a_map_over_the_input_limit_is_refused_by_a_study(cli, tmp_path, monkeypatch) -> None:
    map_path = tmp_path / "paper-2.geojson"
    shutil.copy(_path("paper-2"), map_path)
    size = map_path.stat().st_size
    study = tmp_path / "study.toml"
    study.write_text(
        '[study]\nname = "big"\nterrains = ["paper-2.geojson"]\nactions = [3]\nruns = 1\n'
        'evaluators = ["tripod"]\n'
    )
    assert study.stat().st_size < size // 2
    monkeypatch.setenv("TERRAINKIT_MAX_INPUT_BYTES", str(size // 2))
    line = _one_error_line(cli("study", study, "-o", tmp_path / "out"))
    assert str(map_path) in line and f"larger than the limit of {size // 2:,} bytes" in line
    assert "input-bytes" in line and "TERRAINKIT_MAX_INPUT_BYTES" in line
    assert not (tmp_path / "out" / "results.csv").exists()
    # and classify says the same of the same file
    assert line.split("error: ", 1)[1] in cli("classify", map_path).stderr


def test_a_run_file_with_nan_is_refused_and_run_again(cli, study: Path, tmp_path) -> None:
    out = tmp_path / "out"
    shutil.copytree(study, out)
    path = out / "runs" / run_filename("paper-3/tripod/m9/r0")
    text = path.read_text()
    data = json.loads(text)
    wrong = text.replace(json.dumps(data["result"]["distance"]), "NaN", 1)
    assert "NaN" in wrong
    path.write_text(wrong)
    with pytest.raises(StudyConfigError) as caught:
        folder.read_run(out, "paper-3", "tripod", 9, 0)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{path}: not JSON (uses NaN")
    study_file = next(study.parent.glob("*.toml"))
    result = cli("study", study_file, "-o", out)
    assert result.exit_code == 0, result.stderr
    warned = [line for line in result.stderr.splitlines() if str(path) in line]
    assert len(warned) == 1 and "uses NaN" in warned[0] and "running it again" in warned[0]
    assert json.loads(path.read_text()) == data | {"timing": json.loads(path.read_text())["timing"]}
