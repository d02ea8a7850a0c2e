"""The optional Gymnasium environment."""

from __future__ import annotations

import numpy as np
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


@pytest.mark.parametrize(
    ("mode", "reward", "terminated"),
    [("noop", 0.0, False), ("penalty", -0.012, False), ("terminate", 0.0, True)],
)
def test_unavailable_action_moves_nothing(flat, robot, mode, reward, terminated):
    # penalty: minus the robot's max_step (12 mm), here in metres
    env = HexapodWalkEnv(flat, robot, m=5, reward_unit="m", invalid_action=mode)
    a = env.model.action_index[("R1", "L2", "R3")]
    env.reset()
    first = env.step(a)
    second = env.step(a)  # R1 is already at its LW front and nothing can advance
    assert first[4]["action_mask"][a] == 0
    assert (first[4]["invalid_action"], second[4]["invalid_action"]) == (False, True)
    assert second[1] == pytest.approx(reward, abs=1e-15)
    assert (second[0] == first[0]).all()
    assert (second[2], second[3]) == (terminated, False)
    assert second[4]["distance"] == first[4]["distance"]


def test_stuck_walker_terminates(make_terrain, robot):
    env = HexapodWalkEnv(make_terrain([("left", 36, 61), ("right", 36, 61)]), robot, m=50)
    env.reset(seed=0)
    terminated = False
    for _ in range(50):
        mask = env.action_masks()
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
    with pytest.raises(ParameterError, match="'invalid_action' parameter"):
        HexapodWalkEnv(invalid_action="ignore")
    with pytest.raises(ParameterError, match="'render_mode' parameter"):
        HexapodWalkEnv(render_mode="human")


def _masks_against_the_model(env, model, sid):
    """The env's two masks, checked against the model's available actions in state ``sid``."""
    available = set(model.available(sid))
    expected = [action in available for action in model.actions]
    mask = env.action_masks()
    assert mask.dtype == bool and mask.shape == (env.action_space.n,)
    assert mask.tolist() == expected
    info_mask = env._info()["action_mask"]
    assert info_mask.dtype == np.int8 and info_mask.tolist() == [int(e) for e in expected]


@pytest.mark.parametrize(
    "rocks",
    [(), (("left", 44, 58), ("right", 70, 90)), (("left", 36, 61), ("right", 36, 61))],
    ids=["flat", "rocks", "stuck"],
)
def test_action_masks_are_the_models_available_actions(make_terrain, robot, rocks):
    # A seeded walk of masked random actions (the way MaskablePPO explores): at every step both
    # masks are exactly the model's available actions in the state the model reached by the same
    # actions, and a masked action always moves the walker on as the model says.
    terrain = make_terrain(list(rocks))
    env = HexapodWalkEnv(terrain, robot, m=30)
    model = WalkingModel(terrain, robot)
    observation, info = env.reset(seed=3)
    sid = model.start
    _masks_against_the_model(env, model, sid)
    assert (info["action_mask"] == env.action_masks()).all()
    for _ in range(30):
        if not env.action_masks().any():
            break
        action = int(env.action_space.sample(mask=info["action_mask"]))
        assert env.action_masks()[action]
        observation, reward, terminated, truncated, info = env.step(action)
        sid, advance = model.step(sid, action)
        assert reward == advance and info["distance"] == model.trunk(sid)
        assert observation.tolist() == list(model.observation_vector(sid))
        _masks_against_the_model(env, model, sid)
        assert terminated == (not model.available(sid))
        if terminated or truncated:
            break


def test_action_masks_through_gymnasium_make():
    # MaskablePPO finds action_masks through the wrappers (get_wrapper_attr), as here.
    env = gymnasium.make(ENV_ID, m=4)
    _, info = env.reset(seed=0)
    masks = env.get_wrapper_attr("action_masks")()
    assert masks.dtype == bool and (masks == info["action_mask"].astype(bool)).all()
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("invalid_action", ["penalty", "noop", "terminate"])
@pytest.mark.parametrize("render_mode", [None, "ansi", "rgb_array"])
def test_every_mode_passes_check_env(invalid_action, render_mode):
    env = gymnasium.make(ENV_ID, m=4, invalid_action=invalid_action, render_mode=render_mode)
    check_env(env.unwrapped)


@pytest.mark.parametrize("m", [3, 15])
def test_max_episode_steps_is_m(m):
    env = gymnasium.make(ENV_ID, m=m)
    assert env.spec.max_episode_steps == m
    limits = [w for w in _wrappers(env) if isinstance(w, gymnasium.wrappers.TimeLimit)]
    assert len(limits) == 1 and limits[0]._max_episode_steps == m
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(0)  # mostly unavailable: nothing moves
        steps += 1
        done = terminated or truncated
    assert (steps, truncated) == (m, True)


def _wrappers(env):
    while isinstance(env, gymnasium.Wrapper):
        yield env
        env = env.env


def test_the_plain_id_works_after_import_planner_and_gymnasium_is_imported_lazily():
    import subprocess
    import sys

    code = """
import sys
import planner
print("gymnasium" in sys.modules, "planner.env" in sys.modules)
import gymnasium
env = gymnasium.make("terrainkit/HexapodWalk-v0", m=7)
print("planner.env" in sys.modules, env.spec.max_episode_steps)
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False", "True", "7"]
    absent = (  # as if gymnasium were not installed
        "import sys; sys.modules['gymnasium'] = None; import planner; "
        "print(*(name for name, module in sys.modules.items() if module is not None))"
    )
    done = subprocess.run([sys.executable, "-c", absent], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr  # no gymnasium: import planner still works
    loaded = done.stdout.split()
    assert "planner" in loaded
    assert not any(name.startswith(("gymnasium", "planner.env")) for name in loaded)


def test_rgb_array_draws_the_walk(make_terrain, robot):
    # The image is (H, W, 3) uint8, shows the rock's colour only when there is a rock, and
    # changes as the walker moves.
    from planner.env import PICTURE_SIZE

    terrain = make_terrain([("left", 44, 58)])
    env = HexapodWalkEnv(terrain, robot, m=6, render_mode="rgb_array")
    env.reset(seed=0)
    before = env.render()
    assert before.shape == (PICTURE_SIZE[1], PICTURE_SIZE[0], 3) and before.dtype == np.uint8
    tripods = [env.model.action_index[t] for t in (("L1", "R2", "L3"), ("R1", "L2", "R3"))]
    for action in tripods:
        env.step(action)
    after = env.render()
    assert after.shape == before.shape and (after != before).any()
    brown = np.array([0x8C, 0x6D, 0x4F])
    colours = {tuple(int(c) for c in px) for px in before.reshape(-1, 3)}
    assert tuple(brown) in colours  # the rock is drawn
    flat = HexapodWalkEnv(make_terrain([]), robot, m=6, render_mode="rgb_array")
    flat.reset(seed=0)
    assert not (flat.render() == brown).all(axis=-1).any()  # no rock, no rock colour


def test_ansi_render_names_the_trunk(flat, robot):
    env = HexapodWalkEnv(flat, robot, m=3, render_mode="ansi")
    env.reset(seed=0)
    assert env.render().startswith("trunk 0 mm; feet R1 ")
