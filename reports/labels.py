"""Labels that do not collide: where the maps and walk strips put their numbers and ids.

The SVG figures of :mod:`reports.maps` are written without a browser, so a label's box is
estimated from its text: DejaVu Sans advance widths (the font Chromium, Firefox and matplotlib
fall back to for ``system-ui, sans-serif`` on Linux; wider than most other system fonts) times the
font size, and the font's ascent and descent above and below the baseline. :class:`Placer` keeps
the boxes already drawn (labels, and marks a label must not cover) and gives each new label the
first of its candidate positions whose box is free.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

__all__ = ["Box", "Placer", "text_box", "text_width"]

#: Advance widths in em (DejaVu Sans); other characters count as ``_WIDE``.
_WIDTHS = {
    **dict.fromkeys("0123456789", 0.637),
    **dict.fromkeys(" ,.:;", 0.318),
    **dict.fromkeys("-()", 0.39),
    **dict.fromkeys("ijlt", 0.32),
    **dict.fromkeys("mwMW", 0.95),
}
_WIDE = 0.72
#: Ascent and descent in em (DejaVu Sans: 0.928 and 0.236).
ASCENT, DESCENT = 0.93, 0.24


@dataclass(frozen=True)
class Box:
    """An axis-aligned box in SVG user units (y down)."""

    x0: float
    y0: float
    x1: float
    y1: float

    def overlap(self, other: Box) -> float:
        """The area this box shares with ``other`` (0 when they only touch)."""
        w = min(self.x1, other.x1) - max(self.x0, other.x0)
        h = min(self.y1, other.y1) - max(self.y0, other.y0)
        return w * h if w > 0 and h > 0 else 0.0


def text_width(text: str, size: float, bold: bool = False) -> float:
    """The estimated advance width of ``text`` at font size ``size`` (px)."""
    width = sum(_WIDTHS.get(c, 0.6 if c.islower() else _WIDE) for c in text) * size
    return width * (1.08 if bold else 1.0)


def text_box(
    text: str, x: float, y: float, size: float, anchor: str = "middle", bold: bool = False
) -> Box:
    """The box of ``text`` drawn at ``(x, y)`` (``y`` the baseline) with ``text-anchor``."""
    width = text_width(text, size, bold)
    left = {"start": x, "middle": x - width / 2, "end": x - width}[anchor]
    return Box(left, y - ASCENT * size, left + width, y + DESCENT * size)


@dataclass
class Placer:
    """The boxes drawn so far in one SVG; :meth:`place` finds a free spot for the next label."""

    size: float
    pad: float = 1.0
    boxes: list[Box] = field(default_factory=list)

    def block(self, box: Box) -> None:
        """Keep labels off ``box`` (a mark, or a label placed by other means)."""
        self.boxes.append(box)

    def free(self, box: Box) -> bool:
        """Whether ``box``, grown by the padding, touches no box drawn so far."""
        x0, y0 = box.x0 - self.pad, box.y0 - self.pad
        x1, y1 = box.x1 + self.pad, box.y1 + self.pad
        # Box.overlap(b) > 0, inlined: a strip's hundreds of labels check every box drawn
        return not any(b.x0 < x1 and x0 < b.x1 and b.y0 < y1 and y0 < b.y1 for b in self.boxes)

    def place(
        self,
        text: str,
        candidates: Sequence[tuple[float, float]],
        anchor: str = "middle",
        bold: bool = False,
    ) -> tuple[float, float] | None:
        """The first of ``candidates`` (``(x, baseline y)``) where ``text`` is free, which is then
        kept as drawn; None when every one is taken (the caller decides what to do)."""
        for x, y in candidates:
            box = text_box(text, x, y, self.size, anchor, bold)
            if self.free(box):
                self.boxes.append(box)
                return x, y
        return None
