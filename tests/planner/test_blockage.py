"""Why a walk stops (WalkingModel.blockage), against hand-computed states and the hand-drawn
strip and barrier maps, and how ``terrainkit plan`` prints it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

import planner
from planner.evaluation import stop_of
from planner.model import WalkingModel
from terrainkit import load_robot, load_terrain

MAPS = Path(__file__).resolve().parents[1] / "data"
A, B = ("R1", "L2", "R3"), ("L1", "R2", "L3")
HELD = ("R1", "R2", "L2", "R3", "L3")


def test_a_hand_computed_barrier(make_terrain, robot) -> None:
    # A 24 mm rock [40, 64] in front of L1. A: l = 0, R1 46, L2 6, R3 -34. B: L1 (34) lands on
    # free ground <= 39 only while 34 + l <= 39: l = 5, L1 39, R2 11, L3 -29. A: L1 stands at
    # the rear of its LW (39 - 5 - 34 = 0): l = 0, R1 51, L2 11, R3 -29 (all at the front).
    # Now L1, the others standing (each 12 mm ahead of its rear), reaches [40, 63] over
    # l = 0 ... 12: all rock; the others' windows open only at l = 1, which L1 forbids.
    model = WalkingModel(make_terrain([("left", 40, 64)]), robot)
    walk = model.replay([A, B, A])
    assert model.state(walk.end) == (5, 51, 39, 11, 11, -29, -29)
    assert model.transitions(walk.end)[0] == ()
    blockage = model.blockage(walk.end)
    assert blockage.u == 5.0
    legs = {leg.leg: leg for leg in blockage.legs}
    l1 = legs["L1"]
    assert (l1.reason, l1.foot, l1.room, l1.needs) == ("no foothold", 39.0, 12.0, None)
    (rock,) = l1.obstacles
    assert (rock.side, rock.start, rock.end, rock.length, rock.kind) == (
        "left",
        40.0,
        64.0,
        24.0,
        "large",
    )
    for name in HELD:
        assert (legs[name].reason, legs[name].held_by, legs[name].needs) == ("held", ("L1",), 1.0)
        assert legs[name].room == 0.0
    names = " + ".join(map(str, rock.ids))
    assert str(blockage) == (
        f"blocked at u = 5 mm: L1 has no foothold ({names}, 24 mm large); R1, R2, L2, R3, L3 "
        "wait at the front of their workspaces, the trunk held back by L1"
    )
    # the tripod gait walks exactly that, and stop_of says where and why it stopped
    result = planner.get_evaluator("tripod").evaluate(model.terrain, robot, 6, model=model)
    assert result.actions == (A, B, A) and result.distance == 5.0
    assert stop_of(result, model) == (3, blockage)


def test_no_blockage_where_an_action_is_available(flat, robot) -> None:
    model = WalkingModel(flat, robot)
    assert model.blockage(model.start) is None
    whole = planner.get_evaluator("tripod").evaluate(flat, robot, 4, model=model)
    assert stop_of(whole, model) is None


@pytest.fixture(scope="module")
def strip() -> WalkingModel:
    return WalkingModel(load_terrain(MAPS / "strip.geojson"), load_robot())


def test_the_strip_blocks_at_94_mm_on_rock_07_and_rock_08(strip) -> None:
    result = planner.get_evaluator("tripod").evaluate(strip.terrain, strip.robot, 15, model=strip)
    at, blockage = stop_of(result, strip)
    assert at == len(result.actions) == 13 and blockage.u == result.distance == 94.0
    legs = {leg.leg: leg for leg in blockage.legs}
    left = strip.intervals.left
    right = strip.intervals.right
    rock07 = left.starts[next(i for i, ids in enumerate(left.ids) if ids == ("rock-07",))]
    rock08 = right.starts[next(i for i, ids in enumerate(right.ids) if ids == ("rock-08",))]
    # each front foot stands on the last free tick before its rock
    assert legs["L1"].foot == math.ceil(rock07) - 1 == 130.0
    assert legs["R1"].foot == math.ceil(rock08) - 1 == 128.0
    # R1 stands at the rear of its LW (128 - 94 - 34 = 0): L1 may take the trunk nowhere, and
    # its window [131, 140] is rock-07 (130.5-141.5); L1, 2 mm ahead of its rear, lets R1 reach
    # [129, 142] over l = 0 ... 2: rock-08 (128.5-143.5). Free ground would need l = 2 for L1
    # (142 = 94 + 2 + 46) and l = 4 for R1 (144).
    assert (legs["L1"].reason, legs["L1"].room, legs["L1"].needs) == ("no foothold", 0.0, 2.0)
    assert (legs["R1"].reason, legs["R1"].room, legs["R1"].needs) == ("no foothold", 2.0, 4.0)
    assert [o.ids for o in legs["L1"].obstacles] == [("rock-07",)]
    assert [o.ids for o in legs["R1"].obstacles] == [("rock-08",)]
    assert {leg.leg for leg in blockage.held} == {"R2", "L2", "R3", "L3"}
    assert all(leg.held_by == ("R1",) for leg in blockage.held)
    assert str(blockage).startswith(
        "blocked at u = 94 mm: R1 has no foothold (rock-08, 15 mm large), "
        "L1 (rock-07, 11 mm small); R2, L2, R3, L3 wait"
    )


def test_lengths_and_classes_are_the_classifications(strip) -> None:
    from terrainkit.classify import survey

    records = survey(strip.terrain, strip.robot).classify().records
    result = planner.get_evaluator("tripod").evaluate(strip.terrain, strip.robot, 15, model=strip)
    for obstacle in stop_of(result, strip)[1].obstacles:
        row = records[
            (records["side"] == obstacle.side) & (records["u_start"] == obstacle.start)
        ].iloc[0]
        assert tuple(row["ids"]) == obstacle.ids
        assert (row["length"], row["class"]) == (obstacle.length, obstacle.kind)


def test_plan_prints_why_it_stopped(cli) -> None:
    table = cli("plan", MAPS / "strip.geojson", "-m", "15", "--evaluator", "tripod")
    assert table.exit_code == 0
    line = table.stdout.splitlines()[1]
    assert line.startswith(
        "walked 94 mm in 13 actions (stuck after 13 of 15: blocked at u = 94 mm: R1 has no "
        "foothold (rock-08, 15 mm large), L1 (rock-07, 11 mm small);"
    )
    raw = cli(
        "plan", MAPS / "barrier.geojson", "-m", "15", "--evaluator", "optimal", "--format", "json"
    )
    assert raw.exit_code == 0
    data = json.loads(raw.stdout)
    assert data["stopped_at"] == len(data["actions"]) < 15
    assert data["stop_reason"] == data["blockage"]["reason"]
    assert data["stop_reason"].startswith("blocked at u = 1 mm: L1 has no foothold (log, 24 mm")
    l1 = next(leg for leg in data["blockage"]["legs"] if leg["leg"] == "L1")
    assert l1["obstacles"][0]["ids"] == ["log"] and l1["obstacles"][0]["class"] == "large"


def test_plan_json_of_a_whole_walk_has_null_stop_members(cli, paper_terrain_path) -> None:
    raw = cli("plan", paper_terrain_path(3), "-m", "9", "--evaluator", "tripod", "--format", "json")
    data = json.loads(raw.stdout)
    assert len(data["actions"]) == 9
    assert (data["stopped_at"], data["stop_reason"], data["blockage"]) == (None, None, None)
    table = cli("plan", paper_terrain_path(3), "-m", "9", "--evaluator", "tripod")
    assert "stuck" not in table.stdout
