"""The kitchen's shape model without physics: kind names to shapes, fixture
poses, free-space search and the small pose algebra the skills rely on."""

from __future__ import annotations

import math

import pytest

from sim.floor_plan import DEFAULT_POSES, resolve_fixture_poses
from sim.geometry import Pose, quat_mul, quat_yaw, rotated_half_extents, wrap_angle, yaw_quat
from sim.layout import (
    Level,
    find_spot,
    fixture_family,
    fixture_geometry,
    item_geometry,
)
from world.scene import FixtureSpec


@pytest.mark.parametrize(
    ("kind", "shape"),
    [
        ("MediumBowl", "vessel"), ("CookingPot", "vessel"), ("FryingPan", "vessel"),
        ("Colander", "vessel"), ("CookingKnife", "box"), ("Whisk", "box"),
        ("Onion", "sphere"), ("Apple", "sphere"), ("Egg", "sphere"),
        ("SugarBag", "box"), ("BakingTray", "box"), ("CuttingBoard", "box"),
        ("Gizmo", "box"),
    ],
)
def test_item_shapes_from_kind_names(kind: str, shape: str) -> None:
    assert item_geometry(kind).shape == shape


def test_item_sizes() -> None:
    assert item_geometry("SmallBowl").radius < item_geometry("MediumBowl").radius
    assert item_geometry("LargeBowl").radius > item_geometry("MediumBowl").radius
    tray = item_geometry("BakingTray").half
    assert tray[2] < 0.03 < tray[0]  # flat
    knife = item_geometry("CookingKnife").half
    assert knife[0] > 5 * knife[1]  # thin
    assert item_geometry("Gizmo").half == pytest.approx((0.05, 0.05, 0.05))
    bowl = item_geometry("MediumBowl")
    apple = item_geometry("Apple")
    assert bowl.level.x1 - bowl.level.x0 > 2 * apple.radius  # an apple fits in a bowl


@pytest.mark.parametrize(
    ("kind", "family"),
    [("KitchenCounter", "counter"), ("KitchenCabinet", "cabinet"), ("Drawer", "drawer"),
     ("Fridge", "fridge"), ("Oven", "oven"), ("Dishwasher", "storage")],
)
def test_fixture_families(kind: str, family: str) -> None:
    assert fixture_family(kind) == family


def test_doors_and_knobs_follow_the_spec() -> None:
    oven = fixture_geometry(FixtureSpec("oven", "Oven", opens=True, switchable=True))
    assert oven.door is not None and oven.door.joint == "hinge" and oven.knob is not None
    drawer = fixture_geometry(FixtureSpec("d", "Drawer", opens=True))
    assert drawer.door is not None and drawer.door.carries_contents and drawer.knob is None
    shelf = fixture_geometry(FixtureSpec("s", "Shelf"))
    assert shelf.door is None and shelf.knob is None and len(shelf.levels) == 2
    counter = fixture_geometry(FixtureSpec("c", "KitchenCounter"))
    assert counter.surface and counter.levels[0].z == pytest.approx(counter.size[2])


def test_default_layout_is_abesims_and_extras_go_along_walls() -> None:
    specs = [
        FixtureSpec("kitchen_counter", "KitchenCounter"),
        FixtureSpec("kitchen_cabinet", "KitchenCabinet", opens=True),
        FixtureSpec("drawer", "Drawer", opens=True),
        FixtureSpec("fridge", "Fridge", opens=True),
        FixtureSpec("oven", "Oven", opens=True, switchable=True),
        *(FixtureSpec(f"extra{i}", "Pantry" if i % 2 else "Dishwasher", opens=True)
          for i in range(6)),
        FixtureSpec("island", "KitchenIsland", pose=(1.0, 0.0, 0.3)),
    ]
    geoms = {s.name: fixture_geometry(s) for s in specs}
    poses = resolve_fixture_poses(specs, geoms)
    for name, fam in (("kitchen_counter", "counter"), ("kitchen_cabinet", "cabinet"),
                      ("fridge", "fridge"), ("oven", "oven"), ("drawer", "drawer")):
        x, y, yaw = DEFAULT_POSES[fam]
        assert poses[name].pos[:2] == pytest.approx((x, y))
        assert wrap_angle(quat_yaw(poses[name].orn) - yaw) == pytest.approx(0.0, abs=1e-9)
    assert poses["island"].pos[:2] == pytest.approx((1.0, 0.0))
    boxes = {n: geoms[n].footprint(p, standing_zone=False) for n, p in poses.items()}
    names = list(boxes)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            ba, bb = boxes[a], boxes[b]
            apart = ba[1] <= bb[0] or bb[1] <= ba[0] or ba[3] <= bb[2] or bb[3] <= ba[2]
            assert apart, (a, b)
    # every standing spot is unambiguous (the robot's "at" radius is 0.3 m)
    spots = [geoms[n].standing_pose(p)[:2] for n, p in poses.items()]
    for i, sa in enumerate(spots):
        for sb in spots[i + 1:]:
            assert math.dist(sa, sb) > 0.6


def test_find_spot_packs_and_reports_full() -> None:
    level = Level(-0.5, 0.5, -0.2, 0.2, 0.0, 0.3)
    half = (0.1, 0.1, 0.05)
    taken: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = []
    for _ in range(8):
        spot = find_spot(level, half, taken)
        if spot is None:
            break
        x, y = spot
        assert -0.4 - 1e-9 <= x <= 0.4 + 1e-9 and -0.1 - 1e-9 <= y <= 0.1 + 1e-9
        for lo, hi in taken:  # no overlap with what is already there
            assert x + 0.1 <= lo[0] or x - 0.1 >= hi[0] or y + 0.1 <= lo[1] or y - 0.1 >= hi[1]
        taken.append(((x - 0.1, y - 0.1, 0.0), (x + 0.1, y + 0.1, 0.1)))
    assert len(taken) == 4  # 1.0 m of shelf holds four 0.2 m boxes with gaps
    assert find_spot(level, (0.05, 0.05, 0.2), []) is None  # too tall
    assert find_spot(level, (0.6, 0.05, 0.05), []) is None  # too wide
    # obstacles above the level's height range do not block it
    assert find_spot(level, half, [((-1, -1, 0.5), (1, 1, 0.6))]) is not None


def test_pose_algebra() -> None:
    a = Pose((1.0, 2.0, 0.5), yaw_quat(0.7))
    b = Pose((0.3, -0.2, 0.1), yaw_quat(-1.2))
    ab = a.compose(b)
    assert a.inverse().compose(ab).pos == pytest.approx(b.pos)
    assert quat_yaw(ab.orn) == pytest.approx(wrap_angle(0.7 - 1.2))
    p = (0.4, 0.5, 0.6)
    assert a.inverse_apply(a.apply(p)) == pytest.approx(p)
    q = quat_mul(yaw_quat(math.pi / 2), yaw_quat(0.0))
    assert rotated_half_extents(q, (0.3, 0.1, 0.05)) == pytest.approx((0.1, 0.3, 0.05))
