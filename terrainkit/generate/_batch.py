"""Many generated terrains as the text that is written, in parallel where it pays.

Terrain k (from 0) is drawn from the child ``SeedSequence(entropy, spawn_key=(*key, k))`` of
the root seed: the k-th child :meth:`numpy.random.SeedSequence.spawn` gives, so terrain k is
the same bytes whoever draws it, in whatever order. Workers draw blocks of terrains; at most
a few blocks per worker are in flight, so nothing in proportion to the count is held, and the
texts come back in order.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Iterator, Mapping
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from terrainkit._workers import start_worker
from terrainkit.robot import Robot

__all__ = ["Drawn", "Request", "drawn_terrains"]

#: Terrains a worker draws per task.
_BLOCK = 16
#: Tasks in flight per worker.
_AHEAD = 3


@dataclass(frozen=True)
class Request:
    """What every terrain of a set is drawn for (parameters already checked)."""

    robot: Robot
    wanted: Mapping[str, int | tuple[int, int]]
    distance: float
    shapes: str
    entropy: int | tuple[int, ...]
    spawn_key: tuple[int, ...]
    pool_size: int

    def child(self, number: int) -> np.random.SeedSequence:
        """The seed of terrain ``number`` (from 0)."""
        return np.random.SeedSequence(
            self.entropy, spawn_key=(*self.spawn_key, number), pool_size=self.pool_size
        )


@dataclass(frozen=True)
class Drawn:
    """One terrain: its number (from 0), the counts drawn for it and its text."""

    number: int
    counts: dict[str, int]
    text: str


def _draw(request: Request, number: int) -> Drawn:
    from terrainkit.generate import _drawn, _generate

    rng = np.random.default_rng(request.child(number))
    counts = _drawn(request.wanted, rng)
    _, text = _generate(request.robot, counts, request.distance, rng, request.shapes)
    return Drawn(number, counts, text)


def _draw_block(request: Request, numbers: range) -> list[Drawn]:
    return [_draw(request, number) for number in numbers]


def workers_for(count: int, jobs: int | None) -> int:
    """Worker processes for ``count`` terrains: ``jobs``, else (0 or None) one per CPU from 64
    terrains on; never more than there are blocks of terrains."""
    workers = jobs or ((os.cpu_count() or 1) if count >= 64 else 1)
    return max(1, min(workers, -(-count // _BLOCK)))


def drawn_terrains(request: Request, count: int, jobs: int | None = None) -> Iterator[Drawn]:
    """Terrains 0 .. count - 1 of ``request``, in order, drawn by ``jobs`` worker processes
    (:func:`workers_for`)."""
    workers = workers_for(count, jobs)
    if workers == 1:
        for number in range(count):
            yield _draw(request, number)
        return
    blocks = (range(low, min(low + _BLOCK, count)) for low in range(0, count, _BLOCK))
    pool = ProcessPoolExecutor(max_workers=workers, initializer=start_worker)
    try:
        pending: deque[Future[list[Drawn]]] = deque()
        for block in blocks:
            pending.append(pool.submit(_draw_block, request, block))
            if len(pending) >= workers * _AHEAD:
                yield from pending.popleft().result()
        while pending:
            yield from pending.popleft().result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
