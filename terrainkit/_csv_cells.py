"""CSV that a spreadsheet cannot execute (OWASP's CSV-injection guidance), and that reads back.

A text cell that starts with ``=``, ``+``, ``-``, ``@``, a tab or a carriage return is a formula to
Excel, LibreOffice and Google Sheets. Such cells are written with a leading apostrophe, which
spreadsheets show as text; cells that already start with an apostrophe get one more, so that
:func:`restore` undoes :func:`neutralise` exactly. Numbers (``-3.5``, ``+1e3``) are left alone:
they stay numbers in every reader.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pandas is imported by the frame functions only: classify's CSV needs none
    import pandas as pd

__all__ = ["neutralise", "neutralise_frame", "restore", "restore_frame"]

_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")
_QUOTE = "'"
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|nan)", re.IGNORECASE)


def neutralise(cell: str) -> str:
    """``cell`` as a spreadsheet shows it as text, never as a formula.

    Examples
    --------
    >>> neutralise('=HYPERLINK("http://x")')
    '\\'=HYPERLINK("http://x")'
    >>> neutralise("-12.5"), neutralise("rock-1"), neutralise("'quoted")
    ('-12.5', 'rock-1', "''quoted")
    """
    if cell.startswith(_QUOTE) or (cell.startswith(_FORMULA_START) and not _NUMBER.fullmatch(cell)):
        return _QUOTE + cell
    return cell


def restore(cell: str) -> str:
    """The cell :func:`neutralise` was given.

    Examples
    --------
    >>> restore(neutralise("=1+2")), restore(neutralise("'quoted"))
    ('=1+2', "'quoted")
    """
    return cell[1:] if cell.startswith(_QUOTE) else cell


def _text_columns(frame: pd.DataFrame) -> list[Any]:
    import pandas as pd

    return [c for c in frame.columns if not pd.api.types.is_numeric_dtype(frame[c].dtype)]


def neutralise_frame(frame: pd.DataFrame) -> pd.DataFrame:
    """A copy of ``frame`` with every text cell neutralised (numeric columns untouched)."""
    out = frame.copy()
    for column in _text_columns(out):
        out[column] = out[column].map(lambda v: neutralise(v) if isinstance(v, str) else v)
    return out


def restore_frame(frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` (read from a neutralised CSV) with every text cell restored, in place."""
    for column in _text_columns(frame):
        frame[column] = frame[column].map(lambda v: restore(v) if isinstance(v, str) else v)
    return frame
