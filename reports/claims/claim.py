"""A claim of the paper with its verdict on a study's data, and what every check shares."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, Literal

import pandas as pd

from terrainkit._io import plain_json

__all__ = ["Claim", "Verdict", "by_kind", "cells_by_terrain", "distances_by_m", "join_values"]

#: ``inconclusive``: the verdict differs between replicate studies
#: (:mod:`reports.claims.replicates`).
Verdict = Literal["holds", "does not hold", "not testable", "inconclusive"]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and what this study's data say about it."""

    key: str
    statement: str
    verdict: Verdict
    reason: str
    numbers: Mapping[str, Any] = field(default_factory=dict)
    #: Share of bootstrap resamples of the runs in which the claim holds (None: not resampled).
    #: Kept only for the claims on all runs' cycles (5, 6), where resampling runs is sound.
    support: float | None = None
    resamples: int = 0
    #: In how many replicate studies it holds (:func:`reports.claims.replicates.replicate_counts`;
    #: None: not counted).
    replicates: Mapping[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        # the fields in order, as dataclasses.asdict gives them, without deep-copying the numbers
        # (made JSON-able here anyway; a study of hundreds of terrains has many)
        fields_ = {f.name: getattr(self, f.name) for f in fields(self)}
        return fields_ | {"numbers": plain_json(self.numbers), "how_sure": self.how_sure}

    @property
    def how_sure(self) -> str:
        """How sure, in words: ``holds in 6 of 10 replicate studies`` (with more than one; with
        one, that there are none), and the bootstrap's ``93% of 1000 resamples of each cell's
        runs`` where there is one."""
        parts = []
        n = self.replicates
        if n and n.get("studies", 0) > 1:
            parts.append(f"holds in {n['holds']} of {n['studies']} replicate studies")
        elif n and self.verdict != "not testable":
            parts.append("one study, no replicates (data/studies/replicates.toml has ten)")
        if self.support is not None:
            parts.append(
                f"holds in {_percent(self.support)} of {self.resamples} resamples of each "
                "cell's runs"
            )
        return "; ".join(parts)


def _percent(share: float) -> str:
    value = 100 * share
    if 0 < value < 1:
        return "<1%"
    if 99 < value < 100:
        return ">99%"
    return f"{value:.0f}%"


def join_values(values: Any) -> str:
    """``1, 2, 3``: values as a reason lists them."""
    return ", ".join(str(v) for v in values)


def by_kind(kinds: Mapping[str, str], *wanted: str) -> list[str]:
    """The terrains whose kind is one of ``wanted``, in the order of ``kinds``."""
    return [name for name, kind in kinds.items() if kind in wanted]


def distances_by_m(best: pd.DataFrame, terrain: str) -> dict[int, float]:
    """m -> the best walk's distance on ``terrain``, by increasing m."""
    rows = best[best["terrain"] == terrain].sort_values("m")
    return {int(m): float(d) for m, d in zip(rows["m"], rows["distance"], strict=True)}


def cells_by_terrain(best: pd.DataFrame, *columns: str) -> dict[str, dict[int, tuple[Any, ...]]]:
    """terrain -> m -> the best walk's ``columns`` (by increasing m): what
    :func:`distances_by_m` gives for one terrain, for all of them in one pass."""
    rows = best.sort_values("m", kind="stable")
    found: dict[str, dict[int, tuple[Any, ...]]] = {}
    values = zip(rows["terrain"], rows["m"], *(rows[c] for c in columns), strict=True)
    for terrain, m, *rest in values:
        found.setdefault(terrain, {})[int(m)] = tuple(rest)
    return found
