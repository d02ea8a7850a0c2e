"""The opposite-workspace check's early answer (``terrainkit._method._apart``): when every big
left interval lies farther from every big right one than a leg workspace spans, there is no
violation, and :func:`violations` says so without the per-pair search. Both answers are the
search's, on random intervals at every distance from each other (touching the limit too)."""

from __future__ import annotations

from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from terrainkit import _method
from terrainkit.lanes import TOLERANCE, Intervals, IntervalSet
from terrainkit.robot import Robot


def _side(side: str, spans: list[tuple[float, float]], first_id: int) -> IntervalSet:
    spans = sorted(spans)
    merged: list[list[float]] = []
    for a, b in spans:  # disjoint and sorted, as the lanes make them
        if merged and a <= merged[-1][1] + 2 * TOLERANCE:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    n = len(merged)
    starts = np.array([a for a, _ in merged], dtype=float)
    ends = np.array([b for _, b in merged], dtype=float)
    ids = tuple(range(first_id, first_id + n))
    return IntervalSet(side, starts, ends, np.arange(n), np.arange(n + 1), ids)  # type: ignore[arg-type]


SPAN = st.tuples(st.integers(-80, 200), st.sampled_from([4, 12, 12.5, 13, 20, 24, 25, 30])).map(
    lambda t: (float(t[0]), float(t[0] + t[1]))
)
ROBOTS = st.sampled_from(
    [Robot(), Robot(max_step=10.0, max_crossing=15.0), Robot(max_step=20.0, max_crossing=40.0)]
)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(SPAN, max_size=5),
    st.lists(SPAN, max_size=5),
    ROBOTS,
    st.sampled_from([0.0, 40.0, 140.0, 500.0]),
)
def test_the_early_answer_is_the_searchs(
    left: list, right: list, robot: Robot, distance: float
) -> None:
    intervals = Intervals(robot, _side("left", left, 0), _side("right", right, 100))
    fast = _method.violations(robot, intervals, distance)
    with mock.patch.object(_method, "_apart", lambda *args: False):
        full = _method.violations(robot, intervals, distance)
    assert fast == full


def test_apart_by_just_more_than_a_workspace() -> None:
    robot = Robot()  # max_step 12
    slack = 2 * TOLERANCE
    for gap, expected in ((robot.max_step + slack + 1e-3, True), (robot.max_step + slack, False)):
        left = _side("left", [(0.0, 20.0)], 0)
        right = _side("right", [(20.0 + gap, 45.0 + gap)], 100)
        big = np.array([0])
        assert _method._apart(left, right, big, big, robot) is expected
    # just within a workspace: the search finds the violation
    left = _side("left", [(0.0, 20.0)], 0)
    right = _side("right", [(31.0, 56.0)], 100)
    found = _method.violations(robot, Intervals(robot, left, right), 200.0)
    assert found and not _method._apart(left, right, np.array([0]), np.array([0]), robot)
