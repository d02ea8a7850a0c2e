"""The ``terrainkit`` command line: a click group that finds its commands by entry point.

Every command is an entry point of the group ``terrainkit.commands`` (the pattern of rasterio's
``rio``): the core registers ``classify``, ``validate`` and ``generate``, ``planner`` registers
``plan``, ``evaluators`` and ``study``, ``reports`` registers ``report``, and a third-party
package adds a command the same way, in its ``pyproject.toml``::

    [project.entry-points."terrainkit.commands"]
    lint = "mypackage.cli:lint"

So the core names no package above it. A command's module is imported only when that command
runs (or ``--help`` lists it): ``terrainkit classify`` never pays for the planner or the
report machinery. A command whose entry point cannot be loaded costs one warning line in the
listing and a one-line error when it is run; the other commands work as before.

``terrainkit --version`` and TAB completion of command names import no command and nothing
heavy (no numpy, shapely or pandas: ``terrainkit`` itself imports its names on first use), so
they answer in a small fraction of a second (benchmarks/cli_startup.py). Completion is click's:
``eval "$(_TERRAINKIT_COMPLETE=bash_source terrainkit)"`` (zsh_source, fish_source), the same
variable under ``python -m terrainkit``.
"""

from __future__ import annotations

import difflib
import functools
import sys
from importlib.metadata import EntryPoint, PackageNotFoundError, distribution, entry_points
from typing import Any

import click
from click.shell_completion import CompletionItem

from terrainkit.errors import TerrainkitError

__all__ = ["COMMAND_GROUP", "COMPLETE_VAR", "main"]

#: The entry-point group every ``terrainkit`` command is registered in.
COMMAND_GROUP = "terrainkit.commands"

#: Longest command summary in ``terrainkit --help`` (a first sentence is far shorter).
_SUMMARY_LIMIT = 300

#: The distribution whose commands win when another one registers the same name.
_OWN_DISTRIBUTION = "terrainkit"

#: The exit status of a command stopped by Ctrl-C (SIGINT): 128 + 2, as a shell reports it.
_INTERRUPTED = 130

#: The environment variable of click's shell completion, whatever the program is called.
COMPLETE_VAR = "_TERRAINKIT_COMPLETE"


def _echo(text: str, *, err: bool = False) -> None:
    from terrainkit.cli._common import echo  # the helpers import numpy: only when printing

    echo(text, err=err)


@functools.cache
def _own_entry_points() -> dict[str, EntryPoint]:
    """terrainkit's own commands: reading one distribution's metadata is a fraction of the cost
    of scanning every installed one, so running a built-in command starts no slower."""
    try:
        own = distribution(_OWN_DISTRIBUTION)
    except PackageNotFoundError:  # run from a source tree that was never installed
        return {}
    return {ep.name: ep for ep in own.entry_points.select(group=COMMAND_GROUP)}


@functools.cache
def _command_entry_points() -> dict[str, EntryPoint]:
    """Command name -> its entry point; terrainkit's own wins a name, then the first found."""
    found: dict[str, EntryPoint] = {}
    for entry_point in entry_points(group=COMMAND_GROUP):
        current = found.get(entry_point.name)
        if current is None or (_is_own(entry_point) and not _is_own(current)):
            found[entry_point.name] = entry_point
    return found


def _is_own(entry_point: EntryPoint) -> bool:
    dist = getattr(entry_point, "dist", None)
    return dist is not None and dist.name == _OWN_DISTRIBUTION


@functools.cache
def _load(entry_point: EntryPoint) -> click.Command:
    """The click command behind ``entry_point``, or a stand-in saying why it cannot be loaded."""
    try:
        command = entry_point.load()
    except Exception as exc:  # a broken plugin must not take the CLI down with it
        return _BrokenCommand(entry_point, f"{type(exc).__name__}: {exc}")
    if not isinstance(command, click.Command):
        return _BrokenCommand(entry_point, f"it is a {type(command).__name__}, not a click command")
    return command


class _BrokenCommand(click.Command):
    """Stands in for a command that could not be loaded: lists as broken, fails in one line."""

    def __init__(self, entry_point: EntryPoint, reason: str) -> None:
        self.reason = " ".join(reason.split())
        self.problem = (
            f"command {entry_point.name!r} could not be loaded from {entry_point.value} "
            f"({self.reason})"
        )
        super().__init__(
            entry_point.name,
            callback=self._fail,
            help=f"Could not be loaded from {entry_point.value}: {self.reason}",
            short_help="(could not be loaded; see the warning above)",
            context_settings={"ignore_unknown_options": True, "allow_extra_args": True},
        )

    def _fail(self) -> None:
        raise TerrainkitError(self.problem)


class _EntryPointGroup(click.Group):
    """A click group whose commands are the entry points of :data:`COMMAND_GROUP`."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(self.commands) | set(_command_entry_points()))

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name in self.commands:
            return self.commands[cmd_name]
        entry_point = _own_entry_points().get(cmd_name) or _command_entry_points().get(cmd_name)
        return None if entry_point is None else _load(entry_point)

    def resolve_command(  # type: ignore[no-untyped-def]
        self, ctx: click.Context, args: list[str]
    ):
        try:
            return super().resolve_command(ctx, args)
        except click.UsageError as exc:
            name = args[0] if args else ""
            close = difflib.get_close_matches(name, self.list_commands(ctx), n=1)
            if close and exc.message.startswith("No such command"):
                exc.message += f" Did you mean {close[0]!r}?"
            raise

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        # click cuts a command's summary to the first column's leftover width ("..."); here
        # each summary is its whole first sentence, wrapped beside the name instead.
        rows = []
        for name in self.list_commands(ctx):
            command = self.get_command(ctx, name)
            if isinstance(command, _BrokenCommand):
                _echo(f"terrainkit: warning: {command.problem}", err=True)
            if command is not None and not command.hidden:
                rows.append((name, command.get_short_help_str(limit=_SUMMARY_LIMIT)))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)

    def invoke(self, ctx: click.Context):  # type: ignore[no-untyped-def]
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt:
            # Ctrl-C: one line and the shell's 130 (128 + SIGINT), not click's "Aborted!" and 1;
            # what a command wrote is whole (outputs are written atomically)
            name = ctx.invoked_subcommand or "terrainkit"
            click.echo(f"terrainkit: interrupted: {name} stopped by Ctrl-C", err=True)
            ctx.exit(_INTERRUPTED)
        except TerrainkitError as exc:
            from terrainkit.cli._common import error_line

            name = ctx.invoked_subcommand
            command = None if name is None else self.get_command(ctx, name)
            _echo(error_line(exc, command), err=True)
            ctx.exit(2)

    def shell_complete(self, ctx: click.Context, incomplete: str) -> list[CompletionItem]:
        # click loads every command to show its summary beside its name; a name is enough
        # here, and loading none keeps TAB instant (a command's own options still load it)
        names = [name for name in self.list_commands(ctx) if name.startswith(incomplete)]
        items = [CompletionItem(name) for name in names]
        if incomplete.startswith("-") or not names:
            items += [
                item for item in super().shell_complete(ctx, incomplete) if item.value not in names
            ]
        return items

    def main(self, *args: Any, **kwargs: Any) -> Any:  # type: ignore[override]
        kwargs.setdefault("complete_var", COMPLETE_VAR)
        return super().main(*args, **kwargs)


@click.group(cls=_EntryPointGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="terrainkit")
def main() -> None:
    """Describe how hard a terrain is for a six-legged walker, and what it does to its gait."""


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
