"""``terrainkit study STUDY.toml -o OUT``: run a study, resumably, locally or on Dask.

Registered in the ``terrainkit.commands`` entry-point group (``pyproject.toml``); the core's CLI
finds it there and never imports the planner itself.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import click

from terrainkit.cli._common import bundled, summary_format_option

__all__ = ["study"]


@click.command()
@click.argument("study_file", metavar="STUDY.toml", type=click.Path(path_type=Path))
@click.option(
    "-o",
    "--out",
    required=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Output folder; rerunning into it continues where it stopped.",
)
@click.option(
    "--executor",
    type=click.Choice(["local", "dask"]),
    default="local",
    show_default=True,
    help="local: a process pool over all cores; dask: Dask distributed.",
)
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    default=None,
    help="A running Dask scheduler (tcp://host:8786); default a LocalCluster on 127.0.0.1.",
)
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="Worker processes (default: all cores).",
)
@click.option(
    "--force",
    is_flag=True,
    help="Discard results in OUT that a different study made, instead of refusing.",
)
@click.option(
    "--actions",
    "actions_table",
    is_flag=True,
    help="Also write OUT/actions.csv: one row per action of every run (rerun on a finished "
    "study to write it from the stored runs).",
)
@summary_format_option(
    "table: one summary line; json: a JSON summary on stdout (folder, runs, stuck, failed, time)."
)
def study(
    study_file: Path,
    out: Path,
    executor: str,
    scheduler: str | None,
    workers: int | None,
    force: bool,
    actions_table: bool,
    fmt: str,
) -> None:
    """Run every (terrain, m, evaluator, run) of STUDY.toml into OUT/results.csv.

    Each finished run is stored on its own in OUT/runs, so an interrupted study loses only the
    runs in flight: run the same command again to continue. A changed study file, terrain or
    robot is detected and refused (see --force).
    """
    from planner.study.config import load_study
    from planner.study.executors import make_executor
    from planner.study.run import run_study
    from planner.study.tasks import UnwalkableTerrain

    spec = load_study(bundled(study_file, "studies"))  # a bundled name: `study paper`
    pool = make_executor(executor, scheduler=scheduler, workers=workers)
    reporter = _Reporter(sys.stderr.isatty(), spec.name, spec.cycles)
    started = time.perf_counter()
    previous = _on_sigterm()
    try:
        outcome = run_study(spec, out, executor=pool, force=force, progress=reporter, warn=_warn)
    except (KeyboardInterrupt, _Terminated) as exc:
        reporter.finish()
        how = "terminated" if isinstance(exc, _Terminated) else "interrupted"
        click.echo(
            f"terrainkit: {how}: {reporter.done} of {reporter.total} runs are stored in "
            f"{out}; run the same command again to continue",
            err=True,
        )
        sys.exit(143 if isinstance(exc, _Terminated) else 130)
    except UnwalkableTerrain as exc:  # readable, but its path is not walkable: exit 1
        click.echo(f"terrainkit: error: {exc}", err=True)
        sys.exit(1)
    finally:
        pool.close()
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    reporter.finish()
    actions = None
    if actions_table:
        from planner.study.results import write_actions

        actions = write_actions(out)
    elapsed = time.perf_counter() - started
    if fmt == "json":
        click.echo(_json_summary(spec.name, out, outcome, elapsed, actions))
        return
    stuck = (
        f"; {outcome.stuck} of them stuck before m actions (stopped_at, stop_reason)"
        if outcome.stuck
        else ""
    )
    failed = getattr(outcome, "failed", 0)
    failures = f"; {failed} failed (see results.csv)" if failed else ""
    also = f" and {out / 'actions.csv'} ({actions:,} actions)" if actions is not None else ""
    click.echo(
        f"study {spec.name}: {outcome.total} runs ({outcome.ran} run now, {outcome.reused} "
        f"already stored) in {elapsed:.1f} s -> {out / 'results.csv'}{also}{stuck}{failures}"
    )


def _json_summary(name: str, out: Path, outcome: Any, elapsed: float, actions: int | None) -> str:
    """The study's summary as one JSON object (``--format json``; docs/study.md)."""
    from planner.study._files import dumps
    from terrainkit import __version__

    summary = {
        "study": name,
        "folder": str(out),
        "results": str(out / "results.csv"),
        "actions": None if actions is None else str(out / "actions.csv"),
        "action_rows": actions,
        "runs": outcome.total,
        "ran": outcome.ran,
        "reused": outcome.reused,
        "stuck": outcome.stuck,
        "failed": int(getattr(outcome, "failed", 0)),
        "time_s": round(elapsed, 3),
        "config_hash": outcome.config_hash,
        "terrainkit_version": __version__,
    }
    return dumps(summary, indent=2).rstrip("\n")


class _Terminated(Exception):
    """SIGTERM arrived: stop as Ctrl-C does (the pool's workers are ended, stored runs kept)."""


def _raise_terminated(signum: int, frame: Any) -> None:
    raise _Terminated


def _on_sigterm() -> Any:
    """Turn SIGTERM into :class:`_Terminated` in the main thread; the previous handler, or None
    when signals cannot be set here (not the main thread)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _raise_terminated)


def _warn(line: str) -> None:
    click.echo(f"terrainkit: warning: {line}", err=True)


class _Reporter:
    """A progress bar on a terminal, plain log lines (at most one a second) otherwise."""

    def __init__(self, tty: bool, name: str = "study", cycles: int | None = None) -> None:
        self.tty = tty
        self.name = name
        self.cycles = cycles
        self.done = 0
        self.total = 0
        self._bar: Any = None
        self._last = 0.0
        self._start = time.perf_counter()
        self._first = 0

    def __call__(self, done: int, total: int, record: Mapping[str, Any] | None) -> None:
        self.done, self.total = done, total
        if record is None:
            self._first = done
            self._start = time.perf_counter()
            each = (
                f" x {self.cycles:,} learning cycles each (learners)"
                if self.cycles is not None
                else " (learners at their default cycles)"
            )
            click.echo(f"study {self.name}: {total:,} runs{each}", err=True)
            if done:
                click.echo(f"{done} of {total} runs already stored; continuing", err=True)
            if self.tty:
                self._bar = click.progressbar(
                    length=total,
                    label="runs",
                    show_eta=True,
                    show_pos=True,
                    file=sys.stderr,
                )
                self._bar.__enter__()
                self._bar.update(done)
            return
        if self._bar is not None:
            self._bar.update(1)
            return
        now = time.perf_counter()
        if now - self._last >= 1.0 or done == total:
            self._last = now
            result = record["result"]
            rate = (done - self._first) / max(now - self._start, 1e-9)
            eta = (total - done) / rate if rate > 0 else float("nan")
            click.echo(
                f"[{done}/{total}] {result['terrain']} {result['evaluator']} m={result['m']} "
                f"run={result['run']}: {result['distance']:g} mm; eta {eta:.0f} s",
                err=True,
            )

    def finish(self) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None
