"""The Q-learner's learning cycles as one compiled loop (optional: needs ``numba``).

:meth:`planner.qlearning.QLearningEvaluator._learn` has two implementations of the same
arithmetic: the reference, in plain Python over the model's tuples, and this kernel, compiled by
numba over dense arrays when the ``fast`` extra is installed. They perform the same floating-point
operations in the same order (``math.exp``, ``pow`` with a float exponent, sequential cumulative
sums), so they give the same numbers bit for bit; ``tests/planner/test_qlearning.py`` pins that.

The walking model discovers its states lazily, in Python, so the kernel cannot run to the end on
its own: it stops and returns a request whenever it needs a state that has not been expanded yet
(:data:`NEED_STATE`) or fresh random numbers (:data:`NEED_RANDOMS`), with its loop variables
saved in ``ints``/``floats``; the driver answers and calls it again, and it resumes where it
stopped. A warm model (one that earlier runs have explored) needs few such round trips.
"""

from __future__ import annotations

import importlib.util
import math
import os
import warnings
import weakref
from collections.abc import Callable

import numpy as np

__all__ = [
    "DONE",
    "NEED_RANDOMS",
    "NEED_STATE",
    "NEED_TABLES",
    "StateTable",
    "compiled_kernel",
    "loaded",
    "state_table",
]

#: Set to ``python`` to run the reference even where numba is installed (``auto``: the kernel).
ENVIRONMENT = "TERRAINKIT_QLEARNING_KERNEL"

DONE, NEED_STATE, NEED_RANDOMS, NEED_TABLES = 0, 1, 2, 3

# Slots of the saved loop variables in ``ints``.
CYCLE, SID, WALKED, STEPS, REP, CHOICE, PHASE, RPOS, UPDATES, NEED = range(10)
N_INTS = 10
# Phases: 0 a cycle starts, 1 a step starts, 2 a selection, 3 the update of the selection.
_CYCLE_START, _STEP, _SELECT, _UPDATE = 0, 1, 2, 3
# Below this, exp() is exactly 0.0 (the smallest subnormal is exp(-744.44...)): no call needed.
_EXP_ZERO = -746.0


def _learning_cycles(
    nact: np.ndarray,
    acts: np.ndarray,
    nexts: np.ndarray,
    advs: np.ndarray,
    obs: np.ndarray,
    q: np.ndarray,
    counts: np.ndarray,
    visits: np.ndarray,
    touched: np.ndarray,
    temperatures: np.ndarray,
    rates: np.ndarray,
    randoms: np.ndarray,
    weights: np.ndarray,
    curve: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    stop: int,
    m: int,
    repetitions: int,
    start: int,
    required: float,
    unit: float,
    gamma: float,
    e_min: float,
    beta: float,
    by_state: bool,
    resolution: float,
) -> int:
    """Run learning cycles until cycle ``stop`` (returns :data:`DONE`) or a request.

    ``nact[s]`` is the number of available actions of model state ``s`` (-1: not expanded),
    ``acts``/``nexts``/``advs[s, :nact[s]]`` their indices, next states and advances (ticks),
    ``obs[s]`` its observation id; ``q``/``counts``/``visits`` the run's Q-table, update counts
    and visits by observation id, ``touched[o]`` whether observation ``o`` has been updated.
    ``temperatures[n]`` is eq. (3)'s temperature after ``n``
    visits and ``rates[n]`` eq. (1)'s learning rate after ``n`` updates, both computed by the
    public functions; the kernel asks for longer tables (:data:`NEED_TABLES`) when they end.
    ``curve`` receives each cycle's walked distance (mm).
    """
    cycle = ints[CYCLE]
    sid = ints[SID]
    walked = ints[WALKED]
    steps = ints[STEPS]
    rep = ints[REP]
    j = ints[CHOICE]
    phase = ints[PHASE]
    rpos = ints[RPOS]
    updates = ints[UPDATES]
    e_cycle = floats[0]
    n_randoms = randoms.shape[0]
    n_temperatures = temperatures.shape[0]
    n_rates = rates.shape[0]
    code = DONE
    while True:
        if phase == _CYCLE_START:
            if cycle >= stop:
                code = DONE
                break
            sid = start
            walked = 0
            steps = 0
            phase = _STEP
        if phase == _STEP:
            k = 0
            if steps < m and walked < required:
                k = nact[sid]
                if k < 0:
                    ints[NEED] = sid
                    code = NEED_STATE
                    break
            if k == 0:  # the cycle ends: m actions, l_required walked, or no action
                curve[cycle] = walked * resolution
                updates += steps
                e_cycle = e_min + beta * (e_cycle - e_min)
                cycle += 1
                phase = _CYCLE_START
                continue
            rep = 0
            phase = _SELECT
        if phase == _SELECT:
            k = nact[sid]
            o = obs[sid]
            if k > 1 and rpos == n_randoms:
                code = NEED_RANDOMS
                break
            if by_state:
                if visits[o] >= n_temperatures:
                    code = NEED_TABLES
                    break
                e = temperatures[visits[o]]
                visits[o] += 1
            else:
                e = e_cycle
            if k == 1:
                j = 0
            else:
                u = randoms[rpos]
                rpos += 1
                top = q[o, acts[sid, 0]]
                for i in range(1, k):
                    v = q[o, acts[sid, i]]
                    if v > top:
                        top = v
                # Eq. (2)'s weights, summed in order (as itertools.accumulate does).
                total = 0.0
                for i in range(k):
                    v = q[o, acts[sid, i]]
                    if e > 0.0:
                        x = (v - top) / e
                        if x > _EXP_ZERO:
                            total += math.exp(x)
                    elif v == top:
                        total += 1.0
                    weights[i] = total
                # The first action whose cumulative weight exceeds u * total (bisect_right).
                threshold = u * total
                j = 0
                while j < k and weights[j] <= threshold:
                    j += 1
                if j == k:
                    j = k - 1
            phase = _UPDATE
        # phase == _UPDATE: update Q(s, t) with the max over the next state's actions
        nxt = nexts[sid, j]
        k2 = nact[nxt]
        if k2 < 0:
            ints[NEED] = nxt
            code = NEED_STATE
            break
        o = obs[sid]
        a = acts[sid, j]
        n = counts[o, a]
        if n >= n_rates:
            code = NEED_TABLES
            break
        best = 0.0
        if k2 > 0:
            o2 = obs[nxt]
            best = q[o2, acts[nxt, 0]]
            for i in range(1, k2):
                v = q[o2, acts[nxt, i]]
                if v > best:
                    best = v
        counts[o, a] = n + 1
        touched[o] = True
        before = q[o, a]
        q[o, a] = before + rates[n] * (advs[sid, j] * unit + gamma * best - before)
        rep += 1
        if rep < repetitions:
            phase = _SELECT
            continue
        walked += advs[sid, j]
        sid = nxt
        steps += 1
        phase = _STEP
    ints[CYCLE] = cycle
    ints[SID] = sid
    ints[WALKED] = walked
    ints[STEPS] = steps
    ints[REP] = rep
    ints[CHOICE] = j
    ints[PHASE] = phase
    ints[RPOS] = rpos
    ints[UPDATES] = updates
    floats[0] = e_cycle
    return code


_compiled: Callable[..., int] | None = None
_failed = False


def loaded() -> bool:
    """Whether the compiled kernel has already run in this process (it costs nothing more)."""
    return _compiled is not None and bool(_compiled.signatures)


def compiled_kernel() -> Callable[..., int] | None:
    """The compiled :func:`_learning_cycles`, or ``None`` when it cannot run here: numba is not
    installed, it failed to load (a one-time warning says why), or the environment variable
    ``TERRAINKIT_QLEARNING_KERNEL=python`` asks for the reference.

    numba is imported on first use (it takes about a second), never by ``import planner``, and
    it caches the machine code next to this module, so it compiles once per installation.
    """
    global _compiled, _failed
    if os.environ.get(ENVIRONMENT, "auto") == "python":
        return None
    if _compiled is not None or _failed:
        return _compiled
    if importlib.util.find_spec("numba") is None:
        return None
    try:
        import numba

        _compiled = numba.njit(cache=True, nogil=True)(_learning_cycles)
    except Exception as error:  # a broken numba install: the reference gives the same numbers
        _failed = True
        warnings.warn(
            f"numba is installed but unusable ({error}); Q-learning runs the (slower) reference",
            RuntimeWarning,
            stacklevel=2,
        )
    return _compiled


class StateTable:
    """The expanded states of one walking model as dense arrays (grown on demand).

    Shared by every run on the model in this process, like the model's own caches: expanding a
    state changes no result.
    """

    def __init__(self, model) -> None:
        self.model = model
        self.width = len(model.actions)
        #: One more than the largest observation id of an expanded state.
        self.observations = 0
        self._allocate(max(1024, model.n_states))

    def _allocate(self, capacity: int) -> None:
        old = getattr(self, "nact", None)
        nact = np.full(capacity, -1, dtype=np.int64)
        acts = np.zeros((capacity, self.width), dtype=np.int64)
        nexts = np.zeros((capacity, self.width), dtype=np.int64)
        advs = np.zeros((capacity, self.width), dtype=np.int64)
        obs = np.zeros(capacity, dtype=np.int64)
        if old is not None:
            used = len(old)
            nact[:used] = old
            acts[:used] = self.acts
            nexts[:used] = self.nexts
            advs[:used] = self.advs
            obs[:used] = self.obs
        self.nact, self.acts, self.nexts, self.advs, self.obs = nact, acts, nexts, advs, obs

    def expand(self, sid: int) -> None:
        """Fill in state ``sid`` (its successors get ids, not rows)."""
        model = self.model
        actions, successors, advances = model.transitions(sid)
        if model.n_states > len(self.nact):
            self._allocate(max(2 * len(self.nact), model.n_states))
        k = len(actions)
        self.acts[sid, :k] = actions
        self.nexts[sid, :k] = successors
        self.advs[sid, :k] = advances
        observation = model.observation(sid)
        self.obs[sid] = observation
        self.observations = max(self.observations, observation + 1)
        self.nact[sid] = k


_tables: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def state_table(model) -> StateTable:
    """The :class:`StateTable` of ``model`` (one per model, kept while the model lives)."""
    table = _tables.get(model)
    if table is None:
        table = _tables[model] = StateTable(model)
    return table
