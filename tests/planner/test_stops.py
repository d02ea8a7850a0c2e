"""planner.stops: the obstacles a blockage names meet the landing windows within the tolerance,
as the walking model blocks ground (an obstacle that blocks only by the tolerance is named)."""

from __future__ import annotations

import pytest

from planner import stops
from planner.model import WalkingModel
from terrainkit import load_terrain
from terrainkit.lanes import TOLERANCE
from terrainkit.robot import Robot

LOG = [[36, 15], [60, 15], [60, 40], [36, 40], [36, 15]]  # 24 mm in front of L1: [36, 60]


def _model(ring: list[list[float]]) -> WalkingModel:
    document = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "id": "log",
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            }
        ],
    }
    return WalkingModel(load_terrain(document, name="log"), Robot())


@pytest.mark.parametrize(
    ("lo", "hi", "named"),
    [
        (50.0, 70.0, True),  # inside
        (60.0, 70.0, True),  # touching its end
        (60.0 + 0.5 * TOLERANCE, 70.0, True),  # beyond its end by less than the tolerance
        (60.0 + 2 * TOLERANCE, 70.0, False),
        (20.0, 36.0 - 0.5 * TOLERANCE, True),  # before its start by less than the tolerance
        (20.0, 36.0 - 2 * TOLERANCE, False),
    ],
)
def test_an_obstacle_is_named_when_it_meets_the_window_within_the_tolerance(
    lo: float, hi: float, named: bool
) -> None:
    model = _model(LOG)
    found = stops.obstacles_in(model.intervals, model.robot, "left", lo, hi)
    assert [o.ids for o in found] == ([("log",)] if named else [])
    assert stops.obstacles_in(model.intervals, model.robot, "right", lo, hi) == ()


def test_the_barrier_blockage_names_the_log() -> None:
    model = _model(LOG)
    walk = model.rollout(lambda k, sid, options: 0, 20)
    blockage = model.blockage(walk.end)
    assert blockage is not None and blockage.u == 1.0
    (leg,) = blockage.no_foothold
    assert leg.leg == "L1" and [o.ids for o in leg.obstacles] == [("log",)]
    assert (leg.obstacles[0].start, leg.obstacles[0].end, leg.obstacles[0].kind) == (
        36.0,
        60.0,
        "large",
    )
