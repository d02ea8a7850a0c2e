"""The optional Gymnasium environment."""

from __future__ import annotations

import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from planner.env import ENV_ID, HexapodWalkEnv  # noqa: E402
from planner.model import WalkingModel  # noqa: E402
from terrainkit.errors import ParameterError  # noqa: E402


def test_registered_id_passes_check_env():
    env = gymnasium.make(ENV_ID, m=6)
    check_env(env.unwrapped, skip_render_check=True)


def test_make_imports_the_module_itself():
    env = gymnasium.make(f"planner.env:{ENV_ID}", m=3)
    observation, info = env.reset(seed=0)
    assert observation.shape == (12,)
    assert info["distance"] == 0.0


def test_tripod_episode_walks_like_the_model(flat, robot):
    env = HexapodWalkEnv(flat, robot, m=5)
    model = WalkingModel(flat, robot)
    a, b = model.action_index[("R1", "L2", "R3")], model.action_index[("L1", "R2", "L3")]
    env.reset(seed=0)
    rewards, truncated = [], False
    for action in [a, b, a, b, a]:
        _, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        assert not terminated
    assert rewards == [0.0, 12.0, 12.0, 12.0, 12.0]
    assert truncated
    assert info["distance"] == 48.0


def test_unavailable_action_moves_nothing(flat, robot):
    env = HexapodWalkEnv(flat, robot, m=5, reward_unit="m")
    a = env.model.action_index[("R1", "L2", "R3")]
    env.reset()
    first = env.step(a)
    second = env.step(a)  # R1 is already at its LW front and nothing can advance
    assert first[4]["action_mask"][a] == 0
    assert second[1] == 0.0
    assert (second[0] == first[0]).all()


def test_stuck_walker_terminates(make_terrain, robot):
    env = HexapodWalkEnv(make_terrain([("left", 36, 61), ("right", 36, 61)]), robot, m=50)
    env.reset(seed=0)
    terminated = False
    for _ in range(50):
        mask = env._info()["action_mask"]
        if not mask.any():
            break
        _, _, terminated, _, _ = env.step(int(mask.nonzero()[0][0]))
        if terminated:
            break
    assert terminated


def test_env_parameters_are_validated():
    with pytest.raises(ParameterError, match="'m' parameter"):
        HexapodWalkEnv(m=0)
    with pytest.raises(ParameterError, match="'reward_unit' parameter"):
        HexapodWalkEnv(reward_unit="km")
