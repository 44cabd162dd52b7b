"""The pybullet kitchen end to end: real physics, no mocks.

Every claim the executive relies on is checked against a snapshot read back
from the simulation: where items are after each primitive, that cancelling a
skill in any phase leaves a consistent world, and that kitchens can be built
and torn down by the hundred without leaking physics clients.
"""

from __future__ import annotations

import math
import struct
import time
import zlib
from collections.abc import Iterator
from pathlib import Path

import pybullet as p
import pytest
import yaml

from sim.camera import write_png
from sim.kitchen import Kitchen
from sim.skill import Skill, SkillStatus
from world.scene import FixtureSpec, ItemSpec, RobotSpec, Scene
from world.state import WorldState

ROOT = Path(__file__).resolve().parents[1]


def load_scene(path: Path) -> Scene:
    """A minimal YAML reader for the test (the executive owns the real one)."""
    data = yaml.safe_load(path.read_text())
    fixtures = tuple(
        FixtureSpec(**{**f, "pose": tuple(f["pose"]) if f.get("pose") else None})
        for f in data["fixtures"]
    )
    items = tuple(ItemSpec(**i) for i in data["items"])
    return Scene(data["name"], fixtures, items, RobotSpec(**data["robot"]), source=str(path))


DEFAULT = load_scene(ROOT / "scenes" / "yaml_kitchen.yaml")


@pytest.fixture
def kitchen() -> Iterator[Kitchen]:
    with Kitchen(DEFAULT) as k:
        yield k


def run(k: Kitchen, skill: Skill, limit: int = 1500) -> tuple[SkillStatus, int, list[str]]:
    """Step and tick until the skill ends; returns status, ticks and phases seen."""
    phases: list[str] = []
    for n in range(1, limit + 1):
        status = skill.step()
        if not phases or phases[-1] != skill.phase:
            phases.append(skill.phase)
        k.tick()
        if status is not SkillStatus.RUNNING:
            return status, n, phases
    raise AssertionError(f"{skill.name} still running after {limit} ticks")


def ok(k: Kitchen, skill: Skill) -> int:
    status, n, _ = run(k, skill)
    assert status is SkillStatus.SUCCEEDED, f"{skill.name}: {skill.failure}"
    return n


def failed(k: Kitchen, skill: Skill) -> str:
    status, _, _ = run(k, skill)
    assert status is SkillStatus.FAILED, f"{skill.name} should have failed"
    assert skill.failure
    return skill.failure


def step_until_phase(k: Kitchen, skill: Skill, phase: str, extra: int = 0) -> None:
    for _ in range(500):
        assert skill.step() is SkillStatus.RUNNING, skill.failure
        k.tick()
        if skill.phase == phase:
            break
    else:
        raise AssertionError(f"{skill.name} never reached phase {phase}")
    for _ in range(extra):
        assert skill.step() is SkillStatus.RUNNING
        k.tick()


def where(state: WorldState) -> dict[str, str | None]:
    return {n: s.at for n, s in state.items.items()}


def settle(k: Kitchen, ticks: int = 10) -> None:
    for _ in range(ticks):
        k.tick()


# ------------------------------------------------------------------ building


def test_default_scene_initial_snapshot(kitchen: Kitchen) -> None:
    s = kitchen.snapshot()
    expected = {i.name: i.at for i in DEFAULT.items}
    assert where(s) == expected
    assert s.items["apple"].at == "medium_bowl2"
    assert s.fixture_of("apple") == "kitchen_cabinet"
    assert s.inside_transitively("kitchen_cabinet") >= {"apple", "medium_bowl2", "sugar_bag"}
    for name in ("kitchen_cabinet", "drawer", "fridge", "oven"):
        assert s.fixtures[name].open is False, name
        assert s.fixtures[name].door_joint == pytest.approx(0.0, abs=1e-3)
    assert s.fixtures["kitchen_counter"].open is None
    assert s.fixtures["kitchen_counter"].door_joint is None
    assert s.fixtures["oven"].on is False
    assert s.fixtures["fridge"].on is None
    assert (s.robot.at, s.robot.left, s.robot.right) == ("kitchen_counter", None, None)
    assert all(i.held_by is None for i in s.items.values())
    assert s.items["cooking_knife"].properties == {"canCut": True}
    # settled: nothing moves over the next second
    settle(kitchen, 20)
    later = kitchen.snapshot()
    for n, item in s.items.items():
        moved = math.dist(item.position, later.items[n].position)
        assert moved < 0.003, (n, moved)
    assert where(later) == expected


def test_build_is_fast_and_ticks_are_cheap() -> None:
    t0 = time.perf_counter()
    k = Kitchen(DEFAULT)
    build = time.perf_counter() - t0
    try:
        t0 = time.perf_counter()
        for _ in range(100):
            k.tick()
        tick = (time.perf_counter() - t0) / 100
    finally:
        k.close()
    assert build < 1.0, build  # measured ~0.03 s
    assert tick < 0.01, tick  # measured ~0.5 ms at rest
    assert k.sim_time == pytest.approx(5.0)


def _connected() -> int:
    return sum(p.getConnectionInfo(physicsClientId=i)["isConnected"] for i in range(64))


def test_kitchens_do_not_leak_clients() -> None:
    before = _connected()
    for _ in range(30):
        k = Kitchen(DEFAULT)
        assert k.client_id >= 0
        k.tick()
        k.close()
        k.close()  # idempotent
    assert _connected() == before
    with Kitchen(DEFAULT) as k:
        assert _connected() == before + 1
    assert _connected() == before
    assert k.closed


def test_unknown_kinds_poses_and_initial_states() -> None:
    scene = Scene(
        name="odd",
        fixtures=(
            FixtureSpec("kitchen_counter", "KitchenCounter"),
            FixtureSpec("dishwasher", "Dishwasher", opens=True, switchable=True, open=True,
                        on=True),
            FixtureSpec("shelf", "Shelf"),
            FixtureSpec("drawer", "Drawer", opens=True, open=True),
            FixtureSpec("side_table", "KitchenCounter", pose=(3.5, 0.0, math.pi / 2)),
        ),
        items=(
            ItemSpec("plate", "Plate", "dishwasher"),
            ItemSpec("pot", "CookingPot", "shelf"),
            ItemSpec("egg", "Egg", "pot"),
            ItemSpec("spoon", "WoodenSpoon", "drawer"),
            ItemSpec("board", "CuttingBoard", "side_table"),
        ),
        robot=RobotSpec("shelf"),
    )
    with Kitchen(scene) as k:
        s = k.snapshot()
        assert where(s) == {"plate": "dishwasher", "pot": "shelf", "egg": "pot",
                            "spoon": "drawer", "board": "side_table"}
        assert s.fixtures["dishwasher"].open is True and s.fixtures["dishwasher"].on is True
        assert s.fixtures["drawer"].open is True
        assert s.fixtures["shelf"].open is None and s.fixtures["shelf"].on is None
        assert s.fixtures["side_table"].position[:2] == pytest.approx((3.5, 0.0))
        assert s.robot.at == "shelf"
        # fixtures placed along walls do not overlap each other
        boxes = [fb.geom.footprint(fb.pose, standing_zone=False) for fb in k.fixtures.values()]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1:]:
                assert a[1] <= b[0] or b[1] <= a[0] or a[3] <= b[2] or b[3] <= a[2]
        ok(k, k.navigate("plate"))
        ok(k, k.grasp("plate"))
        ok(k, k.close("dishwasher"))
        ok(k, k.turn_off("dishwasher"))
        s = k.snapshot()
        assert s.fixtures["dishwasher"].open is False and s.fixtures["dishwasher"].on is False
        assert s.robot.right == "plate"


# ------------------------------------------------------------------ primitives


def test_full_fetch_by_primitives(kitchen: Kitchen) -> None:
    k = kitchen
    ticks = 0
    for skill in (k.navigate("kitchen_cabinet"), k.open("kitchen_cabinet"),
                  k.grasp("medium_bowl3"), k.close("kitchen_cabinet"),
                  k.navigate("kitchen_counter"), k.place("medium_bowl3", "kitchen_counter")):
        ticks += ok(k, skill)
    s = k.snapshot()
    assert s.items["medium_bowl3"].at == "kitchen_counter"
    assert (s.robot.left, s.robot.right) == (None, None)
    assert s.fixtures["kitchen_cabinet"].open is False
    assert s.robot.at == "kitchen_counter"
    assert 150 < ticks < 800  # ~440 with the default speeds
    settle(k, 20)
    assert k.snapshot().items["medium_bowl3"].at == "kitchen_counter"


def test_skill_phases(kitchen: Kitchen) -> None:
    k = kitchen
    assert run(k, k.navigate("kitchen_cabinet"))[2] == ["navigate"]
    assert run(k, k.open("kitchen_cabinet"))[2] == ["reach", "open", "retract"]
    assert run(k, k.grasp("medium_bowl1"))[2] == ["reach", "grasp", "lift"]
    assert run(k, k.place("medium_bowl1", "kitchen_cabinet"))[2] == ["reach", "release", "retract"]
    assert run(k, k.close("kitchen_cabinet"))[2] == ["reach", "close", "retract"]
    assert run(k, k.wait(0.5))[1] == 10
    assert k.snapshot().items["medium_bowl1"].at == "kitchen_cabinet"


def test_already_open_or_closed_succeeds_at_once(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("fridge"))
    status, n, _ = run(k, k.close("fridge"))
    assert status is SkillStatus.SUCCEEDED and n == 1
    ok(k, k.open("fridge"))
    status, n, _ = run(k, k.open("fridge"))
    assert status is SkillStatus.SUCCEEDED and n == 1


def test_grasp_fails_in_closed_fridge_and_when_away(kitchen: Kitchen) -> None:
    k = kitchen
    assert "not at fridge" in failed(k, k.grasp("butter"))
    ok(k, k.navigate("fridge"))
    assert "closed" in failed(k, k.grasp("butter"))
    assert "not at kitchen_cabinet" in failed(k, k.open("kitchen_cabinet"))
    ok(k, k.open("fridge"))
    ok(k, k.grasp("butter", hand="left"))
    assert k.snapshot().robot.left == "butter"
    assert "already held" in failed(k, k.grasp("butter"))


def test_no_free_hand(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("kitchen_cabinet"))
    ok(k, k.open("kitchen_cabinet"))
    ok(k, k.grasp("medium_bowl1"))
    assert "right hand is holding" in failed(k, k.grasp("sugar_bag", hand="right"))
    ok(k, k.grasp("sugar_bag"))
    s = k.snapshot()
    assert (s.robot.right, s.robot.left) == ("medium_bowl1", "sugar_bag")
    assert failed(k, k.grasp("medium_bowl3")) == "no free hand"
    assert failed(k, k.close("kitchen_cabinet")) == "no free hand"


def test_place_fails_into_closed_fixture_and_without_space(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("kitchen_cabinet"))
    ok(k, k.open("kitchen_cabinet"))
    ok(k, k.grasp("medium_bowl1"))
    assert "no free space in medium_bowl3" in failed(k, k.place("medium_bowl1", "medium_bowl3"))
    assert "not a vessel" in failed(k, k.place("medium_bowl1", "sugar_bag"))
    ok(k, k.close("kitchen_cabinet"))
    assert "kitchen_cabinet is closed" in failed(k, k.place("medium_bowl1", "kitchen_cabinet"))
    assert "not held" in failed(k, k.place("sugar_bag", "kitchen_counter"))
    assert k.snapshot().robot.right == "medium_bowl1"


def test_place_into_vessel_and_carry_it_with_contents(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("kitchen_cabinet"))
    ok(k, k.open("kitchen_cabinet"))
    ok(k, k.grasp("medium_bowl3"))
    ok(k, k.navigate("kitchen_counter"))
    ok(k, k.place("medium_bowl3", "kitchen_counter"))
    ok(k, k.grasp("onion"))
    ok(k, k.place("onion", "medium_bowl3"))
    s = k.snapshot()
    assert s.items["onion"].at == "medium_bowl3"
    assert s.items["medium_bowl3"].at == "kitchen_counter"
    # carry the bowl with the onion in it back to the (still open) cabinet
    ok(k, k.grasp("medium_bowl3"))
    s = k.snapshot()
    assert s.items["medium_bowl3"].held_by == "right"
    assert s.items["onion"].at == "medium_bowl3" and s.items["onion"].held_by is None
    ok(k, k.navigate("kitchen_cabinet"))
    assert k.snapshot().items["onion"].at == "medium_bowl3"
    ok(k, k.place("medium_bowl3", "kitchen_cabinet"))
    settle(k, 10)
    s = k.snapshot()
    assert s.items["medium_bowl3"].at == "kitchen_cabinet"
    assert s.items["onion"].at == "medium_bowl3"
    assert s.fixture_of("onion") == "kitchen_cabinet"


def test_nested_apple_travels_with_its_bowl(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("apple"))  # the fixture holding the bowl holding the apple
    assert k.snapshot().robot.at == "kitchen_cabinet"
    ok(k, k.open("kitchen_cabinet"))
    ok(k, k.grasp("medium_bowl2"))
    ok(k, k.navigate("kitchen_counter"))
    s = k.snapshot()
    assert s.items["apple"].at == "medium_bowl2"
    assert s.fixture_of("apple") is None  # its bowl is in a hand
    assert s.items["apple"].position[1] < -3.0  # it came along
    ok(k, k.place("medium_bowl2", "kitchen_counter"))
    settle(k, 10)
    s = k.snapshot()
    assert s.items["apple"].at == "medium_bowl2"
    assert s.items["medium_bowl2"].at == "kitchen_counter"


def test_cabinet_takes_more_items(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("kitchen_cabinet"))
    ok(k, k.open("kitchen_cabinet"))
    ok(k, k.navigate("fridge"))
    ok(k, k.open("fridge"))
    ok(k, k.grasp("butter"))
    ok(k, k.navigate("kitchen_counter"))
    ok(k, k.grasp("onion"))
    ok(k, k.navigate("kitchen_cabinet"))
    ok(k, k.place("butter", "kitchen_cabinet"))
    ok(k, k.place("onion", "kitchen_cabinet"))
    settle(k, 10)
    s = k.snapshot()
    assert len(s.contents("kitchen_cabinet")) == 7
    assert s.items["butter"].at == "kitchen_cabinet" and s.items["onion"].at == "kitchen_cabinet"


def test_drawer_contents_ride_along(kitchen: Kitchen) -> None:
    k = kitchen
    before = k.snapshot().items["cooking_knife"].position
    ok(k, k.navigate("drawer"))
    ok(k, k.open("drawer"))
    s = k.snapshot()
    assert s.fixtures["drawer"].door_joint == pytest.approx(0.5, abs=0.01)
    assert s.items["cooking_knife"].at == "drawer" and s.items["whisk"].at == "drawer"
    assert math.dist(s.items["cooking_knife"].position, before) > 0.3
    ok(k, k.grasp("whisk"))
    ok(k, k.place("whisk", "drawer"))
    ok(k, k.close("drawer"))
    s = k.snapshot()
    assert s.fixtures["drawer"].open is False
    assert s.items["whisk"].at == "drawer" and s.items["cooking_knife"].at == "drawer"


def test_oven_knob(kitchen: Kitchen) -> None:
    k = kitchen
    assert "not at oven" in failed(k, k.turn_on("oven"))
    assert "has no knob" in failed(k, k.turn_on("fridge"))
    ok(k, k.navigate("oven"))
    assert run(k, k.turn_on("oven"))[2] == ["reach", "turn", "retract"]
    s = k.snapshot()
    assert s.fixtures["oven"].on is True
    assert s.fixtures["oven"].open is False
    assert k.joint_value("oven", "knob") == pytest.approx(math.pi / 2, abs=0.1)
    assert run(k, k.turn_on("oven"))[1] == 1  # already on
    ok(k, k.turn_off("oven"))
    assert k.snapshot().fixtures["oven"].on is False
    ok(k, k.open("oven"))
    assert k.snapshot().fixtures["oven"].open is True


def test_cut_with_knife(kitchen: Kitchen) -> None:
    k = kitchen
    assert "cooking_knife is not held" in failed(k, k.cut("onion", "cooking_knife"))
    ok(k, k.navigate("drawer"))
    ok(k, k.open("drawer"))
    ok(k, k.grasp("cooking_knife"))
    ok(k, k.close("drawer"))
    ok(k, k.navigate("onion"))
    onion = k.snapshot().items["onion"].position
    cut = k.cut("onion", "cooking_knife", strokes=3)
    status, _, phases = run(k, cut)
    assert status is SkillStatus.SUCCEEDED, cut.failure
    assert phases == ["reach", "cut", "retract"]
    assert cut.strokes_done == 3  # type: ignore[attr-defined]
    s = k.snapshot()
    assert s.robot.right == "cooking_knife"
    # cut into three pieces where it lay (sim.pieces); the onion itself is gone
    assert "onion" not in s.items
    pieces = [s.items[f"onion_piece_{i}"] for i in (1, 2, 3)]
    assert all(p.at == "kitchen_counter" and p.origin == "onion" and p.kind == "Onion"
               for p in pieces)
    assert all(math.dist(p.position, onion) < 0.06 for p in pieces)


def test_item_on_the_floor(kitchen: Kitchen) -> None:
    k = kitchen
    c = k.client
    # on the floor itself: dropped from 0.3 m, a resting body stays put in the air
    # until touched, then falls out of the closing hand (which then grasps nothing)
    c.resetBasePositionAndOrientation(k.items["onion"].body, [1.0, -1.0, 0.045], [0, 0, 0, 1])
    settle(k, 30)
    s = k.snapshot()
    assert s.items["onion"].at is None and s.items["onion"].on_floor
    assert s.fixture_of("onion") is None
    assert "out of reach" in failed(k, k.grasp("onion"))
    ok(k, k.navigate("onion"))
    assert k.snapshot().robot.at is None
    ok(k, k.grasp("onion"))
    ok(k, k.navigate("kitchen_counter"))
    ok(k, k.place("onion", "kitchen_counter"))
    assert k.snapshot().items["onion"].at == "kitchen_counter"


# ------------------------------------------------------------------ aborts


def test_cancel_mid_carry_keeps_the_item(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("kitchen_cabinet"))
    ok(k, k.open("kitchen_cabinet"))
    ok(k, k.grasp("medium_bowl3"))
    nav = k.navigate("kitchen_counter")
    step_until_phase(k, nav, "navigate", extra=40)
    nav.cancel()
    nav.cancel()  # idempotent
    before = k.snapshot().robot.position
    for _ in range(2):  # the base's motors catch up with where it was told to stop
        nav.step()
        k.tick()
    base = k.snapshot().robot.position
    assert math.dist(before, base) < 0.02
    for _ in range(50):
        assert nav.step() is SkillStatus.FAILED
        k.tick()
        s = k.snapshot()
        assert s.robot.right == "medium_bowl3"
        assert s.items["medium_bowl3"].held_by == "right"
    assert nav.failure == "cancelled"
    assert math.dist(s.robot.position, base) < 1e-3  # a motor holds it: under a millimetre
    hand = k.hand_world("right")[0]
    assert math.dist(s.items["medium_bowl3"].position, hand) < 0.2


def test_cancel_mid_open_holds_the_door(kitchen: Kitchen) -> None:
    k = kitchen
    ok(k, k.navigate("fridge"))
    ok(k, k.open("fridge"))
    ok(k, k.grasp("butter", hand="left"))
    ok(k, k.close("fridge"))
    skill = k.open("fridge")
    step_until_phase(k, skill, "open", extra=5)
    skill.cancel()
    angle = k.joint_value("fridge")
    assert angle is not None and 0.1 < angle < 1.4
    for _ in range(50):
        k.tick()
    s = k.snapshot()
    assert s.fixtures["fridge"].door_joint == pytest.approx(angle, abs=0.05)
    assert s.fixtures["fridge"].open is True  # ajar counts as open
    assert s.robot.left == "butter" and s.robot.right is None
    ok(k, k.close("fridge"))  # and it can be closed from there
    assert k.snapshot().fixtures["fridge"].open is False


@pytest.mark.parametrize("which", ["grasp", "place", "close_drawer"])
def test_abort_in_every_phase_leaves_a_consistent_world(which: str) -> None:
    """Cancel at many points of one skill: nothing teleports, holds are kept."""
    for n in range(1, 40, 4):
        with Kitchen(DEFAULT) as k:
            ok(k, k.navigate("drawer"))
            ok(k, k.open("drawer"))
            if which == "place":
                ok(k, k.grasp("whisk"))
                for _ in range(20):  # the knife the whisk brushed on its way up settles
                    k.tick()
            if which == "grasp":
                skill = k.grasp("cooking_knife")
            elif which == "place":
                skill = k.place("whisk", "drawer")
            else:
                skill = k.close("drawer")
            for _ in range(n):
                if skill.step() is not SkillStatus.RUNNING:
                    break
                k.tick()
            before = k.snapshot()
            hands = {h: k.hand_world(h)[0] for h in ("left", "right")}
            skill.cancel()
            for _ in range(20):
                skill.step()
                k.tick()
            after = k.snapshot()
            assert (after.robot.left, after.robot.right) == (before.robot.left,
                                                              before.robot.right)
            for h, pos in hands.items():
                assert math.dist(pos, k.hand_world(h)[0]) < 1e-9, (which, n, h)
            for name, item in before.items.items():
                if item.held_by is None and (which != "place" or name != "whisk"):
                    moved = math.dist(item.position, after.items[name].position)
                    assert moved < 0.03, (which, n, skill.phase, name, moved)
            door_before = before.fixtures["drawer"].door_joint
            door_after = after.fixtures["drawer"].door_joint
            assert door_before is not None and door_after is not None
            assert door_after == pytest.approx(door_before, abs=0.02), (which, n, skill.phase)


# ------------------------------------------------------------------ pictures


def test_camera_image_and_png(kitchen: Kitchen, tmp_path: Path) -> None:
    w, h, rgb = kitchen.camera_image(64, 48)
    assert (w, h, len(rgb)) == (64, 48, 64 * 48 * 3)
    assert len(set(rgb)) > 10  # not a blank frame
    _, _, rgb2 = kitchen.camera_image(32, 24, target="kitchen_cabinet")
    assert len(rgb2) == 32 * 24 * 3
    out = write_png(tmp_path / "view.png", w, h, rgb)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert struct.unpack(">II", data[16:24]) == (64, 48)
    idat = data.index(b"IDAT")
    length = struct.unpack(">I", data[idat - 4:idat])[0]
    raw = zlib.decompress(data[idat + 4:idat + 4 + length])
    assert len(raw) == 48 * (1 + 64 * 3)


def test_close_is_overloaded_for_the_door_skill(kitchen: Kitchen) -> None:
    skill = kitchen.close("fridge")
    assert skill is not None and skill.name == "close fridge"
    assert kitchen.skill("close", "fridge").name == "close fridge"
    assert not kitchen.closed
    kitchen.close()
    assert kitchen.closed


def test_a_grasp_whose_item_moved_away_fails_and_holds_nothing(kitchen: Kitchen) -> None:
    # An item knocked away while the hand came down to it is not grasped from afar
    # (a fixed constraint at any distance would carry it a metre below the hand).
    k = kitchen
    ok(k, k.navigate("kitchen_counter"))
    skill = k.grasp("onion")
    step_until_phase(k, skill, "grasp")
    body = k.items["onion"].body
    pos, orn = k.client.getBasePositionAndOrientation(body)
    k.client.resetBasePositionAndOrientation(body, (pos[0], pos[1] - 0.5, pos[2]), orn)
    status, _, _ = run(k, skill)
    assert status is SkillStatus.FAILED
    assert skill.failure is not None and "onion moved out of the" in skill.failure
    state = k.snapshot()
    assert state.robot.left is None and state.robot.right is None


def test_a_hand_passes_over_what_stands_in_its_way(kitchen: Kitchen) -> None:
    # The height a hand travels at over a worktop clears what stands between
    # (a knife brought down diagonally to the counter caught a bowl's rim).
    from sim.skills import PALM_BELOW, PASS_CLEAR, pass_over

    k = kitchen
    ok(k, k.navigate("kitchen_counter"))
    here = k.hand_reading("right").pos
    onion = k.snapshot().items["onion"]
    (ox, oy, _), top = onion.position, onion.aabb[1][2]
    beyond = (2 * ox - here[0], 2 * oy - here[1], here[2])  # the onion is half way
    need = pass_over(k, "right", here, beyond, (k.base[2],))
    assert need == pytest.approx(top + PASS_CLEAR + PALM_BELOW, abs=0.01)
    assert pass_over(k, "right", here, beyond, (k.base[2],), skip={"onion"}) == -math.inf
    assert pass_over(k, "right", here, here, (k.base[2],)) == -math.inf  # nothing under it


def test_the_quick_look_finds_what_the_exact_one_finds(kitchen: Kitchen,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    # The snapshot leaves out, by a world box, the containers too far to hold an
    # item before it tests the item in each one's frame: the same `at` as testing
    # every container (which took half a second in a 400-item kitchen).
    import sim.perception as perception

    k = kitchen
    ok(k, k.navigate("kitchen_counter"))
    ok(k, k.grasp("onion"))
    ok(k, k.navigate("kitchen_cabinet"))
    ok(k, k.open("kitchen_cabinet"))
    ok(k, k.place("onion", "medium_bowl1"))  # in a bowl in the cabinet
    quick = where(k.snapshot())
    monkeypatch.setattr(perception, "_around", lambda pos, boxes: list(boxes[0]))  # every one
    assert where(k.snapshot()) == quick
    assert quick["onion"] == "medium_bowl1" and quick["butter"] == "fridge"


def test_the_boxes_around_a_point_are_those_inside_box_finds() -> None:
    import random

    import sim.perception as perception
    from sim.layout import inside_box

    rng = random.Random(5)
    boxes = []
    for i in range(60):
        lo = tuple(rng.uniform(-2, 2) for _ in range(3))
        boxes.append((f"b{i}", (lo, tuple(c + rng.uniform(0, 1.5) for c in lo))))
    table = perception._table(boxes)
    for _ in range(300):
        pos = tuple(rng.uniform(-2.5, 3) for _ in range(3))
        assert perception._around(pos, table) == [n for n, b in boxes if inside_box(pos, b)]
    lo = boxes[0][1][0]  # on the box's edge: inside, as inside_box has it
    assert "b0" in perception._around(lo, table)
    assert perception._around((0.0, 0.0, 0.0), perception._table([])) == []
