"""A Gymnasium environment over the walking model (optional extra ``terrainkit[gym]``).

Importing this module registers the id :data:`ENV_ID`; ``import planner`` does that as soon as
Gymnasium is imported (before or after it), so after ``import planner`` the plain id works::

    >>> import gymnasium
    >>> import planner
    >>> env = gymnasium.make("terrainkit/HexapodWalk-v0", m=6)
    >>> observation, info = env.reset(seed=0)
    >>> observation.shape, int(env.action_space.n), info["distance"], env.spec.max_episode_steps
    ((12,), 16, 0.0, 6)

Observation: the paper's state ``(p_R1 .. p_L3, r_R1 .. r_L3)`` in grid ticks (see
:mod:`planner.model`). Action: an index into the model's action set. Reward: the trunk advance
(mm, or m with ``reward_unit="m"``). An unavailable action (``invalid_action``): ``"noop"``
(the default: plain PPO learns fastest with it) moves nothing and earns 0; ``"penalty"`` moves
nothing and earns minus the robot's ``max_step``; ``"terminate"`` ends the episode with 0.
The available actions are marked two ways: :meth:`HexapodWalkEnv.action_masks` (a boolean
array, the convention of sb3-contrib's ``MaskablePPO``) and ``info["action_mask"]`` (the same
as 0/1 ``np.int8``, what ``env.action_space.sample(mask=...)`` takes). The episode is
truncated after ``m`` actions (``gymnasium.make`` adds a ``TimeLimit`` of ``m``:
``env.spec.max_episode_steps == m``) and terminated when no action is available (the walker
is stuck).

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
from terrainkit.data import resolve
from terrainkit.io import load_terrain
from terrainkit.robot import LEG_NAMES, LEGS, Robot, default_robot
from terrainkit.terrain import Terrain

__all__ = ["ENV_ID", "INVALID_ACTIONS", "HexapodWalkEnv"]

#: The id under which the environment is registered.
ENV_ID = "terrainkit/HexapodWalk-v0"
_OWNER = "HexapodWalkEnv"
_RENDER_MODES = ("ansi", "rgb_array")
_RENDER_MODE = _validation.NoneOr(_validation.Options(_RENDER_MODES))
#: What an unavailable action does (``invalid_action``); the first is the default.
INVALID_ACTIONS = ("noop", "penalty", "terminate")


class HexapodWalkEnv(gymnasium.Env[np.ndarray, np.int64]):
    """Walk a terrain with the paper's hexapod, one static-stable action per step.

    Parameters
    ----------
    terrain
        A :class:`~terrainkit.terrain.Terrain`, the path of a terrain file or a bundled
        terrain's name (``"paper-3"``, :mod:`terrainkit.data`; a real file of that name wins);
        default ``data/terrains/paper-1.geojson``.
    robot
        A :class:`~terrainkit.robot.Robot`; default the bundled robot.
    m
        Actions per episode.
    reward_unit
        ``"mm"`` or ``"m"``.
    invalid_action
        What an unavailable action does: ``"noop"`` (default; nothing moves, reward 0),
        ``"penalty"`` (nothing moves, the reward is minus the robot's ``max_step``) or
        ``"terminate"`` (the episode ends, reward 0). Action masking never takes one.
    render_mode
        ``None``, ``"ansi"`` (a one-line text of the feet) or ``"rgb_array"`` (an
        ``(H, W, 3)`` ``uint8`` picture of the walk so far: lanes, obstacles, footholds, trunk).
    """

    metadata = {"render_modes": list(_RENDER_MODES), "render_fps": 4}  # noqa: RUF012

    def __init__(
        self,
        terrain: Terrain | str | os.PathLike[str] | None = None,
        robot: Robot | None = None,
        m: int = 15,
        reward_unit: str = "mm",
        render_mode: str | None = None,
        invalid_action: str = INVALID_ACTIONS[0],
    ) -> None:
        if terrain is None:
            terrain = data_path("terrains", "paper-1.geojson")
        if not isinstance(terrain, Terrain):
            if isinstance(terrain, str | os.PathLike):
                terrain = resolve(terrain, "terrains")
            terrain = load_terrain(terrain)
        _validation.check(_OWNER, "m", m, _validation.SHARED["m"])
        _validation.check(_OWNER, "reward_unit", reward_unit, _validation.SHARED["reward_unit"])
        _validation.check(_OWNER, "render_mode", render_mode, _RENDER_MODE)
        _validation.check(
            _OWNER, "invalid_action", invalid_action, _validation.Options(INVALID_ACTIONS)
        )
        self.model = WalkingModel(terrain, robot or default_robot())
        self.m = m
        self.render_mode = render_mode
        self.invalid_action = invalid_action
        self._scale = self.model.resolution / (1000.0 if reward_unit == "m" else 1.0)
        spans = np.array(self.model.span * 2, dtype=np.int64)
        self.observation_space = spaces.MultiDiscrete(spans + 1)
        self.action_space = spaces.Discrete(len(self.model.actions))
        self._sid = self.model.start
        self._steps = 0
        self._visited = [self._sid]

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
        self._visited = [self._sid]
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
        reward, invalid = 0.0, result is None
        if result is not None:
            self._sid, advance = result
            reward = advance / self.model.resolution * self._scale
            self._visited.append(self._sid)
        elif self.invalid_action == "penalty":
            reward = -self.model.robot.max_step / self.model.resolution * self._scale
        self._steps += 1
        info = self._info()
        info["invalid_action"] = invalid
        terminated = not info["action_mask"].any() or (
            invalid and self.invalid_action == "terminate"
        )
        truncated = self._steps >= self.m
        return self._observation(), float(reward), bool(terminated), bool(truncated), info

    def render(self) -> str | np.ndarray | None:
        if self.render_mode == "rgb_array":
            return _picture(self.model, self._visited)
        if self.render_mode != "ansi":
            return None
        feet = ", ".join(
            f"{leg} {u:g}" for leg, u in zip(LEG_NAMES, self.model.feet(self._sid), strict=True)
        )
        return f"trunk {self.model.trunk(self._sid):g} mm; feet {feet}"


#: The picture's size in pixels (width, height).
PICTURE_SIZE = (640, 200)
_DPI = 80


def _picture(model: WalkingModel, visited: list[int]) -> np.ndarray:
    """The walk through the states ``visited``, drawn with matplotlib's Agg backend: the two
    lanes along ``u`` (mm), their obstacle intervals, every foothold so far (the current ones
    filled), the trunk's path as a line on the centre axis and its position as a bar."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    robot = model.robot
    figure = Figure(figsize=(PICTURE_SIZE[0] / _DPI, PICTURE_SIZE[1] / _DPI), dpi=_DPI)
    canvas = FigureCanvasAgg(figure)
    axes = figure.add_axes((0.06, 0.2, 0.92, 0.72))
    feet = [model.feet(sid) for sid in visited]
    trunks = [model.trunk(sid) for sid in visited]
    lo = min(min(f) for f in feet) - robot.max_crossing
    hi = max(model.distance(), max(max(f) for f in feet)) + robot.max_crossing
    lanes = {"left": (robot.inner, robot.outer), "right": (-robot.outer, -robot.inner)}
    for side, (v_lo, v_hi) in lanes.items():
        axes.axhspan(v_lo, v_hi, color="#eeeeee", zorder=0)
        intervals = model.intervals.side(side)
        for start, end in zip(intervals.starts, intervals.ends, strict=True):
            axes.fill_between((start, end), v_lo, v_hi, color="#8c6d4f", zorder=1)
    for i, leg in enumerate(LEGS):
        v = sum(lanes[leg.side]) / 2
        colour = f"C{i}"
        axes.plot([f[i] for f in feet], [v] * len(feet), "o", mfc="none", color=colour, ms=4)
        axes.plot(feet[-1][i], v, "o", color=colour, ms=7, label=leg.name)
    axes.plot(trunks, [0.0] * len(trunks), "-", color="black", lw=1)
    axes.plot(trunks[-1], 0.0, "s", color="black", ms=8)
    axes.set_xlim(lo, hi)
    axes.set_ylim(-robot.outer - 5, robot.outer + 5)
    axes.set_xlabel("u (mm)", fontsize=8)
    axes.tick_params(labelsize=7)
    axes.set_yticks([])
    axes.set_title(f"trunk {trunks[-1]:g} mm after {len(visited) - 1} moves", fontsize=8)
    axes.legend(loc="center right", fontsize=6, ncol=6, frameon=False)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _time_limited(**kwargs: Any) -> gymnasium.Env[np.ndarray, np.int64]:
    """The registered entry point: a :class:`HexapodWalkEnv` inside a ``TimeLimit`` of its
    ``m``, so that ``env.spec.max_episode_steps`` is ``m``."""
    env = HexapodWalkEnv(**kwargs)
    return gymnasium.wrappers.TimeLimit(env, max_episode_steps=env.m)


_time_limited.metadata = HexapodWalkEnv.metadata  # type: ignore[attr-defined] # make's render modes

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="planner.env:_time_limited")
