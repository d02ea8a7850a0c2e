"""Plugins are guests in a study (issue 22 item 5): a plugin that raises, returns junk, fails
in ``__init__`` or never returns gives failed runs — recorded, said in one warning line each,
shown in results.csv — while the other runs go on; a run past ``study.run_timeout`` is ended
with its processes. The study runs as a real process with plugins registered at run time."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from planner.study.run import FAILED
from terrainkit import data

ROOT = Path(__file__).resolve().parents[2]
PAPER_1 = ROOT / "data" / "terrains" / "paper-1.geojson"

PLUGINS = """
import os, subprocess, time

from planner import get_evaluator


class Raiser:
    name = "raiser"
    params = {}
    deterministic = True

    def evaluate(self, terrain, robot, m, seed=None):
        raise KeyError("no such thing")


class Junk(Raiser):
    name = "junk"

    def evaluate(self, terrain, robot, m, seed=None):
        return {"distance": 1e9}


class BadInit(Raiser):
    name = "badinit"

    def __init__(self):
        raise RuntimeError("cannot start")


class Cheater(Raiser):
    # walks the tripod gait and reports more than it walked

    name = "cheater"

    def evaluate(self, terrain, robot, m, seed=None):
        import dataclasses

        walk = get_evaluator("tripod").evaluate(terrain, robot, m, seed)
        return dataclasses.replace(walk, evaluator=self.name, distance=9999.0)


class Hanger(Raiser):
    name = "hanger"

    def evaluate(self, terrain, robot, m, seed=None):
        child = subprocess.Popen(["sleep", "1000"])
        with open(os.path.join(os.environ["GUEST_PIDS"], f"{m}-{child.pid}"), "w"):
            pass
        time.sleep(1000)
"""

ENTRY_POINTS = """\
[terrainkit.evaluators]
raiser = study_guests:Raiser
junk = study_guests:Junk
badinit = study_guests:BadInit
hanger = study_guests:Hanger
cheater = study_guests:Cheater
"""


def _site(tmp_path: Path) -> Path:
    """A folder on PYTHONPATH holding the plugins and their entry points (a dist-info), so that
    the study's worker processes find them the way an installed package is found."""
    site = tmp_path / "site"
    info = site / "study_guests-0.1.dist-info"
    info.mkdir(parents=True)
    (site / "study_guests.py").write_text(PLUGINS)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: study-guests\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    return site


def terrainkit(site: Path, *args: str, env=None) -> subprocess.CompletedProcess[str]:
    path = os.pathsep.join([str(site), str(ROOT), os.environ.get("PYTHONPATH", "")])
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        env={**os.environ, "PYTHONPATH": path, **(env or {})},
    )


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def test_a_plugin_that_cannot_be_made_is_refused_before_any_run(tmp_path):
    study = tmp_path / "bad.toml"
    study.write_text(
        f"[study]\nterrains = [{str(PAPER_1)!r}]\nactions = [3]\n"
        'evaluators = ["tripod", "badinit"]\n'
    )
    done = terrainkit(_site(tmp_path), "study", str(study), "-o", str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        "terrainkit: error: evaluator 'badinit' (study_guests:BadInit) failed in __init__: "
        "RuntimeError: cannot start"
    ]
    assert not (tmp_path / "out" / "runs").exists() or not any(
        (tmp_path / "out" / "runs").iterdir()
    )


def test_failing_plugins_are_failed_runs_and_the_study_goes_on(tmp_path):
    site = _site(tmp_path)
    pids = tmp_path / "pids"
    pids.mkdir()
    study = tmp_path / "guests.toml"
    study.write_text(
        f"[study]\nterrains = [{str(PAPER_1)!r}]\nactions = [3, 6]\nrun_timeout = 3\n"
        'evaluators = ["tripod", "raiser", "junk", "hanger", "cheater"]\n'
    )
    out = tmp_path / "out"
    began = time.monotonic()
    done = terrainkit(
        site, "study", str(study), "-o", str(out), "--workers", "2", env={"GUEST_PIDS": str(pids)}
    )
    took = time.monotonic() - began
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    assert took < 200
    with open(out / "results.csv", newline="") as handle:
        rows = {(r["evaluator"], int(r["m"])): r for r in csv.DictReader(handle)}
    assert len(rows) == 12  # and the optimum, run once per (terrain, m)
    for m in (3, 6):
        tripod = rows[("tripod", m)]
        assert float(tripod["distance"]) == 12 * (m - 1) and tripod["stop_reason"] == ""
    expected = {
        "raiser": "evaluator 'raiser' (study_guests:Raiser) raised KeyError: 'no such thing'",
        "junk": "evaluator 'junk' (study_guests:Junk) returned a bad result: dict, not a "
        "planner.Evaluation",
        "hanger": "evaluator 'hanger' (study_guests:Hanger) did not return within 3 s (ended, "
        "with its processes)",
    }
    warnings = [line for line in done.stderr.splitlines() if "warning" in line]
    for name, said in expected.items():
        for m in (3, 6):
            row = rows[(name, m)]
            assert row["stop_reason"] == FAILED + said
            assert float(row["distance"]) == 0.0 and row["actions"] == ""
            assert int(row["stopped_at"]) == 0
            record = json.loads(next((out / "runs").glob(f"paper-1__{name}__m{m}__*")).read_text())
            assert record["result"]["walk_error"] == said
            assert sum(said in line for line in warnings) >= 1
    for m in (3, 6):  # a legal walk reported longer than it is: never beyond the optimum
        row = rows[("cheater", m)]
        walked = float(rows[("tripod", m)]["distance"])
        assert walked <= float(rows[("optimal", m)]["distance"])
        assert row["stop_reason"] == (
            f"{FAILED}evaluator 'cheater' (study_guests:Cheater) returned a bad result: "
            f"advances sum to {walked}, distance is 9999.0"
        )
        assert float(row["distance"]) == 0.0
    # the report names every failed run, on the paper's own terrain too (no user summary there)
    reported = terrainkit(site, "report", str(out))
    assert reported.returncode == 0, reported.stderr
    numbers = json.loads((out / "report.json").read_text())
    assert numbers["summary"] is None  # paper-1 is the paper's terrain
    data.validator("report").validate(numbers)
    failed = {f["evaluator"]: f for f in numbers["failed_runs"]}
    assert set(failed) == {*expected, "cheater"}
    for name, said in expected.items():
        assert failed[name] == {
            "evaluator": name,
            "reason": said,
            "runs": 2,
            "terrains": ["paper-1"],
            "actions": [3, 6],
        }
    page = (out / "report.html").read_text()
    assert 'id="failed-runs"' in page and "run_timeout" in page
    assert "did not return within 3 s" in page
    # the hanging runs' children were ended with them
    started = [int(p.name.split("-")[1]) for p in pids.iterdir()]
    assert len(started) == 2
    end = time.monotonic() + 10
    while any(_alive(p) for p in started) and time.monotonic() < end:
        time.sleep(0.1)
    assert not any(_alive(p) for p in started)


def test_a_learner_over_its_work_limit_at_one_m_is_a_failed_run(tmp_path):
    # cycles × m × repetitions = 50 × 3 × 2 = 300 fits a limit of 1,000; 50 × 15 × 2 does not
    study = tmp_path / "work.toml"
    study.write_text(
        f"[study]\nterrains = [{str(PAPER_1)!r}]\nactions = [3, 15]\ncycles = 50\n"
        'evaluators = ["qlearning"]\n[evaluators.qlearning]\nrepetitions = 2\n'
    )
    out = tmp_path / "out"
    done = terrainkit(
        tmp_path, "study", str(study), "-o", str(out), env={"TERRAINKIT_MAX_UPDATES": "1000"}
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    with open(out / "results.csv", newline="") as handle:
        rows = {(r["evaluator"], int(r["m"])): r for r in csv.DictReader(handle)}
    assert rows[("qlearning", 3)]["stop_reason"] == "" and float(rows[("qlearning", 3)]["distance"])
    said = (
        "evaluator 'qlearning': qlearning: cycles × m × repetitions = 50 × 15 × 2 = 1,500 "
        "Q-updates: over the learning-updates limit of 1,000 updates; raise it with "
        "TERRAINKIT_MAX_UPDATES=N"
    )
    assert rows[("qlearning", 15)]["stop_reason"] == FAILED + said
    assert float(rows[("optimal", 15)]["distance"]) > 0  # the optimum ran as usual
    assert sum(said in line for line in done.stderr.splitlines()) == 1
