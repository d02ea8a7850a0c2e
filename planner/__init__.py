"""planner: the paper's six-legged walking model and pluggable evaluators of terrains.

An evaluator answers: how far does the hexapod get through a terrain in ``m`` actions, and with
which actions? The paper's learner (``qlearning``), the exact optimum (``optimal``), a tripod
gait, random actions and the replay of a given gait are built in; other packages add theirs
through the ``terrainkit.evaluators`` entry-point group.

    >>> import planner
    >>> from terrainkit import load_robot
    >>> from terrainkit import load_terrain
    >>> flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
    >>> result = planner.get_evaluator("optimal").evaluate(flat, load_robot(), m=6)
    >>> result.distance, planner.format_actions(result.actions[:2])
    (60.0, 'R1+L2+R3,L1+R2+L3')
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from planner._gym_hook import register_env_with_gymnasium as _register_env
from terrainkit._lazy import lazy_exports

if TYPE_CHECKING:  # for type checkers; at run time each name is imported on first use
    from planner.actions import (
        TRIPODS,
        Action,
        action_set,
        format_actions,
        parse_actions,
        stability_margin,
    )
    from planner.baselines import RandomEvaluator, ReplayEvaluator, TripodEvaluator
    from planner.checker import ConformanceError, check_evaluator, check_walk
    from planner.evaluation import BaseEvaluator, Evaluation, Evaluator
    from planner.model import DEFAULT_RESOLUTION, Step, WalkingModel
    from planner.optimal import OptimalEvaluator, optimal_values
    from planner.qlearning import QLearningEvaluator
    from planner.registry import (
        ENTRY_POINT_GROUP,
        EvaluatorSpec,
        RegistrationWarning,
        evaluator_names,
        evaluator_spec,
        get_evaluator,
        register,
    )
    from planner.schedules import boltzmann, learning_rate, temperature

#: Where each exported name lives: ``import planner`` imports none of them (numpy, shapely and
#: the walking model wait until a name is used), so a command's module starts fast.
_EXPORTS: dict[str, list[str]] = {
    "planner.actions": [
        "TRIPODS",
        "Action",
        "action_set",
        "format_actions",
        "parse_actions",
        "stability_margin",
    ],
    "planner.baselines": ["RandomEvaluator", "ReplayEvaluator", "TripodEvaluator"],
    "planner.checker": ["ConformanceError", "check_evaluator", "check_walk"],
    "planner.evaluation": ["BaseEvaluator", "Evaluation", "Evaluator"],
    "planner.model": ["DEFAULT_RESOLUTION", "Step", "WalkingModel"],
    "planner.optimal": ["OptimalEvaluator", "optimal_values"],
    "planner.qlearning": ["QLearningEvaluator"],
    "planner.registry": [
        "ENTRY_POINT_GROUP",
        "EvaluatorSpec",
        "RegistrationWarning",
        "evaluator_names",
        "evaluator_spec",
        "get_evaluator",
        "register",
    ],
    "planner.schedules": ["boltzmann", "learning_rate", "temperature"],
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())

_register_env()  # registers terrainkit/HexapodWalk-v0 once Gymnasium is imported, if installed

__all__ = [
    "DEFAULT_RESOLUTION",
    "ENTRY_POINT_GROUP",
    "TRIPODS",
    "Action",
    "BaseEvaluator",
    "ConformanceError",
    "Evaluation",
    "Evaluator",
    "EvaluatorSpec",
    "OptimalEvaluator",
    "QLearningEvaluator",
    "RandomEvaluator",
    "RegistrationWarning",
    "ReplayEvaluator",
    "Step",
    "TripodEvaluator",
    "WalkingModel",
    "action_set",
    "boltzmann",
    "check_evaluator",
    "check_walk",
    "evaluator_names",
    "evaluator_spec",
    "format_actions",
    "get_evaluator",
    "learning_rate",
    "optimal_values",
    "parse_actions",
    "register",
    "stability_margin",
    "temperature",
]
