"""What the report's browser tests share: headless Chromium (Debian's, through playwright's sync
API; never a browser download), one page opened at a width with its console and page errors
collected, and the scripts several tests evaluate."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
#: Smallest figure text (rendered px): on a desktop, and on a phone (where a figure shrinks to at
#: most reports.maps.MIN_SCALE of its natural size and then scrolls in its own box).
MIN_TEXT_PX = {1400: 10.0, 390: 8.0}
# The rendered size of every text in the figures: its font size times the scale of its
# coordinate system on the screen (viewBox, transforms and CSS all included).
FIGURE_TEXT = """() => [...document.querySelectorAll('figure.fig svg text')]
  .filter(t => t.textContent.trim())
  .map(t => {
    const m = t.getScreenCTM();
    const size = parseFloat(getComputedStyle(t).fontSize);
    return {text: t.textContent, px: size * Math.hypot(m.a, m.b),
            figure: t.closest('figure').dataset.figure};
  })"""
OVERFLOW = """() => ({scroll: document.scrollingElement.scrollWidth, inner: window.innerWidth})"""


def chromium() -> tuple[Any, str]:
    """playwright's ``sync_playwright`` and the Chromium to drive, or a skip when there is none
    and this is not CI (where the browser test must run)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    executable = CHROMIUM if Path(CHROMIUM).exists() else shutil.which("chromium")
    if sync_playwright is None or executable is None:
        if os.environ.get("CI"):
            pytest.fail("CI must run the browser test: playwright and /usr/bin/chromium are needed")
        pytest.skip("no headless Chromium here (install the Debian package chromium)")
    return sync_playwright, executable


def open_page(browser: Any, url: str, width: int, height: int = 900) -> tuple[Any, list, list]:
    """A page at ``width`` px showing ``url``, with the console errors and warnings, page errors
    and dialogs it raised (``problems``) and every URL it requested."""
    problems: list[str] = []
    requests: list[str] = []
    page = browser.new_page(viewport={"width": width, "height": height})
    page.on(
        "console",
        lambda m: (
            problems.append(f"console {m.type}: {m.text}")
            if m.type in ("error", "warning")
            else None
        ),
    )
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("dialog", lambda d: problems.append(f"dialog: {d.message}"))
    page.on("request", lambda r: requests.append(r.url))
    page.goto(url, wait_until="load")
    return page, problems, requests
