"""The Q-learner's learning cycles as one compiled loop (optional: needs ``numba``).

:meth:`planner.qlearning.QLearningEvaluator._learn` has two implementations of the same
arithmetic: the reference, in plain Python over the model's tuples, and this kernel, compiled by
numba over dense arrays (numba is a dependency; where it cannot run, the reference serves). They
perform the same floating-point operations in the same order (``math.exp``, ``pow`` with a float
exponent, sequential cumulative sums), so they give the same numbers bit for bit;
``tests/planner/test_qlearning.py`` pins that.

The walking model discovers its states lazily, in Python, so the kernel cannot run to the end on
its own: it stops and returns a request whenever it needs a state that has not been expanded yet
(:data:`NEED_STATE`) or fresh random numbers (:data:`NEED_RANDOMS`), with its loop variables
saved in ``ints``/``floats``; the driver answers and calls it again, and it resumes where it
stopped. A warm model (one that earlier runs have explored) needs few such round trips.
:func:`learn` is that driver; :func:`worth_loading` decides when loading numba pays.
"""

from __future__ import annotations

import importlib.util
import math
import os
import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from planner._numba import njit_loaded
from planner.schedules import learning_rate, temperature

if TYPE_CHECKING:
    from planner.evaluation import Progress
    from planner.model import WalkingModel

__all__ = [
    "DONE",
    "NEED_RANDOMS",
    "NEED_STATE",
    "NEED_TABLES",
    "StateTable",
    "available",
    "compiled_kernel",
    "learn",
    "loaded",
    "state_table",
    "worth_loading",
]


class Settings(Protocol):
    """What the kernel reads of the learner (:class:`planner.qlearning.QLearningEvaluator`):
    its hyperparameters."""

    cycles: int
    repetitions: int
    alpha0: float
    n0: float
    gamma: float
    e0: float
    e_min: float
    beta: float
    reward_unit: str
    temperature_schedule: str


#: Set to ``python`` to run the reference even where numba is installed (``auto``: the kernel).
ENVIRONMENT = "TERRAINKIT_QLEARNING_KERNEL"
#: Random numbers drawn at a time (the reference draws the same blocks from the same stream).
BLOCK = 1 << 14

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


def available() -> bool:
    """Whether the compiled kernel may run: numba is installed and the environment variable
    ``TERRAINKIT_QLEARNING_KERNEL`` is not ``python`` (nothing is imported or compiled)."""
    return (
        os.environ.get(ENVIRONMENT, "auto") != "python"
        and importlib.util.find_spec("numba") is not None
    )


def _load(kernel: Callable[..., int]) -> None:
    """Compile (or load from numba's cache) the kernel for the argument types :func:`learn`
    passes, by a call that returns at once: a numba that cannot compile it fails here."""
    ints = np.zeros((1, 1), dtype=np.int64)
    floats = np.zeros(1)
    kernel(
        *(ints[0], ints, ints, ints, ints[0]),  # the state table
        *(np.zeros((1, 1)), ints, ints[0], np.zeros(1, dtype=bool)),  # the run's Q-table
        *(floats, floats, floats, floats, floats),  # tables, randoms, weights, curve
        np.zeros(N_INTS, dtype=np.int64),
        floats,
        *(0, 1, 1, 0),  # stop = 0: nothing to do
        *(1.0, 1.0, 0.9, 0.0, 0.9, True, 1.0),
    )


def compiled_kernel() -> Callable[..., int] | None:
    """The compiled :func:`_learning_cycles`, or ``None`` when it cannot run here: numba is not
    installed, it failed to load (a one-time warning says why), or the environment variable
    ``TERRAINKIT_QLEARNING_KERNEL=python`` asks for the reference.

    numba is imported on first use (it takes about a second), never by ``import planner``, and
    it caches the machine code next to this module, so it compiles once per installation.
    """
    global _compiled, _failed
    if not available():
        return None
    if _compiled is not None or _failed:
        return _compiled
    _compiled = njit_loaded(_learning_cycles, _load, "Q-learning runs the (slower) reference")
    _failed = _compiled is None
    return _compiled


class StateTable:
    """The expanded states of one walking model as dense arrays (grown on demand).

    Shared by every run on the model in this process, like the model's own caches: expanding a
    state changes no result. It holds no reference to the model, so that the model (the key of
    the table of tables) can be freed.
    """

    def __init__(self, model: WalkingModel) -> None:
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

    def expand(self, model: WalkingModel, sid: int) -> None:
        """Fill in state ``sid`` of ``model`` (its successors get ids, not rows)."""
        actions, successors, advances = model._moves(sid)  # advances in ticks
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


_state_tables: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def state_table(model: WalkingModel) -> StateTable:
    """The :class:`StateTable` of ``model`` (one per model, kept while the model lives)."""
    table = _state_tables.get(model)
    if table is None:
        table = _state_tables[model] = StateTable(model)
    return table


#: Learning steps this process runs by the reference before the kernel is loaded (about 0.5 s
#: of them); numba's import and the kernel's load cost about 1.5 s once per process.
_KERNEL_AFTER = 50_000
_reference_steps = 0


def worth_loading(steps: int) -> bool:
    """Whether to run ``steps`` learning steps by the kernel: once it is loaded, always; before,
    only when this process has learnt enough (these steps included) for its load to pay. Small
    runs (tests, a quick ``plan``) then never load numba; a study loads it in its first runs."""
    global _reference_steps
    if loaded():
        return True
    _reference_steps += steps
    return _reference_steps >= _KERNEL_AFTER


_value_tables: dict[tuple[Any, ...], np.ndarray] = {}
_TABLE_MIN = 4096


def _table(function: Any, args: tuple[float, ...], size: int) -> np.ndarray:
    """``function(*args, n)`` for ``n = 0, 1, ...`` (at least ``size`` of them), by the
    public function itself; kept per process and arguments. The kernel asks for more when a
    count reaches the end (a state's visits reach ``cycles * repetitions * m`` at most)."""
    key = (function.__name__, *args)
    values = _value_tables.get(key)
    if values is None or len(values) < size:
        count = max(size, _TABLE_MIN, 0 if values is None else 2 * len(values))
        values = _value_tables[key] = np.array([function(*args, n) for n in range(count)])
    return values


def _grow(array: np.ndarray, rows: int) -> np.ndarray:
    grown = np.zeros((rows, *array.shape[1:]), dtype=array.dtype)
    grown[: len(array)] = array
    return grown


def learn(
    learner: Settings,
    model: WalkingModel,
    m: int,
    l_required: float,
    seed: int | None,
    progress: Progress | None,
) -> tuple[dict[int, list[float]], list[float], int]:
    """:meth:`~planner.qlearning.QLearningEvaluator._learn` by the compiled kernel: the same
    result as the reference, bit for bit. Raises RuntimeError where it cannot run."""
    kernel = compiled_kernel()
    if kernel is None:
        raise RuntimeError(
            "the compiled Q-learning kernel cannot run here (numba unusable, or "
            f"{ENVIRONMENT}=python)"
        )
    table = state_table(model)
    width = table.width
    rng = np.random.default_rng(seed)
    randoms = np.empty(0)
    capacity = max(256, table.observations)
    q = np.zeros((capacity, width))
    counts = np.zeros((capacity, width), dtype=np.int64)
    visits = np.zeros(capacity, dtype=np.int64)
    touched = np.zeros(capacity, dtype=bool)
    e0, e_min, beta = float(learner.e0), float(learner.e_min), float(learner.beta)
    alpha0, n0 = float(learner.alpha0), float(learner.n0)
    temperatures = _table(temperature, (e0, e_min, beta), 1)
    rates = _table(learning_rate, (alpha0, n0), 1)
    weights = np.empty(width)
    curve = np.empty(learner.cycles)
    ints = np.zeros(N_INTS, dtype=np.int64)
    floats = np.array([e0])
    every = max(1, learner.cycles // 100)
    stop = learner.cycles if progress is None else min(every, learner.cycles)
    constants = (
        m,
        int(learner.repetitions),
        model.start,
        l_required / model.resolution - 1e-9,
        model.resolution / (1000.0 if learner.reward_unit == "m" else 1.0),
        float(learner.gamma),
        e_min,
        beta,
        learner.temperature_schedule == "state",
        model.resolution,
    )
    while True:
        code = kernel(
            table.nact,
            table.acts,
            table.nexts,
            table.advs,
            table.obs,
            q,
            counts,
            visits,
            touched,
            temperatures,
            rates,
            randoms,
            weights,
            curve,
            ints,
            floats,
            stop,
            *constants,
        )
        if code == NEED_STATE:
            table.expand(model, int(ints[NEED]))
            if table.observations > len(q):
                grown = max(2 * len(q), table.observations)
                q, counts = _grow(q, grown), _grow(counts, grown)
                visits, touched = _grow(visits, grown), _grow(touched, grown)
        elif code == NEED_RANDOMS:
            randoms = rng.random(BLOCK)
            ints[RPOS] = 0
        elif code == NEED_TABLES:
            temperatures = _table(temperature, (e0, e_min, beta), 2 * len(temperatures))
            rates = _table(learning_rate, (alpha0, n0), 2 * len(rates))
        else:
            if progress is not None:
                progress(stop, learner.cycles)
            if stop == learner.cycles:
                break
            stop = min(stop + every, learner.cycles)
    updated = np.flatnonzero(touched)
    q_table = dict(zip(updated.tolist(), q[updated].tolist(), strict=True))
    updates = int(ints[UPDATES]) * int(learner.repetitions)
    return q_table, curve.tolist(), updates
