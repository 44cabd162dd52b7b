"""The simulated kitchen: one pybullet client per `Kitchen`, built from a Scene.

A Kitchen owns its physics client (DIRECT unless `gui=True`) and never
touches pybullet's implicit client 0, so many kitchens can exist in one
process (tests run hundreds of episodes) and closing one frees its client.

Control flow per tick: the executive calls `step()` on the running skill,
which only moves kinematic targets (base pose, hand poses, motor targets);
then `Kitchen.tick()` interpolates the kinematic bodies over the physics
substeps and advances physics by `tick_seconds`. `snapshot()` reads the world
back from the simulation alone: poses, AABBs, joint angles and constraints.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import replace
from types import TracebackType
from typing import Any, overload

import pybullet as p
from pybullet_utils.bullet_client import BulletClient

from sim import perception
from sim.bodies import (
    DOOR_FORCE,
    KNOB_FORCE,
    BodyBuilder,
    body_aabb,
    body_pose,
)
from sim.boxed_models import boxed_urdf, frozen_urdf
from sim.camera import camera_image as _camera_image
from sim.camera import write_png
from sim.faults import Faults
from sim.floor_plan import plan_floor
from sim.geometry import Pose, Vec3, quat_yaw, up_alignment, wrap_angle, yaw_quat
from sim.handles import HAND_REST, HANDS, PHYSICS_HZ, FixtureBody, Hand, ItemBody
from sim.heat import HeatModel
from sim.layout import (
    FixtureGeometry,
    ItemGeometry,
    fixture_geometry,
    item_geometry,
)
from sim.models import type_knowledge
from sim.nesting import NestingError, nest_scale, scale_note, scaled
from sim.pieces import Slicer
from sim.pieces import peel as peel_off
from sim.quiet import quiet_native_output
from sim.robot import BASE_FORCE, HAND_FORCE, HELD_MASS, base_reading, link_pose, load_robot
from sim.skill import Skill, SkillStatus
from sim.skills import (
    Cut,
    Grasp,
    MoveDoor,
    Navigate,
    Place,
    Retract,
    TurnKnob,
    Wait,
    hand_inside,
)
from sim.urdf_geometry import Visual, joint_index, load_model, measure_fixture, measure_item
from world.pieces import peel_name, piece_names
from world.scene import FixtureSpec, ItemSpec, PropSpec, Scene
from world.state import WorldState

__all__ = ["HANDS", "Kitchen", "write_png"]

# The kitchen draws its own floor; AbeSim's ceiling would hide the room from the camera.
SKIPPED_PROPS = frozenset({"Floor", "Ceiling"})
GRIP_FORCE = 5000.0  # N the grasp constraint may exert: a held item does not turn in the hand
CARRY_REACH = 0.42  # m ahead of the base a carried load may reach (a fixture's front: 0.55)
PENETRATION_M = 0.01  # contacts deeper than this are bodies inside one another
SQUARE_UP = math.cos(math.radians(35))  # tilted less than this, a grasp squares the item

class Kitchen:
    """A pybullet kitchen built from `scene`; see the module docstring."""

    def __init__(self, scene: Scene, gui: bool = False, tick_seconds: float = 0.05,
                 settle_s: float = 0.15) -> None:
        if tick_seconds <= 0:
            raise ValueError("tick_seconds must be positive")
        self._settle_s = settle_s
        self._item_models: dict[str, tuple[ItemGeometry, tuple[Visual, ...]]] = {}
        # items built smaller than their kind to fit the vessel they start in
        self.scaled: dict[str, float] = {}
        self.scene = scene
        self.gui = gui
        self.tick_seconds = tick_seconds
        self.sim_time = 0.0
        self.ticks = 0
        self.faults = Faults()  # armed by tests only
        self._grasps: dict[str, int] = {}  # how often each item was grasped
        self._grasped_tick: dict[str, int] = {}
        self._jam_armed: set[str] = set()
        self._held_dynamics: dict[str, tuple[float, tuple[float, ...]]] = {}
        self._hand_working: dict[str, tuple[str, list[tuple[int, int]]]] = {}
        self._lips: dict[int, int] = {}  # fault bodies (a shelf lip) -> tick they go
        # (tool, item) pairs let through one another now: a cut under way, or one an
        # abort stopped with the blade still down in what it cut (sim/skills.Retract)
        self.passing: set[tuple[str, str]] = set()
        self.cutting: dict[str, tuple[str, ...]] = {}  # tool -> the item and vessel it cuts
        self._substeps = max(1, round(tick_seconds * PHYSICS_HZ))
        self._closed = False
        self._wall_start: float | None = None
        with quiet_native_output():
            self._p: Any = BulletClient(connection_mode=p.GUI if gui else p.DIRECT)
        if self._p._client < 0:
            self._closed = True
            raise RuntimeError("could not start a pybullet client (GUI needs a display)")
        try:
            self._build()
        except BaseException:
            self._disconnect()
            raise

    # ---------------------------------------------------------------- building

    def _build(self) -> None:
        c = self._p
        c.setGravity(0, 0, -9.81)
        c.setTimeStep(self.tick_seconds / self._substeps)
        c.setPhysicsEngineParameter(numSolverIterations=30, deterministicOverlappingPairs=1)
        if self.gui:
            c.configureDebugVisualizer(p.COV_ENABLE_GUI, 0)
            c.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 0)
        builder = BodyBuilder(c)
        self._builder = builder
        names = [f.name for f in self.scene.fixtures] + [i.name for i in self.scene.items]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"duplicate names in scene: {sorted(dup)}")
        models: dict[str, tuple[int, int | None, int | None]] = {}
        geoms = {f.name: self._fixture_geometry(f, models) for f in self.scene.fixtures}
        plan = plan_floor(self.scene.fixtures, geoms)  # SceneLayoutError: no place
        poses = plan.poses
        self.room = plan.room  # the floor drawn follows the room the fixtures need
        self.floor = builder.floor(self.room)
        self.fixtures: dict[str, FixtureBody] = {}
        for spec in self.scene.fixtures:
            geom, flat = geoms[spec.name], poses[spec.name]
            pose = Pose((flat.pos[0], flat.pos[1], spec.z), flat.orn)
            if spec.name in models:
                body, door_joint, knob_joint = models[spec.name]
                builder.place_model(body, pose)
                builder.hold_model_joints(body)
            else:
                built = builder.fixture(geom, pose)
                body, door_joint, knob_joint = built.body, built.door_joint, built.knob_joint
            fb = FixtureBody(spec, geom, pose, body, door_joint, knob_joint,
                             geom.standing_pose(pose))
            self.fixtures[spec.name] = fb
            if fb.door_joint is not None and spec.open:
                assert geom.door is not None
                self._reset_joint(fb, "door", geom.door.open_value)
            if fb.knob_joint is not None and spec.on:
                assert geom.knob is not None
                self._reset_joint(fb, "knob", geom.knob.on_value)
        self.items: dict[str, ItemBody] = {}
        for item_spec in self._placement_order():
            self._add_item(item_spec)
        self.heat = HeatModel({i.name: i.temperature for i in self.scene.items})
        self.props: dict[str, int] = {}
        for prop in (*self.scene.props, *self.scene.other_robots()):
            self._add_prop(prop)
        start = self.scene.robot.at
        if start not in self.fixtures:
            raise ValueError(f"robot starts at unknown fixture {start!r}")
        x, y, yaw = self.fixtures[start].standing
        self._base = (x, y, yaw)
        self._model = load_robot(c, self._robot_kind())
        self.robot = self._model.body
        self.hands: dict[str, Hand] = {}
        for name in ("left", "right"):
            self.hands[name] = Hand(name, self.robot, HAND_REST[name],
                                    link=self._model.hand_links[name])
        targets = self._joint_targets()
        for joint, value in zip(self._model.joints, targets, strict=True):
            c.resetJointState(self.robot, joint, value, 0.0)  # building: the start pose
        self._drawn_targets = targets
        self._drive(targets, [0.0] * len(targets))
        self._robot_seen = self._robot_points()
        self.robot_speed = 0.0  # m/s of the fastest of base and hands over the last tick
        for _ in range(int(self._settle_s * PHYSICS_HZ)):  # let resting contacts settle
            c.stepSimulation()
        for it in self.items.values():
            c.resetBaseVelocity(it.body, [0, 0, 0], [0, 0, 0])
            # settled: sleep now rather than after Bullet's 2 s deactivation time
            c.changeDynamics(it.body, -1, activationState=p.ACTIVATION_STATE_SLEEP)
        if self.gui:
            c.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 1)
            x0, x1, y0, y1 = self.room
            span = max(x1 - x0, y1 - y0)
            c.resetDebugVisualizerCamera(max(9.0, 0.9 * span), -90.0, -60.0,
                                         [(x0 + x1) / 2, (y0 + y1) / 2, 0.0])

    def _placement_order(self) -> list[ItemSpec]:
        """Items whose `at` is a fixture first, then items in vessels already placed."""
        remaining = list(self.scene.items)
        known = set(self.fixtures)
        by_name = {i.name for i in remaining}
        order: list[ItemSpec] = []
        while remaining:
            ready = [i for i in remaining if i.pose is not None or i.at in known]
            if not ready:
                bad = remaining[0]
                if bad.at not in by_name:
                    raise ValueError(f"item {bad.name!r} is at unknown {bad.at!r}")
                raise ValueError(f"items {[i.name for i in remaining]} are nested in a cycle")
            for i in ready:
                order.append(i)
                known.add(i.name)
                remaining.remove(i)
        return order

    def _fixture_geometry(self, spec: FixtureSpec,
                          models: dict[str, tuple[int, int | None, int | None]]
                          ) -> FixtureGeometry:
        """AbeSim's model measured where the scene uses models and the kind has one;
        else the shape drawn from the kind's name."""
        known = type_knowledge(spec.kind) if self.scene.models else None
        if known is None or known.urdf is None:
            return fixture_geometry(spec)
        urdf = str(boxed_urdf(known.urdf))
        probe = load_model(self._p, urdf, fixed=True, merge=False)
        geom, door_name, knob_name = measure_fixture(self._p, probe, known, spec.opens,
                                                     spec.switchable)
        self._p.removeBody(probe)
        body = load_model(self._p, urdf, fixed=True)
        models[spec.name] = (body, joint_index(self._p, body, door_name),
                             joint_index(self._p, body, knob_name))
        return geom

    def _add_item(self, spec: ItemSpec) -> None:
        known = type_knowledge(spec.kind) if self.scene.models else None
        visuals: tuple[Visual, ...] = ()
        if known is not None and known.urdf is not None:
            cached = self._item_models.get(spec.kind)
            if cached is None:
                model = load_model(self._p, str(known.urdf), fixed=False)
                cached = measure_item(self._p, model, known)
                self._p.removeBody(model)
                self._item_models[spec.kind] = cached
            geom, visuals = cached
        else:
            geom = item_geometry(spec.kind)
        if spec.pose is not None:
            pos, orn = spec.pose
            placement = Pose(pos, orn).compose(Pose(geom.offset))
        else:
            vessel = self.items.get(spec.at)
            if vessel is not None:
                factor = nest_scale(spec.name, spec.kind, geom, spec.at, vessel.spec.kind,
                                    vessel.geom)
                if factor < 1.0:
                    geom = scaled(geom, factor)
                    visuals = tuple(replace(v, scale=tuple(s * factor for s in v.scale),
                                            pos=tuple(c * factor for c in v.pos))
                                    for v in visuals)
                    self.scaled[spec.name] = factor
            found = perception.find_placement(self, spec.at, geom, (0.0, math.pi / 2),
                                              start=True)
            if found is None:
                held = sorted(i.spec.name for i in self.items.values() if i.spec.at == spec.at)
                raise NestingError(spec.name, f"no room for {spec.name} in {spec.at}" + (
                    f" beside {', '.join(held)}" if held else ""))
            placement = found
        body = self._builder.item(geom, placement, visuals)
        self.items[spec.name] = ItemBody(spec, geom, body)

    def _add_prop(self, prop: PropSpec) -> None:
        """Scenery and other robots: fixed obstacles where the scene puts them."""
        known = type_knowledge(prop.kind)
        if known is None or known.urdf is None or prop.kind in SKIPPED_PROPS:
            return
        frozen = frozen_urdf(known.urdf, tuple(sorted(prop.joints.items())))
        body = load_model(self._p, str(frozen), fixed=True)
        self._builder.place_model(body, Pose(prop.position, prop.orientation))
        self.props[prop.name] = body

    def _reset_joint(self, fb: FixtureBody, which: str, value: float) -> None:
        joint = fb.door_joint if which == "door" else fb.knob_joint
        assert joint is not None
        self._p.resetJointState(fb.body, joint, value, 0.0)
        self.drive_joint(fb.spec.name, which, value)

    @property
    def notes(self) -> list[str]:
        """What the kitchen built otherwise than the scene says (items scaled to fit)."""
        return [scale_note(name, factor, self.items[name].spec.at)
                for name, factor in self.scaled.items()]

    # ---------------------------------------------------------------- lifecycle

    def _disconnect(self) -> None:
        if not self._closed:
            self._closed = True
            with contextlib.suppress(p.error):
                self._p.disconnect()

    @overload
    def close(self) -> None: ...

    @overload
    def close(self, fixture: str, hand: str | None = None) -> Skill: ...

    def close(self, fixture: str | None = None, hand: str | None = None) -> Skill | None:
        """Without arguments: disconnect the physics client (idempotent).

        With a fixture name: the skill that closes its door (same as `close_door`).
        The two meanings share the name because both are part of the contract.
        """
        if fixture is None:
            self._disconnect()
            return None
        return self.close_door(fixture, hand)

    def disconnect(self) -> None:
        """Release the physics client; the kitchen is unusable afterwards."""
        self._disconnect()

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self) -> Kitchen:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._disconnect()

    def __del__(self) -> None:
        # a forgotten kitchen must not keep its client; never raise from here
        if not getattr(self, "_closed", True):
            with contextlib.suppress(Exception):
                self._disconnect()

    @property
    def client(self) -> Any:
        """The BulletClient, for read-only inspection (tests, camera)."""
        return self._p

    @property
    def client_id(self) -> int:
        return int(self._p._client)

    # ---------------------------------------------------------------- time

    def tick(self) -> None:
        """Advance physics by one tick, sweeping kinematic bodies to their targets."""
        if self._closed:
            raise RuntimeError("kitchen is closed")
        c = self._p
        step = c.stepSimulation
        n = self._substeps
        start, goal = self._drawn_targets, self._joint_targets()
        if goal != start:
            speeds = [(b - a) / self.tick_seconds for a, b in zip(start, goal, strict=True)]
            for k in range(1, n + 1):
                f = k / n
                self._drive([a + (b - a) * f for a, b in zip(start, goal, strict=True)], speeds)
                step()
            self._drive(goal, [0.0] * len(goal))
            self._drawn_targets = goal
        else:
            for _ in range(n):
                step()
        self.sim_time += self.tick_seconds
        self.heat.advance(self, self.tick_seconds)
        seen = self._robot_points()
        self.robot_speed = max(math.dist(a, b) for a, b in zip(seen, self._robot_seen,
                                                                strict=True)) / self.tick_seconds
        self._robot_seen = seen
        if self.faults.slips or self.faults.jammed or self.faults.drops or self.faults.snags \
                or self._lips:
            self._apply_faults()
        self.ticks += 1
        if self.gui:
            now = time.monotonic()
            if self._wall_start is None:
                self._wall_start = now - self.sim_time
            lag = self._wall_start + self.sim_time - now
            if lag > 0:
                time.sleep(lag)

    def run(self, skill: Skill, max_ticks: int = 2000) -> SkillStatus:
        """Step `skill` and tick until it ends (or `max_ticks`); its final status.

        A convenience for tests and scripts; the executive drives skills itself.
        Returns RUNNING if the skill was still going after `max_ticks`.
        """
        status = SkillStatus.RUNNING
        for _ in range(max_ticks):
            status = skill.step()
            self.tick()
            if status is not SkillStatus.RUNNING:
                break
        return status

    # ---------------------------------------------------------------- robot state

    def _robot_kind(self) -> str:
        """The AbeSim robot type our robot is built as (the scene's, else `Abe`)."""
        ours = next((r for r in self.scene.robots if r.name == self.scene.robot.name), None)
        return ours.kind if ours is not None else "Abe"

    def _joint_targets(self) -> list[float]:
        """Motor targets for the commanded base and hand poses, in `RobotModel.joints`
        order. Yaw joints are continuous: each target is the commanded heading
        nearest the joint's last target, so a motor never turns the long way round."""
        last = getattr(self, "_drawn_targets", None)
        x, y, yaw = self._base
        values = [x, y, yaw]
        for name in ("left", "right"):
            h = self.hands[name]
            ox, oy, oz = self._model.hand_origins[name]
            values += [h.local[0] - ox, h.local[1] - oy, h.local[2] - oz, h.yaw, 0.0, 0.0]
        if last is not None:
            for i in (2, 6, 12):
                values[i] = last[i] + wrap_angle(values[i] - last[i])
        return values

    def _drive(self, targets: list[float], speeds: list[float]) -> None:
        joints = self._model.joints
        forces = [BASE_FORCE] * 3 + [HAND_FORCE] * (len(joints) - 3)
        self._p.setJointMotorControlArray(
            self.robot, joints, p.POSITION_CONTROL, targetPositions=targets,
            targetVelocities=speeds, forces=forces, positionGains=[0.3] * len(joints),
            velocityGains=[1.0] * len(joints))

    def hand_reading(self, hand: str) -> Pose:
        """Where physics has a hand's grip frame now (the commanded pose is `hand_pose`)."""
        return link_pose(self._p, self.robot, self.hands[hand].link)

    def base_reading(self) -> Pose:
        """Where physics has the base now (the commanded pose is `base_pose`)."""
        x, y, yaw = base_reading(self._p, self._model)
        return Pose.planar(x, y, yaw)

    def _robot_points(self) -> list[tuple[float, ...]]:
        """Where physics has the base and each hand (a point ahead of the base too, so a
        turn on the spot counts as motion)."""
        x, y, yaw = base_reading(self._p, self._model)
        ahead = (x + 0.3 * math.cos(yaw), y + 0.3 * math.sin(yaw), 0.0)
        return [(x, y, 0.0), ahead, *(self.hand_reading(h).pos for h in self.hands)]

    @property
    def base(self) -> tuple[float, float, float]:
        """The base's commanded (x, y, yaw); reached by the end of the next tick."""
        return self._base

    def set_base(self, x: float, y: float, yaw: float) -> None:
        self._base = (x, y, wrap_angle(yaw))

    def base_pose(self) -> Pose:
        x, y, yaw = self._base
        return Pose.planar(x, y, yaw)

    def hand_pose(self, hand: Hand | str) -> Pose:
        """A hand's commanded world pose (it moves with the base)."""
        h = self.hands[hand] if isinstance(hand, str) else hand
        x, y, yaw = self._base
        return Pose(Pose.planar(x, y, yaw).apply(h.local), yaw_quat(yaw + h.yaw))

    def hand_world(self, hand: str) -> tuple[Vec3, float]:
        pose = self.hand_pose(hand)
        return pose.pos, quat_yaw(pose.orn)

    def set_hand_world(self, hand: str, pos: Vec3, yaw: float) -> None:
        h = self.hands[hand]
        h.local = self.base_pose().inverse_apply(pos)
        h.yaw = wrap_angle(yaw - self._base[2])

    def rest_local(self, hand: str) -> Vec3:
        """Where a hand rests (and carries) in the base frame: drawn in, for a long
        load, so nothing it holds reaches more than CARRY_REACH ahead of the base
        (a 63 cm knife held at rest would poke into the cabinet it stands at).
        The reach is the load's as it will be held at rest, square to the base: a
        knife held across for a cut points ahead once the hand turns back, and
        drawn in for its width only, its blade came down on the bowl it had cut in."""
        x, y, z = HAND_REST[hand]
        h = self.hands[hand]
        if not h.carried:
            return x, y, z
        grip = self.hand_reading(hand)
        ahead = 0.0
        for name in h.carried:
            lo, hi = body_aabb(self._p, self.items[name].body)
            for cx in (lo[0], hi[0]):
                for cy in (lo[1], hi[1]):
                    ahead = max(ahead, grip.inverse_apply((cx, cy, grip.pos[2]))[0])
        return min(x, max(-0.1, CARRY_REACH - ahead)), y, z

    def rest_world(self, hand: str) -> Vec3:
        """Where a hand rests (and carries) relative to the current base."""
        return self.base_pose().apply(self.rest_local(hand))

    # ---------------------------------------------------------------- joints

    def _joint_index(self, fixture: str, which: str) -> int | None:
        fb = self.fixtures[fixture]
        return fb.door_joint if which == "door" else fb.knob_joint

    def joint_value(self, fixture: str, which: str = "door") -> float | None:
        """The door/drawer or knob joint position read from physics."""
        joint = self._joint_index(fixture, which)
        if joint is None:
            return None
        return float(self._p.getJointState(self.fixtures[fixture].body, joint)[0])

    def drive_joint(self, fixture: str, which: str, target: float) -> None:
        """Set the position motor's target; physics moves the joint in tick()."""
        fb = self.fixtures[fixture]
        joint = self._joint_index(fixture, which)
        if joint is None:
            raise ValueError(f"{fixture} has no {which}")
        if which == "door":
            fb.door_target = target
        else:
            fb.knob_target = target
        self._builder.hold_joint(fb.body, joint, target,
                                 DOOR_FORCE if which == "door" else KNOB_FORCE)

    def hold_joint_here(self, fixture: str, which: str) -> None:
        """Freeze a joint where it is now (used when a skill is cancelled)."""
        value = self.joint_value(fixture, which)
        if value is not None:
            self.drive_joint(fixture, which, value)

    def hand_works(self, hand: str, fixture: str | None) -> None:
        """Let `hand`, and what it holds, pass through `fixture` while the robot
        works its door or knob, or through no fixture again (None). A gripper's
        fingers close around a handle rather than bounce off the door, and the
        robot stands where AbeSim stands it, closer to a fridge than its door is
        wide: the door's sweep passes the idle hand as it would a person's
        shoulder."""
        h = self.hands[hand]
        old = self._hand_working.get(hand)
        if old is not None and old[0] == fixture:
            return
        if old is not None:
            self._filter_fixture(old[0], old[1], 1)
            del self._hand_working[hand]
        if fixture is not None:
            parts = [(self.robot, h.link), *((self.items[n].body, -1) for n in h.carried)]
            self._filter_fixture(fixture, parts, 0)
            self._hand_working[hand] = (fixture, parts)

    def _filter_fixture(self, fixture: str, parts: list[tuple[int, int]], enable: int) -> None:
        body = self.fixtures[fixture].body
        for link in range(-1, self._p.getNumJoints(body)):
            for other, other_link in parts:
                self._p.setCollisionFilterPair(other, body, other_link, link, enable)

    # ---------------------------------------------------------------- grasping

    def wake(self, items: Iterable[str]) -> None:
        """Wake sleeping items that are about to be moved by something other
        than a contact (a constraint, or a drawer they ride in)."""
        for name in items:
            self._p.changeDynamics(self.items[name].body, -1,
                                   activationState=p.ACTIVATION_STATE_WAKE_UP)

    def attach(self, hand: str, item: str) -> None:
        """Grasp: a fixed constraint hand->item at their current relative pose.

        A held item collides with fixtures and other items as it did on the
        shelf (so a carried pan cannot sweep through a shelf: the hand is
        stopped, see `hand_blockers`), but not with the robot's hands; if it is a
        vessel, what lies in it is tied to it the same way, so a bowl carries its
        onion without the two jostling.
        """
        h = self.hands[hand]
        if h.grasp is not None:
            raise RuntimeError(f"{hand} hand already holds {h.item}")
        it = self.items[item]
        c = self._p
        hand_pose = self.hand_reading(hand)
        item_pose = body_pose(c, it.body)
        if up_alignment(item_pose.orn) > SQUARE_UP:
            # a grip squares an item that a drawer's ride or a knock left tilted
            item_pose = Pose(item_pose.pos, yaw_quat(quat_yaw(item_pose.orn)))
        rel = hand_pose.inverse().compose(item_pose)
        h.grasp = int(c.createConstraint(h.body, h.link, it.body, -1, p.JOINT_FIXED, [0, 0, 0],
                                         list(rel.pos), [0, 0, 0], list(rel.orn)))
        c.changeConstraint(h.grasp, maxForce=GRIP_FORCE)
        h.item = item
        h.carried = [item]
        self._grasps[item] = self._grasps.get(item, 0) + 1
        self._grasped_tick[item] = self.ticks
        if it.geom.vessel:
            state = self.snapshot()
            for inner in sorted(state.inside_transitively(item)):
                ib = self.items[inner]
                parent = self.items[state.items[inner].at or item]
                rel_in = body_pose(c, parent.body).inverse().compose(body_pose(c, ib.body))
                cid = int(c.createConstraint(parent.body, -1, ib.body, -1, p.JOINT_FIXED,
                                             [0, 0, 0], list(rel_in.pos), [0, 0, 0],
                                             list(rel_in.orn)))
                c.changeConstraint(cid, maxForce=200.0)
                h.glue.append(cid)
                h.carried.append(inner)
        for name in h.carried:
            body = self.items[name].body
            info = c.getDynamicsInfo(body, -1)
            self._held_dynamics[name] = (info[0], tuple(info[2]))
            # carried, an item weighs as little as the hand's links (AbeSim's are
            # 0.1 kg): a constraint between bodies of very different masses is
            # one the solver cannot keep, and the wrist would wobble under a bowl
            scale = HELD_MASS / max(info[0], 1e-6)
            c.changeDynamics(body, -1, mass=HELD_MASS,
                             localInertiaDiagonal=[v * scale for v in info[2]])
        self._carried_pairs(h, enable=0)
        for name in h.carried:
            body = self.items[name].body
            # a sleeping body ignores its constraint when the hand moves
            c.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
            c.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP)

    def _carried_pairs(self, h: Hand, enable: int) -> None:
        """Switch off (or back on) contacts between what a hand carries and the
        robot's hands, and among the carried items themselves."""
        c = self._p
        bodies = [self.items[n].body for n in h.carried]
        for i, body in enumerate(bodies):
            for other in self.hands.values():
                c.setCollisionFilterPair(self.robot, body, other.link, -1, enable)
            for inner in bodies[i + 1:]:
                c.setCollisionFilterPair(body, inner, -1, -1, enable)

    def pass_through(self, a: str, b: str, allowed: bool) -> None:
        """Let two items overlap (a blade going through what it cuts) or not."""
        self._p.setCollisionFilterPair(self.items[a].body, self.items[b].body, -1, -1,
                                       0 if allowed else 1)
        if allowed:
            self.passing.add((a, b))
        else:
            self.passing.discard((a, b))

    def hand_blockers(self, hand: str) -> list[str]:
        """What the hand, or what it carries, is touching now (names, sorted)."""
        c = self._p
        h = self.hands[hand]
        names = {it.body: n for n, it in self.items.items()}
        names.update({fb.body: n for n, fb in self.fixtures.items()})
        names.update({body: n for n, body in self.props.items()})
        names.update({body: "a snag" for body in self._lips})
        carried = {self.items[n].body for n in h.carried}
        touching: set[str] = set()
        contacts = list(c.getContactPoints(bodyA=self.robot, linkIndexA=h.link))
        for body in carried:
            contacts += c.getContactPoints(bodyA=body)
        for contact in contacts:
            other = contact[2]
            if other in carried or other == self.robot:
                continue
            touching.add(names.get(other, "the floor" if other == self.floor else "something"))
        return sorted(touching)

    def _drop_in_path(self) -> None:
        """A fault: an item falls onto the floor where the test says (the path)."""
        for item, (tick, x, y) in list(self.faults.drops.items()):
            if self.ticks < tick:
                continue
            del self.faults.drops[item]
            geom = self.items[item].geom
            self._p.resetBasePositionAndOrientation(
                self.items[item].body, [x, y, geom.half[2] + 0.01], [0, 0, 0, 1])
            self.wake([item])
            self.faults.log.append(f"tick {self.ticks}: {item} fell onto the floor at "
                                   f"({x:.2f}, {y:.2f}), in the robot's path")

    def _snag(self) -> None:
        """A fault: a held item inside a storage catches on its edge: a static plate
        stands just in front of it for a while (the way out is blocked), then
        it comes free."""
        for body, until in list(self._lips.items()):
            if self.ticks >= until:
                self._p.removeBody(body)
                del self._lips[body]
                self.faults.log.append(f"tick {self.ticks}: the snag lets go")
        for name, h in self.hands.items():
            item = h.item
            if item is None or item not in self.faults.snags:
                continue
            inside = hand_inside(self, name)
            if inside is None:
                continue
            ticks = self.faults.snags.pop(item)
            lo, hi = body_aabb(self._p, self.items[item].body)
            base = self.base_reading()
            centre = base.inverse_apply(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0))
            deep = max(hi[0] - lo[0], hi[1] - lo[1]) / 2
            x, y, _ = base.apply((centre[0] - deep - 0.08, centre[1], 0.0))
            half = [0.01, deep + 0.1, 0.25]
            col = self._p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
            plate = int(self._p.createMultiBody(0, col, -1, [x, y, lo[2] + 0.26],
                                                list(yaw_quat(self._base[2]))))
            self._lips[plate] = self.ticks + ticks
            self.faults.log.append(f"tick {self.ticks}: {item} caught on the edge of {inside}")

    def _apply_faults(self) -> None:
        if self.faults.snags or self._lips:
            self._snag()
        if self.faults.drops:
            self._drop_in_path()
        for name, h in self.hands.items():
            if h.item is None:
                continue
            for slip in self.faults.slips:
                if (slip.item == h.item and self._grasps.get(h.item) == slip.on_grasp
                        and self.ticks - self._grasped_tick[h.item] >= slip.after_ticks):
                    self.faults.log.append(f"tick {self.ticks}: {h.item} slipped out of "
                                           f"the {name} hand")
                    self.faults.slips.remove(slip)
                    self.detach(name)
                    break
        for fixture, fraction in self.faults.jammed.items():
            fb = self.fixtures[fixture]
            door = fb.geom.door
            if door is None or fb.door_target is None:
                continue
            # in fractions of open: AbeSim's doors open towards negative angles
            opened = (self.joint_value(fixture, "door") or 0.0) / door.open_value
            if opened > fraction:  # it jams only on the way shut, once it has been opened
                self._jam_armed.add(fixture)
            if fixture in self._jam_armed and fb.door_target / door.open_value < fraction:
                self.drive_joint(fixture, "door", fraction * door.open_value)
                if not self.faults.log or "springs back" not in self.faults.log[-1]:
                    self.faults.log.append(f"tick {self.ticks}: {fixture} door springs back")

    def detach(self, hand: str) -> str | None:
        """Release: remove the grasp (and glue) constraints, restore collisions."""
        h = self.hands[hand]
        if h.grasp is None:
            return None
        c = self._p
        for cid in [h.grasp, *h.glue]:
            c.removeConstraint(cid)
        self._carried_pairs(h, enable=1)
        for name in h.carried:
            body = self.items[name].body
            mass, inertia = self._held_dynamics.pop(name)
            c.changeDynamics(body, -1, mass=mass, localInertiaDiagonal=list(inertia))
            c.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0])
            c.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING)
        self.wake(h.carried)
        item = h.item
        h.grasp, h.item, h.glue, h.carried = None, None, [], []
        return item

    # ---------------------------------------------------------------- pieces (sim.pieces)

    def add_body(self, spec: ItemSpec, geom: ItemGeometry, pose: Pose) -> None:
        """A new item built at `pose`: a piece cut off, a peel (sim.pieces)."""
        self.items[spec.name] = ItemBody(spec, geom, self._builder.item(geom, pose))

    def remove_body(self, name: str) -> None:
        """An item gone from the kitchen: cut into pieces (sim.pieces)."""
        it = self.items.pop(name)
        self._p.removeBody(it.body)
        self.heat.remove(name)
        self.passing = {pair for pair in self.passing if name not in pair}

    # ---------------------------------------------------------------- perception

    def penetrations(self, depth: float = PENETRATION_M) -> list[str]:
        """Bodies sunk into one another deeper than `depth`, read from the contact
        points physics keeps (an item inside a shelf's wall, a hand in a door):
        what a motion set by force would leave, and what the sweep checks for."""
        c = self._p
        names = {it.body: n for n, it in self.items.items()}
        names.update({fb.body: n for n, fb in self.fixtures.items()})
        names.update({body: n for n, body in self.props.items()})
        names[self.floor] = "the floor"
        hands = {h.link: f"the {n} hand" for n, h in self.hands.items()}
        found: dict[tuple[str, str], float] = {}
        for contact in c.getContactPoints():
            if contact[8] >= -depth:
                continue
            sides = []
            for body, link in ((contact[1], contact[3]), (contact[2], contact[4])):
                sides.append(hands.get(link, "the robot") if body == self.robot
                             else names.get(body, f"body {body}"))
            pair = (min(sides), max(sides))
            found[pair] = max(found.get(pair, 0.0), -contact[8])
        return [f"{a} into {b} by {d * 1000:.0f} mm" for (a, b), d in sorted(found.items())]

    def snapshot(self) -> WorldState:
        """What the robot sees now, read from the simulation only."""
        return perception.snapshot(self)

    def camera_image(
        self, width: int = 320, height: int = 240, target: str | None = None
    ) -> tuple[int, int, bytes]:
        """An RGB overview of the kitchen (or of `target`) with the TinyRenderer."""
        return _camera_image(self, width, height, target)

    # ---------------------------------------------------------------- skills

    def navigate(self, target: str) -> Skill:
        return Navigate(self, target)

    def open(self, fixture: str, hand: str | None = None) -> Skill:
        return MoveDoor(self, fixture, hand, opening=True)

    def close_door(self, fixture: str, hand: str | None = None) -> Skill:
        return MoveDoor(self, fixture, hand, opening=False)

    def turn_on(self, device: str, hand: str | None = None) -> Skill:
        return TurnKnob(self, device, hand, on=True)

    def turn_off(self, device: str, hand: str | None = None) -> Skill:
        return TurnKnob(self, device, hand, on=False)

    def grasp(self, item: str, hand: str | None = None) -> Skill:
        return Grasp(self, item, hand)

    def place(self, item: str, destination: str) -> Skill:
        return Place(self, item, destination)

    def cut(self, object: str, tool: str, strokes: int = 4,
            pieces: Sequence[str] | None = None) -> Skill:
        """Cut `object` into one piece per stroke, named `pieces` (default: world.pieces).
        Started again (a resumed cut), it makes only the pieces not made yet."""
        names = list(pieces) if pieces is not None else piece_names(object, strokes, self.items)
        left = [n for n in names[:strokes] if n not in self.items]
        if not left and object not in self.items:
            return self.wait(0.0)  # cut already: nothing left to do
        return Cut(self, object, tool, len(left), on_stroke=Slicer(self, object, left).stroke)

    def peel(self, object: str, tool: str, strokes: int = 4, peel: str | None = None) -> Skill:
        """Peel `object`: after the last stroke its peel (named `peel`) lies beside it."""
        name = peel or peel_name(object, self.items)

        def stroke(done: int) -> None:
            if done == strokes:
                peel_off(self, object, name)

        return Cut(self, object, tool, strokes, verb="peel", on_stroke=stroke)

    def retract(self) -> Retract:
        """Back every hand that is inside a storage out of it (sim.skills.Retract)."""
        return Retract(self)

    def wait(self, seconds: float) -> Skill:
        return Wait(self, seconds)

    def skill(self, action: str, *args: Any, **kwargs: Any) -> Skill:
        """A skill by action name ("navigate", "open", "close", "turn_on", ...)."""
        factories: dict[str, Callable[..., Skill]] = {
            "navigate": self.navigate, "open": self.open, "close": self.close_door,
            "close_door": self.close_door, "turn_on": self.turn_on, "turn_off": self.turn_off,
            "grasp": self.grasp, "place": self.place, "cut": self.cut, "peel": self.peel,
            "wait": self.wait,
        }
        key = action.replace("-", "_").lower()
        if key not in factories:
            raise ValueError(f"unknown skill {action!r}")
        return factories[key](*args, **kwargs)
