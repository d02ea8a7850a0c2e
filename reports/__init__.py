"""terrainkit reports: one self-contained HTML page from a study's output folder.

The report reads what ``terrainkit study`` wrote (``results.csv``, ``study.json``,
``terrains/*.geojson``) as data, through :mod:`planner.study.results`, the one module that knows
a study folder (reports -> planner is the intended direction).

>>> from reports import build_report
>>> build_report("out").html  # doctest: +SKIP
PosixPath('out/report.html')
"""

from __future__ import annotations

from reports.build import Report, build_report, compute_numbers
from reports.data import StudyData, load_study_output

__all__ = ["Report", "StudyData", "build_report", "compute_numbers", "load_study_output"]
