"""A greedy evaluator: at every step the available action that walks farthest.

With ``lookahead = k`` it picks the action that begins the farthest walk of the next ``k``
actions (``k = 1``: the farthest single action); ties go to the earlier action of the model's
action order. Deterministic, so the seed is accepted and ignored.

It follows the evaluator protocol (:class:`planner.evaluation.Evaluator`) without deriving
from :class:`planner.BaseEvaluator`: ``name``, ``params``, ``deterministic``, ``learner`` and
``evaluate(terrain, robot, m, seed=None, *, model=None, progress=None)``.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from planner import Evaluation, WalkingModel
from planner.evaluation import Progress
from terrainkit.errors import ParameterError
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = ["GreedyEvaluator"]


class GreedyEvaluator:
    """The available action that starts the farthest walk of the next lookahead actions.

    Parameters
    ----------
    lookahead
        How many actions ahead to compare (1: the farthest single action).
    """

    name = "greedy"
    deterministic = True
    learner = False

    def __init__(self, *, lookahead: int = 1) -> None:
        self.lookahead = lookahead

    @property
    def params(self) -> dict[str, Any]:
        return {"lookahead": self.lookahead}

    def validate(self) -> None:
        """Refuse a bad ``lookahead`` (the registry calls this when it creates the evaluator)."""
        value = self.lookahead
        if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= 6:
            raise ParameterError(
                f"The 'lookahead' parameter of greedy must be an int in [1, 6]; "
                f"got {self.lookahead!r} instead.",
                parameter="lookahead",
            )

    def evaluate(
        self,
        terrain: Terrain,
        robot: Robot,
        m: int,
        seed: int | None = None,
        *,
        model: WalkingModel | None = None,
        progress: Progress | None = None,
    ) -> Evaluation:
        """Walk ``m`` actions greedily; ``progress(done, m)`` after each one when given."""
        self.validate()
        if not isinstance(m, int) or isinstance(m, bool) or m < 1:
            raise ParameterError(
                f"The 'm' parameter of greedy must be an int in [1, inf); got {m!r} instead.",
                parameter="m",
            )
        if model is None or model.terrain is not terrain or model.robot != robot:
            model = WalkingModel(terrain, robot)

        @cache
        def ahead(sid: int, depth: int) -> float:
            # the farthest walk (mm) of at most `depth` actions from state `sid`
            _, nexts, advances = model.transitions(sid)
            if depth == 0 or not nexts:
                return 0.0
            return max(a + ahead(n, depth - 1) for n, a in zip(nexts, advances, strict=True))

        def choose(k: int, sid: int, transitions: tuple) -> int:
            if progress is not None:
                progress(k, m)
            _, nexts, advances = transitions  # advances in mm
            depth = min(self.lookahead, m - k) - 1
            values = [a + ahead(n, depth) for n, a in zip(nexts, advances, strict=True)]
            return values.index(max(values))

        walk = model.rollout(choose, m)
        if progress is not None:
            progress(m, m)
        return Evaluation(
            evaluator=self.name,
            m=m,
            seed=seed,
            distance=float(sum(walk.advances)),
            actions=tuple(model.actions[a] for a in walk.actions),
            advances=walk.advances,
            params=self.params,
        )
