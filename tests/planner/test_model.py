"""Single transitions of the walking model, computed by hand.

Default robot: LWs 12 mm long; relative to the trunk, pair 1 spans [34, 46], pair 2 [-6, 6],
pair 3 [-46, -34]; max_crossing 24. At the start every foot is at the rear of its LW.
"""

from __future__ import annotations

import importlib

import pytest

from planner.model import Rollout, WalkingModel
from terrainkit.classify import classify, survey
from terrainkit.errors import ParameterError, TerrainFileError
from terrainkit.robot import Robot

A = ("R1", "L2", "R3")
B = ("L1", "R2", "L3")
START_FEET = (34.0, 34.0, -6.0, -6.0, -46.0, -46.0)  # R1 L1 R2 L2 R3 L3


def test_start_pose(flat, robot):
    model = WalkingModel(flat, robot)
    assert model.trunk(model.start) == 0.0
    assert model.feet(model.start) == START_FEET
    # r: every foot 12 mm behind its LW front; p: every foot could step 12 mm.
    assert model.observation_vector(model.start) == (12,) * 12


def test_flat_first_tripod_walks_nothing_and_lands_at_the_front(flat, robot):
    (step,) = WalkingModel(flat, robot).walk([A])
    # The stance feet (tripod B) are at the rear of their LWs: the trunk cannot move.
    assert step.advance == 0.0
    assert step.feet_after == (46.0, 34.0, -6.0, 6.0, -34.0, -46.0)


def test_flat_second_tripod_walks_a_full_stroke(flat, robot):
    _first, second = WalkingModel(flat, robot).walk([A, B])
    # Tripod A stands at the front: 12 mm of room; B's feet fly 24 mm to the new LW fronts.
    assert second.advance == 12.0
    assert second.feet_after == (46.0, 58.0, 18.0, 6.0, -34.0, -22.0)
    assert [travel for _, before, after in second.swings for travel in [after - before]] == [
        24.0,
        24.0,
        24.0,
    ]


def test_flat_single_leg_at_the_front_is_unavailable(flat, robot):
    model = WalkingModel(flat, robot)
    after_a = model.step(model.start, A)[0]
    # R1 is at the front of its LW and the stance feet allow no advance: it cannot move forward.
    assert model.step(after_a, ("R1",)) is None
    assert ("R1",) not in model.available(after_a)
    assert ("L1",) in model.available(after_a)


def test_flat_single_leg_after_a_stroke(flat, robot):
    model = WalkingModel(flat, robot)
    sid = model.step(model.step(model.start, A)[0], B)[0]
    # Now A is at the rear, B at the front. Swinging R1 alone: the stance feet of tripod A
    # (L2, R3) are at the rear, so l = 0, and R1 lands at its LW front, 46 + 12 = 58.
    nxt, advance = model.step(sid, ("R1",))
    assert advance == 0.0
    assert model.feet(nxt)[0] == 58.0


def test_small_obstacle_is_stepped_over(make_terrain, robot):
    # A 10 mm rock on the left at [40, 50]: L1 takes off at 34 and lands at 58 as on flat ground.
    model = WalkingModel(make_terrain([("left", 40, 50)]), robot)
    _, second = model.walk([A, B])
    assert second.advance == 12.0
    assert second.feet_after[1] == 58.0


def test_small_obstacle_shortens_the_landing(make_terrain, robot):
    # A rock at [55, 60] covers the front of L1's new LW [46, 58]: L1 lands just short, at 54,
    # and the trunk still advances 12 mm.
    model = WalkingModel(make_terrain([("left", 55, 60)]), robot)
    _, second = model.walk([A, B])
    assert second.advance == 12.0
    assert second.feet_after[1] == 54.0


def test_large_obstacle_reduces_the_advance(make_terrain, robot):
    # A 14 mm rock at [44, 58]: for l = 10..12 L1's new LW [34 + l, 46 + l] lies inside it
    # beyond the take-off point, so the largest advance is l = 9 with L1 landing at 43.
    model = WalkingModel(make_terrain([("left", 44, 58)]), robot)
    _, second = model.walk([A, B])
    assert second.advance == 9.0
    assert second.feet_after[1] == 43.0
    assert second.feet_after[2] == -6.0 + 9.0 + 12.0  # R2 still flies to its LW front


def test_large_obstacle_is_crossed(make_terrain, robot):
    # A 21 mm rock at [36, 57]: L1 flies from 34 to 58, 24 mm, right over it.
    model = WalkingModel(make_terrain([("left", 36, 57)]), robot)
    _, second = model.walk([A, B])
    assert second.advance == 12.0
    assert second.feet_after[1] == 58.0


def test_impassable_obstacle_blocks_the_leg(make_terrain, robot):
    # A 25 mm rock at [36, 61]: L1 can only creep to 35 (l = 1), and from there no landing
    # beyond the rock is within 24 mm: every action that swings L1 is unavailable.
    model = WalkingModel(make_terrain([("left", 36, 61)]), robot)
    _, second = model.walk([A, B])
    assert second.advance == 1.0
    assert second.feet_after[1] == 35.0
    sid = model.step(model.step(model.start, A)[0], B)[0]
    available = model.available(sid)
    assert available
    assert not [a for a in available if "L1" in a]


def test_walk_reports_unavailable_action(flat, robot):
    with pytest.raises(ParameterError, match=r"action 2 \(R1\+L2\+R3\) is not available"):
        WalkingModel(flat, robot).walk([A, A])


def test_non_stable_action_is_refused(flat, robot):
    expected = (
        r"The 'action' parameter of WalkingModel.replay must be an int in \[0, 15\] or one of "
        r"the actions R1,L1,.* of robot 'default'; got \('R1', 'L1'\) instead\.$"
    )
    with pytest.raises(ParameterError, match=expected) as error:
        WalkingModel(flat, robot).walk([("R1", "L1")])
    assert error.value.parameter == "action"


def test_start_foot_on_an_obstacle_is_an_error(make_terrain, robot):
    terrain = make_terrain([("right", 30, 36)])
    with pytest.raises(TerrainFileError, match=r"start: foot R1 .* stands on obstacle 'rock-0'"):
        WalkingModel(terrain, robot)


def test_states_are_interned(flat, robot):
    model = WalkingModel(flat, robot)
    one = model.walk([A, B, A])
    again = model.walk([A, B, A])
    assert one == again
    before = model.n_states
    model.walk([A, B, A])
    assert model.n_states == before


def test_flat_gait_repeats_observations(flat, robot):
    # After one stroke the flat tripod gait alternates between two observations.
    model = WalkingModel(flat, robot)
    sid = model.start
    seen = []
    for action in [A, B] * 4:
        sid = model.step(sid, action)[0]
        seen.append(model.observation(sid))
    assert seen[2:] == seen[:2] * 3


def test_custom_action_subset(flat, robot):
    model = WalkingModel(flat, robot, actions=[A, B])
    assert model.actions == (A, B)
    expected = (
        r"The 'actions' parameter of WalkingModel must be None or a sequence of the actions "
        r"R1,L1,.* of robot 'default'; got \[\('R1', 'L1'\)\] instead\.$"
    )
    with pytest.raises(ParameterError, match=expected) as error:
        WalkingModel(flat, robot, actions=[("R1", "L1")])
    assert error.value.parameter == "actions"


def test_resolution_is_validated(flat, robot):
    with pytest.raises(ParameterError, match="The 'resolution' parameter"):
        WalkingModel(flat, robot, resolution=0)


def test_half_millimetre_grid(make_terrain, robot):
    # On a 0.5 mm grid the foot of the 14 mm rock case lands at 43.5 and the trunk moves 9.5.
    model = WalkingModel(make_terrain([("left", 44, 58)]), robot, resolution=0.5)
    _, second = model.walk([A, B])
    assert second.advance == 9.5
    assert second.feet_after[1] == 43.5


def test_other_robot_geometry(flat):
    wide = Robot(max_step=20.0, max_crossing=30.0, centers=(50.0, 0.0, -50.0))
    _, second = WalkingModel(flat, wide).walk([A, B])
    # A 20 mm stroke, but each swinging foot flies at most 30 mm: rear 40 -> 40 + 30 = 70,
    # within the new LW [40 + 20, 60 + 20].
    assert second.advance == 20.0
    assert second.feet_after[1] == 70.0


def test_evaluations_share_one_model_per_terrain_and_thread(flat, robot):
    from planner.evaluation import shared_model

    assert shared_model(flat, robot) is shared_model(flat, robot)
    assert shared_model(flat, Robot(max_step=10.0, max_crossing=20.0)) is not shared_model(
        flat, robot
    )


def test_shared_models_are_bounded(make_terrain, robot):
    from planner.evaluation import SHARED_MODELS, _shared, shared_model

    terrains = [make_terrain([("left", 60 + k, 66 + k)]) for k in range(SHARED_MODELS + 3)]
    for terrain in terrains:
        shared_model(terrain, robot)
    assert len(_shared.models) == SHARED_MODELS
    assert shared_model(terrains[-1], robot) is shared_model(terrains[-1], robot)


# The one walk loop


def tripods_in_turn(model):
    a, b = model.action_index[A], model.action_index[B]
    return lambda k, sid, options: options[0].index((a, b)[k % 2])


def test_rollout_of_the_tripods_on_flat_ground(flat, robot):
    model = WalkingModel(flat, robot)
    walk = model.rollout(tripods_in_turn(model), 4)
    assert isinstance(walk, Rollout) and len(walk) == 4
    # The first tripod only lifts its feet to the LW fronts; each later one carries the trunk a
    # whole LW (12 ticks of 1 mm).
    assert walk.advances == (0, 12, 12, 12)
    assert [model.actions[a] for a in walk.actions] == [A, B, A, B]
    assert walk.states[0] == model.start and len(walk.states) == 5
    assert [model.trunk(sid) for sid in walk.states] == [0, 0, 12, 24, 36]
    assert walk.end == walk.states[-1]


def test_rollout_asks_with_the_step_the_state_and_its_transitions(flat, robot):
    model = WalkingModel(flat, robot)
    seen = []

    def first(k, sid, options):
        seen.append((k, sid, options))
        return 0

    walk = model.rollout(first, 3)
    assert [k for k, _, _ in seen] == [0, 1, 2]
    assert [sid for _, sid, _ in seen] == list(walk.states[:3])
    assert all(options == model.transitions(sid) for _, sid, options in seen)
    # The first available action each time: R1 (0 ticks), then L1 ... as transitions order.
    assert walk.actions == tuple(options[0][0] for _, _, options in seen)


def test_rollout_ends_where_choose_says_none(flat, robot):
    model = WalkingModel(flat, robot)
    choose = tripods_in_turn(model)
    walk = model.rollout(lambda k, sid, options: None if k == 2 else choose(k, sid, options), 6)
    assert walk.advances == (0, 12) and len(walk.states) == 3


def test_rollout_ends_where_no_action_is_available(make_terrain, robot):
    # 33 mm rocks (impassable: > 24) ahead of both front feet at u = 47: a front foot never gets
    # past u = 46, so the trunk never passes 46 - 34 = 12 and the walk gets stuck.
    model = WalkingModel(make_terrain([("left", 47, 80), ("right", 47, 80)]), robot)
    walk = model.rollout(lambda k, sid, options: 0, 100)
    assert len(walk) < 100
    assert model.transitions(walk.end)[0] == ()
    assert model.trunk(walk.end) <= 12


def test_greedy_choice_over_a_q_table(flat, robot):
    # The documented learner's use: one dict lookup per step, ties to the earlier action.
    model = WalkingModel(flat, robot)
    b = model.action_index[B]
    q_table = {model.observation(model.start): [0.0] * len(model.actions)}
    q_table[model.observation(model.start)][b] = 1.0

    def greedy(k, sid, transitions):
        row = q_table.get(model.observation(sid))
        if row is None:
            return 0
        values = [row[a] for a in transitions[0]]
        return values.index(max(values))

    walk = model.rollout(greedy, 2)
    assert walk.actions[0] == b and walk.advances[0] == 0
    # Then a state the table has no row for: the first available action.
    assert walk.actions[1] == model.transitions(walk.states[1])[0][0]


def test_replay_is_the_rollout_of_given_actions(flat, robot):
    model = WalkingModel(flat, robot)
    assert model.replay([A, B, A]) == model.rollout(tripods_in_turn(model), 3)
    steps = model.walk([A, B, A])
    assert [s.advance for s in steps] == [0.0, 12.0, 12.0]
    # After A, B the B feet are at their LW fronts and the A feet (stance) at the rears: B again
    # can move nothing.
    with pytest.raises(ParameterError, match=r"^action 3 \(L1\+R2\+L3\) is not available with "
                       r"the trunk at u = 12 mm on flat") as error:  # fmt: skip
        model.replay([A, B, B])
    assert error.value.parameter == "actions"


def test_replay_into_a_dead_end_names_the_action_it_could_not_take(make_terrain, robot):
    model = WalkingModel(make_terrain([("left", 47, 80), ("right", 47, 80)]), robot)
    stuck = model.rollout(lambda k, sid, options: 0, 100)
    actions = [model.actions[a] for a in stuck.actions] + [A]
    with pytest.raises(ParameterError, match=rf"^action {len(stuck) + 1} \(R1\+L2\+R3\)"):
        model.replay(actions)


# The survey the model walks over


def test_the_model_walks_over_the_memoised_survey(make_terrain, robot):
    terrain = make_terrain([("left", 60, 70)])
    measured = survey(terrain, robot)
    assert WalkingModel(terrain, robot).survey is measured
    assert WalkingModel(measured).survey is measured
    assert WalkingModel(measured, robot).intervals is measured.intervals
    assert WalkingModel(terrain, robot).distance() == 140.0  # the start's distance


def test_a_classified_terrain_is_not_measured_again_for_the_model(make_terrain, robot, monkeypatch):
    module = importlib.import_module("terrainkit.classify")
    calls = []
    real = module._measure
    monkeypatch.setattr(module, "_measure", lambda t, r: calls.append(r) or real(t, r))
    terrain = make_terrain([("left", 60, 70)])
    classify(terrain, robot, 50)
    WalkingModel(terrain, robot).rollout(lambda k, sid, options: 0, 5)
    assert calls == [robot]


def test_the_model_needs_a_robot_that_matches_its_survey(flat, robot):
    with pytest.raises(ParameterError, match=r"^The 'robot' parameter of WalkingModel must be a "
                       r"Robot; got None instead\.$") as error:  # fmt: skip
        WalkingModel(flat)
    assert error.value.parameter == "robot"
    other = Robot(max_step=10.0, max_crossing=20.0)
    with pytest.raises(ParameterError, match="must be None or the survey's robot"):
        WalkingModel(survey(flat, robot), other)
    with pytest.raises(ParameterError, match="'terrain' parameter of WalkingModel must be a "):
        WalkingModel("flat.geojson", robot)
