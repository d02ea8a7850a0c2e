"""Deprecated: the executors moved to :mod:`planner.study.executors` (this name goes soon)."""

from __future__ import annotations

import warnings

from planner.study.executors import (
    EXECUTORS,
    DaskExecutor,
    Executor,
    LocalExecutor,
    make_executor,
)

__all__ = ["EXECUTORS", "DaskExecutor", "Executor", "LocalExecutor", "make_executor"]

warnings.warn(
    "planner.executors is deprecated; import from planner.study.executors instead",
    DeprecationWarning,
    stacklevel=2,
)
