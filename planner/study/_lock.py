"""One writer at a time in a study folder: :func:`lock` (an ``flock`` on its lock file)."""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from collections.abc import Iterator
from pathlib import Path

from terrainkit.errors import OutputError, StudyConfigError

__all__ = ["LOCK_NAME", "lock"]

#: The lock file of a study folder (:func:`lock`): one writer at a time.
LOCK_NAME = ".terrainkit.lock"
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)  # a FIFO in its place must not block the open


@contextlib.contextmanager
def lock(out: Path) -> Iterator[None]:
    """Hold the study folder ``out`` (created if missing) for this process while in the block.

    The lock is an ``flock`` on ``OUT/.terrainkit.lock``, which holds the pid of its holder; the
    kernel drops it when the holder ends in any way (``kill -9`` included), so a stale lock
    never needs removing. Without ``fcntl`` (Windows) there is no lock.

    Raises
    ------
    StudyConfigError
        Another process holds the folder; the message names its pid.
    OutputError
        ``out`` cannot be made a folder.
    """
    try:
        out.mkdir(parents=True, exist_ok=True)
        # never through a link: a lock file linked to a file of the user's would be truncated
        fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT | _NOFOLLOW | _NONBLOCK, 0o666)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise StudyConfigError(
                f"{out / LOCK_NAME}: is a symbolic link, where a study folder keeps its lock "
                "file; a study folder is read without following links (remove it, or use "
                "another folder)"
            ) from None
        reason = (
            "is not a folder"
            if isinstance(exc, FileExistsError | NotADirectoryError)
            else (f"cannot write: {exc.strerror or exc}")
        )
        raise OutputError(f"{out}: {reason}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise StudyConfigError(
                f"{out / LOCK_NAME}: is not a regular file, where a study folder keeps its lock "
                "file (remove it, or use another folder)"
            )
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows
            fcntl = None
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
                raise StudyConfigError(
                    f"{out}: another study is writing into this folder (pid {holder}); wait "
                    "for it to end, or write to another folder with -o"
                ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        yield
    finally:
        os.close(fd)  # closing the file releases the flock
