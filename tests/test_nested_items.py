"""Items a scene starts inside other items, end to end through the CLI: a bowl in a
bowl of the same kind is built smaller and the report says so; a pot in a cup, an
apple in a knife, items in a cycle or at an unknown name exit 2 at the entry's
line, never with a traceback. Real pybullet, real Fast Downward."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from conftest import assert_valid_report
from proc_helpers import PY, ROOT

from sim.layout import find_spot, item_geometry
from sim.nesting import MIN_SCALE, NestingError, fit_scale, nest_scale, scaled

FIXTURES = ROOT / "tests" / "fixtures"
NESTED_BOWLS = FIXTURES / "scenes" / "nested_bowls.yaml"
POT_IN_CUP = FIXTURES / "scenes" / "pot_in_cup.yaml"
RECIPE = FIXTURES / "recipes" / "nested_bowls_strawberry.yaml"

HEAD = "fixtures:\n  - {name: kitchen_counter, kind: KitchenCounter}\nitems:\n"
TAIL = "robot: {at: kitchen_counter}\n"


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([PY, "-m", "executive", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)


def test_the_fit_is_what_placement_needs() -> None:
    """The scale makes the inner item fit the vessel's floor as placement tests it,
    and a same-kind bowl needs a scale above the limit, a pot in a cup one below."""
    bowl = item_geometry("Bowl")
    factor = fit_scale(bowl, bowl)
    assert MIN_SCALE <= factor < 1.0
    half = scaled(bowl, factor).half
    assert find_spot(bowl.level, half, []) is not None
    assert find_spot(bowl.level, scaled(bowl, factor + 0.02).half, []) is None
    assert fit_scale(item_geometry("Apple"), bowl) == 1.0
    assert fit_scale(item_geometry("CookingPot"), item_geometry("Cup")) < MIN_SCALE
    with pytest.raises(NestingError, match=r"pot \(CookingPot, 0\.24 m\) cannot go inside "
                                           r"cup \(Cup, 0\.08 m\)"):
        nest_scale("pot", "CookingPot", item_geometry("CookingPot"), "cup", "Cup",
                   item_geometry("Cup"))


def test_a_bowl_in_a_bowl_is_scaled_and_the_report_says_so(tmp_path: Path) -> None:
    """Aborted while carrying the strawberry, with every item in scope: the cleanup
    carries the large bowl with the scaled one in it to the cabinet."""
    report_path = tmp_path / "report.json"
    proc = _cli("run", str(RECIPE), "--quiet", "--abort-in-step", "1:carry",
                "--cleanup", "all", "--report", str(report_path))
    assert "Traceback" not in proc.stderr, proc.stderr
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    note = "small_bowl scaled to 0.64 to fit inside large_bowl"
    assert report["scene_notes"] == [note]
    assert f"scene: {note}" in proc.stdout
    items = report["final_state"]["items"]
    assert items["small_bowl"]["at"] == "large_bowl"  # it still stands in it
    assert report["outcome"] == "aborted"
    # the verdict is the honest one either way, and the exit code follows it
    assert report["safe"] is (not report["violations"])
    assert proc.returncode == (0 if report["safe"] else 1), proc.stdout + proc.stderr
    assert report["safe"], report["violations"]
    assert items["large_bowl"]["at"] == "kitchen_cabinet"
    assert items["strawberry"]["at"] == "fridge"


def test_plan_prints_the_scaling() -> None:
    proc = _cli("plan", str(NESTED_BOWLS))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "scene: small_bowl scaled to 0.64 to fit inside large_bowl" in proc.stdout


@pytest.mark.parametrize("command", ["plan", "run"])
def test_a_pot_in_a_cup_exits_2_at_the_pot(command: str, tmp_path: Path) -> None:
    args = ([command, str(POT_IN_CUP)] if command == "plan" else
            [command, "recipes/paper_fetch_bowl.yaml", "--scene", str(POT_IN_CUP),
             "--report", str(tmp_path / "r.json")])
    proc = _cli(*args)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.strip() == (f"{POT_IN_CUP}:9: pot (CookingPot, 0.24 m) cannot go "
                                   "inside cup (Cup, 0.08 m)")
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize(("items", "expected"), [
    ("  - {name: knife, kind: CookingKnife, at: kitchen_counter}\n"
     "  - {name: apple, kind: Apple, at: knife}\n",
     ":5: apple cannot go inside knife (CookingKnife is not a vessel"),
    ("  - {name: a, kind: Bowl, at: b}\n  - {name: b, kind: Bowl, at: a}\n",
     ":4: items contain each other in a cycle: a -> b -> a"),
    ("  - {name: a, kind: Bowl, at: nowhere}\n",
     ":4: item 'a' is at 'nowhere', which is not a fixture or item of this scene"),
    # fits alone, not beside what is in the bowl already: only the built kitchen knows
    ("  - {name: bowl, kind: Bowl, at: kitchen_counter}\n"
     "  - {name: apple1, kind: Apple, at: bowl}\n  - {name: apple2, kind: Apple, at: bowl}\n",
     ":6: no room for apple2 in bowl beside apple1"),
], ids=["not-a-vessel", "cycle", "unknown-name", "no-room-left"])
def test_nestings_that_cannot_be_exit_2_with_the_line(tmp_path: Path, items: str,
                                                       expected: str) -> None:
    scene = tmp_path / "scene.yaml"
    scene.write_text(HEAD + items + TAIL)
    proc = _cli("plan", str(scene))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.startswith(f"{scene}{expected}"), proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_dump_nesting_a_pot_in_a_cup_exits_2_at_its_line(tmp_path: Path) -> None:
    """AbeSim world dumps name what holds what, as YAML scenes do: the same check,
    at the pot's line in the JSON."""
    entries = {
        "counter": {"type": "KitchenCounter", "immobile": True, "fn": {"canContain": True},
                    "position": [0, -4.5, 0]},
        "cup": {"type": "Cup", "at": "counter", "fn": {"graspable": True}},
        "pot": {"type": "CookingPot", "at": "cup", "fn": {"graspable": True}},
    }
    dump = tmp_path / "dump.json"
    dump.write_text(json.dumps({k: {"name": k, **v} for k, v in entries.items()}, indent=1))
    line = next(i for i, text in enumerate(dump.read_text().splitlines(), 1)
                if text.startswith(' "pot"'))
    proc = _cli("plan", str(dump))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.strip() == (f"{dump}:{line}: pot (CookingPot, 0.24 m) cannot go "
                                   "inside cup (Cup, 0.08 m)")
