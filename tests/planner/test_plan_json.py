"""``terrainkit plan --format json`` writes RFC 8259 JSON: never the NaN/Infinity tokens."""

from __future__ import annotations

import json
import math

import pytest

from planner.evaluation import Evaluation


def _strict(text: str) -> object:
    """Parse as RFC 8259 allows: the NaN, Infinity and -Infinity tokens are an error."""

    def refuse(token: str) -> object:
        raise ValueError(f"not RFC 8259 JSON: {token}")

    return json.loads(text, parse_constant=refuse)


class _NonFinite:
    """A plugin whose result carries NaN and infinities (a learning curve, a parameter)."""

    name = "nonfinite"
    deterministic = True

    @property
    def params(self):
        return {"scale": math.inf, "bounds": (0.0, -math.inf), "label": "x"}

    def evaluate(self, terrain, robot, m, seed=None, *, model=None, progress=None):
        from planner import get_evaluator

        walk = get_evaluator("tripod").evaluate(terrain, robot, m)  # hosts check the walk
        return Evaluation(
            evaluator=self.name,
            m=m,
            seed=seed,
            distance=walk.distance,
            actions=walk.actions,
            advances=walk.advances,
            cycles=4,
            cycles_to_max=1,
            learning_curve=(1.5, math.nan, math.inf, -math.inf),
            params=self.params,
        )


@pytest.fixture
def nonfinite(monkeypatch):
    import planner.registry as registry
    from planner import evaluator_names, register

    evaluator_names()  # discover the entry points before the registry is copied
    monkeypatch.setattr(registry, "_registry", dict(registry._registry))
    register("nonfinite", _NonFinite)
    return _NonFinite


def test_non_finite_numbers_are_written_as_null(cli, paper_terrain_path, nonfinite):
    result = cli("plan", paper_terrain_path(1), "-m", "2", "--evaluator", "nonfinite",
                 "--format", "json")  # fmt: skip
    assert result.exit_code == 0, result.stderr
    for token in ("NaN", "Infinity"):
        assert token not in result.stdout
    data = _strict(result.stdout)
    assert data["learning_curve"] == [1.5, None, None, None]
    assert data["params"] == {"scale": None, "bounds": [0.0, None], "label": "x"}
    assert data["cycles"] == 4 and data["cycles_to_max"] == 1
    assert data["terrain"] == str(paper_terrain_path(1)) and data["robot"] == "default"


def test_finite_output_is_what_json_dumps_gives(cli, paper_terrain_path):
    # nothing changes for ordinary results: the same text as a plain json.dumps of the data
    args = ("plan", paper_terrain_path(1), "-m", "4", "--evaluator", "optimal", "--format", "json")
    result = cli(*args)
    assert result.exit_code == 0, result.stderr
    data = _strict(result.stdout)
    assert result.stdout == json.dumps(data, indent=2) + "\n"
    assert data["evaluator"] == "optimal" and data["m"] == 4
    assert math.isclose(data["distance"], sum(data["advances"]))
