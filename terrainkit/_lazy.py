"""A package's exported names imported on first use (PEP 562), the way ``terrainkit`` itself
does it: ``import planner`` or ``import reports`` then costs no numpy, pandas or shapely, and a
command module inside them (``planner.cli``) imports only what it declares its options with."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from importlib import import_module
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, exports: Mapping[str, Iterable[str]], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``, whose ``namespace`` (its globals) gets
    each name of ``exports`` (module -> names) from its module when first asked for.

    >>> getattr_, dir_ = lazy_exports("demo", {"json": ["dumps"]}, scope := {})
    >>> getattr_("dumps")([1]), "dumps" in scope, "dumps" in dir_()
    ('[1]', True, True)
    """
    where = {name: module for module, names in exports.items() for name in names}

    def __getattr__(name: str) -> Any:
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(module), name)
        namespace[name] = value  # once: the next use is a plain lookup
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(where))

    return __getattr__, __dir__
