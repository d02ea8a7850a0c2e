"""``terrainkit validate``: check folders of terrain files before a study.

Declared with click and light modules only; the checks are imported when the command runs.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any

import click

from terrainkit import _validation
from terrainkit._names import WALK_CHECKS
from terrainkit.cli._common import (
    bundled,
    dumps_json,
    echo,
    heightmap_context,
    heightmap_options,
    jobs_option,
    layer_option,
    map_context,
    path_option,
    robot_option,
    start_option,
)
from terrainkit.errors import ParameterError

if TYPE_CHECKING:
    from terrainkit.problems import Problem
    from terrainkit.validate import FileReport

__all__ = ["validate"]

#: The format's old name: still accepted, with one warning (issue 21 item 6: one word, table,
#: for the human format of every command).
_DEPRECATED_FORMATS = {"text": "table"}


class _FormatChoice(click.Choice):  # type: ignore[type-arg]
    """``table`` or ``json``; the hidden old name ``text`` means ``table`` and warns once."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if isinstance(value, str) and value.lower() in _DEPRECATED_FORMATS:
            new = _DEPRECATED_FORMATS[value.lower()]
            echo(
                f"terrainkit: warning: --format {value} is deprecated; it is now called "
                f"--format {new}",
                err=True,
            )
            return new
        return super().convert(value, param, ctx)


@click.command()
@click.argument("paths", nargs=-1, required=True, metavar="PATH...")
@robot_option
@start_option
@layer_option
@path_option
@heightmap_options
@click.option(
    "--distance",
    type=float,
    default=None,
    metavar="D",
    help="Walked distance D [mm] of the path checks. Default: each file's start distance, "
    "else up to its farthest obstacle ahead.",
)
@click.option(
    "--format",
    "fmt",
    type=_FormatChoice(["table", "json"]),
    default="table",
    show_default=True,
    help="table: one line per file and per problem, then a summary; json: one document.",
)
@click.option(
    "--fix",
    "fix_dir",
    metavar="OUTDIR",
    default=None,
    help="Write repaired copies here (inputs are never modified) and say what changed.",
)
@click.option("--strict", is_flag=True, help="Warnings make a file invalid too.")
@click.option(
    "--walk",
    is_flag=True,
    help="Also walk each map: where the exact optimum gets stuck before the path's end, and "
    "why (walk-blocked; a check the planner registers).",
)
@jobs_option("files")
def validate(
    paths: tuple[str, ...],
    robot_path: str | None,
    start: tuple[float, float, float] | None,
    layer: str | None,
    path_file: str | None,
    step_height: float | None,
    cell_size: float | None,
    ground_window: float | None,
    distance: float | None,
    fmt: str,
    fix_dir: str | None,
    strict: bool,
    walk: bool,
    jobs: int,
) -> None:
    """Check terrain files: every problem of every file, each with a stable code.

    PATHs are files or folders (searched recursively for *.geojson and *.json). The checks
    are listed in docs/validation.md. Exit status: 0 all files valid (warnings allowed unless
    --strict), 1 problems found, 2 usage error.
    """
    from terrainkit.datasets import find_terrain_files, validate_paths
    from terrainkit.repair import fix_targets

    # the library's one rule (finite, >= 0; the same wording as classify's, naming the flag):
    # click's FloatRange lets NaN through, and each file would then fail on it
    allowed = _validation.NoneOr(_validation.SHARED["distance"])
    _validation.check("validate", "distance", distance, allowed)
    if walk and not walk_checks():
        raise ParameterError(
            f"--walk: no walk check is registered (entry-point group {WALK_CHECKS!r}); "
            "install the planner (pip install terrainkit)"
        )
    heights = heightmap_context(step_height, cell_size, ground_window)
    context = map_context(robot_path, start, layer, heights, path_file)
    # paper-3 too; a folder's heightmaps when --step-height says how to read them
    files = find_terrain_files([bundled(p, "terrains") for p in paths], rasters=heights is not None)
    if not files:
        raise ParameterError(
            f"no terrain files (*.geojson, *.json) in {', '.join(paths)}; nothing to validate"
        )
    # checked before anything is written: no copy may replace an input (the robot file too)
    targets = None if fix_dir is None else fix_targets(files, fix_dir, other_inputs=(robot_path,))
    reports = validate_paths(files, context, distance, jobs=jobs, fix_to=targets, walk=walk)
    collected = list(_with_progress(reports, len(files)))
    if fmt == "json":
        _print_json(collected, strict)
    else:
        _print_table(collected, strict)
    raise SystemExit(0 if all(r.valid(strict) for r in collected) else 1)


def walk_checks() -> dict[str, Callable[..., list[Problem]]]:
    """The registered walk checks (:func:`terrainkit.validate.walk_checks`), imported when
    ``--walk`` asks for them."""
    from terrainkit.validate import walk_checks as registered

    return registered()


def _with_progress(reports: Iterator[FileReport], total: int) -> Iterator[FileReport]:
    """A progress bar on stderr when it is a terminal and there is enough to wait for."""
    if total < 2 or not sys.stderr.isatty():
        yield from reports
        return
    with click.progressbar(length=total, label="validating", file=sys.stderr) as bar:
        for report in reports:
            bar.update(1)
            yield report


def _where(problem: Problem) -> str:
    if problem.feature is None:
        return ""
    where = f"feature {problem.feature}"
    if problem.id is not None and problem.id != problem.feature:
        where += f" ({json.dumps(problem.id)})"
    return where + ": "


def _count(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _print_table(reports: list[FileReport], strict: bool) -> None:
    for report in reports:
        if not report.problems:
            status = "valid"
        else:
            verdict = "valid" if report.valid(strict) else "INVALID"
            found = [_count(report.errors, "error"), _count(report.warnings, "warning")]
            status = f"{verdict} ({', '.join(found)})"
        echo(f"{report.path}: {status}")
        for problem in report.problems:
            echo(f"  {problem.severity:7} {problem.code:22} {_where(problem)}{problem.message}")
        if report.fix is not None:
            for line in _fix_lines(report):
                echo(line)
    echo(_summary_line(reports, strict))


def _fix_lines(report: FileReport) -> list[str]:
    """What --fix did to this file; nothing for a valid file copied as it was."""
    fix = report.fix
    assert fix is not None
    if not fix.written:
        return [f"  fix: not repaired ({fix.reason})"]
    left = [p for p in fix.remaining if p.severity == "error"]
    lines = []
    if fix.changes:
        lines.append(f"  fix: wrote {fix.target}:")
        lines += [f"    - {change}" for change in fix.changes]
    elif left:
        lines.append(f"  fix: copied unchanged to {fix.target}: nothing to repair")
    if left:
        codes = ", ".join(dict.fromkeys(p.code for p in left))
        lines.append(f"    still {_count(len(left), 'error')}: {codes}")
    return lines


def _summary_line(reports: list[FileReport], strict: bool) -> str:
    valid = sum(r.valid(strict) for r in reports)
    errors = sum(r.errors for r in reports)
    warnings = sum(r.warnings for r in reports)
    return (
        f"{_count(len(reports), 'file')}: {valid} valid, {len(reports) - valid} invalid; "
        f"{_count(errors, 'error')}, {_count(warnings, 'warning')}"
    )


def _print_json(reports: list[FileReport], strict: bool) -> None:
    document = {
        "files": [r.to_dict(strict) for r in reports],
        "summary": {
            "files": len(reports),
            "valid": sum(r.valid(strict) for r in reports),
            "errors": sum(r.errors for r in reports),
            "warnings": sum(r.warnings for r in reports),
        },
    }
    echo(dumps_json(document, indent=2))
    # The JSON shape stays exactly the documented one; what --fix did goes to stderr.
    for report in reports:
        lines = _fix_lines(report) if report.fix is not None else []
        if lines:
            echo(f"{report.path}:", err=True)
            for line in lines:
                echo(line, err=True)
