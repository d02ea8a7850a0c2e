"""How the core's tests hold the CLI to its rule for bad input: exit 2, one line, no traceback
(in-process through the ``cli`` fixture, or as a real process)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def one_error_line(result) -> str:
    """The one stderr line of a command refused in-process (click's Result)."""
    assert result.exit_code == 2, (result.exit_code, result.output, result.stderr)
    assert "Traceback" not in result.output + result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("terrainkit: error: ")
    return lines[0]


def run(
    *args: str | Path, env: dict[str, str] | None = None, stdin: bytes | None = None
) -> subprocess.CompletedProcess[bytes]:
    """``python -m terrainkit ARGS`` as a real process (arguments as the OS's bytes)."""
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", *map(os.fsencode, args)],
        capture_output=True,
        input=stdin,
        env={**os.environ, **(env or {})},
        timeout=120,
        check=False,
    )


def one_process_error_line(proc: subprocess.CompletedProcess[bytes]) -> str:
    """The one stderr line of a command refused as a real process (:func:`run`)."""
    stderr = proc.stderr.decode("utf-8")
    assert proc.returncode == 2, (proc.returncode, stderr)
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1, lines
    return lines[0]
