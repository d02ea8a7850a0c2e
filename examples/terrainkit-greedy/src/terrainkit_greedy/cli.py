"""``terrainkit greedy-check MAP -m M``: run the conformance checker on the greedy evaluator."""

from __future__ import annotations

import click

from planner import ConformanceError, check_evaluator, optimal_values
from planner.model import WalkingModel
from terrainkit import load_robot, load_terrain
from terrainkit.errors import TerrainkitError


@click.command(name="greedy-check")
@click.argument("map_path", metavar="MAP")
@click.option("-m", "m", type=int, default=6, show_default=True, help="Number of actions.")
@click.option("--lookahead", type=int, default=1, show_default=True, help="Actions to look ahead.")
def greedy_check(map_path: str, m: int, lookahead: int) -> None:
    """Check that the greedy evaluator keeps the evaluator contract on MAP."""
    terrain = load_terrain(map_path)
    robot = load_robot()
    try:
        result = check_evaluator("greedy", terrain, robot, m, params={"lookahead": lookahead})
    except ConformanceError as exc:
        raise TerrainkitError(str(exc)) from None
    model = WalkingModel(terrain, robot)
    best = optimal_values(model, m)[0] * model.resolution  # the optimum in grid ticks
    click.echo(
        f"{terrain.source}: greedy (lookahead {lookahead}) conforms; walked {result.distance:g} mm "
        f"in {len(result.actions)} actions, the optimum is {best:g} mm"
    )
