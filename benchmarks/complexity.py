"""Benchmark: the complexity study (issue 12) and its report end to end, as a user runs them.

    python benchmarks/complexity.py [--study data/studies/complexity.toml] [--executor local|dask]
                                    [--scheduler tcp://127.0.0.1:8786] [--workers N] [--keep OUT]
    python benchmarks/complexity.py --existing OUT      # only the report of a finished study

Times ``terrainkit study STUDY -o OUT`` and ``terrainkit report OUT`` as two fresh processes
(interpreter start-up, imports, the terrains' generation, worker start-up included) and prints
the figures with the machine's load average before and after, since a shared machine's load moves
them; then the report's complexity section on its own (``reports.complexity.answer`` and its
figure, in this process, wall and CPU seconds). Target (issue 12): 3 minutes on 2 cores for the
study and the report, the section a small part of it (aim: 15 s). ``--study`` times another
study file the same way (say ``data/studies/sensitivity.toml``, target 30 s). ``--existing``
copies a finished study folder (it is never written to) and times the report and the section.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "data" / "studies" / "complexity.toml"
TARGET_S = 180.0


def _run(args: list[str]) -> float:
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "terrainkit", *args], check=True, env=env, cwd=ROOT)
    return time.perf_counter() - start


def _load() -> str:
    try:
        return ", ".join(f"{value:.2f}" for value in os.getloadavg())
    except OSError:  # pragma: no cover - not on every platform
        return "unknown"


def _section(out: Path) -> str:
    """The complexity section's own time on the study folder ``out``: wall and CPU seconds."""
    sys.path.insert(0, str(ROOT))
    from reports import complexity
    from reports.data import load_study_output
    from reports.figures import complexity_study_figure  # matplotlib's import is not the section's

    data = load_study_output(out)
    learner = "qlearning" if "qlearning" in set(data.results["evaluator"]) else None
    wall, cpu = time.perf_counter(), time.process_time()
    numbers = complexity.answer(data, learner)
    answer = time.perf_counter() - wall, time.process_time() - cpu
    if numbers is None:
        return "section: none (no complexity.csv, or fewer than 10 terrains)"
    wall, cpu = time.perf_counter(), time.process_time()
    complexity_study_figure(numbers)
    figure = time.perf_counter() - wall, time.process_time() - cpu
    return (
        f"section: {answer[0] + figure[0]:6.1f} s  (numbers {answer[0]:.1f} s, figure "
        f"{figure[0]:.1f} s; CPU {answer[1] + figure[1]:.1f} s) on {numbers['terrains']} terrains"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", type=Path, default=STUDY)
    parser.add_argument("--executor", choices=["local", "dask"], default="local")
    parser.add_argument("--scheduler", default=None, help="a running Dask scheduler's address")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--keep", type=Path, default=None, help="write the study here and keep it")
    parser.add_argument("--target", type=float, default=TARGET_S, help="seconds (default 180)")
    parser.add_argument(
        "--existing", type=Path, default=None, help="a finished study folder: time its report only"
    )
    options = parser.parse_args()

    import pandas as pd

    if options.existing:
        with tempfile.TemporaryDirectory() as scratch:
            out = Path(scratch) / "out"
            shutil.copytree(options.existing, out)
            before = _load()
            report_s = _run(["report", str(out)])
            print()
            print(f"study folder: {options.existing} (a copy)")
            print(f"load average (1, 5, 15 min): before {before}; after {_load()}")
            size = (out / "report.html").stat().st_size / 1e3
            print(f"report: {report_s:6.1f} s  ({size:.0f} kB)")
            print(_section(out))
        return

    with tempfile.TemporaryDirectory() as scratch:
        out = options.keep or Path(scratch) / "out"
        args = ["study", str(options.study), "-o", str(out), "--executor", options.executor]
        args.append("--force")
        if options.scheduler:
            args += ["--scheduler", options.scheduler]
        if options.workers:
            args += ["--workers", str(options.workers)]
        before = _load()
        study_s = _run(args)
        report_s = _run(["report", str(out)])
        after = _load()
        results = pd.read_csv(out / "results.csv")
        complexity = pd.read_csv(out / "complexity.csv")
        total = study_s + report_s
        print()
        workers = options.workers or "all"
        print(f"study file: {options.study}")
        print(f"cores: {os.cpu_count()}, executor: {options.executor}, workers: {workers}")
        print(f"load average (1, 5, 15 min): before {before}; after {after}")
        print(
            f"study:  {study_s:6.1f} s  ({len(results)} runs on {results['terrain'].nunique()} "
            f"terrains; {len(complexity)} rows of complexity.csv)"
        )
        print(f"        {results['wall_s'].sum():6.1f} s of runs on the workers (sum of wall_s)")
        print(f"report: {report_s:6.1f} s  ({(out / 'report.html').stat().st_size / 1e3:.0f} kB)")
        verdict = "under" if total <= options.target else "OVER"
        print(f"total:  {total:6.1f} s  ({verdict} the {options.target:g} s target)")
        print(_section(out))


if __name__ == "__main__":
    main()
