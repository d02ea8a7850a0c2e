"""Where the feet landed, as the study recorded it: each counted obstacle crossed or reached.

Table 2 counts an obstacle for a walk of distance D when it lies on the path section the leg
workspaces sweep, up to the front of the front workspace at ``u = D + front``. That does not say a
foot got past it: the walk may end with its front foot in front of it. An obstacle is **crossed**
when a foot of its side has landed beyond its far end (``u > u_end``, along the walking direction)
after some action of the walk; otherwise it was only **reached**.

The study's worker records both once, from the walk's one rollout on its walking model: every
run file holds the trunk and the six feet after each action, and per counted obstacle of the
classification at the walked distance where it was crossed or reached
(:class:`planner.study.records.RunRecord`, :class:`~planner.study.records.Crossing`). This
module reads those records (:class:`RecordedWalks`): the ones the check of ``results.csv`` has
read already (:attr:`reports.data.StudyData.runs`), and each other run file once; the report
never builds a walking model and never replays a walk.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from planner.study import results as study_folder
from planner.study.records import Crossing, RunRecord
from terrainkit.errors import StudyConfigError

__all__ = ["Crossing", "RecordedWalks", "Walk"]


@dataclass(frozen=True)
class Walk:
    """A recorded walk: the trunk and the six feet (``u`` in mm along the walking direction,
    trunk at 0 at the start) at the start and after each action.

    ``feet[k]`` is ordered as :data:`terrainkit.robot.LEG_NAMES`; index 0 is the start.
    ``swung[k]`` names the legs that swung in action ``k`` (``swung[0]`` is empty).
    """

    trunk: tuple[float, ...]
    feet: tuple[tuple[float, ...], ...]
    swung: tuple[tuple[str, ...], ...]

    @classmethod
    def of(cls, record: RunRecord) -> Walk:
        """The walk a run record holds."""
        return cls(record.trunk, record.feet, ((), *record.actions))


class RecordedWalks:
    """The run records of one study folder, each read once, for every part of the report.

    Claim 7 reads the crossings of every run of the evaluator under study, the sensitivity
    section those of each variant's best walks, the walk figures the best walks' footholds: all
    from the run files (:func:`planner.study.results.read_run`). ``read``: run records already
    read, by ``(terrain, evaluator, m, run)`` (:attr:`reports.data.StudyData.runs`, what the
    check of ``results.csv`` read), taken instead of their files. What a run file could not give
    (missing, damaged, or a walk the walking model could not take) is kept as a sentence, so
    that each caller reports it as it would have alone.
    """

    def __init__(
        self,
        folder: str | Path,
        read: Mapping[tuple[str, str, int, int], RunRecord] | None = None,
    ) -> None:
        self.folder = Path(folder)
        self._read = read or {}
        self._records: dict[tuple[str, str, int, int], RunRecord | str] = {}
        #: How many run files this object read itself (not handed over in ``read``).
        self.files_read = 0

    @classmethod
    def of(cls, data: Any) -> RecordedWalks:
        """The run records of a study's data (:class:`reports.data.StudyData`): those its check
        read, and the folder's files for any other."""
        return cls(data.folder, getattr(data, "runs", None))

    def record(self, terrain: str, evaluator: str, m: int, run: int) -> RunRecord | str:
        """The run record of one run, or why there is none to read (a sentence)."""
        key = (str(terrain), str(evaluator), int(m), int(run))
        if key not in self._records:
            given = self._read.get(key)
            try:
                if given is None:
                    self.files_read += 1
                found: RunRecord | str = (
                    study_folder.read_run(self.folder, *key) if given is None else given
                )
            except StudyConfigError as exc:
                found = f"its run file does not read ({exc})"
            else:
                if found.walk_error is not None:
                    found = f"run {key[3]}: the recorded walk replays no more ({found.walk_error})"
            self._records[key] = found
        return self._records[key]

    def crossings(
        self, runs: pd.DataFrame
    ) -> tuple[dict[Any, tuple[Crossing, ...] | None], dict[str, str]]:
        """The recorded crossings of every run (``terrain, evaluator, m, run``), by row label.

        Returns the crossings (None where a run has none recorded) and, per terrain whose runs
        have none, why.
        """
        problems: dict[str, str] = {}
        out: dict[Any, tuple[Crossing, ...] | None] = {}
        columns = (runs[c].tolist() for c in ("terrain", "evaluator", "m", "run"))
        for label, terrain, evaluator, m, run in zip(runs.index, *columns, strict=True):
            found = self.record(terrain, evaluator, m, run)
            if isinstance(found, str):
                problems.setdefault(str(terrain), found)
                out[label] = None
            else:
                out[label] = found.crossings
        return out, problems

    def walks(
        self, walks: Iterable[tuple[str, str, int, int]]
    ) -> tuple[dict[tuple[str, int], Walk], dict[str, str]]:
        """The recorded walks of ``(terrain, evaluator, m, run)``, by ``(terrain, m)``, and per
        terrain whose walk is not recorded, why."""
        out: dict[tuple[str, int], Walk] = {}
        problems: dict[str, str] = {}
        for terrain, evaluator, m, run in walks:
            found = self.record(terrain, evaluator, m, run)
            if isinstance(found, str):
                problems.setdefault(str(terrain), found)
            else:
                out[str(terrain), int(m)] = Walk.of(found)
        return out, problems
