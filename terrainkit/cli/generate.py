"""``terrainkit generate``: terrains of a chosen complexity, checked with the real method.

Declared with click and light modules only; the generator is imported when the command runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from terrainkit import _validation
from terrainkit._names import COUNT_KEYS, SHAPES
from terrainkit.cli._common import (
    check_not_input,
    dumps_json,
    echo,
    jobs_option,
    robot_option,
    summary_format_option,
)
from terrainkit.errors import OutputError
from terrainkit.limits import check_at_most

if TYPE_CHECKING:
    from terrainkit.generate._batch import Request
    from terrainkit.robot import Robot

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
@summary_format_option(
    "table: one line on stderr saying what was written; json: a summary on stdout (files, "
    "seeds, counts)."
)
@jobs_option("terrains")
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
    fmt: str,
    jobs: int,
) -> None:
    """Write terrains whose classification at distance D is exactly the requested counts.

    Every terrain is passable, has no opposite-workspace violation and a free start pose, and
    is verified with `terrainkit classify`'s own method before it is written. Requests that
    cannot fit in the path section are refused with the reason.
    """
    from terrainkit._io import write_atomic
    from terrainkit.generate import _prepare
    from terrainkit.generate._batch import Request, drawn_terrains
    from terrainkit.generate._write import BatchWriter
    from terrainkit.robot import load_robot

    counts = {
        "small_left": small_left,
        "large_left": large_left,
        "small_right": small_right,
        "large_right": large_right,
    }
    _check_limits(counts, distance, seed, count)
    robot = load_robot(robot_path)
    to_stdout = output == "-"  # as everywhere: -o - is standard output
    if to_stdout and count is not None:
        raise OutputError("-o -: --count writes a folder of files; give the folder's name")
    if to_stdout and fmt == "json":
        raise OutputError(
            "-o - --format json: the terrain goes to standard output, where the JSON summary "
            "would; give -o FILE"
        )
    target = Path(output)
    if count is None and not to_stdout:
        check_not_input(target, (robot_path,))
    if count is None and not to_stdout and target.is_dir():
        raise OutputError(f"-o {output}: is a folder; give a file name, or --count K")
    if count is not None and target.exists() and not target.is_dir():
        raise OutputError(f"-o {output}: is a file; with --count, -o names a folder")
    # checked here, by the library's rule, because SeedSequence has its own wording for -1;
    # --distance and the counts are checked by the library itself
    _validation.check("generate", "seed", seed, _validation.SHARED["seed"])
    robot, wanted, root = _prepare(count or 1, robot, counts, distance, seed, shapes, "generate")
    request = Request(robot, wanted, distance, shapes, root.entropy, root.spawn_key, root.pool_size)
    width = max(4, len(str(count or 1)))
    written = 0
    # what --format json lists: each file's number and drawn counts (compact, as --count may be
    # large)
    listed: list[tuple[int, tuple[int, ...]]] = []
    # Each terrain is written as it comes (flushed to disk a batch at a time): nothing in
    # proportion to --count is held but the summary's counts, and an interrupted run leaves
    # only whole files.
    with BatchWriter() as writer:
        for drawn in drawn_terrains(request, count or 1, jobs):
            if to_stdout:
                echo(drawn.text, nl=False)
            elif count is None:
                write_atomic(target, drawn.text)
            else:
                writer.write(target / _name(drawn.number, width), drawn.text)
            written += 1
            if fmt == "json":
                listed.append((drawn.number, tuple(drawn.counts[key] for key in COUNT_KEYS)))
    if fmt == "json":
        echo(dumps_json(_summary(target, count, width, robot, request, listed), indent=2))
        return
    asked = ", ".join(f"{key.replace('_', ' ')} {_show(counts[key])}" for key in COUNT_KEYS)
    where = f"{written} terrains into {target}" if count is not None else str(target)
    where = "standard output" if to_stdout else where
    echo(
        f"wrote {where}: {asked} at distance {distance:g} mm for robot {robot.name!r} "
        f"(seed {root.entropy})",
        err=True,
    )


def _name(number: int, width: int) -> str:
    return f"terrain-{number + 1:0{width}d}.geojson"


def _check_limits(
    counts: dict[str, int | tuple[int, int]], distance: float, seed: int | None, count: int | None
) -> None:
    """Every parameter under its limit (terrainkit.limits), before anything is drawn."""
    if count is not None:
        check_at_most("count", count, f"--count {count}", parameter="count")
    # the library's rule first (finite, >= 0), then the limit
    _validation.check("generate", "distance", distance, _validation.SHARED["distance"])
    check_at_most("generate-distance", distance, f"--distance {distance:g}")
    total = sum(value[1] if isinstance(value, tuple) else value for value in counts.values())
    asked = " + ".join(f"--{key.replace('_', '-')} {_show(counts[key])}" for key in COUNT_KEYS)
    check_at_most("generate-obstacles", total, f"{asked}: {total} obstacles")
    if seed is not None and seed >= 0:
        check_at_most("generate-seed", seed, f"--seed {seed}")


def _summary(
    target: Path,
    count: int | None,
    width: int,
    robot: Robot,
    request: Request,
    written: list[tuple[int, tuple[int, ...]]],
) -> dict[str, Any]:
    """``generate --format json``: what was written, each file with its seed and counts."""
    asked = {
        key: list(value) if isinstance(value, tuple) else value
        for key, value in request.wanted.items()
    }
    files = []
    for number, drawn in written:
        path = target / _name(number, width) if count is not None else target
        files.append(
            {
                "path": str(path),
                "seed": {"entropy": request.entropy, "spawn_key": [*request.spawn_key, number]},
                "counts": dict(zip(COUNT_KEYS, drawn, strict=True)),
            }
        )
    return {
        "output": str(target),
        "terrains": len(written),
        "seed": request.entropy,
        "robot": robot.name,
        "distance": request.distance,
        "shapes": request.shapes,
        "requested": asked,
        "files": files,
    }


def _show(value: int | tuple[int, int]) -> str:
    return f"{value[0]}-{value[1]}" if isinstance(value, tuple) else str(value)
