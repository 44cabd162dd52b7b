"""Small rigid-body math in pure Python, so layout and free-space search can be
unit-tested and run without a physics client.

Quaternions are (x, y, z, w) like pybullet's; rotations are 3x3 row-major
tuples. Only what the kitchen needs: yaw rotations, composing poses, and the
axis-aligned half extents of a rotated box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

IDENTITY_QUAT: Quat = (0.0, 0.0, 0.0, 1.0)


def yaw_quat(yaw: float) -> Quat:
    """The quaternion of a rotation by `yaw` radians about +z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def quat_mul(a: Quat, b: Quat) -> Quat:
    """Hamilton product a*b: first rotate by b, then by a."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_conj(q: Quat) -> Quat:
    """The inverse of a unit quaternion."""
    return (-q[0], -q[1], -q[2], q[3])


def quat_matrix(q: Quat) -> Mat3:
    """The rotation matrix of a unit quaternion."""
    x, y, z, w = q
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def rotate(q: Quat, v: Vec3) -> Vec3:
    """v rotated by q."""
    m = quat_matrix(q)
    return (
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    )


def quat_yaw(q: Quat) -> float:
    """The heading of the body's x axis projected on the floor."""
    m = quat_matrix(q)
    return math.atan2(m[1][0], m[0][0])


def up_alignment(q: Quat) -> float:
    """How upright a body is: the z component of its z axis (1 = upright)."""
    return quat_matrix(q)[2][2]


def rotated_half_extents(q: Quat, half: Vec3) -> Vec3:
    """Half extents of the axis-aligned box around a box of `half` rotated by q."""
    m = quat_matrix(q)
    return (
        abs(m[0][0]) * half[0] + abs(m[0][1]) * half[1] + abs(m[0][2]) * half[2],
        abs(m[1][0]) * half[0] + abs(m[1][1]) * half[1] + abs(m[1][2]) * half[2],
        abs(m[2][0]) * half[0] + abs(m[2][1]) * half[1] + abs(m[2][2]) * half[2],
    )


@dataclass(frozen=True)
class Pose:
    """A rigid transform: position and orientation in some parent frame."""

    pos: Vec3
    orn: Quat = IDENTITY_QUAT

    def apply(self, v: Vec3) -> Vec3:
        """A point given in this frame, expressed in the parent frame."""
        r = rotate(self.orn, v)
        return (r[0] + self.pos[0], r[1] + self.pos[1], r[2] + self.pos[2])

    def inverse_apply(self, v: Vec3) -> Vec3:
        """A point given in the parent frame, expressed in this frame."""
        d = (v[0] - self.pos[0], v[1] - self.pos[1], v[2] - self.pos[2])
        return rotate(quat_conj(self.orn), d)

    def compose(self, other: Pose) -> Pose:
        """self * other: `other` is given in this frame."""
        return Pose(self.apply(other.pos), quat_mul(self.orn, other.orn))

    def inverse(self) -> Pose:
        inv = quat_conj(self.orn)
        p = rotate(inv, self.pos)
        return Pose((-p[0], -p[1], -p[2]), inv)

    @staticmethod
    def planar(x: float, y: float, yaw: float, z: float = 0.0) -> Pose:
        return Pose((x, y, z), yaw_quat(yaw))


def wrap_angle(a: float) -> float:
    """a mapped into (-pi, pi], so turns take the short way round."""
    return math.atan2(math.sin(a), math.cos(a))


def step_towards(current: Vec3, target: Vec3, max_step: float) -> tuple[Vec3, bool]:
    """Move at most `max_step` along the straight line to `target`; True when there."""
    d = (target[0] - current[0], target[1] - current[1], target[2] - current[2])
    dist = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    if dist <= max_step:
        return target, True
    f = max_step / dist
    return (current[0] + d[0] * f, current[1] + d[1] * f, current[2] + d[2] * f), False


def step_angle(current: float, target: float, max_step: float) -> tuple[float, bool]:
    """Turn at most `max_step` the short way towards `target`; True when there."""
    d = wrap_angle(target - current)
    if abs(d) <= max_step:
        return target, True
    return wrap_angle(current + math.copysign(max_step, d)), False


def distance(a: Vec3, b: Vec3) -> float:
    return math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


def planar_distance(a: Vec3, b: Vec3) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
