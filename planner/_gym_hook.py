"""The Gymnasium environment id registered on ``import planner`` without importing Gymnasium
(or anything heavy): a finder that imports :mod:`planner.env` right after ``gymnasium``."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from typing import Any

__all__ = ["register_env_with_gymnasium"]


class _RegisterEnvOnImport(importlib.abc.MetaPathFinder):
    """Imports :mod:`planner.env` (which registers the Gymnasium id) right after ``gymnasium``
    itself is imported, so that ``import planner`` costs no Gymnasium import."""

    def find_spec(self, name: str, path: Any, target: Any = None) -> Any:
        if name != "gymnasium":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is None or spec.loader is None:
            return spec
        spec.loader = _ThenRegister(spec.loader)
        return spec


class _ThenRegister(importlib.abc.Loader):
    def __init__(self, loader: Any) -> None:
        self.loader = loader

    def create_module(self, spec: Any) -> Any:
        return self.loader.create_module(spec)

    def exec_module(self, module: Any) -> None:
        self.loader.exec_module(module)
        importlib.import_module("planner.env")


def register_env_with_gymnasium() -> None:
    """Register the Gymnasium environment id (:data:`planner.env.ENV_ID`) when Gymnasium is
    installed: at once if it is already imported, else as soon as it is. Without Gymnasium,
    nothing happens; ``import planner`` calls it."""
    if sys.modules.get("gymnasium") is not None:
        importlib.import_module("planner.env")
    elif not any(isinstance(f, _RegisterEnvOnImport) for f in sys.meta_path) and (
        importlib.util.find_spec("gymnasium") is not None
    ):
        sys.meta_path.insert(0, _RegisterEnvOnImport())
