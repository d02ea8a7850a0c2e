"""tools/fit_paper_terrains.py: what it writes meets the fit's constraints, and a seed fixes it.

A tiny iteration budget keeps the runs short; the constraints hold for any budget (the search
only ever keeps placements that meet them), the distance to Table 3 is what the budget buys and
is checked on the bundled files (tests/core/test_paper_fit.py).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from terrainkit import load_robot, load_terrain
from tests.core.test_paper_fit import (
    check_counts,
    check_margins,
    check_no_violation,
    check_not_stuck,
    check_only_the_unavoidable_violation,
)

pytestmark = pytest.mark.slow  # four runs of the search, about 20 s of CPU

TOOL = Path(__file__).resolve().parents[2] / "tools" / "fit_paper_terrains.py"
NAMES = ("paper-2", "paper-3", "paper-3-table2")


def _tool():
    spec = importlib.util.spec_from_file_location("fit_paper_terrains", TOOL)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses and process pools look the module up by name
    spec.loader.exec_module(module)
    return module


fit = _tool()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The tool run twice with seed 7 and one proposal per terrain: serially, and on 2 processes."""
    out = {}
    for jobs in ("1", "2"):
        folder = tmp_path_factory.mktemp(f"fit-jobs-{jobs}")
        args = ["--seed", "7", "--iterations", "1", "--jobs", jobs, "--write", str(folder)]
        assert fit.main(args) == 0
        out[jobs] = folder
    return out


def test_writes_the_three_terrains(runs):
    for folder in runs.values():
        assert sorted(p.name for p in folder.iterdir()) == sorted(f"{n}.geojson" for n in NAMES)
    data = json.loads((runs["1"] / "paper-3.geojson").read_text())
    assert data["name"] == "paper-3"
    assert [f["id"] for f in data["features"]][:2] == ["start", "rock-01"]


def test_same_seed_same_bytes_serial_or_parallel(runs):
    for name in NAMES:
        serial = (runs["1"] / f"{name}.geojson").read_bytes()
        assert serial == (runs["2"] / f"{name}.geojson").read_bytes(), name


def test_endpoints_sit_in_the_free_ticks_around_the_blocked_run():
    """Ticks 5..15 blocked (11 mm of grid) as a small obstacle: the middle of the free ticks
    (4.5 .. 15.5, 11 mm) is too long, so the start moves to 5.0 (the first of the equally near
    choices); ticks 71..84 as a large obstacle starting after u = 70: 70.5 .. 84.5 as it is."""
    spec = fit.fitted_spec(3, load_robot())
    small = next(s for s in spec.slots if s.kind == "small")
    large = next(s for s in spec.slots if s.kind == "large")
    assert (small.lo, small.hi, large.lo, large.hi) == (-1, 700, 700, 950)
    assert fit.endpoints(small, 5, 15) == (50, 155)
    assert fit.endpoints(large, 71, 84) == (705, 845)
    assert fit.endpoints(large, 70, 84) is None  # would start at or before u = 70
    assert fit.endpoints(small, 5, 16) is None  # 12 ticks: at least 11 mm


@pytest.mark.parametrize("name", NAMES)
def test_table_2_counts(runs, name):
    check_counts(load_terrain(runs["1"] / f"{name}.geojson"), name)


@pytest.mark.parametrize("name", NAMES)
def test_length_margins(runs, name):
    check_margins(load_terrain(runs["1"] / f"{name}.geojson"))


@pytest.mark.parametrize("name", ["paper-2", "paper-3"])
def test_no_violation(runs, name):
    check_no_violation(load_terrain(runs["1"] / f"{name}.geojson"))


def test_the_exact_variant_keeps_only_the_unavoidable_violation(runs):
    check_only_the_unavoidable_violation(load_terrain(runs["1"] / "paper-3-table2.geojson"))


@pytest.mark.parametrize("name", ["paper-2", "paper-3"])
def test_not_stuck(runs, name):
    check_not_stuck(runs["1"] / f"{name}.geojson")


def test_check_mode_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert fit.main(["--seed", "8", "--iterations", "0", "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "total error, paper-2 and paper-3:" in out
    assert "m = 15: optimum" in out
    assert list(tmp_path.iterdir()) == []
