"""Benchmark: a study end to end, as a user runs it (the paper's study by default).

    python benchmarks/study.py [--study data/studies/sensitivity.toml] [--no-report]
                               [--executor local|dask] [--workers N] [--keep OUT]
                               [--screenshot docs/images/report.png]

Times ``terrainkit study STUDY -o OUT`` and ``terrainkit report OUT`` as two fresh processes
(interpreter start-up, imports and worker start-up included) into a fresh folder, prints both
times against the study's target, then (for a study with Table 3) the paper-vs-terrainkit
Table 3 as a markdown table and the claims. Targets on 2 cores, study and report together: the
paper study 30 s (issue #4), the sensitivity study 30 s (issue #10), the complexity study 180 s
(issue #12). With ``--screenshot`` it also photographs the report in headless Chromium.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "data" / "studies" / "paper.toml"
#: Seconds for study and report together on 2 cores, by the study file's stem.
TARGETS_S = {"paper": 30.0, "sensitivity": 30.0, "complexity": 180.0}
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


def _run(args: list[str]) -> float:
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "terrainkit", *args], check=True, env=env, cwd=ROOT)
    return time.perf_counter() - start


def table3_markdown(numbers: dict) -> str:
    """Table 3 of the paper beside this study's: best learner run / exact optimum / paper."""
    study = numbers["study"]
    primary = study["primary_evaluator"]
    ms = study["actions"]
    lines = [
        f"| terrain | source | {' | '.join(f'm = {m}' for m in ms)} |",
        "|---|---|" + "---:|" * len(ms),
    ]
    for row in numbers["table3"]:
        cells = row["cells"]

        def fmt(value: object) -> str:
            if value is None:
                return "–"
            return f"{value:g}" if isinstance(value, float) else str(value)

        sources = [
            ("paper (Table 3)", [cells[str(m)]["paper"] for m in ms]),
            (
                f"terrainkit {primary}, best of {cells[str(ms[0])]['runs']} runs",
                [cells[str(m)]["max"].get(primary) for m in ms],
            ),
            ("terrainkit exact optimum", [cells[str(m)]["optimum"] for m in ms]),
        ]
        for label, values in sources:
            lines.append(f"| {row['terrain']} | {label} | {' | '.join(fmt(v) for v in values)} |")
    return "\n".join(lines)


def screenshot(html: Path, target: Path) -> None:
    """The top of the report and its claims, as the docs show it."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS
        )
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 1500})
            page.goto(html.as_uri(), wait_until="load")
            page.screenshot(path=str(target))
            claims = target.with_name(target.stem + "-claims" + target.suffix)
            page.locator("section#claims").screenshot(path=str(claims))
            table3 = target.with_name(target.stem + "-table3" + target.suffix)
            page.locator("section#table3").screenshot(path=str(table3))
        finally:
            browser.close()
    print(f"screenshots: {target}, {claims}, {table3}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", type=Path, default=STUDY, help="the study file to time")
    parser.add_argument("--no-report", action="store_true", help="time the study alone")
    parser.add_argument("--executor", choices=["local", "dask"], default="local")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--keep", type=Path, default=None, help="write the study here and keep it")
    parser.add_argument("--screenshot", type=Path, default=None)
    options = parser.parse_args()

    study = options.study.resolve()
    target = TARGETS_S.get(study.stem)
    if options.keep is not None and options.keep.exists() and any(options.keep.iterdir()):
        parser.error(f"--keep {options.keep}: not empty; a resumed study would time nothing")
    with tempfile.TemporaryDirectory() as scratch:
        out = options.keep or Path(scratch) / "out"
        args = ["study", str(study), "-o", str(out), "--executor", options.executor]
        if options.workers:
            args += ["--workers", str(options.workers)]
        study_s = _run(args)
        runs = len(list((out / "runs").glob("*.json")))
        print()
        print(f"cores: {os.cpu_count()}, executor: {options.executor}, study: {study.name}")
        print(f"study:  {study_s:6.1f} s  ({runs} runs)")
        if options.no_report:
            return
        report_s = _run(["report", str(out)])
        numbers = json.loads((out / "report.json").read_text())
        total = study_s + report_s
        print(f"report: {report_s:6.1f} s  ({(out / 'report.html').stat().st_size / 1e3:.0f} kB)")
        if target is None:
            print(f"total:  {total:6.1f} s")
        else:
            verdict = "under" if total < target else "OVER"
            print(f"total:  {total:6.1f} s  ({verdict} the {target:g} s target)")
        if numbers.get("table3"):
            print()
            print(table3_markdown(numbers))
        if numbers.get("claims"):
            print()
            for claim in numbers["claims"]:
                print(f"- {claim['verdict']}: {claim['statement']} ({claim['reason']})")
        if options.screenshot:
            screenshot(out / "report.html", options.screenshot)


if __name__ == "__main__":
    main()
