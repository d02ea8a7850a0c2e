"""The ``terrainkit`` command line: the one place that wires core, planner and reports together.

Each command lives in a module of its own and is imported only when it runs, so that
``terrainkit classify`` never pays for the planner or the report machinery.
"""

from __future__ import annotations

import importlib
import sys

import click

from terrainkit.errors import TerrainkitError

__all__ = ["main"]

#: command name -> "module:attribute" of its click command.
COMMANDS: dict[str, str] = {
    "classify": "terrainkit.cli.classify:classify",
    "plan": "terrainkit.cli.plan:plan",
    "evaluators": "terrainkit.cli.plan:evaluators",
    "study": "terrainkit.cli.study:study",
    "report": "terrainkit.cli.report:report",
    "validate": "terrainkit.cli.validate:validate",
    "generate": "terrainkit.cli.generate:generate",
}


class _LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        target = COMMANDS.get(cmd_name)
        if target is None:
            return None
        module_name, attribute = target.split(":")
        return getattr(importlib.import_module(module_name), attribute)

    def invoke(self, ctx: click.Context):  # type: ignore[no-untyped-def]
        try:
            return super().invoke(ctx)
        except TerrainkitError as exc:
            click.echo(f"terrainkit: error: {_one_line(str(exc))}", err=True)
            ctx.exit(2)


def _one_line(message: str) -> str:
    return " ".join(message.split())


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="terrainkit")
def main() -> None:
    """Describe how hard a terrain is for a six-legged walker, and what it does to its gait."""


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
