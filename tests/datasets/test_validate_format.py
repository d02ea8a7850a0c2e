"""``validate --format table|json`` (issue 21 item 6): the human format is called table, as in
every other command; ``text`` stays a hidden alias that warns once; the JSON keeps its shape.
Real processes, as a user runs them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHECKS = ROOT / "tests" / "data" / "checks"
FILES = [CHECKS / "opposite-workspace.fail.geojson", CHECKS / "opposite-workspace.pass.geojson"]


def run(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", "validate", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        timeout=120,
        check=False,
    )


def test_table_is_the_default_and_text_its_deprecated_alias() -> None:
    default, table, text = (
        run(*FILES),
        run(*FILES, "--format", "table"),
        run(*FILES, "--format", "text"),
    )
    assert default.returncode == table.returncode == text.returncode == 1
    assert default.stdout == table.stdout == text.stdout
    assert default.stdout.splitlines()[-1] == "2 files: 1 valid, 1 invalid; 1 error, 0 warnings"
    assert default.stderr == table.stderr == ""
    (warning,) = text.stderr.splitlines()  # once
    assert warning.startswith("terrainkit: warning: --format text is deprecated")
    assert "--format table" in warning


def test_help_lists_table_and_json_only() -> None:
    usage = run("--help").stdout
    assert "[table|json]" in usage and "text" not in usage.split("--format", 1)[1].split("--", 1)[0]


def test_json_keeps_its_shape() -> None:
    proc = run(*FILES, "--format", "json")
    document = json.loads(proc.stdout)
    assert set(document) == {"files", "summary"}
    assert document["summary"] == {"files": 2, "valid": 1, "errors": 1, "warnings": 0}
    first = document["files"][0]
    assert set(first) == {"path", "valid", "problems"} and first["valid"] is False
    assert set(first["problems"][0]) == {"code", "severity", "message", "feature", "id"}
    assert proc.stderr == ""


def test_an_unknown_format_is_a_usage_error() -> None:
    proc = run(*FILES, "--format", "csv")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "'csv' is not one of 'table', 'json'" in proc.stderr
