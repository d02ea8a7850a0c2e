"""``terrainkit plan`` and ``terrainkit evaluators``: walk a terrain with an evaluator."""

from __future__ import annotations

import json
import secrets
import sys
from contextlib import ExitStack
from typing import Any

import click

from terrainkit.cli._common import load_map, robot_option
from terrainkit.errors import ParameterError
from terrainkit.robot import LEG_NAMES, load_robot

__all__ = ["evaluators", "plan"]

#: Learners run at least this many cycles before a progress bar is worth showing.
_PROGRESS_MIN_CYCLES = 200


def _parse_param(text: str) -> tuple[str, Any]:
    name, sep, raw = text.partition("=")
    if not sep or not name.strip():
        raise ParameterError(f"--param {text!r}: write NAME=VALUE, e.g. gamma=0.8")
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw  # a bare word such as reward_unit=mm
    return name.strip(), value


@click.command()
@click.argument("map_path", metavar="MAP")
@click.option("-m", "m", type=int, default=None, metavar="M", help="Number of actions.")
@click.option(
    "--evaluator",
    "name",
    default=None,
    metavar="NAME",
    help="Evaluator (see `terrainkit evaluators`). Default: qlearning; replay with --actions.",
)
@click.option("--seed", type=int, default=None, metavar="S", help="Random seed (default: drawn).")
@click.option("--cycles", type=int, default=None, metavar="N", help="Learning cycles (learners).")
@robot_option
@click.option(
    "--actions",
    "sequence",
    default=None,
    metavar="SEQ",
    help='Replay this gait: legs joined by "+", actions by ",", e.g. "R1+L2+R3,L1+R2+L3".',
)
@click.option(
    "--param",
    "raw_params",
    multiple=True,
    metavar="NAME=VALUE",
    help="Any other hyperparameter of the evaluator (repeatable), e.g. --param gamma=0.8.",
)
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def plan(
    map_path: str,
    m: int | None,
    name: str | None,
    seed: int | None,
    cycles: int | None,
    robot_path: str | None,
    sequence: str | None,
    raw_params: tuple[str, ...],
    fmt: str,
) -> None:
    """Walk MAP (a GeoJSON terrain) with M actions chosen by an evaluator.

    Prints the walked distance, the actions as a gait diagram and, for learners, how many
    learning cycles it took to first reach the run's largest distance.
    """
    from planner import evaluator_spec, get_evaluator, parse_actions

    params: dict[str, Any] = dict(_parse_param(p) for p in raw_params)
    if sequence is not None:
        if name not in (None, "replay"):
            raise ParameterError(
                f"--actions replays a gait; it cannot be used with --evaluator {name}"
            )
        name = "replay"
        actions = parse_actions(sequence)
        if m is not None and m != len(actions):
            raise ParameterError(
                f"-m {m}: does not match --actions, which has {len(actions)} actions"
            )
        m = len(actions)
        params["actions"] = actions
    name = name or "qlearning"
    if m is None:
        raise ParameterError("-m: missing; give the number of actions (or --actions SEQ)")
    spec = evaluator_spec(name)
    if cycles is not None:
        if "cycles" not in spec.parameters:
            raise ParameterError(f"--cycles: evaluator {name!r} does not learn (no 'cycles')")
        params["cycles"] = cycles
    evaluator = get_evaluator(name, **params)
    terrain = load_map(map_path)
    robot = load_robot(robot_path)
    if seed is None and not spec.deterministic:
        seed = secrets.randbelow(2**31)
    with ExitStack() as stack:
        progress = None
        total = evaluator.params.get("cycles") if spec.learner else None
        if isinstance(total, int) and total >= _PROGRESS_MIN_CYCLES and sys.stderr.isatty():
            bar = stack.enter_context(
                click.progressbar(length=total, label="learning", file=sys.stderr)
            )

            def progress(done: int, _total: int) -> None:
                bar.update(done - bar.pos)

        kwargs = {"progress": progress} if progress is not None else {}
        result = evaluator.evaluate(terrain, robot, m, seed, **kwargs)
    if fmt == "json":
        data = {"terrain": terrain.source, "robot": robot.name} | result.to_dict()
        click.echo(json.dumps(data, indent=2))
    else:
        click.echo(_table(terrain.source, robot.name, result), nl=False)


def _table(source: str, robot: str, result: Any) -> str:
    seed = "" if result.seed is None else f", seed {result.seed}"
    n = len(result.actions)
    lines = [
        f"{source}: {result.evaluator}{seed}, m = {result.m}, robot {robot!r}",
        f"walked {result.distance:g} mm in {n} actions"
        + ("" if n == result.m else f" (stuck after {n} of {result.m}: no action available)"),
        "",
    ]
    width = max(3, *(len(f"{a:g}") + 1 for a in result.advances)) if n else 3
    lines.append("action " + "".join(f"{k + 1:>{width}}" for k in range(n)))
    for leg in LEG_NAMES:
        marks = "".join(f"{'^' if leg in a else '.':>{width}}" for a in result.actions)
        lines.append(f"{leg:<7}" + marks)
    lines.append("advance" + "".join(f"{a:>{width}g}" for a in result.advances))
    lines.append("(^ swing, . stance; advance in mm)")
    if result.cycles is not None:
        lines += [
            "",
            f"learning: {result.cycles} cycles; largest distance of a learning walk "
            f"{max(result.learning_curve):g} mm, first reached in cycle {result.cycles_to_max}",
        ]
    return "\n".join(lines) + "\n"


@click.command()
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def evaluators(fmt: str) -> None:
    """List the registered evaluators and their parameters."""
    from planner import evaluator_names, evaluator_spec

    specs = [evaluator_spec(name) for name in evaluator_names()]
    if fmt == "json":
        data = [
            {
                "name": s.name,
                "description": s.description,
                "deterministic": s.deterministic,
                "learner": s.learner,
                "entry_point": s.entry_point,
                "origin": s.origin,
                "parameters": s.parameters,
            }
            for s in specs
        ]
        click.echo(json.dumps(data, indent=2, default=repr))
        return
    for s in specs:
        kind = "learner" if s.learner else "deterministic" if s.deterministic else "seeded"
        click.echo(f"{s.name}  ({kind}, {s.origin})")
        click.echo(f"    {s.description}")
        if s.parameters:
            params = ", ".join(f"{k}={v!r}" for k, v in s.parameters.items())
            click.echo(f"    parameters: {params}")
