"""Writing many small files whole and durable without one disk flush per file.

:func:`terrainkit._io.write_atomic` flushes every file to disk (``fsync``) before renaming it
into place: 3-20 ms a file on the development machine, most of ``generate --count``'s time. A
:class:`BatchWriter` writes a batch of files to temporary names in their folders, flushes the
whole batch with one ``syncfs`` of the file system (``os.sync`` where there is no ``syncfs``),
then renames each into place; a batch is flushed at 256 files, 16 MiB or, at the next file,
half a second after its first, whichever comes first. The guarantee stays write_atomic's: a
reader sees no file or the whole file under its name, and a crash leaves no partial file under
a final name; interrupted, the batch's temporary files are removed.
"""

from __future__ import annotations

import ctypes
import os
import secrets
import stat
import sys
import time
from functools import lru_cache
from pathlib import Path
from types import TracebackType
from typing import Any

from terrainkit._io import encode_text, write_atomic
from terrainkit.errors import OutputError

__all__ = ["BatchWriter"]

#: Files written before one flush of the batch.
BATCH_FILES = 256
#: Bytes written before one flush of the batch.
BATCH_BYTES = 16 * 2**20
#: Seconds a batch waits at most: the first files of a long run appear at once.
BATCH_SECONDS = 0.5


def _syncfs(folder: Path) -> None:
    """Flush the file system that holds ``folder`` to disk."""
    syncfs = _libc_syncfs()
    if syncfs is not None:
        fd = os.open(folder, os.O_RDONLY)
        try:
            if syncfs(fd) == 0:
                return
        finally:
            os.close(fd)
    os.sync()


@lru_cache(maxsize=1)
def _libc_syncfs() -> Any:
    """Linux's ``syncfs(2)`` from the C library the process runs on, or None."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        return getattr(ctypes.CDLL(None, use_errno=True), "syncfs", None)
    except OSError:
        return None


class BatchWriter:
    """Write files whole, flushed to disk a batch at a time; use it as a context manager.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> with BatchWriter() as writer:
    ...     for n in range(3):
    ...         writer.write(folder / f"{n}.txt", f"file {n}\\n")
    >>> sorted(p.name for p in folder.iterdir()), (folder / "2.txt").read_text()
    (['0.txt', '1.txt', '2.txt'], 'file 2\\n')
    """

    def __init__(
        self, files: int = BATCH_FILES, size: int = BATCH_BYTES, seconds: float = BATCH_SECONDS
    ) -> None:
        self._files, self._size, self._seconds = files, size, seconds
        self._pending: list[tuple[Path, Path]] = []  # (temporary, target)
        self._bytes = 0
        self._since = 0.0  # when the batch's first file was written

    def write(self, path: str | os.PathLike[str], data: str | bytes) -> None:
        """Write ``data`` to ``path`` (made visible, whole, at the latest when the batch is
        flushed). A folder at ``path`` is an :class:`~terrainkit.errors.OutputError`; a FIFO or
        device is written to as a stream (as :func:`~terrainkit._io.write_atomic` does)."""
        target = Path(path)
        raw = encode_text(data) if isinstance(data, str) else data
        try:
            mode = target.lstat().st_mode
        except OSError:
            mode = None
        if mode is not None and not stat.S_ISREG(mode):
            write_atomic(target, raw)  # its refusals and its streams, one file at a time
            return
        tmp = target.with_name(f".tk-{secrets.token_hex(8)}.tmp")
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            if not self._pending:
                self._since = time.monotonic()
            # pending before it exists: an interruption at any point leaves nothing behind
            self._pending.append((tmp, target))
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            with os.fdopen(fd, "wb") as handle:
                handle.write(raw)
        except OSError as exc:
            raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
        self._bytes += len(raw)
        full = len(self._pending) >= self._files or self._bytes >= self._size
        if full or time.monotonic() - self._since >= self._seconds:
            self.flush()

    def flush(self) -> None:
        """Make every pending file durable, then visible under its name."""
        if not self._pending:
            return
        try:
            _syncfs(self._pending[0][1].parent)
            while self._pending:
                tmp, target = self._pending[0]
                os.replace(tmp, target)
                self._pending.pop(0)
        except OSError as exc:
            target = self._pending[0][1]
            self.discard()
            raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
        self._bytes = 0

    def discard(self) -> None:
        """Remove the pending temporary files (nothing under a final name is touched)."""
        for tmp, _ in self._pending:
            tmp.unlink(missing_ok=True)
        self._pending.clear()
        self._bytes = 0

    def __enter__(self) -> BatchWriter:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        if kind is None:
            self.flush()
        else:
            self.discard()
