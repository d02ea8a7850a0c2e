"""Studies: many evaluator runs over terrains × m × runs, stored run by run so they can resume.

A study file (TOML, see ``docs/study.md``) names terrains, a robot, the m values, the evaluators and
their parameters, the runs per cell and a base seed. The package follows a study's way:

- :mod:`~planner.study.config`: :func:`load_study` reads and validates the file;
- :mod:`~planner.study.tasks`: :func:`plan_tasks` expands it into one :class:`Task` per run, with
  its seed (:func:`derive_seed`) and the study's :func:`config_hash`;
- :mod:`~planner.study.run`, :mod:`~planner.study.batches` and :mod:`~planner.study.executors`:
  :func:`run_study` executes the tasks in batches (one terrain's runs together), locally or on
  Dask;
- :mod:`~planner.study.results`: THE study folder (``study.json``, ``terrains/``, ``runs/``,
  ``results.csv``), written and read there only (:func:`read_results`), with
  :mod:`~planner.study.records` (a run file as a :class:`~planner.study.records.RunRecord`,
  its walk included; ``study.json`` as a :class:`~planner.study.records.StudyMeta`) and
  :mod:`~planner.study.meta` (``study.json``, the terrain copies, what a study owns);
- :mod:`~planner.study.cli`: the ``terrainkit study`` command.

Rerunning the same study into the same folder skips every stored run, so an interrupted study
(Ctrl-C or ``kill -9``) loses only the runs that were in flight and ends with exactly the results of
an uninterrupted one. A folder made by a different study (another config hash) is refused.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from terrainkit._lazy import lazy_exports

if TYPE_CHECKING:  # for type checkers; at run time each name is imported on first use
    from planner.study.config import Study, load_study, parse_study
    from planner.study.results import RESULT_COLUMNS, TIMING_COLUMNS, read_results
    from planner.study.run import StudyOutcome, execute_task, run_study
    from planner.study.tasks import (
        EvaluatorSource,
        PlannerSource,
        StudyPlan,
        Task,
        TerrainInput,
        config_hash,
        derive_seed,
        plan_tasks,
    )

#: Where each exported name lives: ``import planner.study`` imports none of them, so its command
#: module starts fast (completing an option imports it).
_EXPORTS: dict[str, list[str]] = {
    "planner.study.config": ["Study", "load_study", "parse_study"],
    "planner.study.results": ["RESULT_COLUMNS", "TIMING_COLUMNS", "read_results"],
    "planner.study.run": ["StudyOutcome", "execute_task", "run_study"],
    "planner.study.tasks": [
        "EvaluatorSource",
        "PlannerSource",
        "StudyPlan",
        "Task",
        "TerrainInput",
        "config_hash",
        "derive_seed",
        "plan_tasks",
    ],
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())

__all__ = [
    "RESULT_COLUMNS",
    "TIMING_COLUMNS",
    "EvaluatorSource",
    "PlannerSource",
    "Study",
    "StudyOutcome",
    "StudyPlan",
    "Task",
    "TerrainInput",
    "config_hash",
    "derive_seed",
    "execute_task",
    "load_study",
    "parse_study",
    "plan_tasks",
    "read_results",
    "run_study",
]
