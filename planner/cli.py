"""``terrainkit plan`` and ``terrainkit evaluators``: walk a terrain with an evaluator.

Declared with click and light modules only; the planner is imported when a command runs.
"""

from __future__ import annotations

import json
import secrets
import sys
import textwrap
from contextlib import ExitStack
from typing import Any, NoReturn

import click

from terrainkit.cli._common import (
    heightmap_context,
    heightmap_options,
    layer_option,
    load_map,
    map_context,
    output_members,
    path_option,
    read_start_layer,
    robot_option,
    start_layer_option,
    start_option,
)
from terrainkit.errors import EvaluatorError, ParameterError
from terrainkit.limits import check_at_most

__all__ = ["evaluators", "plan"]

#: An evaluator reports at least this many steps (a learner's cycles) before a progress bar is
#: worth showing.
_PROGRESS_MIN_CYCLES = 200


def _evaluator_names(prefix: str) -> list[str]:
    """Registered evaluator names starting with ``prefix`` (shell completion of --evaluator)."""
    from planner import evaluator_names

    return [name for name in evaluator_names() if name.startswith(prefix)]


def _on_terminal() -> bool:
    """Whether stderr is a terminal (where ``plan`` offers evaluators a progress bar)."""
    return sys.stderr.isatty()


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
    shell_complete=lambda ctx, param, incomplete: _evaluator_names(incomplete),
)
@click.option("--seed", type=int, default=None, metavar="S", help="Random seed (default: drawn).")
@click.option("--cycles", type=int, default=None, metavar="N", help="Learning cycles (learners).")
@robot_option
@start_option
@layer_option
@path_option
@heightmap_options
@start_layer_option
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
@click.option(
    "--timeout",
    type=click.FloatRange(0, 10**7, min_open=True),
    default=3600.0,
    show_default=True,
    metavar="SECONDS",
    help="End the evaluation (and every process it started) after this long: exit 1.",
)
def plan(
    map_path: str,
    m: int | None,
    name: str | None,
    seed: int | None,
    cycles: int | None,
    robot_path: str | None,
    start: tuple[float, float, float] | None,
    layer: str | None,
    start_layer: str | None,
    path_file: str | None,
    step_height: float | None,
    cell_size: float | None,
    ground_window: float | None,
    sequence: str | None,
    raw_params: tuple[str, ...],
    fmt: str,
    timeout: float,
) -> None:
    """Walk MAP (a terrain map, or a heightmap with --step-height) with M actions chosen by an
    evaluator.

    Prints the walked distance, the actions as a gait diagram and, for learners, how many
    learning cycles it took to first reach the run's largest distance. A terrain whose path
    the robot cannot walk (a start foot on an obstacle, an impassable obstacle, an
    opposite-workspace violation) is not walked: one error line, exit 1 (docs/verdicts.md).
    An evaluator that fails (raises, returns a bad result, runs past --timeout, dies) gives
    one line naming it, exit 1 (docs/plugins.md).
    """
    from planner import evaluator_spec, get_evaluator, parse_actions
    from planner.evaluation import shared_model, stop_of
    from planner.guest import run_guarded
    from terrainkit._io import plain_json
    from terrainkit.classify import survey
    from terrainkit.validate import path_problems  # the one judge of a path (docs/verdicts.md)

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
    try:
        spec = evaluator_spec(name)
    except EvaluatorError as exc:  # exit 1: the plugin failed at import (docs/plugins.md)
        _failed(exc)
    if cycles is not None:
        if "cycles" not in spec.parameters:
            raise ParameterError(f"--cycles: evaluator {name!r} does not learn (no 'cycles')")
        params["cycles"] = cycles
    # before anything is allocated or learnt in proportion to them (docs/cli.md, limits)
    check_at_most("m", m, f"-m {m}", parameter="m")
    learnt = params.get("cycles")
    if isinstance(learnt, int | float) and not isinstance(learnt, bool):
        given = f"--cycles {learnt}" if cycles is not None else f"--param cycles={learnt}"
        check_at_most("cycles", learnt, given)
    try:
        evaluator = get_evaluator(name, **params)
    except EvaluatorError as exc:  # exit 1: the plugin failed in __init__
        _failed(exc)
    start = read_start_layer(map_path, start_layer, start)  # --start-layer NAME
    heights = heightmap_context(step_height, cell_size, ground_window)
    context = map_context(robot_path, start, layer, heights, path_file)
    terrain = load_map(map_path, context)
    robot = context.robot
    _refuse_unwalkable(path_problems(survey(terrain, robot).classify()), terrain.source)
    if seed is None and not spec.deterministic:
        seed = secrets.randbelow(2**31)
    model = shared_model(terrain, robot)

    def progress(stack: ExitStack) -> Any:
        return _progress_bar(stack, spec.learner)

    try:  # a guest: its own process, ended after --timeout with what it started
        result = run_guarded(
            evaluator,
            terrain,
            robot,
            m,
            seed=seed,
            model=model,
            progress=progress if _on_terminal() else None,
            timeout=timeout,
        )
    except EvaluatorError as exc:  # exit 1: the evaluator failed (docs/plugins.md)
        _failed(exc)
    stopped = stop_of(result, model)
    if fmt == "json":
        data = {"terrain": terrain.source, "robot": robot.name} | result.to_dict()
        data |= _stop_members(stopped) | output_members(terrain)  # version, units, crs, start
        # RFC 8259: a plugin's NaN/inf (say in its learning curve) is written as null
        click.echo(json.dumps(plain_json(data, nonfinite="null"), indent=2, allow_nan=False))
    else:
        click.echo(_table(terrain.source, robot.name, result, stopped), nl=False)


def _failed(exc: EvaluatorError) -> NoReturn:
    """Exit 1 with the one line of an evaluator that failed (``plan``'s exit 1)."""
    click.echo(f"terrainkit: error: {exc}", err=True)
    raise SystemExit(1) from None


def _stop_members(stopped: tuple[int, Any] | None) -> dict[str, Any]:
    """``stopped_at``, ``stop_reason`` and ``blockage`` of ``plan --format json`` (nulls for a
    walk of m actions)."""
    from planner.evaluation import stop_reason

    if stopped is None:
        return {"stopped_at": None, "stop_reason": None, "blockage": None}
    at, blockage = stopped
    return {
        "stopped_at": at,
        "stop_reason": stop_reason(blockage),
        "blockage": None if blockage is None else blockage.to_dict(),
    }


def _refuse_unwalkable(findings: list[Any], source: str) -> None:
    """Exit 1 with one line naming the first path finding of severity error, if any."""
    from terrainkit.io import describe

    errors = [p for p in findings if p.severity == "error"]
    if not errors:
        return
    more = len(errors) - 1
    also = f" (and {more} more: terrainkit validate {source})" if more else ""
    click.echo(f"terrainkit: error: {describe(errors[0], source)}; not walked{also}", err=True)
    raise SystemExit(1)


def _progress_bar(stack: ExitStack, learner: bool) -> Any:
    """A ``progress(done, total)`` for the evaluator: a bar on stderr once it reports a total of
    at least :data:`_PROGRESS_MIN_CYCLES` steps, nothing for shorter work."""
    bar: Any = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            if total < _PROGRESS_MIN_CYCLES:
                return
            label = "learning" if learner else "evaluating"
            bar = stack.enter_context(click.progressbar(length=total, label=label, file=sys.stderr))
        bar.update(done - bar.pos)

    return progress


def _table(source: str, robot: str, result: Any, stopped: tuple[int, Any] | None) -> str:
    from terrainkit.robot import LEG_NAMES

    seed = "" if result.seed is None else f", seed {result.seed}"
    n = len(result.actions)
    reason = "" if stopped is None else _stop_members(stopped)["stop_reason"]
    lines = [
        f"{source}: {result.evaluator}{seed}, m = {result.m}, robot {robot!r}",
        f"walked {result.distance:g} mm in {n} actions"
        + ("" if stopped is None else f" (stuck after {n} of {result.m}: {reason})"),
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
        repetitions = result.params.get("repetitions", 1)
        each = "" if repetitions in (None, 1) else f" of {repetitions} repetitions per state"
        lines += [
            "",
            f"learning: {result.cycles} cycles{each}; largest distance of a learning walk "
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
    from terrainkit.errors import TerrainkitError

    specs = []
    for name in evaluator_names():
        try:
            specs.append(evaluator_spec(name))
        except TerrainkitError as exc:  # one plugin that cannot be imported costs one line
            click.echo(f"terrainkit: warning: {exc}; not listed", err=True)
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
        if s.description:
            click.echo(_indented(s.description, 4))
        if s.parameters:
            params = ", ".join(f"{k}={v!r}" for k, v in s.parameters.items())
            click.echo(_indented(f"parameters: {params}", 16))


def _indented(text: str, hanging: int) -> str:
    """``text`` wrapped to 88 columns, indented by 4, continuation lines by ``hanging``."""
    return textwrap.fill(
        text, 88, initial_indent=" " * 4, subsequent_indent=" " * hanging, break_on_hyphens=False
    )
