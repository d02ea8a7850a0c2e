"""Atomic output: write to a temporary file beside the target, then rename over it."""

from __future__ import annotations

import os
import secrets
import tomllib
from pathlib import Path
from typing import Any

from terrainkit.errors import TerrainkitError

__all__ = ["read_toml", "write_atomic"]


def read_toml(
    path: str | os.PathLike[str], error: type[TerrainkitError], what: str
) -> dict[str, Any]:
    """Read a UTF-8 TOML file; every way it can fail is an ``error`` naming the file.

    ``what`` names the kind of file in messages (``"robot file"``, ``"study file"``).
    """
    source = Path(path)
    try:
        return tomllib.loads(source.read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise error(f"{source}: no such file") from None
    except IsADirectoryError:
        raise error(f"{source}: is a directory, not a {what}") from None
    except OSError as exc:
        raise error(f"{source}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise error(f"{source}: not UTF-8 text ({exc.reason})") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{source}: not valid TOML ({exc})") from None


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write ``data`` to ``path`` so that readers see the old file or the whole new one.

    The file gets the usual permissions (0666 less the umask), as with ``open(path, "w")``.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(raw)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
