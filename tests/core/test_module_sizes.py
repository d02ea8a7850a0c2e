"""No core module over 600 lines, and none over 500 without a reason in its docstring (issue 17
item 5): one idea a module, and a long one says why it is long."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

CORE = Path(__file__).resolve().parents[2] / "terrainkit"
MODULES = sorted(CORE.rglob("*.py"))
#: What a long module's docstring says of its length (terrainkit/_reader.py: "The module is
#: longer than most: ...").
REASON = "longer than most"


def _lines(path: Path) -> int:
    return len(path.read_text("utf-8").splitlines())


def test_the_core_has_modules_to_check() -> None:
    assert CORE / "classify.py" in MODULES and len(MODULES) > 20


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(CORE)))
def test_no_core_module_is_too_long(path: Path) -> None:
    lines = _lines(path)
    assert lines <= 600, f"{path.relative_to(CORE)}: {lines} lines; split it (one idea each)"
    if lines > 500:
        docstring = ast.get_docstring(ast.parse(path.read_text("utf-8"))) or ""
        assert REASON in docstring, (
            f"{path.relative_to(CORE)}: {lines} lines, and its docstring does not say why "
            f"({REASON!r})"
        )
