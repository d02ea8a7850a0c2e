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
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from operator import itemgetter

import numpy as np

__all__ = ["NO_FREE", "Expander", "Ground"]

#: ``prev`` of a tick below every tick the model asks about.
NO_FREE = -(10**12)
_CHUNK = 512


class Ground:
    """Largest free grid tick at or below a tick, on one side (closed obstacle intervals).

    ``prev[t - origin]`` is computed lazily in chunks up to the first tick ``top`` beyond every
    obstacle; at and beyond ``top`` every tick is free.
    """

    def __init__(self, starts: np.ndarray, ends: np.ndarray, resolution: float, origin: int):
        self.starts = np.asarray(starts, dtype=float)
        self.ends = np.asarray(ends, dtype=float)
        self.resolution = resolution
        self.origin = origin  # tick of prev[0]; nothing is asked below it
        self.top = origin
        if len(self.ends):
            # The first tick whose position (tick * resolution, as blocked() computes it) is
            # beyond every obstacle's end.
            last = float(self.ends.max())
            top = max(origin, math.floor(last / resolution) - 1)
            while top * resolution <= last:
                top += 1
            self.top = top
        self.prev: list[int] = []
        self._extend(min(origin + _CHUNK, self.top))

    def blocked(self, ticks: np.ndarray) -> np.ndarray:
        u = ticks * self.resolution
        k = np.searchsorted(self.starts, u, side="right") - 1
        inside = np.zeros(len(u), dtype=bool)
        ok = k >= 0
        inside[ok] = u[ok] <= self.ends[k[ok]]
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
