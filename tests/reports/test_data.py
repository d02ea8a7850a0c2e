"""Reports read a study folder only through planner.study.results, the one module that knows it."""

from __future__ import annotations

import ast
from pathlib import Path

import pandas as pd

from planner.study import results as study_folder
from reports import load_study_output

REPORTS = Path(__file__).resolve().parents[2] / "reports"
#: Calls that would read a file (or parse one's text) behind the study folder's back.
READERS = {"load", "loads", "read_text", "read_bytes", "open", "glob", "load_terrain"}
#: The readings reports do themselves: the paper's reference tables (data/reference),
#: ``report -o -`` reading back the page it has just written into its own temporary folder, and
#: ``maps.path_terrain`` handing a classified copy's document (a mapping the folder module has
#: read, never a path: test_path_terrain_parses_the_document_it_is_given) to the core's reader,
#: so that a curved path is drawn in the very frame the classification measured in.
ALLOWED = {("data.py", "read_csv"), ("cli.py", "read_bytes"), ("maps.py", "load_terrain")}


def _calls(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call):
            func = node.func
            names.add(func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", ""))
    return names


def test_no_report_module_reads_files_itself() -> None:
    offenders = {
        (path.name, name)
        for path in sorted(REPORTS.glob("*.py"))
        for name in _calls(path) & (READERS | {"read_csv"})
    } - ALLOWED
    assert offenders == set()


def test_path_terrain_parses_the_document_it_is_given(monkeypatch, tmp_path: Path) -> None:
    from reports import maps

    document = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"kind": "path"},
                "geometry": {"type": "LineString", "coordinates": [[0, 0], [400, 0]]},
            }
        ],
    }
    monkeypatch.chdir(tmp_path)  # nothing to read here: the document is all it has
    terrain = maps.path_terrain(document)
    assert terrain is not None and terrain.path is not None
    assert terrain.path.length == 400.0
    assert list(tmp_path.iterdir()) == []


def test_load_study_output_is_the_folder_readers(real_out: Path) -> None:
    data = load_study_output(real_out)
    pd.testing.assert_frame_equal(data.results, study_folder.read_results(real_out))
    assert data.meta == study_folder.read_study_meta(real_out)
    assert data.meta.to_json() == study_folder.read_meta(real_out)
    assert data.terrains == study_folder.read_terrains(real_out)
    assert set(data.reference) == {"table2", "table3", "table4", "fitted"}
