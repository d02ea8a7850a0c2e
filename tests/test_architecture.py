"""Dependency direction: reports -> planner -> terrainkit core, never upwards.

Checked twice: statically (every ``import`` in the source, wherever it sits, lazily inside a
function included) and dynamically (import every module, then look at ``sys.modules``).
"""

from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _imported_modules(path: Path) -> list[tuple[int, str]]:
    """(line, module) of every absolute import in ``path``, and of every literal module name
    given to ``importlib.import_module`` or ``__import__``."""
    found: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
        elif isinstance(node, ast.Call) and node.args:
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            first = node.args[0]
            if name in ("import_module", "__import__") and isinstance(first, ast.Constant):
                found.append((node.lineno, str(first.value)))
    return found


def _upward_imports(package: str, forbidden: tuple[str, ...]) -> list[str]:
    bad = []
    for path in sorted((ROOT / package).rglob("*.py")):
        for line, module in _imported_modules(path):
            if module.split(".")[0] in forbidden:
                bad.append(f"{path.relative_to(ROOT)}:{line}: imports {module}")
    return bad


def _modules_loaded_by_importing_all_of(package: str, watched: tuple[str, ...]) -> list[str]:
    """Import every module of ``package`` in a fresh interpreter; the ``watched`` ones loaded."""
    code = f"""
import importlib, pkgutil, sys
package = importlib.import_module({package!r})
names = [m.name for m in pkgutil.walk_packages(package.__path__, {package!r} + ".")]
names = [name for name in names if not name.endswith(".__main__")]  # that one runs the CLI
for name in names:
    try:
        importlib.import_module(name)
    except ModuleNotFoundError as exc:
        # an optional third-party extra (dask, gymnasium) may be missing; our own modules not
        if (exc.name or "").split(".")[0] in ("terrainkit", "planner", "reports"):
            raise
print(len(names))
print("loaded:" + ",".join(sorted(m for m in sys.modules if m.split(".")[0] in {watched!r})))
"""
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=False
    )
    assert done.returncode == 0, done.stderr
    count, loaded = done.stdout.splitlines()[-2:]
    assert int(count) > 5  # really walked the package
    return [m for m in loaded.removeprefix("loaded:").split(",") if m]


def test_the_import_scan_sees_every_kind_of_import(tmp_path):
    source = tmp_path / "sample.py"
    source.write_text(
        "import os\n"
        "import planner.model as m\n"
        "from reports import build_report\n"
        "from . import sibling\n"
        "def later():\n"
        "    import importlib\n"
        "    importlib.import_module('planner.cli')\n",
        encoding="utf-8",
    )
    assert _imported_modules(source) == [
        (1, "os"),
        (2, "planner.model"),
        (3, "reports"),
        (6, "importlib"),
        (7, "planner.cli"),
    ]


@pytest.mark.parametrize(
    ("package", "forbidden"),
    [("terrainkit", ("planner", "reports")), ("planner", ("reports",))],
)
def test_no_module_imports_upwards_statically(package, forbidden):
    assert _upward_imports(package, forbidden) == []


def test_importing_every_core_module_loads_neither_planner_nor_reports():
    # terrainkit.cli.* included: the CLI finds the planner's and reports' commands by entry
    # point, so importing the core's CLI must not pull them in.
    assert _modules_loaded_by_importing_all_of("terrainkit", ("planner", "reports")) == []


def test_importing_every_planner_module_loads_no_reports():
    assert _modules_loaded_by_importing_all_of("planner", ("reports",)) == []


def test_each_package_registers_its_own_commands():
    # the core's CLI knows no command by name: every package declares its commands itself
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    commands = declared["project"]["entry-points"]["terrainkit.commands"]
    owners = {name: value.split(".")[0] for name, value in commands.items()}
    assert owners == {
        "classify": "terrainkit",
        "validate": "terrainkit",
        "generate": "terrainkit",
        "obstacles": "terrainkit",
        "plan": "planner",
        "evaluators": "planner",
        "study": "planner",
        "report": "reports",
    }


def _module_graph() -> dict[str, set[str]]:
    """``module -> modules it imports`` over the three packages: every import in the source,
    lazy ones inside functions and type-only ones included; ``from package import name`` points
    at the submodule when ``name`` is one."""
    files = {}
    for package in ("terrainkit", "planner", "reports"):
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path

    def owner(name: str) -> str | None:
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {module: set() for module in files}
    for module, path in files.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                assert node.level == 0, f"{path}: relative import"  # the house uses absolute ones
                names = [
                    f"{node.module}.{alias.name}"
                    if f"{node.module}.{alias.name}" in files
                    else node.module
                    for alias in node.names
                ]
            else:
                continue
            graph[module] |= {
                found for name in names if (found := owner(name)) not in (None, module)
            }
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_circle_finder_finds_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert _circles(graph) == [["a", "b", "c"]]
    assert _circles({"a": {"b"}, "b": set()}) == []


def test_no_import_circle_between_modules():
    graph = _module_graph()
    assert len(graph) > 60  # really read the packages
    assert graph["planner.model"] >= {"planner._model_kernel", "terrainkit.classify"}
    assert _circles(graph) == []


#: The planner's walking model and what builds or walks one: the report reads the walks the
#: study recorded (run files, planner.study.records) and never builds a model or replays a walk.
WALKING = ("planner.model", "planner.stops", "planner._model_kernel", "planner.evaluation")


def _reaches(graph: dict[str, set[str]], start: str) -> dict[str, str]:
    """Every module ``start`` imports, directly or not, with the module that imports it."""
    seen: dict[str, str] = {}
    todo = [start]
    while todo:
        module = todo.pop()
        for other in sorted(graph.get(module, ())):
            if other not in seen and other != start:
                seen[other] = module
                todo.append(other)
    return seen


def test_the_reach_finder_follows_imports_through_modules():
    graph = {"r": {"p.a"}, "p.a": {"p.model"}, "p.model": set(), "x": {"p.model"}}
    assert _reaches(graph, "r") == {"p.a": "r", "p.model": "p.a"}


def test_reports_import_no_walking_model():
    """No module of reports imports the walking model, nor does any module of the study
    folder's reading side that reports import (the report reads the recorded walks). The one
    way round is the package root ``planner`` (its registry, imported lazily by
    ``planner.study.tasks.PlannerSource`` to create evaluators, which a report never does)."""
    graph = _module_graph()
    assert {"reports.feet", "reports.maps", "reports.claims.overcome"} <= set(graph)
    bad = []
    for module in sorted(m for m in graph if m.split(".")[0] == "reports"):
        bad += [f"{module} imports {t}" for t in WALKING if t in graph[module]]
        for other, by in _reaches(graph, module).items():
            if other.startswith("planner.study") and graph[other] & set(WALKING):
                bad.append(f"{module} reaches {other} (through {by}), which imports a model")
    assert bad == []
    # the scan sees the imports it checks: the report reads the study's run records
    assert "planner.study.records" in _reaches(graph, "reports.feet")
    assert "planner.model" in graph["planner.evaluation"]
