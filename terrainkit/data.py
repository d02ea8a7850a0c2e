"""The bundled data by name: the paper's terrains, the studies and the robot, wherever pip put them.

After ``pip install terrainkit`` the data lives inside the package (``terrainkit/_bundled``); in a
source checkout it is the repository's ``data/`` folder. Either way a name finds it::

    >>> from terrainkit import data
    >>> data.path("paper-3").name
    'paper-3.geojson'
    >>> data.path("paper", kind="studies").relative_to(data.root()).as_posix()
    'studies/paper.toml'
    >>> sorted(data.names("robots"))
    ['default']
    >>> data.names("terrains")[:4]  # the paper's three and the reproduction set's 80
    ['paper-1', 'paper-2', 'paper-2-01', 'paper-2-02']

Every command that takes a terrain, study or robot file takes a bundled name instead
(``terrainkit classify paper-3``, ``terrainkit study paper -o out``, ``--robot default``): a
real file of that name wins (:func:`resolve`). The bundled heightmap of paper terrain 3 is a
terrain of its own name (``terrainkit classify paper-3-heights --step-height 2``;
:data:`MORE_SUFFIXES`). ``terrainkit.data`` imports nothing heavy.

The JSON Schemas (draft 2020-12) of every JSON output are bundled too, by name: ``classify``,
``plan``, ``validate``, ``evaluators``, ``generate``, ``report``, ``report-summary``,
``run-record``, ``study``, ``study-summary`` and the input's ``terrain``. Their ``$id`` is
relative (``classify.schema.json``), resolved against where the files are
(``root() / "schema"``): :func:`schema_registry` holds them all, so a ``$ref`` from one to
another resolves offline; :func:`validator` checks a document::

    >>> {"classify", "plan", "run-record", "terrain"} <= set(schema_names())
    True
    >>> validator("validate").is_valid({"files": [], "summary": {}})
    False
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from terrainkit._data import _data_root
from terrainkit.errors import ParameterError

__all__ = [
    "KINDS",
    "MORE_SUFFIXES",
    "listing",
    "names",
    "path",
    "resolve",
    "root",
    "schema",
    "schema_names",
    "schema_registry",
    "validator",
]

#: The kinds of bundled data a name can stand for, and the suffix of their files.
KINDS: dict[str, str] = {"terrains": ".geojson", "studies": ".toml", "robots": ".toml"}
#: A kind's other suffixes: the bundled heightmaps (``paper-3-heights``; docs/heightmaps.md).
MORE_SUFFIXES: dict[str, tuple[str, ...]] = {"terrains": (".asc",)}


def root() -> Path:
    """The folder of the bundled data (``terrainkit/_bundled`` when installed, else ``data/``)."""
    return _data_root()


def _suffixes(kind: str) -> tuple[str, ...]:
    return (KINDS[kind], *MORE_SUFFIXES.get(kind, ()))


def _stem(name: str, kind: str) -> str:
    """``name`` without the suffix of ``kind`` it ends with (unchanged if none)."""
    for suffix in _suffixes(kind):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name


def _files(kind: str) -> dict[str, Path]:
    folder = root() / kind
    files = [file for suffix in _suffixes(kind) for file in folder.rglob(f"*{suffix}")]
    found: dict[str, Path] = {}
    # the folder's own files first, then subfolders (data/terrains/reproduction/paper-2-01...)
    for file in sorted(files, key=lambda p: (len(p.parts), p.as_posix())):
        found.setdefault(_stem(file.name, kind), file)
    return found


def _check_kind(kind: str | None) -> None:
    if kind is not None and kind not in KINDS:
        raise ParameterError(
            f"no bundled kind {kind!r}; the kinds are {', '.join(KINDS)}", parameter="kind"
        )


def names(kind: str | None = None) -> list[str]:
    """The bundled names of ``kind`` (``"terrains"``, ``"studies"``, ``"robots"``), sorted; of
    every kind without one."""
    _check_kind(kind)
    kinds = [kind] if kind is not None else list(KINDS)
    return sorted({name for k in kinds for name in _files(k)})


def listing() -> dict[str, list[str]]:
    """Every bundled name by kind: ``{"terrains": [...], "studies": [...], "robots": [...]}``."""
    return {kind: sorted(_files(kind)) for kind in KINDS}


def path(name: str, kind: str | None = None) -> Path:
    """The file of the bundled ``name`` (``"paper-3"``, ``"paper"``, ``"default"``, the
    heightmap ``"paper-3-heights"``; with or without its suffix), of ``kind`` or of the one
    kind that has it.

    Raises
    ------
    ParameterError
        No bundled data has that name (the line lists what there is), or two kinds have it and
        ``kind`` is not given.
    """
    _check_kind(kind)
    kinds = [kind] if kind is not None else list(KINDS)
    hits = []
    for k in kinds:
        file = _files(k).get(_stem(name, k))
        if file is not None:
            hits.append((k, file))
    if len(hits) == 1:
        return hits[0][1]
    if len(hits) > 1:
        raise ParameterError(
            f"bundled name {name!r} is one of the {' and one of the '.join(k for k, _ in hits)}; "
            "say which with kind=",
            parameter="kind",
        )
    where = kind or "terrains, studies or robots"
    offered = ", ".join(_shown(k) for k in kinds)
    raise ParameterError(
        f"no bundled {where} named {name!r} (bundled: {offered})", parameter="name"
    )


def _shown(kind: str) -> str:
    files = _files(kind)
    every = sorted(files)
    top = [n for n in every if files[n].parent == root() / kind]
    more = len(every) - len(top)
    return f"{kind} {' '.join(top)}" + (f" and {more} more" if more else "")


def resolve(given: str | os.PathLike[str], kind: str) -> str | Path:
    """What a command means by ``given``: the file itself when it exists (or is ``-``, or looks
    like a path: it has a folder part), else the bundled ``kind`` of that name, else ``given``
    unchanged (so that the reader says the file is missing, as before).

    >>> resolve("paper-3", "terrains") == path("paper-3")
    True
    >>> resolve("no/such/file.geojson", "terrains")
    'no/such/file.geojson'
    """
    _check_kind(kind)
    text = os.fspath(given)
    if text == "-" or os.path.lexists(text) or os.sep in text or "/" in text:
        return given
    return _files(kind).get(_stem(text, kind), given)


def schema_names() -> list[str]:
    """The names of the bundled JSON Schemas (``"classify"``, ``"plan"``, ...)."""
    suffix = ".schema.json"
    return sorted(p.name[: -len(suffix)] for p in (root() / "schema").glob(f"*{suffix}"))


def schema(name: str) -> dict[str, Any]:
    """The bundled JSON Schema ``name`` (``"classify"``; the file name works too).

    Raises
    ------
    ParameterError
        No bundled schema of that name.
    """
    stem = name.removesuffix(".json").removesuffix(".schema")
    if stem not in schema_names():
        raise ParameterError(
            f"no bundled schema {name!r} (bundled: {', '.join(schema_names())})", parameter="name"
        )
    text = (root() / "schema" / f"{stem}.schema.json").read_text("utf-8")
    loaded: dict[str, Any] = json.loads(text)
    return loaded


def schema_registry() -> Any:
    """A ``referencing.Registry`` of every bundled schema under its ``$id`` (what
    ``jsonschema`` resolves ``$ref`` s with)."""
    from referencing import Registry, Resource

    resources = [Resource.from_contents(schema(name)) for name in schema_names()]
    return Registry().with_resources((r.id(), r) for r in resources)


def validator(name: str) -> Any:
    """A ``jsonschema`` validator of the bundled schema ``name``, with the registry and the
    format checker (``date-time``)."""
    import jsonschema

    contents = schema(name)
    cls = jsonschema.validators.validator_for(contents)
    return cls(contents, registry=schema_registry(), format_checker=cls.FORMAT_CHECKER)
