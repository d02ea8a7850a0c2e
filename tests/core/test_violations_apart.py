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


def _apart_dense(left: IntervalSet, right: IntervalSet, big_l, big_r, robot: Robot) -> bool:  # type: ignore[no-untyped-def]
    """The early answer over every pair at once (what ``_apart`` computed before it bisected)."""
    starts_l, ends_l = left.starts[big_l], left.ends[big_l]
    starts_r, ends_r = right.starts[big_r], right.ends[big_r]
    gaps = np.maximum(starts_l[:, None], starts_r) - np.minimum(ends_l[:, None], ends_r)
    values = np.abs(np.concatenate([starts_l, ends_l, starts_r, ends_r]))
    scale = max(1.0, float(values.max()), *(abs(c) for c in robot.centers), robot.max_step)
    return bool((gaps > robot.max_step + 2 * TOLERANCE + 1e-9 * scale).all())


FAR_SPAN = st.tuples(
    st.integers(-3000, 3000), st.sampled_from([0.5, 4, 12, 12.5, 13, 25, 300])
).map(lambda t: (t[0] / 2, t[0] / 2 + t[1]))


@settings(max_examples=400, deadline=None)
@given(
    st.lists(st.one_of(SPAN, FAR_SPAN), min_size=1, max_size=12),
    st.lists(st.one_of(SPAN, FAR_SPAN), min_size=1, max_size=12),
    ROBOTS,
    st.data(),
)
def test_the_bisected_early_answer_is_the_dense_ones(
    left: list, right: list, robot: Robot, data: st.DataObject
) -> None:
    sides = _side("left", left, 0), _side("right", right, 100)
    picks = [
        np.array(sorted(data.draw(st.sets(st.integers(0, len(s.starts) - 1), min_size=1))))
        for s in sides
    ]
    expected = _apart_dense(*sides, *picks, robot)
    assert _method._apart(*sides, *picks, robot) is expected


def test_far_apart_sides_are_apart_and_near_ones_not() -> None:
    robot = Robot()
    left = _side("left", [(float(a), a + 13.0) for a in range(0, 4000, 40)], 0)
    right = _side("right", [(a + 10_000.0, a + 10_013.0) for a in range(0, 4000, 40)], 1000)
    big = np.arange(100)
    assert _method._apart(left, right, big, big, robot) and _apart_dense(
        left, right, big, big, robot
    )
    near = _side("right", [(a + 20.0, a + 33.0) for a in range(0, 4000, 40)], 1000)
    assert not _method._apart(left, near, big, big, robot)
    assert not _apart_dense(left, near, big, big, robot)
