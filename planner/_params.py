"""Moved to :mod:`terrainkit._validation` (the core checks its parameters too); this name
forwards there until its last importer has switched."""

from __future__ import annotations

from terrainkit._validation import Custom, Integral, NoneOr, Options, Real, check, validate

__all__ = ["Custom", "Integral", "NoneOr", "Options", "Real", "check", "validate"]
