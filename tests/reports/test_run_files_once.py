"""A report reads each run file of its study folder once: the check of ``results.csv`` hands
what it read to the report's sections (``StudyData.runs``, ``RecordedWalks.of``)."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

from planner.study import _files
from planner.study import results as study_folder
from planner.study.tasks import run_filename
from reports import build_report
from reports.data import load_study_output
from reports.feet import RecordedWalks
from terrainkit.errors import StudyConfigError


def _counting_reads(monkeypatch: pytest.MonkeyPatch) -> Counter:
    """Every file of a study folder read through the folder layer, counted by its path."""
    reads: Counter = Counter()
    original = _files._read_fd

    def counting(fd: int, path: Path) -> bytes:
        reads[Path(path)] += 1
        return original(fd, path)

    monkeypatch.setattr(_files, "_read_fd", counting)
    return reads


def test_the_report_reads_each_run_file_once(
    real_out: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    reads = _counting_reads(monkeypatch)
    build_report(real_out, tmp_path / "page.html")
    runs = {p for p in reads if p.parent.name == "runs"}
    assert runs == set((real_out / "runs").glob("*.json"))  # the check reads every one
    assert {reads[p] for p in runs} == {1}  # and nothing reads one again


def test_the_records_handed_over_are_the_run_files(real_out: Path) -> None:
    data = load_study_output(real_out)
    results = data.results
    assert len(data.runs) == len(results)
    for row in results.itertuples():
        key = (row.terrain, row.evaluator, int(row.m), int(row.run))
        assert data.runs[key] == study_folder.read_run(real_out, *key)
    recorded = RecordedWalks.of(data)
    first = results.iloc[0]
    found = recorded.record(first.terrain, first.evaluator, first.m, first.run)
    assert found is data.runs[first.terrain, first.evaluator, int(first.m), int(first.run)]
    assert recorded.files_read == 0
    # without handed-over records (data not read by load_study_output) it reads the file
    alone = RecordedWalks(real_out)
    assert alone.record(first.terrain, first.evaluator, first.m, first.run) == found
    assert alone.files_read == 1


def test_a_run_file_of_another_row_is_refused_by_the_check(real_out: Path, copy_out) -> None:
    """The check compares the run file's terrain, evaluator, m and run with its row, as the
    report's own reading did (the report then trusts what the check handed over)."""
    folder = copy_out(real_out)
    results = study_folder.read_results(folder)
    row = results.iloc[0]
    key = f"{row.terrain}/{row.evaluator}/m{row.m}/r{row.run}"
    path = folder / "runs" / run_filename(key)
    record = json.loads(path.read_text())
    record["result"]["run"] = int(row.run) + 7
    path.write_text(json.dumps(record))
    with pytest.raises(StudyConfigError) as caught:
        load_study_output(folder)
    message = str(caught.value)
    assert "\n" not in message
    assert str(path) in message
    assert f"run: {int(row.run) + 7} where this study's run has {int(row.run)}" in message
