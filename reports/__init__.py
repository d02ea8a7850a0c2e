"""terrainkit reports: one self-contained HTML page from a study's output folder.

The report reads what ``terrainkit study`` wrote (``results.csv``, ``study.json``,
``terrains/*.geojson``) as data, through :mod:`planner.study.results`, the one module that knows
a study folder (reports -> planner is the intended direction).

>>> from reports import build_report
>>> build_report("out").html  # doctest: +SKIP
PosixPath('out/report.html')
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from terrainkit._lazy import lazy_exports

if TYPE_CHECKING:  # for type checkers; at run time each name is imported on first use
    from reports.build import Report, build_report, compute_numbers
    from reports.data import StudyData, load_study_output

#: Where each exported name lives: ``import reports`` imports none of them, so its command
#: module starts fast (completing an option imports it).
_EXPORTS: dict[str, list[str]] = {
    "reports.build": ["Report", "build_report", "compute_numbers"],
    "reports.data": ["StudyData", "load_study_output"],
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())

__all__ = ["Report", "StudyData", "build_report", "compute_numbers", "load_study_output"]
