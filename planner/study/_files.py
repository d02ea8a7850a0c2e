"""A study folder's files as data from strangers: read, written and removed without following a
link, read through the core's bounded JSON layer, written as RFC 8259.

A study folder may come from anyone (``docs/security.md``, "A study folder from a stranger").
Every file of it is reached from the folder named on the command line one component at a time
(``os.open`` with ``dir_fd`` and ``O_NOFOLLOW``), so a ``terrains/`` or ``runs/`` that is a
symbolic link, or a file that is one, is refused in one line and never followed: nothing
outside the folder is read, written or removed through it (the folder itself may be a link:
the user named it). Only regular files are read (a FIFO, a device, ``/dev/zero`` linked in are
refused before a byte is read), and a file larger than the ``input-bytes`` limit
(:mod:`terrainkit.limits`) is refused by its size before reading (a sparse 20 GB file costs
one ``fstat``).

:func:`read_bytes` reads one file so; :func:`load_json` decodes it with :mod:`terrainkit._json`
(UTF-8 only; ``NaN``/``Infinity`` refused, as the terrain reader refuses them);
:func:`write_file` writes atomically (a temporary file renamed over the target, in the same
folder, never through a link); :func:`remove_file` removes a regular file only when its bytes
are what the caller expects (a content hash, or a check of what the study writes).
:func:`dumps` writes a non-finite number as null, never as ``NaN``.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import secrets
import stat
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from terrainkit._io import encode_text, plain_json
from terrainkit._json import NOT_JSON, decode_text, parse_json
from terrainkit.errors import OutputError, StudyConfigError
from terrainkit.limits import LIMITS

__all__ = [
    "FolderRefused",
    "decode_json",
    "dumps",
    "dumps_plain",
    "entry_kind",
    "holds",
    "json_or_none",
    "list_folder",
    "load_json",
    "read_bytes",
    "read_json",
    "remove_file",
    "remove_folder",
    "sha256",
    "write_file",
]

_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_DIRECTORY = getattr(os, "O_DIRECTORY", 0)
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)
_CLOEXEC = getattr(os, "O_CLOEXEC", 0)


class FolderRefused(StudyConfigError):
    """A file or folder of a study folder that is not what a study keeps there (a link, a
    special file, one too large): the message names it and says what it is."""


def sha256(data: bytes) -> str:
    """The hex SHA-256 of ``data`` (what ``study.json`` records of the files a study wrote)."""
    return hashlib.sha256(data).hexdigest()


def _parts(relative: str) -> list[str]:
    parts = [p for p in relative.split("/") if p not in ("", ".")]
    if not parts or ".." in parts or any("\0" in p for p in parts):
        raise FolderRefused(f"{relative!r}: not a path inside a study folder")
    return parts


def _kind(mode: int) -> str:
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a regular file" if stat.S_ISREG(mode) else "a special file"


def _refuse_entry(path: Path, mode: int, wanted: str) -> FolderRefused:
    return FolderRefused(
        f"{path}: not {wanted}: it is {_kind(mode)}; a study folder holds regular files only "
        "and is read without following links (remove it, or use another folder)"
    )


@contextlib.contextmanager
def _folder_fd(out: Path, parts: list[str], *, create: bool = False) -> Iterator[int]:
    """A file descriptor of the folder ``out/parts...``, each part opened without following a
    link (``out`` itself is followed: the user named it). Missing folders are made when
    ``create``; else :class:`FileNotFoundError`."""
    fd = os.open(out, os.O_RDONLY | _DIRECTORY | _CLOEXEC)
    try:
        here = out
        for part in parts:
            here = here / part
            try:
                child = os.open(part, os.O_RDONLY | _DIRECTORY | _NOFOLLOW | _CLOEXEC, dir_fd=fd)
            except FileNotFoundError:
                if not create:
                    raise
                os.mkdir(part, 0o777, dir_fd=fd)
                child = os.open(part, os.O_RDONLY | _DIRECTORY | _NOFOLLOW | _CLOEXEC, dir_fd=fd)
            except OSError as exc:
                if exc.errno not in (errno.ELOOP, errno.ENOTDIR):
                    raise
                mode = os.stat(part, dir_fd=fd, follow_symlinks=False).st_mode
                raise _refuse_entry(here, mode, "a folder a study writes") from None
            os.close(fd)
            fd = child
        yield fd
    finally:
        os.close(fd)


def entry_kind(out: str | Path, relative: str) -> str | None:
    """What ``out/relative`` is (``"a regular file"``, ``"a folder"``, ``"a symbolic link"``,
    ...), reached without following a link; None when it is missing.

    Raises
    ------
    FolderRefused
        A folder on the way is a link or not a folder.
    """
    out, parts = Path(out), _parts(relative)
    try:
        with _folder_fd(out, parts[:-1]) as fd:
            return _kind(os.stat(parts[-1], dir_fd=fd, follow_symlinks=False).st_mode)
    except FileNotFoundError:
        return None
    except NotADirectoryError:
        return None


def _bound() -> int:
    return int(LIMITS["input-bytes"].value())


def _too_large(path: Path, size: int) -> FolderRefused:
    entry = LIMITS["input-bytes"]
    return FolderRefused(
        f"{path}: larger than the limit of {_bound():,} bytes ({entry.name}; it holds "
        f"{size:,}){entry.how_to_raise()}"
    )


def _read_fd(fd: int, path: Path) -> bytes:
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        raise _refuse_entry(path, info.st_mode, "a file a study writes")
    bound = _bound()
    if info.st_size > bound:  # refused by its size, before a byte is read (a sparse file too)
        raise _too_large(path, info.st_size)
    chunks, total = [], 0
    while total <= bound:
        chunk = os.read(fd, min(1 << 20, bound + 1 - total))
        if not chunk:
            break
        chunks.append(chunk)
        total += len(chunk)
    if total > bound:  # it grew while read
        raise _too_large(path, total)
    return b"".join(chunks)


def _open_file(fd: int, name: str, path: Path) -> int:
    try:
        return os.open(name, os.O_RDONLY | _NOFOLLOW | _NONBLOCK | _CLOEXEC, dir_fd=fd)
    except OSError as exc:
        if exc.errno != errno.ELOOP:
            raise
        raise _refuse_entry(path, stat.S_IFLNK, "a file a study writes") from None


def read_bytes(out: str | Path, relative: str) -> bytes:
    """The bytes of the regular file ``out/relative``, reached without following a link, at
    most the ``input-bytes`` limit (refused by size before reading).

    Raises
    ------
    FolderRefused
        The file, or a folder on the way, is a link or not what a study keeps there, or it is
        over the limit; one line naming it.
    OSError
        The file is missing or cannot be read.
    """
    out, parts = Path(out), _parts(relative)
    path = out.joinpath(*parts)
    with _folder_fd(out, parts[:-1]) as folder:
        fd = _open_file(folder, parts[-1], path)
        try:
            return _read_fd(fd, path)
        finally:
            os.close(fd)


def holds(out: str | Path, relative: str, data: bytes) -> bool:
    """Whether the regular file ``out/relative`` (reached without following a link) holds
    exactly ``data``: compared by size first, so a sparse giant is told apart by one
    ``fstat``."""
    out, parts = Path(out), _parts(relative)
    try:
        with _folder_fd(out, parts[:-1]) as folder:
            fd = _open_file(folder, parts[-1], out.joinpath(*parts))
            try:
                info = os.fstat(fd)
                if not stat.S_ISREG(info.st_mode) or info.st_size != len(data):
                    return False
                return _read_fd(fd, out.joinpath(*parts)) == data
            finally:
                os.close(fd)
    except (OSError, FolderRefused):
        return False


def list_folder(out: str | Path, relative: str) -> list[str]:
    """The names in the folder ``out/relative`` (sorted), reached without following a link;
    empty when it is missing.

    Raises
    ------
    FolderRefused
        It, or a folder on the way, is a link or not a folder.
    """
    out = Path(out)
    parts = [] if relative in ("", ".") else _parts(relative)
    try:
        with _folder_fd(out, parts) as fd:
            return sorted(os.listdir(fd))
    except FileNotFoundError:
        return []


def write_file(out: str | Path, relative: str, data: str | bytes) -> Path:
    """Write ``out/relative`` atomically, never through a link: a temporary file made in the
    target's folder (reached without following links, made when missing) is renamed over it.

    Raises
    ------
    FolderRefused
        The target or a folder on the way is a link, a folder or a special file.
    OutputError
        The write fails (the message names the path).
    """
    out, parts = Path(out), _parts(relative)
    path = out.joinpath(*parts)
    raw = encode_text(data) if isinstance(data, str) else data
    try:
        with _folder_fd(out, parts[:-1], create=True) as fd:
            name = parts[-1]
            with contextlib.suppress(FileNotFoundError):
                mode = os.stat(name, dir_fd=fd, follow_symlinks=False).st_mode
                if not stat.S_ISREG(mode):
                    raise _refuse_entry(path, mode, "a file a study writes")
            tmp = f".tk-{secrets.token_hex(8)}.tmp"
            handle = os.open(
                tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | _CLOEXEC, 0o666, dir_fd=fd
            )
            try:
                with os.fdopen(handle, "wb") as stream:
                    stream.write(raw)
                    stream.flush()
                    os.fsync(stream.fileno())
                os.replace(tmp, name, src_dir_fd=fd, dst_dir_fd=fd)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.unlink(tmp, dir_fd=fd)
                raise
    except FolderRefused:
        raise
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    return path


def remove_file(
    out: str | Path, relative: str, expected: str | Callable[[bytes], bool] | None = None
) -> bool:
    """Remove the regular file ``out/relative`` when its bytes are what ``expected`` says (a
    hex SHA-256, or a check of the bytes; None: any regular file, for the study's own
    temporary files). Nothing is followed: a link in the way (the file, or a folder on the
    way) is left alone, and the name removed is the entry of the folder just checked
    (``unlinkat``), so nothing outside the folder can be removed. True when it was removed.
    """
    out = Path(out)
    try:
        parts = _parts(relative)
        path = out.joinpath(*parts)
        with _folder_fd(out, parts[:-1]) as folder:
            name = parts[-1]
            try:
                fd = os.open(name, os.O_RDONLY | _NOFOLLOW | _NONBLOCK | _CLOEXEC, dir_fd=folder)
            except OSError:
                return False
            try:
                info = os.fstat(fd)
                if not stat.S_ISREG(info.st_mode):
                    return False
                if expected is not None:
                    data = _read_fd(fd, path)
                    ok = sha256(data) == expected if isinstance(expected, str) else expected(data)
                    if not ok:
                        return False
            finally:
                os.close(fd)
            now = os.stat(name, dir_fd=folder, follow_symlinks=False)
            if (now.st_ino, now.st_dev) != (info.st_ino, info.st_dev):
                return False  # replaced since it was checked
            os.unlink(name, dir_fd=folder)
            return True
    except (OSError, FolderRefused):
        return False


def remove_folder(out: str | Path, relative: str) -> None:
    """Remove the folder ``out/relative`` when it is empty (never through a link)."""
    out, parts = Path(out), _parts(relative)
    with contextlib.suppress(OSError, FolderRefused), _folder_fd(out, parts[:-1]) as fd:
        mode = os.stat(parts[-1], dir_fd=fd, follow_symlinks=False).st_mode
        if stat.S_ISDIR(mode):
            os.rmdir(parts[-1], dir_fd=fd)


def load_json(out: str | Path, relative: str) -> tuple[Any, str | None]:
    """``out/relative`` read by :func:`read_bytes` and the core's JSON layer: ``(value,
    None)``, or ``(None, why)`` in a few words when it is not plain RFC 8259 JSON (too large,
    a link or a special file, not UTF-8, not JSON, ``NaN``/``Infinity``) or cannot be read."""
    try:
        raw = read_bytes(out, relative)
    except FolderRefused as exc:
        return None, str(exc).split(": ", 1)[-1]
    except OSError as exc:
        return None, f"cannot read: {exc.strerror or exc}"
    return decode_json(raw)


def decode_json(raw: bytes) -> tuple[Any, str | None]:
    """Bytes of a study folder's JSON file decoded as :func:`load_json` does."""
    problems, text = decode_text(raw)
    if not problems:
        value = _plain(text)
        if value is not NOT_JSON:
            return value, None
        value, problems = parse_json(text)  # the core's verdict (and its words)
        if value is not NOT_JSON and not any(p.severity == "error" for p in problems):
            return value, None
    first = next((p for p in problems if p.severity == "error"), problems[0])
    return None, f"not JSON ({first.message})"


class _NotPlain(Exception):
    pass


def _refuse(name: str) -> float:
    raise _NotPlain(name)


def _plain(text: str) -> Any:
    """The value of ``text`` when the core's :func:`~terrainkit._json.parse_json` would take it
    without an error, else ``NOT_JSON`` (the core then decides and words it). The shortcut a
    folder of thousands of run files needs: no ``NaN``/``Infinity`` (refused here), no ``\\u``
    escape (a lone surrogate is the core's to judge), nothing the C scanner refuses; repeated
    keys, which the core only warns of, keep the last value as there."""
    if "\\u" in text:
        return NOT_JSON
    try:
        return json.loads(text, parse_constant=_refuse)
    except (_NotPlain, ValueError, RecursionError):
        return NOT_JSON


def read_json(out: str | Path, relative: str) -> Any:
    """:func:`load_json`, raising its one line.

    Raises
    ------
    StudyConfigError
        ``path: why`` (the file is not plain JSON, is a link or special file, or cannot be
        read).
    """
    value, wrong = load_json(out, relative)
    if wrong is not None:
        raise StudyConfigError(f"{Path(out).joinpath(*_parts(relative))}: {wrong}")
    return value


def dumps(value: Any, **options: Any) -> str:
    """RFC 8259 JSON (a non-finite number is null, never NaN or Infinity), one line ending."""
    return dumps_plain(value, **options)[0]


def dumps_plain(value: Any, **options: Any) -> tuple[str, bool]:
    """:func:`dumps` of ``value``, and whether ``value`` was plain JSON data as it stood.

    A run's record is plain JSON data already (the worker builds it of Python numbers and
    strings): json's C encoder writes it as it stands, the same text that walking it through
    plain_json first gives, at a fraction of the cost.
    """
    try:
        return json.dumps(value, allow_nan=False, **options) + "\n", True
    except (TypeError, ValueError):  # NumPy scalars, pandas' NA, non-finite numbers
        return json.dumps(plain_json(value), allow_nan=False, **options) + "\n", False


def json_or_none(out: str | Path, relative: str) -> Any:
    """:func:`load_json`'s value, None when the file is not plain JSON."""
    return load_json(out, relative)[0]
