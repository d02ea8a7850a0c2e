"""``terrainkit generate``: terrains of a chosen complexity, checked with the real method."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
import numpy as np

from terrainkit import _validation
from terrainkit._io import write_atomic
from terrainkit.cli._common import check_not_input, echo, robot_option
from terrainkit.errors import OutputError
from terrainkit.generate import COUNT_KEYS, SHAPES, dumps_terrain, generate_terrains
from terrainkit.limits import check_at_most
from terrainkit.robot import load_robot

__all__ = ["generate"]


class _Count(click.ParamType):
    """``N`` or an inclusive range ``LO-HI`` (drawn per terrain under the seed)."""

    name = "N"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if isinstance(value, int | tuple):
            return value
        text = str(value).strip()
        try:
            if "-" in text:
                lo, hi = (int(part) for part in text.split("-", 1))
                if 0 <= lo <= hi:
                    return lo if lo == hi else (lo, hi)
            elif int(text) >= 0:
                return int(text)
        except ValueError:
            pass
        self.fail(f"{value!r} is not a count N >= 0 or a range LO-HI", param, ctx)


def _count_option(key: str) -> Any:
    side = key.split("_")[1]
    kind = key.split("_")[0]
    return click.option(
        f"--{key.replace('_', '-')}",
        key,
        type=_Count(),
        default=0,
        show_default=True,
        help=f"{kind.capitalize()} obstacles on the {side} side (N, or LO-HI per terrain).",
    )


@click.command()
@click.option(
    "-o",
    "--output",
    required=True,
    metavar="FILE",
    help="The terrain file to write (- for standard output); with --count, the folder to write "
    "the terrains into.",
)
@_count_option("small_left")
@_count_option("large_left")
@_count_option("small_right")
@_count_option("large_right")
@click.option(
    "--distance",
    type=float,
    default=140.0,
    show_default=True,
    metavar="D",
    help="Walked distance D [mm] the counts are for (the paper's l_required is 140).",
)
@robot_option
@click.option(
    "--seed",
    type=int,
    default=None,
    help="Random seed: the same seed writes the same bytes. Default: fresh, and printed.",
)
@click.option(
    "--shapes", type=click.Choice(SHAPES), default="any", show_default=True, help="Obstacle shapes."
)
@click.option(
    "--count",
    type=click.IntRange(min=1),
    default=None,
    metavar="K",
    help="Write K terrains into the folder -o (terrain-0001.geojson, ...).",
)
def generate(
    output: str,
    small_left: int | tuple[int, int],
    large_left: int | tuple[int, int],
    small_right: int | tuple[int, int],
    large_right: int | tuple[int, int],
    distance: float,
    robot_path: str | None,
    seed: int | None,
    shapes: str,
    count: int | None,
) -> None:
    """Write terrains whose classification at distance D is exactly the requested counts.

    Every terrain is passable, has no opposite-workspace violation and a free start pose, and
    is verified with `terrainkit classify`'s own method before it is written. Requests that
    cannot fit in the path section are refused with the reason.
    """
    robot = load_robot(robot_path)
    counts = {
        "small_left": small_left,
        "large_left": large_left,
        "small_right": small_right,
        "large_right": large_right,
    }
    to_stdout = output == "-"  # as everywhere: -o - is standard output
    if to_stdout and count is not None:
        raise OutputError("-o -: --count writes a folder of files; give the folder's name")
    target = Path(output)
    if count is not None:
        check_at_most("count", count, f"--count {count}", parameter="count")
    if count is None and not to_stdout:
        check_not_input(target, (robot_path,))
    if count is None and not to_stdout and target.is_dir():
        raise OutputError(f"-o {output}: is a folder; give a file name, or --count K")
    if count is not None and target.exists() and not target.is_dir():
        raise OutputError(f"-o {output}: is a file; with --count, -o names a folder")
    # checked here, by the library's rule, because SeedSequence has its own wording for -1;
    # --distance and the counts are checked by generate_terrains itself
    _validation.check("generate", "seed", seed, _validation.SHARED["seed"])
    sequence = np.random.SeedSequence(seed)
    terrains = generate_terrains(
        count or 1, robot, counts=counts, distance=distance, seed=sequence, shapes=shapes
    )
    width = max(4, len(str(count or 1)))
    written = 0
    # Each terrain is written as soon as it is drawn: nothing in proportion to --count is
    # held in memory, and an interrupted run leaves every file it reported whole.
    for number, data in enumerate(terrains, start=1):
        if to_stdout:
            echo(dumps_terrain(data), nl=False)
        else:
            path = target / f"terrain-{number:0{width}d}.geojson" if count is not None else target
            write_atomic(path, dumps_terrain(data))
        written += 1
    asked = ", ".join(f"{key.replace('_', ' ')} {_show(counts[key])}" for key in COUNT_KEYS)
    where = f"{written} terrains into {target}" if count is not None else str(target)
    where = "standard output" if to_stdout else where
    echo(
        f"wrote {where}: {asked} at distance {distance:g} mm for robot {robot.name!r} "
        f"(seed {sequence.entropy})",
        err=True,
    )


def _show(value: int | tuple[int, int]) -> str:
    return f"{value[0]}-{value[1]}" if isinstance(value, tuple) else str(value)
