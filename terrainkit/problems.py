"""The one catalogue of problem codes: every code with its one severity, stage and summary.

A :class:`Problem` is one thing wrong with a terrain file. Its ``code`` is one of
:data:`CATALOGUE`, and its severity is the catalogue's: a problem cannot be an error in one
command and a warning in another. The stage says who finds it and what it means for every
command (``docs/verdicts.md``):

- ``read``: the reader (:mod:`terrainkit.io`) finds it in the bytes, the JSON or the terrain
  format. An error means the file is unreadable: every command refuses it (exit 2).
- ``dataset``: only ``terrainkit validate`` looks for it (schema, ids, overlaps, units).
- ``path``: a finding about the walking path for a robot (:mod:`terrainkit.validate`'s
  :func:`~terrainkit.validate.path_problems`); an error means the robot cannot walk the file:
  ``classify``, ``validate``, ``plan`` and ``study`` all exit 1.
- ``internal``: terrainkit itself failed (a bug).

Examples
--------
>>> CATALOGUE["start-on-obstacle"].severity, CATALOGUE["start-on-obstacle"].stage
('error', 'path')
>>> Problem.of("ring-unclosed", "exterior ring is not closed", 3, "rock-3").severity
'error'
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Literal

from terrainkit.errors import TerrainFileError

__all__ = ["CATALOGUE", "LISTED_IDS", "STAGES", "Code", "Problem", "Severity", "Stage", "listed"]

#: How many obstacle ids a message names before it says how many more there are.
LISTED_IDS = 10

Severity = Literal["error", "warning"]
Stage = Literal["read", "dataset", "path", "internal"]

#: The stages in the order of ``docs/validation.md``, with the title of their table.
STAGES: dict[Stage, str] = {
    "read": "Reading: bytes, JSON and the terrain format (terrainkit.io)",
    "dataset": "Dataset checks (terrainkit.validate)",
    "path": "The path, for the robot and distance (terrainkit.validate.path_problems)",
    "internal": "terrainkit itself",
}


@dataclass(frozen=True)
class Code:
    """One problem code: its one severity, the stage that finds it and a one-line summary."""

    code: str
    severity: Severity
    stage: Stage
    summary: str


def listed(names: Iterable[str], sep: str = ", ", limit: int = LISTED_IDS) -> str:
    """``names`` (already written: quoted or not) joined by ``sep``, at most ``limit`` of them:
    the one way a message names many obstacles (a start foot on 500 overlapping rocks).

    >>> listed([f"rock-{n}" for n in range(1, 501)], limit=2)
    'rock-1, rock-2, … and 498 more'
    >>> listed(['"a"', '"b"'], sep=" + ")
    '"a" + "b"'
    """
    names = list(names)
    if len(names) <= limit:
        return sep.join(names)
    return sep.join([*names[:limit], f"… and {len(names) - limit:,} more"])


def _catalogue(*rows: tuple[str, Severity, Stage, str]) -> dict[str, Code]:
    return {code: Code(code, severity, stage, summary) for code, severity, stage, summary in rows}


#: Every problem code terrainkit reports (documented in ``docs/validation.md``).
CATALOGUE: dict[str, Code] = _catalogue(
    # the reader: bytes and JSON
    ("file-missing", "error", "read", "the file does not exist"),
    ("file-unreadable", "error", "read", "the file cannot be read (a folder, no permission)"),
    ("file-empty", "error", "read", "the file is empty or only whitespace"),
    ("file-too-large", "error", "read", "more bytes than the input-bytes limit (64 MiB)"),
    ("file-encoding", "error", "read", "the bytes are not UTF-8 (UTF-16, Latin-1, ...)"),
    ("encoding-bom", "warning", "read", "a UTF-8 byte-order mark, which RFC 8259 forbids"),
    ("json-invalid", "error", "read", "not JSON (syntax error, or nested too deeply)"),
    ("json-too-deep", "error", "read", "arrays and objects nested past the nesting limit (64)"),
    ("json-nonstandard", "error", "read", "NaN or Infinity tokens, which are not JSON"),
    ("json-duplicate-key", "warning", "read", "an object repeats a key (the last one wins)"),
    ("json-lone-surrogate", "error", "read", "a string with a lone surrogate: not Unicode text"),
    # the reader: the terrain format (terrainkit._reader, by the rules of terrainkit._format)
    ("not-feature-collection", "error", "read", "the top level is not a FeatureCollection"),
    ("features-invalid", "error", "read", '"features" is not a list'),
    ("feature-invalid", "error", "read", "a member of features is not a Feature"),
    ("properties-invalid", "error", "read", '"properties" is neither an object nor null'),
    ("id-invalid", "error", "read", "an id that is neither a string nor a number"),
    ("geometry-missing", "warning", "read", "a feature without geometry (ignored)"),
    ("geometry-type-unknown", "error", "read", "a geometry type GeoJSON does not have"),
    ("geometry-empty", "error", "read", "a polygon or MultiPolygon without rings"),
    ("geometry-invalid", "error", "read", "a polygon shapely finds invalid, with reason and place"),
    ("kind-unknown", "error", "read", "a kind other than obstacle, start, lane"),
    ("kind-geometry", "error", "read", "a start that is not a Point, an obstacle not polygonal"),
    ("coordinates-invalid", "error", "read", "positions that are not lists of 2 or 3 numbers"),
    ("coordinates-nonfinite", "error", "read", "NaN or infinite coordinates"),
    ("coordinates-range", "error", "read", "a coordinate beyond the coordinate limit (1e9 mm)"),
    ("ring-too-short", "error", "read", "a ring of fewer than 4 positions"),
    ("ring-unclosed", "error", "read", "a ring whose last position is not its first"),
    ("height-invalid", "error", "read", "a height that is not a finite number"),
    ("heading-invalid", "error", "read", "a start heading that is not a finite number"),
    ("distance-invalid", "error", "read", "a start distance that is not a finite number >= 0"),
    ("start-multiple", "error", "read", "more than one start feature"),
    ("units-degrees", "error", "read", "degrees: a geographic CRS, or a map that looks like one"),
    ("frame-invalid", "error", "read", 'a "terrainkit" or "crs" member that names no usable frame'),
    ("start-missing", "error", "read", "a map in a CRS or in metres (or far off) with no start"),
    ("path-invalid", "error", "read", "a path that is no LineString of 2 distinct points or more"),
    ("path-multiple", "error", "read", "more than one path feature"),
    ("path-start-off", "error", "read", "a start off the path's first vertex"),
    ("path-distance", "error", "read", "a start distance past the path's end"),
    # terrainkit validate only
    ("schema", "error", "dataset", "breaks the terrain JSON Schema where the reader found nothing"),
    ("id-duplicate", "error", "dataset", "two features share an id"),
    ("id-missing", "warning", "dataset", "an obstacle without id (known by its index only)"),
    ("obstacle-overlap", "warning", "dataset", "two obstacles overlap (area > 0)"),
    ("units-tiny", "warning", "dataset", "obstacles far smaller than a step: metres, not mm?"),
    ("units-far", "warning", "dataset", "obstacles over 1 km from the start: a projected CRS?"),
    ("crs-member", "warning", "dataset", 'a "crs" member: RFC 7946 removed it, not all read it'),
    # terrainkit validate --walk only (a check the planner registers)
    ("walk-blocked", "warning", "dataset", "the exact optimum gets stuck before the path's end"),
    # the path, for a robot and a distance
    ("start-on-obstacle", "error", "path", "a foot of the start pose stands on an obstacle"),
    ("impassable-on-path", "error", "path", "an obstacle on the path over max_crossing long"),
    ("opposite-workspace", "error", "path", "large obstacles in both LWs of a pair at once"),
    ("path-misses-map", "error", "path", "the path section misses every obstacle's extent"),
    ("path-bend", "error", "path", "a path bent tighter than the outer edge, or back over itself"),
    # terrainkit itself
    ("internal-error", "error", "internal", "terrainkit itself failed on this file (a bug)"),
)


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a terrain file.

    ``code`` is one of :data:`CATALOGUE` and ``severity`` the catalogue's (checked);
    ``feature`` is the index of the feature in the collection and ``id`` its identity, when the
    problem belongs to one. :meth:`of` fills in the severity.
    """

    code: str
    severity: Severity
    message: str
    feature: int | None = None
    id: str | int | None = None

    def __post_init__(self) -> None:
        entry = CATALOGUE.get(self.code)
        if entry is None:
            raise ValueError(f"unknown problem code {self.code!r}: add it to CATALOGUE")
        if entry.severity != self.severity:
            raise ValueError(
                f"problem {self.code!r} is an {entry.severity} in the catalogue, "
                f"not an {self.severity}"
            )

    @classmethod
    def of(
        cls, code: str, message: str, feature: int | None = None, id: str | int | None = None
    ) -> Problem:
        """The problem ``code`` with its catalogue severity."""
        entry = CATALOGUE.get(code)
        if entry is None:
            raise ValueError(f"unknown problem code {code!r}: add it to CATALOGUE")
        return cls(code, entry.severity, message, feature, id)

    @property
    def stage(self) -> Stage:
        """Who finds this problem (:data:`STAGES`)."""
        return CATALOGUE[self.code].stage

    def to_error(self, source: str) -> TerrainFileError:
        """This problem as the exception :func:`terrainkit.io.load_terrain` raises."""
        return TerrainFileError(
            source, self.message, feature=self.feature, feature_id=self.id, code=self.code
        )

    def to_dict(self) -> dict[str, Any]:
        """The problem as plain JSON (``terrainkit validate --format json``)."""
        return {
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "feature": self.feature,
            "id": self.id,
        }


def first_error(problems: list[Problem] | tuple[Problem, ...]) -> Problem | None:
    """The first problem of severity ``error``, or ``None``."""
    return next((p for p in problems if p.severity == "error"), None)
