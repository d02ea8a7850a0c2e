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


def test_seaborn_is_imported_by_the_figures_that_use_it_only() -> None:
    import subprocess
    import sys

    code = (
        "import sys, reports.figures, reports.build, reports.maps, reports.walks; "
        "print('seaborn' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_palette_is_seaborns_deep() -> None:
    import seaborn as sns

    from reports.figures import palette

    assert list(palette()) == sns.color_palette("deep").as_hex()


def _runs() -> pd.DataFrame:
    """Runs of two terrains at two m: distance falls with the obstacles met, cycles grow."""
    rows = []
    for m in (6, 9):
        for k in range(12):
            small = k % 6
            rows.append(
                {
                    "terrain": f"t{k % 2}",
                    "m": m,
                    "small_left": small,
                    "small_right": 0,
                    "large_left": k % 2,
                    "large_right": 0,
                    "distance": 10.0 * m - 4.0 * small + (k % 3),
                    "cycles_to_max": 20.0 * small + k,
                }
            )
    return pd.DataFrame(rows)


def test_complexity_figure_draws_a_band_per_m_the_same_every_time() -> None:
    from reports.figures import complexity_figure

    first, second = str(complexity_figure(_runs())), str(complexity_figure(_runs()))
    strip = re.compile(r'id="f\d+-|url\(#f\d+-|href="#f\d+-')  # ids are unique per page
    assert strip.sub("", first) == strip.sub("", second)  # seeded bootstrap: a stable SVG
    assert first.count("<svg") == 2  # distance and cycles, one panel each
    # seaborn's regplot: per panel and m, a line and its band (fill_between's collection)
    for panel in first.split("<svg")[1:]:
        bands = re.findall(r'id="f\d+-(?:FillBetween)?PolyCollection_\d+"', panel)
        assert len(bands) == 2, "one band per m"


def test_cycles_figure_draws_the_distribution_where_runs_differ() -> None:
    from reports.figures import cycles_figure

    runs = _runs()
    one = runs[runs["m"] == 6].assign(cycles_to_max=7.0)  # m = 6: every run the same
    frame = pd.concat([one, runs[runs["m"] == 9]])
    svg = str(cycles_figure(frame, ["t0"], None))
    # a violin (a PolyCollection) at m = 9 only: a density needs two different values
    assert len(re.findall(r'id="f\d+-(?:FillBetween)?PolyCollection_\d+"', svg)) == 1


def test_placer_puts_each_label_in_its_first_free_place() -> None:
    from reports.labels import Placer, text_box, text_width

    placer = Placer(12.0, pad=1.0)
    assert placer.place("10", [(100.0, 50.0)]) == (100.0, 50.0)
    # the same spot is taken: the next candidate
    assert placer.place("12", [(104.0, 50.0), (104.0, 70.0)]) == (104.0, 70.0)
    assert placer.place("14", [(100.0, 50.0), (104.0, 70.0)]) is None  # all taken
    boxes = placer.boxes
    assert all(a.overlap(b) == 0 for i, a in enumerate(boxes) for b in boxes[i + 1 :])
    # a box by hand: "10" at 12 px is 2 * 0.637 * 12 px wide, centred, ascent 0.93 em above
    box = text_box("10", 100.0, 50.0, 12.0)
    assert box.x1 - box.x0 == pytest.approx(2 * 0.637 * 12)
    assert (box.x0 + box.x1) / 2 == pytest.approx(100.0)
    assert (box.y0, box.y1) == pytest.approx((50.0 - 0.93 * 12, 50.0 + 0.24 * 12))
    assert text_width("10, 12", 12.0) == pytest.approx((4 * 0.637 + 2 * 0.318) * 12)


def test_walk_strip_labels_do_not_overlap_and_obstacles_are_named() -> None:
    """A walk whose trunk moves a little at a time: the action numbers must not collide."""
    from reports.labels import text_box

    trunk = [0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 24.0, 28.0, 32.0, 36.0, 40.0, 44.0, 48.0]
    feet = [[40.0 + t, t, -40.0 + t, 40.0 + t, t, -40.0 + t] for t in trunk]
    swung = [()] + [("L1", "R2", "L3") if k % 2 else ("R1", "L2", "R3") for k in range(1, 13)]
    walk = Walk(trunk=tuple(trunk), feet=tuple(map(tuple, feet)), swung=tuple(swung))
    document = _document(0.0)
    svg = str(walk_strip("m = 12", document, ROBOT, walk, (-60.0, 120.0)))
    texts = re.findall(r'<text[^>]*x="([-0-9.]+)" y="([-0-9.]+)"[^>]*>([^<]+)</text>', svg)
    boxes = [
        text_box(t, float(x), float(y), 12.0)
        for x, y, t in texts
        if re.fullmatch(r"[0-9, ]+", t)  # the action numbers
    ]
    assert len(boxes) > 20
    clashes = [(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1 :] if a.overlap(b) > 0]
    assert clashes == []
    named = re.findall(r'<text class="obstacle-id"[^>]*>([^<]+)</text>', svg)
    in_view = [f["id"] for f in document["features"] if f.get("id", "").startswith("rock")]
    assert sorted(named) == sorted(in_view)


def test_fig5_swarms_hold_every_run_at_table4s_numbers(real_out: Path) -> None:
    """Fig. 5's dots are seaborn's swarm of each m's runs: at their exact cycles (Table 4's n,
    min, quartiles, max of the same runs), hollow as many as Table 4 counts censored, and no
    dot over another (the beeswarm; the uniform jitter they replace could overlap)."""
    import matplotlib
    import numpy as np
    from matplotlib.figure import Figure

    from reports.build import compute_numbers
    from reports.data import load_study_output
    from reports.figures import _STYLE, _mark_censored, _tight_svg

    data = load_study_output(real_out)
    numbers = compute_numbers(data)
    primary = numbers["study"]["primary_evaluator"]
    results = data.results[data.results["evaluator"] == primary]
    table4 = {(row["terrain"], row["m"]): row for row in numbers["table4"]}
    checked = 0
    for terrain, part in results.groupby("terrain"):
        ms = sorted(part["m"].unique())
        with matplotlib.rc_context(_STYLE):
            fig = Figure(figsize=(4.0, 3.4))
            ax = fig.subplots()
            _mark_censored(ax, part, ms)
            _tight_svg(fig)  # drawn: the swarm is laid out at draw time
        swarms = [c for c in ax.collections if (c.get_gid() or "").startswith("swarm-")]
        assert len(swarms) == len(ms)
        for swarm in swarms:
            xy = np.asarray(swarm.get_offsets(), dtype=float)
            m = ms[round(float(np.median(xy[:, 0])))]
            assert np.all(np.abs(xy[:, 0] - ms.index(m)) < 0.45)  # within its m's slot
            row = table4[terrain, int(m)]
            cycles = np.sort(xy[:, 1])
            own = np.sort(part.loc[part["m"] == m, "cycles_to_max"].to_numpy(float))
            assert cycles == pytest.approx(own, abs=1e-6)  # every run at its own cycles
            ours = row["ours"]
            assert len(cycles) == ours["n"]
            assert (cycles[0], cycles[-1]) == pytest.approx((ours["min"], ours["max"]), abs=1e-6)
            q1, median, q3 = np.quantile(cycles, [0.25, 0.5, 0.75], method="hazen")
            assert (q1, median, q3) == pytest.approx(
                (ours["q1"], ours["median"], ours["q3"]), abs=1e-6
            )
            hollow = np.asarray(swarm.get_facecolors())[:, 3] == 0
            assert int(hollow.sum()) == row["to_optimum"]["censored"]
            # no dot over another: centres at least the two radii apart, in display points
            centres = ax.transData.transform(xy)
            radius = (np.sqrt(swarm.get_sizes()[0]) + swarm.get_linewidth()[0]) / 2 * fig.dpi / 72
            gaps = np.hypot(*(centres[:, None, :] - centres[None, :, :]).transpose(2, 0, 1))
            apart = gaps[np.triu_indices(len(centres), 1)]
            assert np.all(apart >= 2 * radius * (1 - 1e-6))
            checked += 1
    assert checked >= 6
