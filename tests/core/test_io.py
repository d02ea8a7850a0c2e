"""Atomic writes."""

from __future__ import annotations

import os
import stat

import pytest

from terrainkit._io import write_atomic
from terrainkit.errors import OutputError


def test_write_atomic_replaces_the_whole_file_and_leaves_nothing_behind(tmp_path):
    target = tmp_path / "sub" / "out.json"
    write_atomic(target, "first")
    write_atomic(target, b"second")
    assert target.read_text() == "second"
    assert os.listdir(target.parent) == ["out.json"]


def test_write_atomic_gives_ordinary_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        target = write_atomic(tmp_path / "out.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(target.stat().st_mode) == 0o644


def test_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "out.txt"
    write_atomic(target, "old")

    def broken(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OutputError, match="disk full"):
        write_atomic(target, "new")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["out.txt"]
