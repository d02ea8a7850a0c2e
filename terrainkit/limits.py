"""Every limit terrainkit enforces on what it is given, in one place (table: ``docs/cli.md``).

Nothing a user gives is trusted (``docs/security.md``): a file, a robot or a number beyond one
of these limits is refused with one line naming the limit, before any memory or time is spent
in proportion to it and before a number can overflow in the geometry (GEOS) or the learner.
A limit that bounds only work (bytes read, actions, cycles, terrains) can be raised with its
environment variable; the others bound the arithmetic and cannot.

Examples
--------
>>> LIMITS["coordinate"].value()
1000000000.0
>>> LIMITS["m"].env
'TERRAINKIT_MAX_M'
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Literal

from terrainkit.errors import ParameterError

__all__ = ["LIMITS", "Limit", "check_at_most", "limit"]

#: Who enforces a limit: the reader (terrain, robot and study files), the robot, a command.
Owner = Literal["reader", "robot", "generate", "plan", "study"]


@dataclass(frozen=True)
class Limit:
    """One limit: its ``name``, ``default`` value and ``unit``, what it bounds (``applies``),
    the environment variable that raises it (``env``, ``None``: fixed) and who enforces it."""

    name: str
    default: float
    unit: str
    applies: str
    env: str | None
    owner: Owner

    def value(self) -> float:
        """The limit in force: ``default``, or the environment variable's whole number.

        Raises
        ------
        ParameterError
            The environment variable is set to something other than a whole number >= 1.
        """
        raw = os.environ.get(self.env) if self.env else None
        if raw is None or not raw.strip():
            return self.default
        try:
            value = int(raw.strip().replace("_", ""))
        except ValueError:
            value = 0
        if value < 1:
            raise ParameterError(
                f"{self.env}={raw!r}: must be a whole number >= 1 (the limit of {self.applies})",
                parameter=self.env,
            )
        return value

    def how_to_raise(self) -> str:
        """``"; raise it with TERRAINKIT_MAX_M=N"``, or nothing for a fixed limit."""
        return f"; raise it with {self.env}=N" if self.env else ""


def _limits(*rows: Limit) -> dict[str, Limit]:
    return {row.name: row for row in rows}


#: Every limit, by name (the order of the table in ``docs/cli.md``).
LIMITS: dict[str, Limit] = _limits(
    Limit(
        "input-bytes",
        64 * 2**20,
        "bytes",
        "a terrain, robot or study file read (also standard input)",
        "TERRAINKIT_MAX_INPUT_BYTES",
        "reader",
    ),
    Limit(
        "nesting",
        64,
        "levels",
        "nesting of JSON arrays and objects (outside geometry coordinates) and of TOML tables "
        "and arrays",
        None,
        "reader",
    ),
    Limit(
        "coordinate",
        1e9,
        "mm",
        "the magnitude of every coordinate of a terrain, start included (1000 km)",
        None,
        "reader",
    ),
    Limit(
        "features",
        1_000_000,
        "features",
        "the features of an OGR source's layers or a Python object (counted before reading)",
        "TERRAINKIT_MAX_FEATURES",
        "reader",
    ),
    Limit(
        "vertices",
        10_000_000,
        "vertices",
        "the vertices of an OGR source's geometries or a Python object's",
        "TERRAINKIT_MAX_VERTICES",
        "reader",
    ),
    # heightmaps (issue 20): bounded before the raster's cells are read
    Limit(
        "raster-bytes",
        1024 * 2**20,
        "bytes",
        "a heightmap file read (GeoTIFF, ESRI ASCII grid, .npy, any GDAL raster), on disk",
        "TERRAINKIT_MAX_RASTER_BYTES",
        "reader",
    ),
    Limit(
        "raster-cells",
        25_000_000,
        "cells",
        "a heightmap's cells, rows × columns (5,000 × 5,000; about 1 GB of working memory)",
        "TERRAINKIT_MAX_RASTER_CELLS",
        "reader",
    ),
    Limit(
        "step-height",
        1e6,
        "mm",
        "--step-height, over 0 and at most 1 km (--cell-size and --ground-window over 0 too)",
        None,
        "reader",
    ),
    Limit(
        "heightmap-polygons",
        100_000,
        "polygons",
        "the obstacle polygons one heightmap gives (counted before any is built)",
        "TERRAINKIT_MAX_HEIGHTMAP_POLYGONS",
        "reader",
    ),
    Limit(
        "robot-length",
        1e6,
        "mm",
        "each robot number: max_step, max_crossing, foot_clearance, workspace.inner, "
        "workspace.outer and the magnitude of workspace.centers (1 km)",
        None,
        "robot",
    ),
    Limit("m", 1000, "actions", "plan's -m (actions of one walk)", "TERRAINKIT_MAX_M", "plan"),
    Limit(
        "optimal-states",
        500_000,
        "states",
        "the walking-model states the exact optimum (evaluator optimal) may look at for one "
        "walk, about 1.5 kB each (750 MB); beyond it the run is refused",
        "TERRAINKIT_MAX_OPTIMAL_STATES",
        "plan",
    ),
    Limit(
        "cycles",
        1_000_000,
        "cycles",
        "plan's --cycles (learning cycles of one walk)",
        "TERRAINKIT_MAX_CYCLES",
        "plan",
    ),
    Limit(
        "repetitions",
        100,
        "repetitions",
        "qlearning's repetitions (Table 1's n_repetitions: selections and updates per state "
        "visited; the paper's is 1)",
        "TERRAINKIT_MAX_REPETITIONS",
        "plan",
    ),
    Limit(
        "learning-updates",
        50_000_000,
        "updates",
        "a learner's Q-updates for one walk at most, cycles × m × repetitions (about 3 min at "
        "300,000 updates/s), checked before learning starts",
        "TERRAINKIT_MAX_UPDATES",
        "plan",
    ),
    Limit(
        "count",
        1_000_000,
        "terrains",
        "generate's --count (terrains written into one folder)",
        "TERRAINKIT_MAX_COUNT",
        "generate",
    ),
    # generate's parameters (issue 22 item 4): each bounded before any drawing starts
    Limit(
        "generate-obstacles",
        1000,
        "obstacles",
        "generate's obstacles of one terrain (the four counts together, a range by its top)",
        "TERRAINKIT_MAX_GENERATE_OBSTACLES",
        "generate",
    ),
    Limit(
        "generate-distance",
        1e6,
        "mm",
        "generate's --distance (1 km; the drawn coordinates stay far inside the coordinate limit)",
        None,
        "generate",
    ),
    Limit(
        "generate-seed",
        2**128 - 1,
        "(128 bits)",
        "generate's --seed, a whole number >= 0 (a fresh seed's entropy has 128 bits)",
        None,
        "generate",
    ),
    Limit(
        "study-runs",
        10_000,
        "runs",
        "a study's runs per (terrain, m, evaluator)",
        "TERRAINKIT_MAX_RUNS",
        "study",
    ),
    Limit(
        "study-cycles",
        1_000_000,
        "cycles",
        "a study's cycles per run",
        "TERRAINKIT_MAX_CYCLES",
        "study",
    ),
    Limit("study-m", 1000, "actions", "each of a study's actions (m)", "TERRAINKIT_MAX_M", "study"),
    Limit(
        "study-terrains",
        10_000,
        "terrains",
        "a study's terrain files",
        "TERRAINKIT_MAX_TERRAINS",
        "study",
    ),
    Limit(
        "study-glob",
        100_000,
        "entries",
        "folder entries a glob of a study's terrains visits (links to folders are not entered)",
        "TERRAINKIT_MAX_GLOB",
        "study",
    ),
    Limit(
        "study-tasks",
        1_000_000,
        "runs",
        "a study's runs in all (terrains × m × evaluators × runs), planned before any starts",
        "TERRAINKIT_MAX_TASKS",
        "study",
    ),
)


def limit(name: str) -> float:
    """The value in force of the limit ``name`` (see :data:`LIMITS`)."""
    return LIMITS[name].value()


def _show(value: float) -> str:
    if isinstance(value, int) or (isinstance(value, float) and value.is_integer() and value < 1e7):
        return f"{int(value):,}"
    return f"{value:g}"


def check_at_most(name: str, value: float, what: str, *, parameter: str | None = None) -> None:
    """Refuse ``value`` (given as ``what``, say ``"-m 10**12"``) when it exceeds the limit.

    Raises
    ------
    ParameterError
        ``value`` is over the limit; the message names it and how to raise it.

    Examples
    --------
    >>> check_at_most("m", 15, "-m 15")
    >>> check_at_most("m", 10**12, "-m 1000000000000")
    Traceback (most recent call last):
    ...
    terrainkit.errors.ParameterError: -m 1000000000000: over the m limit of 1,000 actions; raise ...
    """
    entry = LIMITS[name]
    bound = entry.value()
    if not (isinstance(value, int | float) and not math.isnan(value)) or value > bound:
        raise ParameterError(
            f"{what}: over the {entry.name} limit of {_show(bound)} {entry.unit}"
            f"{entry.how_to_raise()}",
            parameter=parameter,
        )
