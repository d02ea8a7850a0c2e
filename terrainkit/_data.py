"""Where the bundled data (robots, terrains, studies, schema, reference tables) lives."""

from __future__ import annotations

from pathlib import Path

__all__ = ["data_path"]


def _data_root() -> Path:
    installed = Path(__file__).with_name("_bundled")  # inside a wheel
    if installed.is_dir():
        return installed
    return Path(__file__).resolve().parent.parent / "data"  # a source checkout or editable install


def data_path(*parts: str) -> Path:
    """Path of a bundled data file, e.g. ``data_path("robots", "default.toml")``."""
    return _data_root().joinpath(*parts)
