"""The documented training example (docs/walking-model.md, "Gymnasium environment"), run.

The Python block of that subsection is executed as it stands (sb3-contrib's MaskablePPO on
paper-3 at m = 15, rewards in mm). Its walk is checked against the model's exact optimum,
computed here independently, and against the level the documentation promises.
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "walking-model.md"


def documented_example() -> str:
    """The ```python block of the "Gymnasium environment" subsection."""
    text = DOC.read_text(encoding="utf-8")
    section = text[text.index("### Gymnasium environment") :]
    section = section[: section.index("\n## ")]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1, "the subsection has one Python example"
    return blocks[0]


def promised_level() -> float:
    """The least distance (mm) the subsection says the example reaches."""
    text = DOC.read_text(encoding="utf-8")
    match = re.search(r"walks at least \*\*(\d+) mm\*\*", text)
    assert match, "the subsection states the expected result"
    return float(match.group(1))


@pytest.mark.slow
def test_the_documented_training_example_reaches_the_learners_level(monkeypatch):
    pytest.importorskip("gymnasium")
    pytest.importorskip("sb3_contrib")
    from planner import get_evaluator
    from terrainkit import load_robot, load_terrain

    monkeypatch.chdir(ROOT)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(documented_example(), str(DOC), "exec"), {"__name__": "example"})
    walked, optimum = (float(v) for v in re.findall(r"[-\d.]+(?= mm)", printed.getvalue()))
    terrain, robot = load_terrain(ROOT / "data" / "terrains" / "paper-3.geojson"), load_robot()
    assert optimum == get_evaluator("optimal").evaluate(terrain, robot, 15).distance
    print(f"the documented example walked {walked:g} mm of the optimum's {optimum:g}")
    assert promised_level() <= walked <= optimum
