"""Pictures of the kitchen for reports: TinyRenderer (no display) and a
dependency-free PNG writer (zlib + struct), so CI needs neither Pillow nor X.
"""

from __future__ import annotations

import math
import struct
import zlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pybullet as p

from sim.floor_plan import DEFAULT_ROOM

if TYPE_CHECKING:
    from sim.handles import KitchenHandles


def _target_point(k: KitchenHandles, target: str | None) -> tuple[list[float], float]:
    """Where to look and from how far: the room centre, or one fixture/item."""
    if target is None:
        if k.room == DEFAULT_ROOM:
            return [-1.2, 0.0, 0.4], 8.0
        x0, x1, y0, y1 = k.room  # a grown room: all of it in view
        return [(x0 + x1) / 2, (y0 + y1) / 2, 0.4], 1.1 * max(x1 - x0, y1 - y0)
    if target in k.fixtures:
        fb = k.fixtures[target]
        return [fb.pose.pos[0], fb.pose.pos[1], fb.geom.size[2] / 2], 2.2
    if target in k.items:
        pos, _ = k.client.getBasePositionAndOrientation(k.items[target].body)
        return list(pos), 1.5
    if target == "robot":
        x, y, _ = k.base
        return [x, y, 0.8], 3.0
    raise ValueError(f"unknown camera target {target!r}")


def camera_image(
    k: KitchenHandles, width: int = 320, height: int = 240, target: str | None = None
) -> tuple[int, int, bytes]:
    """(width, height, RGB bytes row-major) of an oblique view."""
    look, dist = _target_point(k, target)
    yaw = 90.0 if target is None else _facing_yaw(k, target)
    pitch = -58.0 if target is None else -35.0
    view = p.computeViewMatrixFromYawPitchRoll(look, dist, yaw, pitch, 0.0, 2)
    proj = p.computeProjectionMatrixFOV(60.0, width / height, 0.1, max(50.0, 3 * dist))
    w, h, rgba, _, _ = k.client.getCameraImage(
        width, height, viewMatrix=view, projectionMatrix=proj, renderer=p.ER_TINY_RENDERER,
        shadow=0,
    )
    raw = _as_bytes(rgba, w * h * 4)
    rgb = bytearray(w * h * 3)
    rgb[0::3] = raw[0::4]
    rgb[1::3] = raw[1::4]
    rgb[2::3] = raw[2::4]
    return int(w), int(h), bytes(rgb)


def _facing_yaw(k: KitchenHandles, target: str) -> float:
    """Camera yaw looking at a fixture's front (pybullet yaw is in degrees)."""
    from sim.geometry import quat_yaw

    if target in k.fixtures:
        return math.degrees(quat_yaw(k.fixtures[target].pose.orn)) + 180.0
    return 0.0


def _as_bytes(pixels: Any, n: int) -> bytes:
    """pybullet returns a numpy array or a flat list depending on its build."""
    if hasattr(pixels, "astype"):
        data = bytes(pixels.astype("uint8").tobytes())
    else:
        data = bytes(int(v) & 0xFF for v in pixels)
    if len(data) != n:
        raise ValueError(f"unexpected image buffer size {len(data)} != {n}")
    return data


def write_png(path: str | Path, width: int, height: int, rgb: bytes) -> Path:
    """Write 8-bit RGB as a PNG file using only zlib and struct."""
    if len(rgb) != width * height * 3:
        raise ValueError("rgb must hold width*height*3 bytes")
    stride = width * 3
    raw = b"".join(b"\x00" + rgb[y * stride:(y + 1) * stride] for y in range(height))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + tag + data
                + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    png = (b"\x89PNG\r\n\x1a\n"
           + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 6))
           + chunk(b"IEND", b""))
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(png)
    return out
