"""The walking model's state expansion: every action from one state, in grid ticks.

:class:`planner.model.WalkingModel` documents the dynamics; this module computes them fast.
For an action (swinging legs ``W``, stance legs ``S``) from a state (trunk ``T``, feet ``f``),
the trunk advances by the largest ``l`` in ``[0, limit]``, ``limit = min_{i in S} (f_i - T -
a_i)``, at which every swinging leg ``i`` finds free ground in its landing window
``[lo_i(l), hi_i(l)]``, ``lo_i(l) = max(T + l + a_i, f_i + 1)`` and ``hi_i(l) = min(T + l + b_i,
f_i + c)``; it lands on ``prev(hi_i(l))``, the largest free tick at or below ``hi_i(l)``.

Both window ends never decrease with ``l``, so when the window is blocked at ``l``
(``p = prev(hi_i(l)) < lo_i(l)``), it is blocked at every ``l' < l`` too unless its rear end
comes back to ``p``: every free tick at or below ``hi_i(l') <= hi_i(l)`` is at most ``p``. Hence
either ``p <= f_i`` (no ``l' <= l`` is feasible for leg ``i``: the action is unavailable) or the
largest candidate below ``l`` is ``p - T - a_i``. Instead of trying every ``l`` downwards (the
straightforward reading), :meth:`Expander.expand` jumps there, which is exact: it returns the
same advance and landings, with one or two window tests per swinging leg instead of one per
advance. ``tests/planner/test_model_equivalence.py`` pins it against a plain transcription of the
dynamics.

:func:`expand_arrays` is the same arithmetic over dense arrays, compiled by numba when the
``fast`` extra is installed (:func:`compiled_expand`). A model switches to it once it has
expanded :data:`COMPILED_AFTER` states in pure Python and loading it pays (:func:`worth_loading`:
numba already runs in this process, e.g. for the Q-learning kernel, or the process has expanded
:data:`PROCESS_AFTER` states), so that small models, tests and a quick ``plan`` never load
numba. It also computes the observation of every next state. Same integers either way; the
equivalence tests pin the compiled kernel against :class:`Expander`.
"""

from __future__ import annotations

import importlib.util
import math
import os
from collections.abc import Callable, Sequence
from operator import itemgetter

import numpy as np

from planner import _numba
from terrainkit.lanes import TOLERANCE

__all__ = [
    "COMPILED_AFTER",
    "ENVIRONMENT",
    "NO_FREE",
    "CompiledExpander",
    "Expander",
    "Ground",
    "compiled_expand",
    "expand_arrays",
    "loaded",
    "worth_loading",
]

#: Set to ``python`` to expand states in pure Python even where numba is installed.
ENVIRONMENT = "TERRAINKIT_MODEL_KERNEL"
#: States a model expands in pure Python before it uses the compiled kernel.
COMPILED_AFTER = 256
#: States this process expands in pure Python before loading numba for the kernel pays (the
#: first numba kernel of a process costs about a second; the compiled kernel saves ~30 us a
#: state).
PROCESS_AFTER = 40_000
#: The compiled kernel holds a side's free ground as one array: up to this many ticks.
_DENSE_LIMIT = 1 << 20

#: ``prev`` of a tick below every tick the model asks about.
NO_FREE = -(10**12)
_CHUNK = 512


class Ground:
    """Largest free grid tick at or below a tick, on one side.

    A tick is blocked when its position ``u`` lies in an obstacle interval or within
    :data:`~terrainkit.lanes.TOLERANCE` of one (``start - TOLERANCE <= u <= end +
    TOLERANCE``), so that a foot never stands on an obstacle's edge or within GIS noise of it.
    ``prev[t - origin]`` is computed lazily in chunks up to the first tick ``top`` beyond every
    obstacle; at and beyond ``top`` every tick is free.
    """

    def __init__(self, starts: np.ndarray, ends: np.ndarray, resolution: float, origin: int):
        self.starts = np.asarray(starts, dtype=float)
        self.ends = np.asarray(ends, dtype=float)
        # Each interval grown by the tolerance: what blocks a tick.
        self._lows = self.starts - TOLERANCE
        self._highs = self.ends + TOLERANCE
        self.resolution = resolution
        self.origin = origin  # tick of prev[0]; nothing is asked below it
        self.top = origin
        if len(self.ends):
            # The first tick whose position (tick * resolution, as blocked() computes it) is
            # beyond every grown interval.
            last = float(self._highs.max())
            top = max(origin, math.floor(last / resolution) - 1)
            while top * resolution <= last:
                top += 1
            self.top = top
        self.prev: list[int] = []
        self._extend(min(origin + _CHUNK, self.top))

    def blocked(self, ticks: np.ndarray) -> np.ndarray:
        """Whether each tick lies within the tolerance of an obstacle interval."""
        u = ticks * self.resolution
        k = np.searchsorted(self._lows, u, side="right") - 1
        inside = np.zeros(len(u), dtype=bool)
        ok = k >= 0
        inside[ok] = u[ok] <= self._highs[k[ok]]
        return inside

    def _extend(self, upto: int) -> None:
        first = self.origin + len(self.prev)
        if upto < first:
            return
        ticks = np.arange(first, min(upto + _CHUNK, self.top + 1), dtype=np.int64)
        if not len(ticks):
            return
        free = np.where(self.blocked(ticks), NO_FREE, ticks)
        if self.prev:
            free[0] = max(free[0], self.prev[-1])
        self.prev.extend(np.maximum.accumulate(free).tolist())

    def dense(self, width: int) -> np.ndarray:
        """``prev`` of the ticks ``origin ... origin + width - 1`` as one array, computed at
        once (the same running maximum as the chunks of the lazy list)."""
        ticks = np.arange(self.origin, self.origin + width, dtype=np.int64)
        free = np.where(self.blocked(ticks) & (ticks < self.top), NO_FREE, ticks)
        return np.maximum.accumulate(free)

    def prev_free(self, tick: int) -> int:
        if tick >= self.top:
            return tick
        index = tick - self.origin
        if index < 0:
            return NO_FREE
        if index >= len(self.prev):
            self._extend(tick)
        return self.prev[index]


class Expander:
    """Every action's outcome from a state (the model's dynamics, see the module docstring).

    Parameters
    ----------
    rear, front
        Per leg, its workspace's rear and front ends relative to the trunk (ticks).
    crossing
        The largest ground travel of a swinging foot (ticks).
    grounds
        Per leg, the :class:`Ground` of its side.
    swings
        Per action, the indices of its swinging legs (the others stand).
    """

    def __init__(
        self,
        rear: Sequence[int],
        front: Sequence[int],
        crossing: int,
        grounds: Sequence[Ground],
        swings: Sequence[Sequence[int]],
    ) -> None:
        self.rear = tuple(rear)
        self.front = tuple(front)
        self.crossing = crossing
        self.grounds = tuple(grounds)
        self.legs = range(len(self.rear))
        plans = []
        for a, swing in enumerate(swings):
            stance = [i for i in self.legs if i not in swing]
            # itemgetter of one index returns the item itself, not a tuple: ask for it twice.
            stance_rooms = itemgetter(*stance) if len(stance) > 1 else itemgetter(*stance * 2)
            plans.append((a, stance_rooms, tuple(swing), len(swing)))
        self.plans = tuple(plans)

    def expand(self, state: tuple[int, ...]) -> tuple[list[int], list[tuple[int, ...]], list[int]]:
        """``(actions, next states, advances)`` of the available actions, in action order."""
        trunk = state[0]
        feet = state[1:]
        rear, front, crossing, grounds = self.rear, self.front, self.crossing, self.grounds
        rooms = [feet[i] - trunk - rear[i] for i in self.legs]
        # Per leg: its window's ends at l = 0 and their bounds, and the free ground of its side.
        legs = [
            (
                trunk + front[i],
                feet[i] + crossing,
                trunk + rear[i],
                feet[i],
                grounds[i].prev,
                grounds[i],
            )
            for i in self.legs
        ]
        acts: list[int] = []
        states: list[tuple[int, ...]] = []
        advances: list[int] = []
        for a, stance_rooms, swing, n_swing in self.plans:
            advance = min(stance_rooms(rooms))
            landings: list[int] = []
            n = 0 if advance >= 0 else n_swing
            while n < n_swing:
                i = swing[n]
                hi0, cap, lo0, foot, prev, ground = legs[i]
                hi = hi0 + advance
                if hi > cap:
                    hi = cap
                try:
                    land = prev[hi - ground.origin]  # never negative: hi > origin
                except IndexError:
                    land = ground.prev_free(hi)
                lo = lo0 + advance
                if lo <= foot:
                    lo = foot + 1
                if land >= lo:
                    landings.append(land)
                    n += 1
                    continue
                if land <= foot:  # no landing ahead of the foot for any smaller advance
                    advance = -1
                    break
                # The largest smaller advance whose window reaches back to the free tick: the
                # legs already checked must be checked again there.
                advance = land - lo0
                landings.clear()
                n = 0
            if advance < 0:
                continue
            new_feet = list(feet)
            for i, land in zip(swing, landings, strict=True):
                new_feet[i] = land
            acts.append(a)
            states.append((trunk + advance, *new_feet))
            advances.append(advance)
        return acts, states, advances

    def observe(self, state: tuple[int, ...]) -> tuple[int, ...]:
        """The paper's ``(p, r)`` of a state (see :meth:`planner.model.WalkingModel`)."""
        trunk = state[0]
        crossing = self.crossing
        r = []
        p = []
        for i, ground in enumerate(self.grounds):
            foot = state[i + 1]
            front = trunk + self.front[i]
            r.append(front - foot)
            reach = front if front < foot + crossing else foot + crossing
            try:
                best = ground.prev[reach - ground.origin]  # never negative: reach > origin
            except IndexError:
                best = ground.prev_free(reach)
            p.append(best - foot if best > foot else 0)
        return (*p, *r)


#: Columns of :func:`expand_arrays`'s ``legs`` table: each leg's workspace ends and its side.
REAR, FRONT, SIDE = range(3)


def expand_arrays(
    state: np.ndarray,
    legs: np.ndarray,
    plans: np.ndarray,
    crossing: int,
    prev: np.ndarray,
    origin: int,
    top: np.ndarray,
    out: np.ndarray,
) -> int:
    """:meth:`Expander.expand` over arrays, with the next states' observations.

    Fills one row of ``out`` per available action, in action order: ``(action, advance, T,
    f_1 .. f_n, p_1 .. p_n, r_1 .. r_n)`` (the next state and its observation, see
    :meth:`Expander.observe`), and returns how many rows there are. ``legs[i]`` holds leg
    ``i``'s ``REAR``, ``FRONT`` and ``SIDE``; ``plans[a]`` is ``(n_swing, n_stance, swinging
    legs..., standing legs...)`` (``n`` columns for each list). ``prev[s, t - origin]`` is side
    ``s``'s largest free tick at or below ``t`` for ``t < top[s]``; at and beyond ``top[s]``
    every tick is free.
    """
    trunk = state[0]
    n = len(legs)
    landings = np.empty(n, dtype=np.int64)
    count = 0
    for a in range(len(plans)):
        n_swing = plans[a, 0]
        advance = -1
        for k in range(plans[a, 1]):
            i = plans[a, 2 + n + k]
            room = state[i + 1] - trunk - legs[i, REAR]
            if k == 0 or room < advance:
                advance = room
        k = 0 if advance >= 0 else n_swing
        while k < n_swing:
            i = plans[a, 2 + k]
            foot = state[i + 1]
            hi = trunk + legs[i, FRONT] + advance
            if hi > foot + crossing:
                hi = foot + crossing
            s = legs[i, SIDE]
            land = hi if hi >= top[s] else prev[s, hi - origin]
            lo = trunk + legs[i, REAR] + advance
            if lo <= foot:
                lo = foot + 1
            if land >= lo:
                landings[k] = land
                k += 1
                continue
            if land <= foot:
                advance = -1
                break
            advance = land - trunk - legs[i, REAR]
            k = 0
        if advance < 0:
            continue
        row = out[count]
        row[0] = a
        row[1] = advance
        row[2] = trunk + advance
        for i in range(n):
            row[3 + i] = state[i + 1]
        for k in range(n_swing):
            row[3 + plans[a, 2 + k]] = landings[k]
        for i in range(n):
            foot = row[3 + i]
            lw_front = row[2] + legs[i, FRONT]
            row[3 + 2 * n + i] = lw_front - foot
            reach = lw_front if lw_front < foot + crossing else foot + crossing
            s = legs[i, SIDE]
            best = reach if reach >= top[s] else prev[s, reach - origin]
            row[3 + n + i] = best - foot if best > foot else 0
        count += 1
    return count


class CompiledExpander:
    """:class:`Expander`'s :meth:`~Expander.expand`, by the compiled :func:`expand_arrays`,
    plus the observations of the next states. Built by :meth:`build`, which returns ``None``
    where the kernel cannot run (no numba, ``TERRAINKIT_MODEL_KERNEL=python``, or a side's free
    ground too long for one array)."""

    def __init__(self, expander: Expander, kernel: Callable[..., int]) -> None:
        n = len(expander.rear)
        self.kernel = kernel
        self.crossing = int(expander.crossing)
        grounds = list(dict.fromkeys(expander.grounds))  # the sides, in order of first leg
        self.legs = np.array(
            [
                (rear, front, grounds.index(g))
                for rear, front, g in zip(
                    expander.rear, expander.front, expander.grounds, strict=True
                )
            ],
            dtype=np.int64,
        )
        self.origin = int(grounds[0].origin)
        self.top = np.array([g.top for g in grounds], dtype=np.int64)
        width = max(1, int(self.top.max()) - self.origin + 1)
        self.prev = np.empty((len(grounds), width), dtype=np.int64)
        for s, ground in enumerate(grounds):
            self.prev[s] = ground.dense(width)
        self.plans = np.zeros((len(expander.plans), 2 + 2 * n), dtype=np.int64)
        for a, (_, _, swing, n_swing) in enumerate(expander.plans):
            stance = [i for i in range(n) if i not in swing]
            self.plans[a, :2] = n_swing, len(stance)
            self.plans[a, 2 : 2 + n_swing] = swing
            self.plans[a, 2 + n : 2 + n + len(stance)] = stance
        self.state = np.zeros(n + 1, dtype=np.int64)
        self.out = np.zeros((len(expander.plans), 3 + 3 * n), dtype=np.int64)
        self.split = 3 + n  # a row: action, advance, the state up to here, then its observation

    @classmethod
    def build(cls, expander: Expander) -> CompiledExpander | None:
        grounds = set(expander.grounds)
        if any(g.top - g.origin > _DENSE_LIMIT for g in grounds):
            return None
        kernel = compiled_expand()
        return None if kernel is None else cls(expander, kernel)

    def expand(self, state: tuple[int, ...]) -> list[list[int]]:
        """One row ``[action, advance, T, f_1 .. f_n, p_1 .. p_n, r_1 .. r_n]`` per available
        action, in action order (see :func:`expand_arrays`)."""
        self.state[:] = state
        count = self.kernel(
            self.state,
            self.legs,
            self.plans,
            self.crossing,
            self.prev,
            self.origin,
            self.top,
            self.out,
        )
        return self.out[:count].tolist()


_compiled: Callable[..., int] | None = None
_failed = False


_python_states = 0


def loaded() -> bool:
    """Whether this process has loaded the compiled kernel (a model may use it at once)."""
    return _compiled is not None


def worth_loading(model_states: int) -> bool:
    """Whether a model that has expanded ``model_states`` states in pure Python (this one
    included) should switch to the compiled kernel; counts the state for the process."""
    global _python_states
    _python_states += 1
    if model_states <= COMPILED_AFTER:
        return False
    if loaded() or _python_states > PROCESS_AFTER:
        return True
    return _numba.ran()  # numba runs here already: loading one more kernel is cheap


def compiled_expand() -> Callable[..., int] | None:
    """The compiled :func:`expand_arrays`, or ``None`` when it cannot run here: numba is not
    installed, it failed to load (a one-time warning says why), or the environment variable
    ``TERRAINKIT_MODEL_KERNEL=python`` asks for pure Python. numba is imported on first use,
    never by ``import planner``, and caches the machine code next to this module."""
    global _compiled, _failed
    if os.environ.get(ENVIRONMENT, "auto") == "python" or _failed:
        return None
    if _compiled is not None:
        return _compiled
    if importlib.util.find_spec("numba") is None:
        _failed = True
        return None
    _compiled = _numba.njit_loaded(
        expand_arrays, _load, "the walking model expands its states in (slower) pure Python"
    )
    _failed = _compiled is None
    return _compiled


def _load(kernel: Callable[..., int]) -> None:
    """Compile (or load from numba's cache) the kernel for the argument types
    :class:`CompiledExpander` passes, by a call on a model of one leg and no action."""
    two = np.zeros((1, 1), dtype=np.int64)
    kernel(
        np.zeros(2, dtype=np.int64),
        np.zeros((1, 3), dtype=np.int64),
        np.zeros((0, 4), dtype=np.int64),
        *(1, two, -2, np.zeros(1, dtype=np.int64)),
        np.zeros((0, 6), dtype=np.int64),
    )
