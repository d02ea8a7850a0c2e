"""Benchmark: how fast ``terrainkit --version`` and TAB completion answer (issue 21 item 6:
target under 0.3 s), as whole processes, beside the floor measured in the same run: the same
Python starting and doing nothing (``python -c pass``), and importing click alone.

Each figure is the median wall time of ``--repeat`` runs; the load average is printed (the
machine may be shared: a loaded machine slows the floor as much as terrainkit). What counts is
terrainkit's time above the floor.

Completing an *option* (``terrainkit classify --f`` TAB) loads that command's module, so each
command has its own row: its module declares the command with click and light modules only,
and imports the work inside the function (tests/core/test_startup_imports.py).

Run: ``python benchmarks/cli_startup.py [--repeat 7]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Every command of the README's install, each loaded by completing one of its options.
COMMANDS = (
    "classify",
    "evaluators",
    "generate",
    "obstacles",
    "plan",
    "report",
    "study",
    "validate",
)


def _seconds(argv: list[str], env: dict[str, str] | None = None, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(
            argv,
            cwd=ROOT,
            env={**os.environ, **(env or {})},
            capture_output=True,
            check=False,
        )
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    python = sys.executable
    complete = {"_TERRAINKIT_COMPLETE": "bash_complete", "COMP_CWORD": "1"}
    option = {"_TERRAINKIT_COMPLETE": "bash_complete", "COMP_CWORD": "2"}
    cases = [
        ("floor: python -c pass", [python, "-c", "pass"], None),
        ("floor: python -c 'import click'", [python, "-c", "import click"], None),
        ("terrainkit --version", [python, "-m", "terrainkit", "--version"], None),
        (
            "TAB after 'terrainkit cl'",
            [python, "-m", "terrainkit"],
            {**complete, "COMP_WORDS": "terrainkit cl"},
        ),
        (
            "TAB after 'terrainkit '",
            [python, "-m", "terrainkit"],
            {**complete, "COMP_WORDS": "terrainkit "},
        ),
    ]
    cases += [
        (
            f"TAB after 'terrainkit {name} --'",
            [python, "-m", "terrainkit"],
            {**option, "COMP_WORDS": f"terrainkit {name} --"},
        )
        for name in COMMANDS
    ]
    print(f"load average before: {os.getloadavg()}")
    rows = [(label, _seconds(argv, env, args.repeat)) for label, argv, env in cases]
    floor = rows[0][1]
    print(f"{'':38}{'median s':>10}{'above floor s':>15}")
    for label, seconds in rows:
        print(f"{label:38}{seconds:>10.3f}{seconds - floor:>15.3f}")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
