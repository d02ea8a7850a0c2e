"""Plugins are guests: an evaluation run in a child process that the host can end.

:func:`run_guarded` runs :func:`planner.evaluation.call_evaluator` in a forked child of its
own process group, with a time limit. Whatever the evaluator does there — raises, returns
something that is not an :class:`~planner.evaluation.Evaluation`, prints to standard output,
never returns, starts processes of its own, dies — reaches the host as one
:class:`~terrainkit.errors.EvaluatorError` line naming the evaluator and what it did, and the
host checks the result itself (:func:`planner.evaluation.result_problem`: a legal walk whose
advances replay). A run past its time limit is killed with every process it started: the
child's process group, and every descendant found under it in ``/proc`` (the child is made a
child subreaper, so that orphans of its children stay under it). A plugin that leaves
processes behind after returning loses them the same way.

What a guest still can do: it runs with the user's rights (files, network) for as long as its
time limit lets it. ``docs/security.md`` ("What a plugin can and cannot do to a study").
"""

from __future__ import annotations

import ctypes
import os
import pickle
import select
import signal
import sys
import time
from collections.abc import Callable
from contextlib import ExitStack, suppress
from pathlib import Path
from typing import Any

from planner.evaluation import Evaluation, Progress, call_evaluator, result_problem
from planner.model import WalkingModel
from terrainkit.errors import EvaluatorError, TerrainkitError
from terrainkit.robot import Robot
from terrainkit.terrain import Terrain

__all__ = ["DEFAULT_TIMEOUT", "descendants", "run_guarded", "said"]

#: Seconds a guarded run may take when nobody says (``plan --timeout``, ``run_timeout`` of a
#: study): far beyond what the built-in evaluators need within their limits.
DEFAULT_TIMEOUT = 3600.0
_PR_SET_CHILD_SUBREAPER = 36


def _who(evaluator: Any) -> str:
    kind = type(evaluator)
    return f"evaluator {getattr(evaluator, 'name', '?')!r} ({kind.__module__}:{kind.__qualname__})"


def _failure(evaluator: Any, what: str) -> EvaluatorError:
    error = EvaluatorError(f"{_who(evaluator)} {what}")
    error.reason = what  # type: ignore[attr-defined]
    return error


def said(exc: BaseException) -> str:
    """``Type: message`` of an exception, on one line (at most 300 characters of message)."""
    text = " ".join(str(exc).split())
    if len(text) > 300:
        text = text[:297] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def descendants(pid: int) -> list[int]:
    """Every live process below ``pid`` (children, their children...), from ``/proc``."""
    parents: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        # pid (comm) state ppid ...: comm may hold spaces and parentheses
        fields = stat[stat.rindex(")") + 2 :].split()
        parents.setdefault(int(fields[1]), []).append(int(entry.name))
    found: list[int] = []
    frontier = [pid]
    while frontier:
        below = parents.get(frontier.pop(), [])
        found.extend(below)
        frontier.extend(below)
    return found


def _kill_all(pids: list[int]) -> None:
    for pid in pids:
        with suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signal.SIGKILL)


def _end_group(pid: int) -> None:
    """Kill the process group ``pid`` leads and every descendant of ``pid``."""
    below = descendants(pid)
    with suppress(ProcessLookupError, PermissionError):
        os.killpg(pid, signal.SIGKILL)
    _kill_all([pid, *below])


def _subreaper() -> None:
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: the process group still ends them
        pass


def _child(
    write: int,
    call: Callable[[Progress | None], Any],
    progress: Callable[[ExitStack], Progress | None] | None,
    evaluator: Any,
) -> None:
    """The guest's side: run ``call``, send back what happened, end its own descendants."""
    os.setpgid(0, 0)
    _subreaper()
    os.dup2(2, 1)  # what a plugin prints goes to stderr, never into the host's output
    try:
        with ExitStack() as stack:
            payload: tuple[str, Any] = ("ok", call(None if progress is None else progress(stack)))
    except TerrainkitError as exc:  # the host's own verdicts (limits, parameters) stay theirs
        payload = ("raise", exc)
    except BaseException as exc:  # whatever a guest raises is reported
        payload = ("failed", f"raised {said(exc)}")
    try:
        data = pickle.dumps(payload)
    except Exception as exc:  # the guest's fault: reported, never raised
        data = pickle.dumps(("failed", f"returned what cannot be sent back ({said(exc)})"))
    _kill_all(descendants(os.getpid()))
    view = memoryview(data)
    while view:
        view = view[os.write(write, view) :]
    os.close(write)


def _receive(read: int, pid: int, deadline: float) -> bytes | None:
    """The child's bytes until it closes the pipe, or ``None`` past ``deadline``."""
    chunks: list[bytes] = []
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        ready, _, _ = select.select([read], [], [], min(left, 1.0))
        if not ready:
            continue
        chunk = os.read(read, 1 << 16)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


def _status(pid: int) -> str:
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        number = os.WTERMSIG(status)
        try:
            name = signal.Signals(number).name
        except ValueError:
            name = str(number)
        return f"died of signal {name}"
    return f"exited with status {os.WEXITSTATUS(status)} before returning"


def run_guarded(
    evaluator: Any,
    terrain: Terrain,
    robot: Robot,
    m: int,
    *,
    seed: int | None = None,
    model: WalkingModel | None = None,
    progress: Callable[[ExitStack], Progress | None] | None = None,
    timeout: float = DEFAULT_TIMEOUT,
    check: bool = True,
) -> Evaluation:
    """:func:`~planner.evaluation.call_evaluator` in a guest process, ended after ``timeout``
    seconds with every process it started.

    ``progress(stack)`` makes the run's progress callback inside the child (a bar entered in
    ``stack``). ``check=False`` returns what the evaluator returned unchecked (a study records
    a walk the model cannot take with its ``walk_error``); it must still be an
    :class:`~planner.evaluation.Evaluation`.

    Raises
    ------
    EvaluatorError
        The evaluator raised, returned a bad result, did not return within ``timeout``, or its
        process died; one line naming it and what it did.
    TerrainkitError
        What the host's own checks raised in the child (a limit, a parameter), as it is.
    """

    def call(made: Progress | None) -> Any:
        # unchecked here: the host checks what comes back, on its own model
        return call_evaluator(
            evaluator, terrain, robot, m, seed=seed, model=model, progress=made, check=False
        )

    sys.stdout.flush()
    sys.stderr.flush()
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child's coverage is not collected
        code = 0
        try:
            os.close(read)
            _child(write, call, progress, evaluator)
        except BaseException:  # nothing of the host's may run on in the child
            code = 70
        os._exit(code)
    os.close(write)
    with suppress(ProcessLookupError, PermissionError):  # done by the child already, or gone
        os.setpgid(pid, pid)
    try:
        data = _receive(read, pid, time.monotonic() + timeout)
    finally:
        os.close(read)
    if data is None:
        _end_group(pid)
        _status(pid)
        raise _failure(
            evaluator, f"did not return within {timeout:g} s (ended, with its processes)"
        )
    _end_group(pid)  # anything the guest left behind
    if not data:
        raise _failure(evaluator, _status(pid))
    _status(pid)
    try:
        kind, value = pickle.loads(data)
    except Exception as exc:  # e.g. an exception class that cannot be rebuilt
        raise _failure(evaluator, f"sent back what cannot be read ({said(exc)})") from None
    if kind == "raise":
        raise value
    if kind == "failed":
        raise _failure(evaluator, value)
    if not isinstance(value, Evaluation):
        kind_name = type(value).__name__
        raise _failure(evaluator, f"returned a bad result: {kind_name}, not a planner.Evaluation")
    if check:
        if model is None or model.terrain is not terrain or model.robot != robot:
            from planner.evaluation import shared_model

            model = shared_model(terrain, robot)
        problem = result_problem(value, model, m)
        if problem is not None:
            raise _failure(evaluator, f"returned a bad result: {problem}")
    return value
