"""Executors for studies: where the runs of a study are computed.

An executor has one method that matters, ``map_unordered(fn, tasks)``: it yields ``(task,
fn(task))`` pairs as they finish, in any order. The study stores each result as it arrives, so an
executor never needs to be reliable about order, only about completeness: every task is yielded
exactly once, or an exception is raised. A study hands it batches of runs
(:class:`planner.study.run.Batch`), as many as its ``capacity`` (the runs it computes at once)
keeps busy; ``warm()``, when an executor has it, starts its workers while the study plans.

- :class:`LocalExecutor`: a process pool over all cores of this machine. Its fork server loads
  what every run needs once (:mod:`planner.study._warm`: the imports, the robot's actions, the
  compiled Q-learning kernel of the ``fast`` extra), and each worker it forks inherits that.
- :class:`DaskExecutor`: Dask distributed, either a ``LocalCluster`` on 127.0.0.1 (no dashboard)
  or an existing cluster's scheduler. Dask reschedules the tasks of a worker that dies, and the
  study writes one file per task key, so a lost worker neither loses nor duplicates a run.
"""

from __future__ import annotations

import multiprocessing
import os
import re
import signal
import sys
import threading
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol, TypeVar

from terrainkit.errors import ParameterError, StudyConfigError

__all__ = ["EXECUTORS", "DaskExecutor", "Executor", "LocalExecutor", "make_executor"]

T = TypeVar("T")
R = TypeVar("R")

#: Seconds a study waits for a ``--scheduler`` without workers to get one before it refuses
#: (the environment variable :data:`WORKER_WAIT_ENV` sets another number of seconds).
WORKER_WAIT = 30.0
WORKER_WAIT_ENV = "TERRAINKIT_DASK_WORKER_WAIT"


def _seconds(raw: str | None, default: float) -> float:
    """``raw`` as seconds in (0, 1e6], else ``default``."""
    try:
        value = float(raw) if raw is not None else default
    except ValueError:
        return default
    return value if 0 < value <= 1e6 else default


#: Names accepted by ``terrainkit study --executor``.
EXECUTORS: tuple[str, ...] = ("local", "dask")

#: Modules the local pool's fork server imports once, so that workers start warm (the last one
#: loads the compiled kernel and the default robot's actions: :mod:`planner.study._warm`).
_PRELOAD = [
    "planner",
    "planner.study.run",
    "terrainkit.classify",
    "terrainkit.io",
    "planner.study._warm",
]


class Executor(Protocol):
    """What a study needs from an executor."""

    def map_unordered(
        self, fn: Callable[[T], R], tasks: Sequence[T]
    ) -> Iterator[tuple[T, R]]:  # pragma: no cover - protocol
        """Yield ``(task, fn(task))`` for every task, in the order they finish."""
        ...

    def close(self) -> None:  # pragma: no cover - protocol
        """Release workers; running tasks are abandoned."""
        ...


def _check_workers(workers: int | None) -> int:
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(
            f"The 'workers' parameter must be a positive integer. Got {workers!r}."
        )
    return workers


#: Seconds between a worker's checks that the study process is still alive.
_WATCH_INTERVAL = 0.5
_PR_SET_PDEATHSIG = 1


def _start_worker(study_pid: int) -> None:
    """Initialise a pool worker: ignore Ctrl-C, and die with the study process.

    Ctrl-C is the parent's business: it stores what finished and stops the workers itself. If
    the study process ends without stopping them (``kill -9``), a worker ends too, within
    about a second: on Linux the kernel kills it when its parent (the fork server, which ends
    with the study) dies (``prctl(PR_SET_PDEATHSIG)``), and on every system a watchdog thread
    ends it once its parent changes or the study's pid is gone.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog remains
            pass
        if os.getppid() != parent:  # pragma: no cover - the parent died before prctl
            os._exit(1)
    threading.Thread(
        target=_watch, args=(parent, study_pid), name="terrainkit-watchdog", daemon=True
    ).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - a pid reused by another user's process
        return False
    return True


def _watch(parent: int, study_pid: int) -> None:
    while os.getppid() == parent and _alive(study_pid):
        time.sleep(_WATCH_INTERVAL)
    os._exit(1)  # orphaned: nobody will store what this worker computes


class LocalExecutor:
    """A process pool over the cores of this machine.

    Parameters
    ----------
    workers
        Number of worker processes; default ``os.cpu_count()``.

    Examples
    --------
    >>> with LocalExecutor(workers=1) as pool:
    ...     sorted(r for _, r in pool.map_unordered(abs, [-2, 1]))
    [1, 2]
    """

    def __init__(self, workers: int | None = None) -> None:
        self.workers = _check_workers(workers)
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def capacity(self) -> int:
        """Runs computed at once: the number of workers."""
        return self.workers

    def warm(self) -> None:
        """Start the fork server now, so that it loads what workers need (:data:`_PRELOAD`)
        while the study plans; without a fork server (Windows), nothing happens."""
        self._ensure()
        if "forkserver" in multiprocessing.get_all_start_methods():
            from multiprocessing import forkserver

            forkserver.ensure_running()

    def _ensure(self) -> ProcessPoolExecutor:
        if self._pool is None:
            methods = multiprocessing.get_all_start_methods()
            # A fork server is forked once from a clean interpreter, never from this possibly
            # multi-threaded process, and then forks warm workers quickly.
            if "forkserver" in methods:
                context = multiprocessing.get_context("forkserver")
                context.set_forkserver_preload(_PRELOAD)
            else:  # pragma: no cover - Windows, macOS without forkserver
                context = multiprocessing.get_context("spawn")
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=context,
                initializer=_start_worker,
                initargs=(os.getpid(),),
            )
        return self._pool

    def map_unordered(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[T, R]]:
        """Yield ``(task, fn(task))`` as each finishes; the first failure is raised."""
        pool = self._ensure()
        futures: dict[Future, T] = {pool.submit(fn, task): task for task in tasks}
        pending = set(futures)
        try:
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in finished:
                    try:
                        result = future.result()
                    except BrokenProcessPool:
                        raise StudyConfigError(
                            "a worker process died (killed, or out of memory); the runs stored "
                            "so far are kept: run the same command again to continue"
                        ) from None
                    yield futures[future], result
        except BaseException:
            self.close(abandon=True)
            raise

    def close(self, abandon: bool = False) -> None:
        """Shut the pool down; with ``abandon``, end running workers instead of waiting for them."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if abandon:
            # ProcessPoolExecutor has no public way to stop running tasks; its processes are
            # ours, and their runs are lost anyway (the study stores only finished runs).
            for process in list(getattr(pool, "_processes", {}).values()):
                process.terminate()
        pool.shutdown(wait=not abandon, cancel_futures=True)


class DaskExecutor:
    """Dask distributed: a local cluster on 127.0.0.1, or an existing scheduler.

    Parameters
    ----------
    scheduler
        Address of a running scheduler (``tcp://host:8786``); None starts a ``LocalCluster`` on
        127.0.0.1 without a dashboard, closed again by :meth:`close`.
    workers
        Workers of the local cluster (one thread each); default ``os.cpu_count()``. Ignored with
        ``scheduler``.
    timeout
        Seconds to wait for ``scheduler`` to accept a connection and answer (a listener that
        does not begin Dask's handshake in that time is refused); then up to
        :data:`WORKER_WAIT` seconds for its first worker.
    """

    def __init__(
        self, scheduler: str | None = None, workers: int | None = None, timeout: float = 10.0
    ) -> None:
        self.scheduler = scheduler
        self.workers = _check_workers(workers)
        self.timeout = timeout
        self._cluster: Any = None
        self._client: Any = None

    def __enter__(self) -> DaskExecutor:
        self.client  # noqa: B018 - start the cluster now
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def capacity(self) -> int:
        """Runs computed at once: the cluster's worker threads (at least 1)."""
        try:
            threads = sum(int(n) for n in self.client.nthreads().values())
        except Exception:  # a scheduler that does not say: assume the local count
            return self.workers
        return max(threads, 1)

    @property
    def client(self) -> Any:
        """The ``distributed.Client``, started on first use."""
        if self._client is None:
            try:
                import distributed
            except ImportError:  # pragma: no cover - depends on the installation
                raise StudyConfigError(
                    "--executor dask needs dask[distributed]: pip install 'terrainkit[dask]'"
                ) from None
            if self.scheduler is None:
                import logging

                self._cluster = distributed.LocalCluster(
                    host="127.0.0.1",
                    dashboard_address=None,
                    n_workers=self.workers,
                    threads_per_worker=1,
                    processes=True,
                    silence_logs=logging.CRITICAL,  # failures reach the study as one line
                )
                self._client = distributed.Client(self._cluster)
            else:
                _check_address(self.scheduler)
                _check_reachable(self.scheduler, self.timeout)
                try:
                    self._client = distributed.Client(self.scheduler, timeout=f"{self.timeout}s")
                except Exception as exc:  # Dask's own errors for an address it cannot use
                    raise StudyConfigError(
                        f"--scheduler: cannot reach a Dask scheduler at {self.scheduler} "
                        f"({_one_line(exc)})"
                    ) from None
                self._wait_for_workers()
        return self._client

    def _wait_for_workers(self) -> None:
        """Refuse a scheduler that has no worker within :data:`WORKER_WAIT` seconds (or
        ``TERRAINKIT_DASK_WORKER_WAIT``)."""
        wait = _seconds(os.environ.get(WORKER_WAIT_ENV), WORKER_WAIT)
        try:
            self._client.wait_for_workers(1, timeout=wait)
        except Exception:  # distributed's TimeoutError (its class moved between versions)
            self.close()
            raise StudyConfigError(
                f"--scheduler: the Dask scheduler at {self.scheduler} has no workers (waited "
                f"{wait:g} s); start some with: dask worker {self.scheduler}"
            ) from None

    def map_unordered(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[T, R]]:
        """Yield ``(task, fn(task))`` as each finishes; Dask reruns tasks of lost workers."""
        import distributed

        client = self.client
        session = uuid.uuid4().hex[:8]
        futures = {
            client.submit(fn, task, key=f"terrainkit-{session}-{index}", pure=False): task
            for index, task in enumerate(tasks)
        }
        try:
            for future in distributed.as_completed(futures):
                try:
                    result = future.result()
                except distributed.KilledWorker:  # Dask gave up on a task's workers
                    raise StudyConfigError(
                        "Dask workers died running a study task as often as Dask allows "
                        "(distributed.scheduler.allowed-failures); the runs stored so far are "
                        "kept: run the same command again to continue"
                    ) from None
                yield futures[future], result
        finally:
            client.cancel(list(futures))

    def close(self) -> None:
        """Close the client and, if it started one, the local cluster."""
        client, self._client = self._client, None
        cluster, self._cluster = self._cluster, None
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


_ADDRESS = re.compile(
    r"(?:(tcp|tls|inproc|ucx|ws|wss)://)?(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):(\d{1,5})"
)


def _check_address(address: str) -> None:
    """Refuse a scheduler address that is not ``[PROTOCOL://]HOST:PORT``, or whose protocol
    cannot work here: ``inproc://`` (a scheduler inside this process: none runs here),
    ``ucx://`` without ucx-py, ``tls://``/``wss://`` without a TLS configuration in Dask's
    config (``distributed.comm.tls``: terrainkit passes no certificates of its own).

    Raises
    ------
    ParameterError
        The address names no host and port (``"not a url"``), or its protocol cannot be used.
    """
    match = _ADDRESS.fullmatch(address.strip()) if isinstance(address, str) else None
    if match is None or not 0 < int(match.group(3)) < 65536:
        raise ParameterError(
            f"--scheduler {address!r}: not a scheduler address; write it as tcp://HOST:PORT "
            "(e.g. tcp://10.0.0.5:8786)",
            parameter="scheduler",
        )
    problem = _protocol_problem(match.group(1) or "tcp")
    if problem is not None:
        raise ParameterError(f"--scheduler {address!r}: {problem}", parameter="scheduler")


def _protocol_problem(protocol: str) -> str | None:
    import importlib.util

    if protocol == "inproc":
        return (
            "inproc:// reaches a scheduler inside the same process, and none runs in terrainkit "
            "study; leave out --scheduler for a local cluster, or give a tcp:// address"
        )
    if protocol == "ucx" and importlib.util.find_spec("ucp") is None:
        return "ucx:// needs ucx-py (the ucp module), which is not installed; use tcp://"
    if protocol in ("tls", "wss"):
        import dask.config

        tls = dask.config.get("distributed.comm.tls", default={}) or {}
        if not (tls.get("ca-file") and (tls.get("client") or {}).get("cert")):
            return (
                f"{protocol}:// needs TLS certificates in Dask's configuration "
                "(distributed.comm.tls.ca-file and distributed.comm.tls.client.cert); none is "
                "set, so it cannot connect"
            )
    return None


def _check_reachable(address: str, timeout: float) -> None:
    """Refuse a scheduler that does not accept a connection within ``timeout`` seconds, or
    (``tcp://``) a listener that does not begin Dask's handshake within that time: a Dask
    scheduler writes first, so a silent listener is not one (Dask would wait forever).

    Raises
    ------
    StudyConfigError
        Nothing listens there, it does not answer, or it does not speak first.
    """
    import socket

    match = _ADDRESS.fullmatch(address.strip())
    assert match is not None  # _check_address came first
    protocol, host, port = match.group(1) or "tcp", match.group(2).strip("[]"), match.group(3)
    if protocol == "ucx":
        return  # not a socket Python can open
    where = f"--scheduler: cannot reach a Dask scheduler at {address}"
    try:
        connection = socket.create_connection((host, int(port)), timeout=timeout)
    except OSError as exc:
        said = f"no answer within {timeout:g} s" if isinstance(exc, TimeoutError) else None
        raise StudyConfigError(f"{where} ({said or _one_line(exc)})") from None
    with connection:
        if protocol != "tcp":
            return
        connection.settimeout(timeout)
        try:
            first = connection.recv(1)
        except OSError:
            first = b""
    if not first:
        raise StudyConfigError(
            f"{where}: something listens there but does not answer as a Dask scheduler "
            f"within {timeout:g} s"
        )


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def make_executor(
    name: str, *, scheduler: str | None = None, workers: int | None = None
) -> LocalExecutor | DaskExecutor:
    """The executor called ``name`` (``"local"`` or ``"dask"``)."""
    if name == "local":
        if scheduler is not None:
            raise ParameterError("--scheduler needs --executor dask")
        return LocalExecutor(workers)
    if name == "dask":
        if scheduler is not None:
            _check_address(scheduler)
        return DaskExecutor(scheduler=scheduler, workers=workers)
    raise ParameterError(f"The 'executor' parameter must be one of {EXECUTORS}. Got {name!r}.")
