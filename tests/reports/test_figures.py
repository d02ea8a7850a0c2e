"""The report's pictures: terrain maps, walks over them, gait panels, their sizing, and the
embedded data — checked against hand-computed geometry."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest

from reports.analysis import gait
from reports.feet import RecordedWalks, Walk
from reports.figures import gait_figure
from reports.maps import MIN_SCALE, size_style, terrain_map
from reports.page import embedded_json
from reports.walks import walk_strip

ROBOT = {"max_step": 12.0, "max_crossing": 24.0, "inner": 20.0, "outer": 50.0}
ROBOT["centers"] = [40.0, 0.0, -40.0]


def _document(heading: float, ident: str = "rock-1") -> dict:
    square = [[60.0, 25.0], [70.0, 25.0], [70.0, 35.0], [60.0, 35.0], [60.0, 25.0]]
    return {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "id": ident,
                "properties": {
                    "kind": "obstacle",
                    "records": [{"side": "left", "class": "small", "ids": [ident]}],
                },
                "geometry": {"type": "Polygon", "coordinates": [square]},
            },
            {
                "type": "Feature",
                "properties": {"kind": "start", "heading": heading},
                "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
            },
        ],
    }


def _points(polygon: str) -> list[tuple[float, float]]:
    return [tuple(map(float, p.split(","))) for p in polygon.split()]


def _workspaces(svg: str) -> list[list[tuple[float, float]]]:
    return [
        _points(p)
        for p in re.findall(r'<polygon points="([^"]+)" fill="none"[^>]*stroke-dasharray', svg)
    ]


@pytest.mark.parametrize(("heading", "along_x"), [(0.0, True), (90.0, False)])
def test_terrain_map_draws_the_start_workspaces_turned_with_the_heading(heading, along_x) -> None:
    svg = str(terrain_map("t", _document(heading), ROBOT))
    spaces = _workspaces(svg)
    assert len(spaces) == 6  # one per leg
    for corners in spaces:
        xs, ys = [x for x, _ in corners], [y for _, y in corners]
        width, height = max(xs) - min(xs), max(ys) - min(ys)
        # 12 mm along the heading (max_step) by 30 mm across it (outer - inner)
        ratio = width / height if along_x else height / width
        assert ratio == pytest.approx(12 / 30, rel=0.02)
    for leg in ("L1", "L2", "L3", "R1", "R2", "R3"):
        assert f">{leg}</text>" in svg
    # heading 0: L1's workspace (u 34..46 ahead, v 20..50 to the left) lies right of and above R3's
    centre = {
        leg: (sum(x for x, _ in c) / 4, sum(y for _, y in c) / 4)
        for leg, c in zip(("R1", "L1", "R2", "L2", "R3", "L3"), spaces, strict=True)
    }
    if along_x:
        assert centre["L1"][0] > centre["R3"][0] and centre["L1"][1] < centre["R1"][1]
    else:  # heading 90: ahead is up the page (smaller y), left is to the left (smaller x)
        assert centre["L1"][1] < centre["R3"][1] and centre["L1"][0] < centre["R1"][0]


def test_terrain_map_names_and_escapes_obstacle_ids() -> None:
    svg = str(terrain_map("t", _document(0.0, '<script>alert("x")</script>'), ROBOT))
    ids = re.findall(r'<text class="obstacle-id"[^>]*>([^<]*)</text>', svg)
    assert ids == ["&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt;"]
    assert "<script" not in svg
    assert 'fill="#9ecae1"' in svg  # small, left


def test_walk_strip_draws_every_foothold_and_trunk_position() -> None:
    # three tripod actions from the default start (R1, L1, R2, L2, R3, L3), by hand: each
    # swing lands 12 or 24 mm ahead; the trunk advances 0, 12, 12 mm
    walk = Walk(
        trunk=(0.0, 0.0, 12.0, 24.0),
        feet=(
            (34.0, 34.0, -6.0, -6.0, -46.0, -46.0),
            (46.0, 34.0, -6.0, 6.0, -34.0, -46.0),
            (46.0, 58.0, 18.0, 6.0, -34.0, -22.0),
            (70.0, 58.0, 18.0, 30.0, -10.0, -22.0),
        ),
        swung=((), ("R1", "L2", "R3"), ("L1", "R2", "L3"), ("R1", "L2", "R3")),
    )
    svg = str(walk_strip("m = 3", _document(0.0), ROBOT, walk, (-60.0, 100.0)))
    # distinct footholds per leg: R1 3, L1 2, R2 2, L2 3, R3 3, L3 2
    circles = re.findall(r'<circle class="foothold" cx="([0-9.]+)"', svg)
    assert len(circles) == 15
    left, scale = 16.0, 3.0  # the strip's margin and px per mm
    assert f"{left + (70 + 60) * scale:.1f}" in circles  # R1's last landing at u = 70
    trunk = re.findall(r'<rect class="trunk" x="([0-9.]+)"[^>]*/><text[^>]*>([^<]*)</text>', svg)
    assert [label for _, label in trunk] == ["0, 1", "2", "3"]  # action 1 did not move it
    assert [float(x) + 3 for x, _ in trunk] == pytest.approx(
        [left + (u + 60) * scale for u in (0, 12, 24)]
    )
    assert len(_workspaces(svg)) == 6  # at the end of the walk


def test_recorded_walks_end_where_the_study_says(real_out: Path) -> None:
    results = pd.read_csv(real_out / "results.csv", keep_default_na=False)
    # one learner run per (terrain, m): the walks are keyed by the cell
    rows = results[results.evaluator == "qlearning"].groupby(["terrain", "m"]).head(1)
    cells = [(r.terrain, r.evaluator, int(r.m), int(r.run)) for r in rows.itertuples()]
    walks, problems = RecordedWalks(real_out).walks(cells)
    assert problems == {}
    assert set(walks) == {(name, m) for name, _, m, _ in cells}
    for r in rows.itertuples():
        walk = walks[r.terrain, int(r.m)]
        assert len(walk.trunk) == len(walk.feet) == len(r.actions.split(",")) + 1
        assert walk.trunk[0] == 0 and walk.trunk[-1] == pytest.approx(float(r.distance))


def test_gait_panels_have_axes_legs_and_no_unexplained_marks() -> None:
    actions = "R1+L2+R3,L1+R2+L3,R1+L2+R3,L1+R2+L3"
    html = str(gait_figure("flat", [(4, gait(actions), 48.0)]))
    panels = re.findall(r"<svg.*?</svg>", html, re.S)
    assert len(panels) == 1
    texts = re.findall(r"<text[^>]*>([^<]*)</text>", panels[0])
    assert {"action number", "legs", "L1", "L2", "L3", "R1", "R2", "R3"} <= set(texts)
    assert [t for t in texts if t.isdigit()] == ["1", "2", "3", "4"]
    assert "<line" not in panels[0]  # the old red centre line is gone
    fills = re.findall(r'<rect [^>]*fill="(#[0-9a-f]+)"', panels[0])
    assert len(fills) == 6 * 4
    # rows L1, L2, L3, R1, R2, R3; L1 swings (white) in actions 2 and 4 only
    assert fills[:4] == ["#222222", "#ffffff", "#222222", "#ffffff"]
    assert fills[12:16] == ["#ffffff", "#222222", "#ffffff", "#222222"]  # R1: 1 and 3


def test_size_style_scales_down_to_the_minimum_then_scrolls() -> None:
    style = dict(item.split(":") for item in size_style(500).split(";"))
    assert style == {
        "width": "500px",
        "max-width": "100%",
        "min-width": f"{500 * MIN_SCALE:.0f}px",
        "height": "auto",
    }


def test_embedded_json_cannot_break_out_and_reads_back() -> None:
    numbers = {"name": "</script><script>alert(1)</script>", "x": "<!-- a & b -->", "u": "\u2028"}
    text = str(embedded_json(numbers))
    assert "<" not in text and ">" not in text and "&" not in text
    assert json.loads(text) == numbers


def test_figures_are_cropped_as_savefig_crops_them() -> None:
    """One draw, cropped by viewBox, gives the size savefig(bbox_inches="tight") gives."""
    import io

    import matplotlib
    import numpy as np
    from matplotlib.figure import Figure

    from reports.figures import _STYLE, _tight_svg

    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=(4.0, 3.0))
        ax = fig.subplots()
        ax.plot(np.arange(5), np.arange(5) ** 2, label="a long legend label outside the axes")
        ax.set_title("title")
        ax.set_ylabel("cycles to reach the maximum")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
        buffer = io.StringIO()
        fig.savefig(buffer, format="svg", bbox_inches="tight", metadata={"Date": None})
        mine = _tight_svg(fig)

    def size_of(svg: str) -> tuple[float, float]:
        root = re.search(r"<svg[^>]*>", svg).group(0)
        w = float(re.search(r'\swidth="([0-9.]+)pt"', root).group(1))
        h = float(re.search(r'\sheight="([0-9.]+)pt"', root).group(1))
        return w, h

    assert size_of(mine) == pytest.approx(size_of(buffer.getvalue()), abs=0.01)
    assert size_of(mine)[0] > 4.0 * 72  # the legend outside the axes widened it
    view = [float(v) for v in re.search(r'viewBox="([^"]+)"', mine).group(1).split()]
    assert view[2:] == pytest.approx(list(size_of(mine)), abs=1e-3)
