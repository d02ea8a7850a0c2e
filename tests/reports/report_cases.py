"""Study texts, hostile strings and the study runner shared by the report tests."""

from __future__ import annotations

from pathlib import Path

SMALL_REAL = """
[study]
name = "small real"
terrains = ["terrains/paper-*.geojson"]
actions = [3, 6, 9]
runs = 4
cycles = 300
evaluators = ["qlearning", "tripod", "optimal"]
seed = 1
"""

#: Strings that would run script or break the markup if they reached the page unescaped.
HOSTILE_ID = '<script>alert("id")</script>'
HOSTILE_NAME = "<img src=x onerror=alert(1)>"  # the terrain's file stem: no "/" allowed
HOSTILE_STUDY = '</title><script>alert("study")</script>'


def run_study_folder(study_text: str, folder: Path, terrains: dict[str, bytes]) -> Path:
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    (folder / "terrains").mkdir(parents=True)
    for name, content in terrains.items():
        (folder / "terrains" / name).write_bytes(content)
    study_file = folder / "study.toml"
    study_file.write_text(study_text, encoding="utf-8")
    out = folder / "out"
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(study_file), out, executor=pool)
    return out
