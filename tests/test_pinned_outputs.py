"""Outputs on the bundled data stay byte-identical to the files pinned before the refactor.

The pins live in ``tests/data/pinned`` and are written by its ``make_pins.py``; a change that alters
an output on purpose regenerates them in the same commit and says why.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

PINNED = Path(__file__).parent / "data" / "pinned"
_spec = importlib.util.spec_from_file_location("make_pins", PINNED / "make_pins.py")
assert _spec is not None and _spec.loader is not None
make_pins = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_pins)

STATUS = dict(line.split() for line in (PINNED / "exit-status.txt").read_text().splitlines())
CASES = [
    (name, terrain, extra, fmt)
    for name, terrain, extra in make_pins.CLASSIFY_CASES
    for fmt in make_pins.FORMATS
]


@pytest.mark.parametrize(
    ("name", "terrain", "extra", "fmt"), CASES, ids=[c[0] + "." + c[3] for c in CASES]
)
def test_classify_output_is_pinned(
    name: str, terrain: str, extra: tuple[str, ...], fmt: str
) -> None:
    status, stdout = make_pins.classify_output(terrain, fmt, extra)
    key = f"classify-{name}.{fmt}"
    assert stdout == (PINNED / key).read_bytes()
    assert status == int(STATUS[key])


@pytest.mark.slow
def test_paper_study_results_are_pinned() -> None:
    assert make_pins.study_results() == (PINNED / "paper-study-results.csv").read_text()
