"""A Gymnasium environment over the walking model (optional extra ``terrainkit[gym]``).

Importing this module registers the id :data:`ENV_ID`; Gymnasium can import it on its own::

    >>> import gymnasium
    >>> env = gymnasium.make("planner.env:terrainkit/HexapodWalk-v0", m=6)
    >>> observation, info = env.reset(seed=0)
    >>> observation.shape, int(env.action_space.n), info["distance"]
    ((12,), 16, 0.0)

Observation: the paper's state ``(p_R1 .. p_L3, r_R1 .. r_L3)`` in grid ticks (see
:mod:`planner.model`). Action: an index into the model's action set. Reward: the trunk advance
(mm, or m with ``reward_unit="m"``). An unavailable action moves nothing and earns 0. The
available actions are marked two ways: :meth:`HexapodWalkEnv.action_masks` (a boolean array,
the convention of sb3-contrib's ``MaskablePPO``) and ``info["action_mask"]`` (the same as 0/1
``np.int8``, what ``env.action_space.sample(mask=...)`` takes). The episode is truncated after
``m`` actions and terminated when no action is available (the walker is stuck).

    >>> masks = env.get_wrapper_attr("action_masks")  # through gymnasium.make's wrappers
    >>> masks()[:3], masks().dtype, info["action_mask"].dtype
    (array([ True,  True,  True]), dtype('bool'), dtype('int8'))
    >>> action = env.action_space.sample(mask=info["action_mask"])
    >>> bool(masks()[action])
    True
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from planner.model import WalkingModel
from terrainkit import _validation
from terrainkit._data import data_path
from terrainkit.io import load_terrain
from terrainkit.robot import LEG_NAMES, Robot, default_robot
from terrainkit.terrain import Terrain

__all__ = ["ENV_ID", "HexapodWalkEnv"]

#: The id under which the environment is registered.
ENV_ID = "terrainkit/HexapodWalk-v0"
_OWNER = "HexapodWalkEnv"
_RENDER_MODE = _validation.NoneOr(_validation.Options(("ansi",)))


class HexapodWalkEnv(gymnasium.Env[np.ndarray, np.int64]):
    """Walk a terrain with the paper's hexapod, one static-stable action per step.

    Parameters
    ----------
    terrain
        A :class:`~terrainkit.terrain.Terrain` or the path of a terrain file; default
        ``data/terrains/paper-1.geojson``.
    robot
        A :class:`~terrainkit.robot.Robot`; default the bundled robot.
    m
        Actions per episode.
    reward_unit
        ``"mm"`` or ``"m"``.
    render_mode
        ``None`` or ``"ansi"`` (a one-line text picture of the feet).
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}  # noqa: RUF012 - Gymnasium style

    def __init__(
        self,
        terrain: Terrain | str | os.PathLike[str] | None = None,
        robot: Robot | None = None,
        m: int = 15,
        reward_unit: str = "mm",
        render_mode: str | None = None,
    ) -> None:
        if terrain is None:
            terrain = data_path("terrains", "paper-1.geojson")
        if not isinstance(terrain, Terrain):
            terrain = load_terrain(terrain)
        _validation.check(_OWNER, "m", m, _validation.SHARED["m"])
        _validation.check(_OWNER, "reward_unit", reward_unit, _validation.SHARED["reward_unit"])
        _validation.check(_OWNER, "render_mode", render_mode, _RENDER_MODE)
        self.model = WalkingModel(terrain, robot or default_robot())
        self.m = m
        self.render_mode = render_mode
        self._scale = self.model.resolution / (1000.0 if reward_unit == "m" else 1.0)
        spans = np.array(self.model.span * 2, dtype=np.int64)
        self.observation_space = spaces.MultiDiscrete(spans + 1)
        self.action_space = spaces.Discrete(len(self.model.actions))
        self._sid = self.model.start
        self._steps = 0

    def _observation(self) -> np.ndarray:
        return np.array(self.model.observation_vector(self._sid), dtype=np.int64)

    def action_masks(self) -> np.ndarray:
        """Which actions are available now: a boolean array over the action space (``True``:
        the action moves the walker; the convention of sb3-contrib's ``MaskablePPO``)."""
        mask = np.zeros(self.action_space.n, dtype=bool)
        mask[list(self.model._moves(self._sid)[0])] = True
        return mask

    def _info(self) -> dict[str, Any]:
        return {
            "action_mask": self.action_masks().astype(np.int8),
            "distance": self.model.trunk(self._sid),
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._sid = self.model.start
        self._steps = 0
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        _validation.check(
            f"{_OWNER}.step",
            "action",
            action,
            _validation.Custom(
                self.action_space.contains, f"an int in [0, {self.action_space.n - 1}]"
            ),
        )
        result = self.model.step(self._sid, int(action))
        reward = 0.0
        if result is not None:
            self._sid, advance = result
            reward = advance / self.model.resolution * self._scale
        self._steps += 1
        info = self._info()
        terminated = not info["action_mask"].any()
        truncated = self._steps >= self.m
        return self._observation(), float(reward), bool(terminated), bool(truncated), info

    def render(self) -> str | None:
        if self.render_mode != "ansi":
            return None
        feet = ", ".join(
            f"{leg} {u:g}" for leg, u in zip(LEG_NAMES, self.model.feet(self._sid), strict=True)
        )
        return f"trunk {self.model.trunk(self._sid):g} mm; feet {feet}"


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="planner.env:HexapodWalkEnv")
