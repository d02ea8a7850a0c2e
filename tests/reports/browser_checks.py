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


# ---------------------------------------------------------------------------------------------
# Reading on any screen, measured in the page (tests/reports/test_browser_layout.py)

#: Everything measured in one pass over the page at its current width: the page's own sideways
#: scroll; per table its width against its box and the page; every line of text (a client rect
#: of a text node) that lies beyond the screen or beyond the visible part of its scroll box; every
#: word set on more than one line (a cut word); every scroll box (tables' and figures') that
#: overflows; per SVG, the pairs of its labels whose boxes overlap. Text in closed <details> and in
#: the embedded JSON has no boxes and is not counted.
LAYOUT = r"""() => {
  const vw = document.documentElement.clientWidth;
  const section = el => (el.closest('section, footer, header') || {}).id || '';
  const scroller = el => el.parentElement && el.parentElement.closest('.table-scroll, figure.fig');
  const lines = [], cut = [], visibleLines = [];
  const walker = document.createTreeWalker(document.querySelector('main'), NodeFilter.SHOW_TEXT);
  const range = document.createRange();
  for (let node = walker.nextNode(); node; node = walker.nextNode()) {
    if (!node.textContent.trim() || node.parentElement.closest('svg')) continue;
    const box = scroller(node.parentElement);
    const limit = box ? box.getBoundingClientRect() : {left: 0, right: vw};
    const right = Math.min(vw, limit.right), left = Math.max(0, limit.left);
    range.selectNodeContents(node);
    for (const r of range.getClientRects()) {
      if (r.width < 0.5) continue;
      const line = {text: node.textContent.trim().slice(0, 60),
                    section: section(node.parentElement), left: r.left, right: r.right};
      lines.push(line);
      if (r.right > right + 0.5 || r.left < left - 0.5) visibleLines.push(line);
    }
    const text = node.textContent;
    // a word may break after its own hyphen or en dash ("paper-" / "3", "80–" / "95"), as
    // typesetting does (and browsers: both are break opportunities); a word
    // longer than its line (a hash, a path) must break somewhere and is not counted
    const blocks = 'td, th, dd, dt, li, p, pre, div, summary, h1, h2, h3';
    const block = node.parentElement.closest(blocks);
    const width = (block || document.querySelector('main')).clientWidth;
    for (const m of text.matchAll(/[^\s\-\u2013]+[\-\u2013]?/g)) {
      range.setStart(node, m.index);
      range.setEnd(node, m.index + m[0].length);
      const rects = [...range.getClientRects()].filter(r => r.width >= 0.5);
      const tops = new Set(rects.map(r => Math.round(r.top)));
      const natural = rects.reduce((sum, r) => sum + r.width, 0);
      if (tops.size > 1 && natural <= width) {
        cut.push({word: m[0], section: section(node.parentElement)});
      }
    }
  }
  const tables = [...document.querySelectorAll('main table')].map(t => {
    const box = t.closest('.table-scroll') || t.parentElement;
    const r = t.getBoundingClientRect();
    return {id: t.id, section: section(t), width: r.width, box: box.clientWidth,
            right: r.right, cards: !!t.closest('.cards')};
  });
  const boxes = [...document.querySelectorAll('.table-scroll, figure.fig')].map((b, i) => ({
    index: i, id: (b.querySelector('[id]') || {}).id || b.dataset.figure || '',
    section: section(b), overflows: b.scrollWidth > b.clientWidth + 1,
    scroll: b.scrollWidth, client: b.clientWidth}));
  const overlaps = [];
  for (const svg of document.querySelectorAll('figure.fig svg')) {
    const labels = [...svg.querySelectorAll('text')].filter(t => t.textContent.trim())
      .map(t => ({text: t.textContent.trim(), r: t.getBoundingClientRect()}));
    for (let i = 0; i < labels.length; i++) {
      for (let j = i + 1; j < labels.length; j++) {
        const a = labels[i].r, b = labels[j].r;
        const w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
        const h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
        if (w > 0.5 && h > 0.5) overlaps.push({figure: svg.closest('figure').dataset.figure,
          section: section(svg), a: labels[i].text, b: labels[j].text, w, h});
      }
    }
  }
  return {vw, scroll: document.scrollingElement.scrollWidth, lines: lines.length,
          offscreen: visibleLines, cut, tables, boxes, overlaps};
}"""

#: The legends of the figures: each entry's box, with the figure scrolled to its left edge (the
#: HTML legends under the maps and walks, and matplotlib's legends inside Fig. 4's and the
#: complexity figure's SVG).
LEGENDS = r"""() => {
  const out = [];
  for (const fig of document.querySelectorAll('figure.fig')) {
    fig.scrollLeft = 0;
    const entries = [...fig.querySelectorAll('ul.legend li'),
                     ...fig.querySelectorAll('svg g[id$="legend_1"] text')];
    for (const e of entries) {
      const r = e.getBoundingClientRect();
      out.push({figure: fig.dataset.figure, text: e.textContent.trim(), left: r.left,
                right: r.right, width: r.width});
    }
  }
  return out;
}"""


def cue_pixels(page: Any, index: int) -> int:
    """How many pixels of the "scroll →" cue's colour (#0969da, within a tolerance) the top-right
    corner of scroll box ``index`` (as in :data:`LAYOUT`'s ``boxes``) shows on screen."""
    import io

    import numpy as np
    from PIL import Image

    box = page.locator(".table-scroll, figure.fig").nth(index)
    box.evaluate("b => b.scrollIntoView({block: 'start'})")
    bounds = box.bounding_box()
    clip = {
        "x": bounds["x"] + bounds["width"] - 80,
        "y": bounds["y"],
        "width": 80,
        "height": 18,
    }
    pixels = np.asarray(Image.open(io.BytesIO(page.screenshot(clip=clip))).convert("RGB"))
    near = np.abs(pixels.astype(int) - (0x09, 0x69, 0xDA)).max(axis=2) < 40
    return int(near.sum())
