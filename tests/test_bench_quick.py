"""`python -m executive.tools.bench --quick` completes and every plan it made is valid."""

from __future__ import annotations

import json

from executive.tools.bench import main


def test_quick_bench_completes_with_valid_plans(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["--quick", "--ticks", "200", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert {r["scenario"] for r in data["paper"]} == {"paper_fetch_bowl", "paper_cut_onion"}
    for row in data["paper"]:
        assert row["plan_valid"] and row["safe"], row
        assert row["abort_to_plan_ms"]["median"] > 0 and row["plain_driver_ms"]["median"] > 0
        # the robot moves after the plan is in, and the abort preempts the tick it lands
        assert row["abort_to_first_motion_ms"]["median"] >= row["abort_to_plan_ms"]["min"]
        assert row["reaction_ticks"]["max"] == 0 and row["reaction_ms"]["median"] is not None
        assert row["tick_period_ms"] > 0
        # (None: the abort's planning, from the plan made ahead, spanned no tick)
        assert row["tick_period_planning_ms"] is None or row["tick_period_planning_ms"] > 0
    assert {(r["size"], r["scope"]) for r in data["scaling"]} == {
        (10, "relevant"), (10, "all"), (50, "relevant"), (50, "all")}
    for row in data["scaling"]:
        # A timeout is allowed (slow machine); a plan that was made must be valid.
        assert row["status"] in ("solved", "timeout"), row
        if row["status"] == "solved":
            assert row["valid"] is True and row["plan_length"] > 0, row
            assert row["first_plan_ms"] is not None and row["batches"] >= 1, row
    big = next(r for r in data["scaling"] if (r["size"], r["scope"]) == (50, "all"))
    assert big["status"] != "solved" or big["batches"] > 1  # 50 items are planned in batches
    assert data["sim"]["ticks_per_s"] > 0
    rows = {r["scene"]: r for r in data["sim"]["scenes"]}
    assert set(rows) == {"default.json", "yaml_kitchen.yaml", "defaultScene.json",
                         "saladScene.json"}
    assert all(r["parse_ms"] > 0 and r["build_ms"] > 0 and r["ticks_per_s"] > 0
               for r in rows.values())
    assert rows["default.json"]["bodies"] > rows["yaml_kitchen.yaml"]["bodies"]  # walls, Bea
    remote = data["remote"]
    assert remote["outcome"] == "completed" and remote["zenoh_rtt_ms"]["n"] > 0, remote
    assert remote["tick_period_ms"]["n"] > 0 and remote["tick_period_flood_ms"]["n"] > 0
    for row in data["cli"]:  # the paper scenarios in fresh processes, as a user runs them
        assert row["abort_to_plan_ms"]["median"] > 0 and row["run_start_ms"]["median"] > 0
    named = {t["target"] for t in data["targets"]}
    assert {"paper_fetch_bowl: abort to plan (CLI)", "paper_cut_onion: run start (CLI)"} <= named
    assert all(isinstance(t["pass"], bool) and t["limit"] > 0 for t in data["targets"])
    printed = capsys.readouterr().out
    assert "abort_to_plan" in printed and "targets against the plain call" in printed
