"""What an OGR source may cost, measured before GDAL reads it (:func:`check_source`).

GDAL opens far more than files: archives (``/vsizip/``, ``/vsitar/``, ``/vsigzip/``), network
addresses (``/vsicurl/``, ``https://``), database connections (``PG:``), VRT files that read
other files, and FIFOs that block for ever. terrainkit reads OGR sources given by strangers, so
before GDAL sees one:

- it must be a local regular file or folder (an archive's member: a local archive); other
  GDAL virtual file systems, connection strings and VRT files are refused;
- its bytes, and an archive's decompressed bytes (a zip's members as its directory gives them,
  a gzip stream counted as it is inflated), are held to the ``input-bytes`` limit, like a
  GeoJSON file; a Shapefile counts with its sidecar files, a folder with everything in it.

The features and vertices of its layers are bounded while reading (:mod:`terrainkit.gis`).
"""

from __future__ import annotations

import gzip
import os
import stat
import zipfile
from pathlib import Path

from terrainkit.limits import LIMITS

__all__ = ["SourceRefused", "check_source", "is_sqlite_view"]

#: The GDAL virtual file systems of local archives, which terrainkit reads with a bound.
ARCHIVES = ("/vsizip/", "/vsitar/", "/vsigzip/")
#: Entries of a folder or an archive looked at before refusing the source as too large.
_MAX_ENTRIES = 100_000
_CHUNK = 1 << 20


class SourceRefused(Exception):
    """A source refused before GDAL opens it; ``code`` is its problem code."""

    def __init__(self, message: str, code: str = "file-unreadable") -> None:
        self.code = code
        super().__init__(message)


def local_stat(path: str, refused: type[SourceRefused] = SourceRefused) -> os.stat_result:
    """``os.stat`` of a local path, or ``refused`` in one line: no such file (``file-missing``),
    or cannot read it."""
    try:
        return os.stat(path)
    except FileNotFoundError:
        raise refused("no such file", "file-missing") from None
    except OSError as exc:
        raise refused(f"cannot read: {exc.strerror or exc}") from None


def check_source(path: str | os.PathLike[str]) -> None:
    """Refuse ``path`` unless it is a local file, folder or archive member within the limits.

    Raises
    ------
    SourceRefused
        ``file-missing``, ``file-unreadable`` (not a regular file or folder, a virtual file
        system or connection other than a local archive, a VRT) or ``file-too-large``.
    """
    text = os.fspath(path)
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if "\x00" in text:
        raise SourceRefused("the path holds a NUL character")
    if text.startswith("/vsi"):
        prefix = text[: text.find("/", 1) + 1]
        if prefix not in ARCHIVES:
            raise SourceRefused(
                f"GDAL's {prefix} is not read: give a local file, folder or archive "
                f"({', '.join(ARCHIVES)})"
            )
        archive = _archive_of(text[len(prefix) :])
        _check_archive(archive, prefix)
        return
    if "://" in text or (":" in text.split("/", 1)[0] and not os.path.exists(text)):
        raise SourceRefused("not a local file: network sources and connections are not read")
    info = local_stat(text)
    if stat.S_ISDIR(info.st_mode):
        _check_size(_folder_bytes(text), "")
        return
    if not stat.S_ISREG(info.st_mode):
        raise SourceRefused("not a regular file (a FIFO, device or socket is not read)")
    if text.lower().endswith(".zip"):
        _check_archive(text, "/vsizip/")
        return
    size = info.st_size
    if text.lower().endswith(".shp"):
        size = _with_sidecars(text)
    _check_size(size, "")
    _refuse_vrt(text)


def is_sqlite_view(path: str | os.PathLike[str], layer: str) -> bool:
    """Whether ``layer`` of an SQLite-based source (GeoPackage, SpatiaLite) is an SQL view,
    whose rows a query computes: GDAL cannot count them without running it."""
    import sqlite3

    text = os.fspath(path)
    if not isinstance(text, str) or text.startswith("/vsi") or not os.path.isfile(text):
        return False
    try:
        with open(text, "rb") as stream:
            if stream.read(16) != b"SQLite format 3\x00":
                return False
        uri = Path(text).resolve().as_uri() + "?mode=ro&immutable=1"
        connection = sqlite3.connect(uri, uri=True)
        try:
            row = connection.execute(
                "SELECT type FROM sqlite_master WHERE lower(name) = lower(?)", (layer,)
            ).fetchone()
        finally:
            connection.close()
    except (OSError, sqlite3.Error):
        return True  # cannot tell: read it as a view, with the features bound
    return row is not None and row[0] != "table"


def _bound() -> int:
    return int(LIMITS["input-bytes"].value())


def _too_large(what: str) -> SourceRefused:
    entry = LIMITS["input-bytes"]
    return SourceRefused(
        f"{what}larger than the limit of {_bound():,} bytes ({entry.name}){entry.how_to_raise()}",
        "file-too-large",
    )


def _check_size(size: int, what: str) -> None:
    if size > _bound():
        raise _too_large(what)


def _archive_of(rest: str) -> str:
    """The local archive file a ``/vsizip/`` path's remainder starts with."""
    parts = rest.split("/")
    for end in range(1, len(parts) + 1):
        candidate = "/".join(parts[:end])
        if candidate and os.path.isfile(candidate):
            return candidate
    raise SourceRefused("no such archive (a local file)", "file-missing")


def _check_archive(archive: str, prefix: str) -> None:
    """The archive's own bytes and its decompressed bytes within ``input-bytes``."""
    info = os.stat(archive)
    if not stat.S_ISREG(info.st_mode):
        raise SourceRefused("the archive is not a regular file")
    _check_size(info.st_size, "the archive is ")
    with open(archive, "rb") as stream:
        head = stream.read(4)
    if prefix == "/vsizip/" or head.startswith(b"PK"):
        try:
            with zipfile.ZipFile(archive) as bundle:
                members = bundle.infolist()
        except (zipfile.BadZipFile, OSError, ValueError) as exc:
            raise SourceRefused(f"not a zip archive GDAL could read ({exc})") from None
        if len(members) > _MAX_ENTRIES:
            raise SourceRefused(f"a zip archive of over {_MAX_ENTRIES:,} members", "file-too-large")
        _check_size(sum(member.file_size for member in members), "decompressed, ")
    elif head.startswith(b"\x1f\x8b"):
        _check_size(_inflated_bytes(archive), "decompressed, ")


def _inflated_bytes(archive: str) -> int:
    """The length of a gzip stream inflated, counted up to one chunk past the limit."""
    total, most = 0, _bound() + 1
    try:
        with gzip.open(archive, "rb") as stream:
            while total < most:
                chunk = stream.read(_CHUNK)
                if not chunk:
                    break
                total += len(chunk)
    except (OSError, EOFError) as exc:
        raise SourceRefused(f"not a gzip stream GDAL could read ({exc})") from None
    return total


def _folder_bytes(folder: str) -> int:
    """The bytes of the regular files under ``folder`` (links not followed), up to the limit."""
    total, entries, bound = 0, 0, _bound()
    for root, dirs, files in os.walk(folder, followlinks=False):
        for name in files:
            entries += 1
            try:
                info = os.lstat(os.path.join(root, name))
            except OSError:
                continue
            if stat.S_ISREG(info.st_mode):
                total += info.st_size
            if total > bound or entries + len(dirs) > _MAX_ENTRIES:
                return max(total, bound + 1)
    return total


def _with_sidecars(shp: str) -> int:
    """A Shapefile's bytes: the ``.shp`` and its ``.dbf``, ``.shx``, ... of the same stem."""
    folder, name = os.path.split(shp)
    stem = os.path.splitext(name)[0].lower()
    total = 0
    with os.scandir(folder or ".") as entries:
        for count, entry in enumerate(entries):
            if count > _MAX_ENTRIES:
                break
            if os.path.splitext(entry.name)[0].lower() == stem and entry.is_file(
                follow_symlinks=False
            ):
                total += entry.stat(follow_symlinks=False).st_size
    return total


def _refuse_vrt(path: str) -> None:
    with open(path, "rb") as stream:
        head = stream.read(1024).lstrip().lower()
    if head.startswith(b"<ogrvrtdatasource") or b"<ogrvrtlayer" in head:
        raise SourceRefused(
            "an OGR VRT file reads other files and sources; give the data itself (ogr2ogr)"
        )
