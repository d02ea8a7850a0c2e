"""``terrainkit classify``: the paper's obstacle description of one terrain file."""

from __future__ import annotations

import io

import click

from terrainkit._csv_cells import neutralise_frame
from terrainkit.classify import Classification
from terrainkit.classify import classify as classify_terrain
from terrainkit.cli._common import dumps_json, emit, load_map, robot_option
from terrainkit.robot import load_robot
from terrainkit.validate import path_problems

__all__ = ["classify"]


@click.command()
@click.argument("map_path", metavar="MAP")
@robot_option
@click.option(
    "--distance",
    type=float,
    default=None,
    metavar="D",
    help="Walked distance D [mm] whose path section is described. Default: the start "
    "feature's distance, else up to the farthest obstacle ahead.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["table", "json", "csv", "geojson"]),
    default="table",
    show_default=True,
)
@click.option("-o", "--output", metavar="FILE", default=None, help="Write here instead of stdout.")
def classify(
    map_path: str, robot_path: str | None, distance: float | None, fmt: str, output: str | None
) -> None:
    """Classify the obstacles on the walking path of MAP (a GeoJSON terrain file).

    Exit status: 0 passable, 1 a path finding (impassable obstacles, opposite-workspace
    violations, a start foot on an obstacle; docs/verdicts.md), 2 bad input.
    """
    terrain = load_map(map_path)
    robot = load_robot(robot_path)
    result = classify_terrain(terrain, robot, distance)
    if fmt == "json":
        text = dumps_json(result.to_dict(), indent=2) + "\n"
    elif fmt == "geojson":
        text = dumps_json(result.to_geojson()) + "\n"
    elif fmt == "csv":
        text = _csv(result)
    else:
        text = _table(result)
    emit(text, output, inputs=(map_path,) + ((robot_path,) if robot_path else ()))
    findings = path_problems(result)
    raise SystemExit(1 if any(p.severity == "error" for p in findings) else 0)


def _csv(result: Classification) -> str:
    records = result.records.drop(columns="features").copy()
    records["ids"] = [";".join(str(i) for i in ids) for ids in records["ids"]]
    buffer = io.StringIO()
    # a spreadsheet must not run an id such as =HYPERLINK(...) (docs/security.md)
    neutralise_frame(records).to_csv(buffer, index=False, lineterminator="\n")
    return buffer.getvalue()


def _table(result: Classification) -> str:
    counts = result.counts
    lines = [
        f"{result.terrain.source}: robot {result.robot.name!r}, "
        f"path section for a walked distance of {result.distance:g} mm",
        "",
        f"{'':8}{'small':>7}{'large':>7}{'impassable':>12}",
    ]
    for side in ("left", "right"):
        lines.append(
            f"{side:8}{counts[f'small_{side}']:>7}{counts[f'large_{side}']:>7}"
            f"{counts[f'impassable_{side}']:>12}"
        )
    lines.append("")
    if len(result.records):
        lines.append(
            f"{'side':6}{'class':>11}{'length':>9}{'u_start':>9}{'u_end':>9}{'enters_at':>11}  ids"
        )
        for row in result.records.to_dict("records"):
            lines.append(
                f"{row['side']:6}{row['class']:>11}{row['length']:>9.2f}{row['u_start']:>9.2f}"
                f"{row['u_end']:>9.2f}{row['enters_at']:>11.2f}  "
                + ", ".join(str(i) for i in row["ids"])
            )
    else:
        lines.append("no obstacles on the path")
    lines.append("")
    for v in result.violations:
        lines.append(
            f"violation: pair {v.pair} has large obstacles in both workspaces at trunk "
            f"u = {v.at:g} mm (left {', '.join(map(str, v.left))}; "
            f"right {', '.join(map(str, v.right))})"
        )
    conflicts = result.survey.start_conflicts
    for leg, ids in conflicts:
        lines.append(f"error: at the start, foot {leg} stands on {', '.join(map(str, ids))}")
    lines.append("passable" if result.passable and not conflicts else "NOT passable")
    return "\n".join(lines) + "\n"
