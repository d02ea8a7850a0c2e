"""One parameter check: every public function words a bad parameter the same way.

The template is ``The 'x' parameter of F must be ...; got ... instead.``; the error carries the
parameter's name. The wordings below are written out by hand, so that a changed constraint or
template shows up here.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from planner.actions import action_set, format_actions
from planner.env import HexapodWalkEnv
from planner.model import WalkingModel
from planner.registry import get_evaluator, register
from terrainkit import ParameterError, Robot, classify, survey
from terrainkit._validation import SHARED, Real, check, message
from terrainkit.generate import generate_terrain, generate_terrains
from tests.core.builders import lane_terrain

FLAT = lane_terrain((), name="flat")
ROBOT = Robot()
ACTIONS = format_actions(action_set(ROBOT))


def _evaluate(name, m=3, seed=None, **params):
    return lambda: get_evaluator(name, **params).evaluate(FLAT, ROBOT, m, seed=seed)


def _step(action):
    env = HexapodWalkEnv(FLAT, ROBOT, m=3)
    env.reset(seed=0)
    return lambda: env.step(action)


M = "an int in [1, inf)"
SEED = "None or an int in [0, inf)"
DISTANCE = "a float in [0, inf)"

# (owner, parameter, bad value, call, allowed): the call raises for the bad value.
CASES = [
    ("classify", "distance", -1.0, lambda: classify(FLAT, ROBOT, -1.0), f"None or {DISTANCE}"),
    ("classify", "distance", "5", lambda: survey(FLAT, ROBOT).classify("5"), f"None or {DISTANCE}"),
    ("survey", "robot", None, lambda: survey(FLAT, None), "a Robot"),
    ("generate_terrain", "distance", -5, lambda: generate_terrain(distance=-5), DISTANCE),
    ("generate_terrain", "small_left", -1, lambda: generate_terrain(small_left=-1),
     "an int in [0, inf)"),
    ("generate_terrain", "seed", -1, lambda: generate_terrain(seed=-1),
     f"{SEED}, a numpy.random.Generator or a numpy.random.SeedSequence"),
    ("generate_terrain", "shapes", "round", lambda: generate_terrain(shapes="round"),
     "a str among {'rect', 'convex', 'any'}"),
    ("generate_terrains", "count", 0, lambda: next(generate_terrains(0)), M),
    ("generate_terrains", "distance", float("nan"),
     lambda: next(generate_terrains(1, distance=float("nan"))), DISTANCE),
    ("generate_terrains", "seed", 1.5, lambda: next(generate_terrains(1, seed=1.5)),
     f"{SEED} or a numpy.random.SeedSequence"),
    ("generate_terrains", "small_left", (3, 1),
     lambda: next(generate_terrains(1, counts={"small_left": (3, 1)})),
     "an int in [0, inf) or a range (lo, hi) of them with lo <= hi"),
    ("WalkingModel", "resolution", 0, lambda: WalkingModel(FLAT, ROBOT, resolution=0),
     "a float in (0, inf)"),
    ("WalkingModel", "resolution", 13, lambda: WalkingModel(FLAT, ROBOT, resolution=13),
     "a float in (0, inf) that leaves room in a 12 mm workspace"),
    ("WalkingModel", "robot", None, lambda: WalkingModel(FLAT), "a Robot"),
    ("WalkingModel", "actions", [("R1", "L1")],
     lambda: WalkingModel(FLAT, ROBOT, actions=[("R1", "L1")]),
     f"None or a sequence of the actions {ACTIONS} of robot 'default'"),
    ("WalkingModel.step", "action", 16, lambda: WalkingModel(FLAT, ROBOT).step(0, 16),
     f"an int in [0, 15] or one of the actions {ACTIONS} of robot 'default'"),
    ("HexapodWalkEnv", "m", 0, lambda: HexapodWalkEnv(FLAT, ROBOT, m=0), M),
    ("HexapodWalkEnv", "reward_unit", "km", lambda: HexapodWalkEnv(FLAT, ROBOT, reward_unit="km"),
     "a str among {'m', 'mm'}"),
    ("HexapodWalkEnv", "render_mode", "human",
     lambda: HexapodWalkEnv(FLAT, ROBOT, render_mode="human"),
     "None or a str among {'ansi', 'rgb_array'}"),
    ("HexapodWalkEnv", "invalid_action", "ignore",
     lambda: HexapodWalkEnv(FLAT, ROBOT, invalid_action="ignore"),
     "a str among {'noop', 'penalty', 'terminate'}"),
    ("HexapodWalkEnv.step", "action", 16, _step(16), "an int in [0, 15]"),
    ("qlearning", "reward_unit", "km", _evaluate("qlearning", reward_unit="km"),
     "a str among {'m', 'mm'}"),
    ("register", "name", "", lambda: register("", "a:b"), "a non-empty str"),
    ("register", "entry_point", "a.b", lambda: register("x", "a.b"),
     "a factory or a str 'module:attribute'"),
    ("replay", "m", 2, _evaluate("replay", m=2, actions="R1+L2+R3"),
     "the number of actions to replay (1)"),
]  # fmt: skip
for name in ("qlearning", "optimal", "tripod", "random", "replay"):
    params = {"actions": "R1+L2+R3"} if name == "replay" else {}
    CASES += [
        (name, "m", 0, _evaluate(name, m=0, **params), M),
        (name, "m", 2.0, _evaluate(name, m=2.0, **params), M),
        (name, "seed", -3, _evaluate(name, m=1, seed=-3, **params), SEED),
    ]


@pytest.mark.parametrize(
    ("owner", "parameter", "value", "call", "allowed"),
    CASES,
    ids=[f"{c[0]}-{c[1]}-{c[2]!r}" for c in CASES],
)
def test_every_public_function_uses_the_one_template(owner, parameter, value, call, allowed):
    with pytest.raises(ParameterError) as error:
        call()
    expected = f"The {parameter!r} parameter of {owner} must be {allowed}; got {value!r} instead."
    assert str(error.value) == expected
    assert error.value.parameter == parameter


#: What one function accepts on top of a shared parameter's constraint.
_EXTENSIONS = (
    ", a numpy.random.Generator or a numpy.random.SeedSequence",
    " or a numpy.random.SeedSequence",
    " that leaves room in a 12 mm workspace",
)


def _core(allowed: str) -> str:
    # The wording without the "None or" of a function that also takes None and without what one
    # function accepts on top of it.
    core = allowed.removeprefix("None or ")
    for extension in _EXTENSIONS:
        core = core.removesuffix(extension)
    return core


def test_the_same_parameter_has_the_same_wording_everywhere():
    wordings: dict[str, set[str]] = {}
    for owner, parameter, value, _call, allowed in CASES:
        if (owner, parameter, value) == ("replay", "m", 2):  # replay's own rule, checked after
            continue
        if parameter in SHARED or parameter == "robot":
            wordings.setdefault(parameter, set()).add(_core(allowed))
    assert wordings == {
        "m": {M},
        "seed": {"an int in [0, inf)"},
        "distance": {DISTANCE},
        "resolution": {"a float in (0, inf)"},
        "reward_unit": {"a str among {'m', 'mm'}"},
        "robot": {"a Robot"},
    }
    assert {str(SHARED[name]) for name in ("m", "distance", "resolution", "reward_unit")} == {
        M,
        DISTANCE,
        "a float in (0, inf)",
        "a str among {'m', 'mm'}",
    }
    assert str(SHARED["seed"]) == SEED


def test_the_message_template():
    assert message("F", "x", Real(0.0, 1.0, "left"), 1.5) == (
        "The 'x' parameter of F must be a float in [0, 1); got 1.5 instead."
    )
    with pytest.raises(ParameterError) as error:
        check("F", "x", np.float64(2.0), Real(0.0, 1.0))
    value = repr(np.float64(2.0))  # np.float64(2.0) from NumPy 2 on, 2.0 before
    assert (
        str(error.value)
        == f"The 'x' parameter of F must be a float in [0, 1]; got {value} instead."
    )


def test_a_parameter_error_keeps_its_parameter_through_pickling():
    error = ParameterError("The 'm' parameter of tripod must be ...", parameter="m")
    again = pickle.loads(pickle.dumps(error))
    assert (type(again), str(again), again.parameter) == (ParameterError, str(error), "m")
    plain = pickle.loads(pickle.dumps(ParameterError("no parameter")))
    assert (str(plain), plain.parameter) == ("no parameter", None)
