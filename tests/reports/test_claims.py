"""Each claim of the paper, both ways, on constructed data."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from reports.claims import (
    all_obstacles_overcome,
    check_claims,
    cycles_not_normal,
    flat_linear_and_cyclic,
    large_terrain_acyclic,
    median_cycles_grow,
    obstacles_reduce_distance,
    small_reduce_more_than_large,
)

T1, T2 = "R1+L2+R3", "L1+R2+L3"
KINDS = {"flat": "flat", "small": "small", "large": "large"}


def tripods(m: int) -> str:
    return ",".join(([T1, T2] * m)[:m])


def irregular(m: int) -> str:
    pool = ["R1", T2, "L2", T1, "R3", "L1+R2", "L3", T2, "R1+L3"]
    return ",".join(pool[:m])


def best(spec: dict[str, dict[int, dict]]) -> pd.DataFrame:
    """Rows of best runs: terrain -> m -> {distance, actions?, counts...}."""
    rows = []
    for terrain, cells in spec.items():
        for m, cell in cells.items():
            rows.append(
                {
                    "terrain": terrain,
                    "m": m,
                    "run": 0,
                    "distance": float(cell["distance"]),
                    "actions": cell.get("actions", tripods(m)),
                    "small_left": cell.get("small_left", 0),
                    "large_left": cell.get("large_left", 0),
                    "small_right": cell.get("small_right", 0),
                    "large_right": cell.get("large_right", 0),
                    "impassable_left": cell.get("impassable_left", 0),
                    "impassable_right": 0,
                    "violations": cell.get("violations", 0),
                }
            )
    return pd.DataFrame(rows)


# The paper's own Tables 2 and 3, as constructed input: every distance claim should hold.
PAPERLIKE = best(
    {
        "flat": {3: {"distance": 24}, 6: {"distance": 60}, 9: {"distance": 96}},
        "small": {
            3: {"distance": 24, "small_left": 2},
            6: {"distance": 49, "small_left": 3, "small_right": 2},
            9: {"distance": 64, "small_left": 4, "small_right": 3},
        },
        "large": {
            3: {"distance": 24, "small_left": 2, "actions": irregular(3)},
            6: {"distance": 49, "small_left": 3, "small_right": 1, "actions": irregular(6)},
            9: {
                "distance": 66,
                "small_left": 3,
                "large_left": 1,
                "small_right": 1,
                "large_right": 1,
                "actions": irregular(9),
            },
        },
    }
)


def test_flat_linear_and_cyclic_holds_for_tripods_on_a_line() -> None:
    claim = flat_linear_and_cyclic(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["flat"]["slope_mm_per_action"] == pytest.approx(12.0)
    assert claim.numbers["flat"]["r2"] == pytest.approx(1.0)


def test_flat_claim_fails_on_a_bent_curve_or_an_acyclic_gait() -> None:
    bent = PAPERLIKE.copy()
    bent.loc[(bent.terrain == "flat") & (bent.m == 9), "distance"] = 61.0
    claim = flat_linear_and_cyclic(bent, KINDS)
    assert claim.verdict == "does not hold" and "R²" in claim.reason
    acyclic = PAPERLIKE.copy()
    acyclic.loc[(acyclic.terrain == "flat") & (acyclic.m == 6), "actions"] = irregular(6)
    claim = flat_linear_and_cyclic(acyclic, KINDS)
    assert claim.verdict == "does not hold" and "acyclic gait at m = 6" in claim.reason


def test_flat_claim_needs_a_flat_terrain_and_three_m() -> None:
    assert flat_linear_and_cyclic(PAPERLIKE, {"small": "small"}).verdict == "not testable"
    two = PAPERLIKE[PAPERLIKE.m < 9]
    assert flat_linear_and_cyclic(two, KINDS).verdict == "not testable"


def test_obstacles_reduce_distance_both_ways() -> None:
    claim = obstacles_reduce_distance(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["small"]["deficit_by_m"] == {3: 0.0, 6: 11.0, 9: 32.0}
    farther = PAPERLIKE.copy()
    farther.loc[(farther.terrain == "large") & (farther.m == 9), "distance"] = 100.0
    assert obstacles_reduce_distance(farther, KINDS).verdict == "does not hold"
    equal = PAPERLIKE.copy()
    for m, d in ((6, 60.0), (9, 96.0)):
        equal.loc[(equal.terrain != "flat") & (equal.m == m), "distance"] = d
    claim = obstacles_reduce_distance(equal, KINDS)
    assert claim.verdict == "does not hold" and "as far as" in claim.reason


def test_small_reduce_more_than_large_both_ways() -> None:
    claim = small_reduce_more_than_large(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["small vs large"]["gap_by_m"] == {3: 0.0, 6: 0.0, 9: 2.0}
    swapped = PAPERLIKE.copy()
    swapped.loc[(swapped.terrain == "small") & (swapped.m == 9), "distance"] = 70.0
    claim = small_reduce_more_than_large(swapped, KINDS)
    assert claim.verdict == "does not hold"
    assert claim.reason == "small walks farther than large: 4 mm at m = 9"  # 70 - 66, plain words
    assert small_reduce_more_than_large(PAPERLIKE, {"flat": "flat"}).verdict == "not testable"


def test_large_terrain_acyclic_both_ways() -> None:
    claim = large_terrain_acyclic(PAPERLIKE, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["large"]["m_with_large_obstacles_overcome"] == [9]
    cyclic = PAPERLIKE.copy()
    cyclic.loc[(cyclic.terrain == "large") & (cyclic.m == 9), "actions"] = tripods(9)
    claim = large_terrain_acyclic(cyclic, KINDS)
    assert claim.reason == (
        "judged on the action labels only (the table has no advances): "
        "cyclic gaits: large at m = 9 (cyclic (period 2))"
    )
    no_large = PAPERLIKE[PAPERLIKE.m < 9]
    assert large_terrain_acyclic(no_large, KINDS).verdict == "not testable"


def cycles(medians: dict[str, dict[int, list[int]]]) -> pd.DataFrame:
    rows = [
        {"terrain": t, "m": m, "run": i, "cycles_to_max": v}
        for t, cells in medians.items()
        for m, values in cells.items()
        for i, v in enumerate(values)
    ]
    return pd.DataFrame(rows)


def test_median_cycles_grow_both_ways() -> None:
    growing = cycles(
        {
            "small": {3: [100, 155, 200], 6: [300, 331, 400], 9: [500, 564, 600]},
            "large": {3: [100, 167, 300], 6: [200, 310, 400], 9: [400, 519, 700]},
        }
    )
    claim = median_cycles_grow(growing, KINDS)
    assert claim.verdict == "holds"
    assert claim.numbers["small"]["median_by_m"] == {3: 155.0, 6: 331.0, 9: 564.0}
    falling = cycles(
        {
            "small": {3: [500], 6: [400], 9: [300]},
            "large": {3: [100], 6: [200], 9: [300]},
        }
    )
    claim = median_cycles_grow(falling, KINDS)
    assert claim.verdict == "does not hold" and "small: rho = -1.00" in claim.reason
    assert median_cycles_grow(growing.iloc[0:0], KINDS).verdict == "not testable"


def test_cycles_not_normal_both_ways_and_undefined_cells() -> None:
    jb = pd.DataFrame({"terrain": ["a", "a", "b"], "m": [3, 6, 3], "jb_h": [1, 1, None]})
    claim = cycles_not_normal(jb)
    assert claim.verdict == "holds"
    assert claim.numbers["undefined_cells"] == ["b m=3"] and "(1 undefined)" in claim.reason
    jb.loc[1, "jb_h"] = 0
    claim = cycles_not_normal(jb)
    assert claim.verdict == "does not hold" and claim.numbers["not_rejected_cells"] == ["a m=6"]
    none = pd.DataFrame({"terrain": ["a"], "m": [3], "jb_h": [None]})
    assert cycles_not_normal(none).verdict == "not testable"


def test_all_obstacles_overcome_both_ways() -> None:
    assert all_obstacles_overcome(PAPERLIKE).verdict == "holds"
    blocked = PAPERLIKE.copy()
    blocked.loc[(blocked.terrain == "large") & (blocked.m == 9), "violations"] = 1
    claim = all_obstacles_overcome(blocked)
    assert claim.verdict == "does not hold" and "violation at large at m = 9" in claim.reason
    assert "reading: every best walk advanced" in claim.reason
    assert "blocked" not in claim.reason  # no optimum known: nothing says the walk fell short
    stuck = PAPERLIKE.copy()
    stuck.loc[stuck.index[0], "distance"] = 0.0
    assert all_obstacles_overcome(stuck).verdict == "does not hold"


def test_check_claims_lists_all_seven_in_order() -> None:
    jb = pd.DataFrame({"terrain": ["small"], "m": [3], "jb_h": [1]})
    claims = check_claims(PAPERLIKE, cycles({"small": {3: [1, 2, 3]}}), jb, KINDS)
    assert [c.key for c in claims] == [
        "flat_linear_cyclic",
        "obstacles_reduce",
        "small_more_than_large",
        "large_acyclic",
        "median_cycles_grow",
        "cycles_not_normal",
        "all_overcome",
    ]
    assert all(isinstance(c.to_dict()["numbers"], dict) for c in claims)


def test_cycles_not_normal_reports_the_small_sample_decisions_beside() -> None:
    jb = pd.DataFrame({"terrain": ["a", "a"], "m": [3, 6], "jb_h": [1, 0], "jb_h_small": [1, 1]})
    claim = cycles_not_normal(jb)
    assert claim.verdict == "does not hold"  # decided by scipy's test, as the issue asks
    assert claim.numbers["small_sample_rejected_normality"] == 2
    assert "as MATLAB's jbtest) h = 1 in 2 of 2" in claim.reason


def test_flat_claim_leaves_gaits_too_short_to_tell_out() -> None:
    claim = flat_linear_and_cyclic(PAPERLIKE, KINDS)
    assert claim.numbers["flat"]["gait_by_m"][3] == "too short to tell (3 actions)"
    assert "(at m = 3 too short to tell)" in claim.reason
    only_short = PAPERLIKE[PAPERLIKE.m == 3]
    three = pd.concat([only_short.assign(m=k) for k in (1, 2, 3)])  # every gait too short
    three["actions"] = [tripods(k) for k in three["m"]]
    three["distance"] = [0.0, 12.0, 24.0] * 3
    assert flat_linear_and_cyclic(three, KINDS).verdict == "not testable"


# --------------------------------------------------------------------------------------------
# Claim 7 from the feet


def crossing(side: str, start: float, end: float, crossed: bool, leg: str, u: float):
    from reports.feet import Crossing

    return Crossing(side, "small", ("rock",), start, end, crossed, leg, u, 2 if crossed else None)


def test_all_overcome_reads_the_feet_crossed_ahead_or_behind() -> None:
    walks = PAPERLIKE.assign(crossings=[() for _ in range(len(PAPERLIKE))])
    walks["crossings"] = walks["crossings"].astype(object)
    one = walks.index[(walks.terrain == "large") & (walks.m == 9)][0]
    # crossed; ahead (its far end 107.7 in front of L1's final 95); not crossed although the
    # side's foremost foot ended beyond it (a record no walk gives, but the rule must see it)
    walks.at[one, "crossings"] = (
        crossing("left", 20.0, 30.0, True, "L1", 46.0),
        crossing("left", 95.5, 107.7, False, "L1", 95.0),
    )
    claim = all_obstacles_overcome(walks)
    assert claim.verdict == "holds"  # no optimum known: nothing says the walk stopped short
    assert (claim.numbers["crossed"], claim.numbers["ahead"], claim.numbers["blocked"]) == (1, 1, 0)
    assert "of 2 obstacles counted for the 9 best walks 1 crossed, 1 ahead" in claim.reason
    listed = [w for w in claim.numbers["walks"] if w["obstacles"]]
    assert [o["position"] for o in listed[0]["obstacles"]] == ["crossed", "ahead"]
    walks.at[one, "crossings"] = (crossing("left", 80.0, 90.0, False, "L1", 95.0),)
    claim = all_obstacles_overcome(walks)
    assert claim.verdict == "does not hold"
    assert claim.numbers["behind_not_crossed"] == 1
    assert "1 behind the front feet and not crossed — large at m = 9" in claim.reason


def test_all_overcome_blocked_is_short_of_the_optimum_with_an_obstacle_ahead() -> None:
    walks = PAPERLIKE.assign(
        optimal_distance=PAPERLIKE["distance"], crossings=[() for _ in range(len(PAPERLIKE))]
    )
    walks["crossings"] = walks["crossings"].astype(object)
    for terrain, m in (("small", 3), ("large", 9)):
        where = walks.index[(walks.terrain == terrain) & (walks.m == m)][0]
        walks.at[where, "crossings"] = (crossing("left", 95.5, 107.7, False, "L1", 95.0),)
    # both at the optimum: two obstacles ahead, no walk blocked
    claim = all_obstacles_overcome(walks)
    assert claim.verdict == "holds"
    assert (claim.numbers["ahead"], claim.numbers["blocked"]) == (2, 0)
    # large at m = 9 stops 3 mm short of its optimum with its obstacle ahead: blocked
    walks.loc[(walks.terrain == "large") & (walks.m == 9), "optimal_distance"] = 69.0
    claim = all_obstacles_overcome(walks)
    assert claim.verdict == "does not hold"
    assert claim.numbers["blocked"] == 1 and claim.numbers["blocked_walks"] == ["large at m = 9"]
    assert "large at m = 9 blocked: 3 mm short of the optimum with small left obstacle" in (
        claim.reason
    )
    # short of the optimum with nothing ahead is not blocked
    walks.loc[(walks.terrain == "small") & (walks.m == 6), "optimal_distance"] = 99.0
    assert all_obstacles_overcome(walks).numbers["blocked"] == 1


def test_all_overcome_says_blocked_only_where_a_walk_fell_short_of_the_optimum() -> None:
    walks = PAPERLIKE.assign(optimal_distance=PAPERLIKE["distance"])
    walks.loc[(walks.terrain == "large") & (walks.m == 9), "violations"] = 1
    claim = all_obstacles_overcome(walks)
    assert "(the walk reached the optimum)" in claim.reason and "blocked" not in claim.reason
    walks.loc[(walks.terrain == "large") & (walks.m == 9), "optimal_distance"] = 70.0
    claim = all_obstacles_overcome(walks)
    assert "stopped 4 mm short of the optimum" in claim.reason
    assert claim.reason.endswith("blocked at large at m = 9")


def test_crossed_or_reached_on_a_hand_computed_walk(tmp_path) -> None:
    """Default robot: pair workspaces [34, 46], [-6, 6], [-46, -34] mm about the trunk; the feet
    start at their rears. Tripods A = R1+L2+R3, B = L1+R2+L3 from the start:

    * A: the stance feet are at their rears, the trunk stays at 0; R1 lands at 46, L2 at 6.
    * B: R1 at 46 lets the trunk go 12; L1 lands at 12 + 46 = 58, R2 at 18, L3 at -22.
    * A: T = 24; R1 lands at 70, L2 at 30, R3 at -10.
    * B: T = 36; L1 lands at 82.

    A small left obstacle at 60-66 is counted from D = 24 on (the section ends at 46 + D = 70).
    After A, B, A the foremost left foot, L1, stands at 58: the obstacle is only reached. The
    fourth action lands L1 at 82 > 66: crossed. A right obstacle at 40-44 is crossed by R1's
    landing at 46 in the first action.
    """
    import json

    from planner.model import WalkingModel
    from planner.study.records import crossings_of
    from terrainkit import load_terrain
    from terrainkit.classify import classify
    from terrainkit.robot import Robot

    def walk_crossings(model, terrain, robot, actions, distance):
        """The crossings a study's worker records for this walk (its rollout's footholds)."""
        legs = [tuple(a.split("+")) for a in actions.split(",")]
        states = model.replay(legs).states
        records = classify(terrain, robot, distance).records
        columns = (records[c].tolist() for c in ("side", "class", "ids", "u_start", "u_end"))
        obstacles = [
            (s, c, tuple(i), float(a), float(b)) for s, c, i, a, b in zip(*columns, strict=True)
        ]
        return crossings_of([model.feet(sid) for sid in states], legs, obstacles)

    def box(fid: str, u0: float, u1: float, v0: float, v1: float) -> dict:
        ring = [[u0, v0], [u1, v0], [u1, v1], [u0, v1], [u0, v0]]
        geometry = {"type": "Polygon", "coordinates": [ring]}
        return {"type": "Feature", "id": fid, "properties": {"height": 3}, "geometry": geometry}

    start = {"kind": "start", "heading": 0.0, "distance": 40.0}
    document = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "id": "start",
                "properties": start,
                "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
            },
            box("left-rock", 60.0, 66.0, 25.0, 45.0),
            box("right-rock", 40.0, 44.0, -45.0, -25.0),
        ],
    }
    path = tmp_path / "hand.geojson"
    path.write_text(json.dumps(document), encoding="utf-8")
    terrain, robot = load_terrain(path), Robot()
    model = WalkingModel(terrain, robot)
    reached = walk_crossings(model, terrain, robot, f"{T1},{T2},{T1}", 24.0)
    by_side = {c.side: c for c in reached}
    assert set(by_side) == {"left", "right"}
    left, right = by_side["left"], by_side["right"]
    assert (left.u_start, left.u_end) == (60.0, 66.0)
    assert (left.crossed, left.leg, left.foot_u, left.action) == (False, "L1", 58.0, None)
    assert left.describe() == "small left obstacle at 60–66 mm: only reached, L1 ends at 58 mm"
    assert (right.crossed, right.leg, right.foot_u, right.action) == (True, "R1", 46.0, 1)
    crossed = walk_crossings(model, terrain, robot, f"{T1},{T2},{T1},{T2}", 36.0)
    left = next(c for c in crossed if c.side == "left")
    assert (left.crossed, left.leg, left.foot_u, left.action) == (True, "L1", 82.0, 4)
    before = walk_crossings(model, terrain, robot, f"{T1},{T2}", 12.0)
    assert [c.side for c in before] == ["right"]  # 60 > 46 + 12: not yet on the section


# --------------------------------------------------------------------------------------------
# How sure each verdict is


def runs_of(spec: dict[str, dict[int, list[float]]]) -> pd.DataFrame:
    """Every run: terrain -> m -> the distances of its runs (tripod gaits, no obstacles)."""
    rows = []
    for terrain, cells in spec.items():
        for m, distances in cells.items():
            for run, distance in enumerate(distances):
                rows.append(
                    {
                        "terrain": terrain,
                        "m": m,
                        "run": run,
                        "distance": float(distance),
                        "actions": tripods(m),
                        "small_left": 0,
                        "large_left": 0,
                        "small_right": 0,
                        "large_right": 1 if terrain == "large" else 0,
                        "impassable_left": 0,
                        "impassable_right": 0,
                        "violations": 0,
                    }
                )
    return pd.DataFrame(rows)


def test_a_best_walk_claim_is_not_bootstrapped() -> None:
    from reports.analysis import best_runs

    # small beats large at m = 9 only through run 4's 70 mm: a bootstrap would "hold" in the
    # resamples that miss run 4 (0.9 ** 10 = 0.349), which says nothing of other seeds; the
    # claims on best walks carry no bootstrap (replicate studies tell how they depend on seeds)
    runs = runs_of(
        {
            "small": {3: [24] * 10, 6: [49] * 10, 9: [60, 60, 60, 60, 70, 60, 60, 60, 60, 60]},
            "large": {3: [24] * 10, 6: [49] * 10, 9: [66] * 10},
        }
    )
    best = best_runs(runs.assign(evaluator="q"), "q")
    kinds = {"small": "small", "large": "large"}
    claims = check_claims(best, runs.iloc[0:0][["terrain", "m"]], pd.DataFrame(), kinds, runs=runs)
    claim = claims[2]
    assert claim.verdict == "does not hold"
    assert claim.support is None and claim.how_sure == ""  # no replicates counted either


def test_vectorised_supports_agree_with_deciding_each_resample() -> None:
    from reports.support import best_support, no_farther_support

    rng = np.random.default_rng(3)
    spec = {
        name: {m: list(rng.choice([m * 7.0, m * 7.0 + 3, m * 8.0], size=6)) for m in (3, 6, 9)}
        for name in ("flat", "small", "large")
    }
    runs = runs_of(spec)
    for index, claim, pairs in (
        (1, obstacles_reduce_distance, [("flat", "small"), ("flat", "large")]),
        (2, small_reduce_more_than_large, [("large", "small")]),
    ):
        fast = no_farther_support(runs, pairs, 200, index)
        slow = best_support(
            runs, lambda b, c=claim: c(b, KINDS).verdict == "holds", ["run"], 200, index
        )
        assert fast == slow


def test_cycle_claim_supports_agree_with_the_claims_on_each_resample() -> None:
    from reports.analysis import cycle_stats
    from reports.support import median_trend_support, rejection_support, resample_cells

    rng = np.random.default_rng(5)
    frame = cycles(
        {
            name: {m: list(rng.lognormal(3 + m / 5, 1.2, size=8).round()) for m in (3, 6, 9)}
            for name in ("small", "large")
        }
    ).astype({"cycles_to_max": float})
    keys, draws = resample_cells(frame, 100, 4)
    medians = jb_holds = 0
    values = frame["cycles_to_max"].to_numpy()
    for b in range(100):
        drawn = pd.concat(
            [
                pd.DataFrame({"terrain": t, "m": m, "cycles_to_max": values[d[b]]})
                for (t, m), d in zip(keys, draws, strict=True)
            ]
        )
        medians += median_cycles_grow(drawn, KINDS).verdict == "holds"
        jb = pd.DataFrame(
            [
                {"terrain": t, "m": m, "jb_h": cycle_stats(part["cycles_to_max"]).jb_h}
                for (t, m), part in drawn.groupby(["terrain", "m"])
            ]
        )
        jb_holds += cycles_not_normal(jb).verdict == "holds"
    assert median_trend_support(frame, ["small", "large"], 0.7, 100, 4) == medians / 100
    assert rejection_support(frame, 0.05, 100, 4) == jb_holds / 100


def test_the_report_shows_support_crossings_and_censoring(real_out, tmp_path) -> None:
    import json

    from markupsafe import escape

    from reports import build_report

    report = build_report(real_out, tmp_path / "r.html")
    numbers = json.loads(report.json.read_text())
    html = report.html.read_text()
    results = pd.read_csv(real_out / "results.csv")
    q = results[results.evaluator == "qlearning"]
    for claim in numbers["claims"]:
        # one study: one replicate, counted from its own verdict
        assert claim["replicates"]["studies"] == 1
        assert claim["replicates"]["holds"] == (claim["verdict"] == "holds")
        if claim["key"] in ("median_cycles_grow", "cycles_not_normal"):  # bootstrapped
            if claim["verdict"] != "not testable":
                assert 0.0 <= claim["support"] <= 1.0 and claim["resamples"] == 1000
                assert str(escape(claim["how_sure"])) in html
        else:  # a best-walk claim is not resampled; one study has no replicates
            assert claim["support"] is None
            assert claim["how_sure"].startswith("one study, no replicates")
    # cycles to the optimum: reached + censored = runs, censored = runs short of the optimum
    for row in numbers["table4"]:
        cell = q[(q.terrain == row["terrain"]) & (q.m == row["m"])]
        short = int((cell.distance < cell.optimal_distance - 1e-9).sum())
        assert (row["to_optimum"]["censored"], row["to_optimum"]["reached"]) == (
            short,
            len(cell) - short,
        )
        reached = cell[cell.distance >= cell.optimal_distance - 1e-9].cycles_to_max
        if short == 0 and len(reached):
            assert row["to_optimum"]["median"] == pytest.approx(float(np.median(reached)))
    # claim 7 lists exactly the obstacles Table 2 counts for each best walk
    overcome = next(c for c in numbers["claims"] if c["key"] == "all_overcome")
    counted = {(r["terrain"], m): 0 for r in numbers["table2"] for m in r["cells"]}
    for r in numbers["table2"]:
        for m, cell in r["cells"].items():
            counted[r["terrain"], m] += cell["ours"] or 0
    for walk in overcome["numbers"]["walks"]:
        assert len(walk["obstacles"]) == counted[walk["terrain"], str(walk["m"])]
        for o in walk["obstacles"]:
            assert o["status"] in ("crossed", "reached")
            if o["status"] == "reached":
                assert o["foot_u"] <= o["u_end"] and o["position"] == "ahead"
            else:
                assert o["foot_u"] > o["u_end"] and o["position"] == "crossed"
    # blocked: a best walk short of its optimum with an obstacle ahead, counted from the walks
    blocked = [
        w
        for w in overcome["numbers"]["walks"]
        if w["short_of_optimum_mm"] and any(o["position"] == "ahead" for o in w["obstacles"])
    ]
    assert overcome["numbers"]["blocked"] == len(blocked)
    assert overcome["numbers"]["crossed"] + overcome["numbers"]["ahead"] == sum(
        len(w["obstacles"]) for w in overcome["numbers"]["walks"]
    )
    assert overcome["verdict"] == ("does not hold" if blocked else "holds")
    assert overcome["reason"].startswith("reading: overcome = not blocked")
    assert 'id="crossing-table"' in html and "how sure" in html


def test_every_cell_support_agrees_with_deciding_each_resample() -> None:
    # A conjunction over cells ("no best walk is cyclic", with at least one judged) counted with
    # arrays must equal deciding the whole set of best walks of every resample.
    from reports.support import best_support, every_cell_support

    rng = np.random.default_rng(5)
    runs = runs_of({"large": {m: list(rng.choice([20.0, 30.0], size=5)) for m in (3, 6, 9, 12)}})
    runs = runs.assign(_g=rng.choice(["-", "cyclic", "acyclic"], size=len(runs), p=[0.3, 0.1, 0.6]))

    def whole(best: pd.DataFrame) -> bool:
        return bool((best["_g"] != "-").any() and not (best["_g"] == "cyclic").any())

    slow = best_support(runs, whole, ["_g"], 300, 3)
    fast = every_cell_support(
        runs,
        lambda row: row["_g"].iloc[0] != "cyclic",
        ["_g"],
        300,
        3,
        needs=(runs["_g"] != "-").to_numpy(),
    )
    assert fast == slow and 0 < fast < 1
