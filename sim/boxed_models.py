"""AbeSim's fixture models with each link colliding as a box.

AbeSim's fixtures collide as their meshes (pybullet makes each a convex hull
of hundreds of vertices), and every item resting on a shelf or a counter is
then a hull-against-primitive contact in every physics step: the default
scene ticked at 6.5x real time, bowls on the cabinet's shelves costing most.
Each of those links is a panel (a shelf, a wall, a door, a worktop), so a box
the size of its mesh's bounds is the same surface for physics at a fraction
of the cost. The meshes stay as the look.

The boxed copy of a URDF is written once into the model cache (pybullet
loads URDFs from files only; reading the meshes' bounds and writing the copy
was a tenth of a run's start), keyed by the model folder's files and this
module, with the meshes named by absolute path so they still come from the
vendored model. Where the cache cannot be written, a temporary folder of the
process's own serves.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import math
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable
from functools import lru_cache
from pathlib import Path

import pybullet as p

from planning.cache_home import cache_home
from sim.geometry import Vec3, rotate

CACHE_ENV = "KITCHEN_MODEL_CACHE"  # where boxed and frozen URDF copies are kept

_folder: Path | None = None


def scratch_folder() -> Path:
    global _folder
    if _folder is None or not _folder.is_dir():
        _folder = Path(tempfile.mkdtemp(prefix="kitchen-boxed-models-"))
        atexit.register(shutil.rmtree, _folder, True)
    return _folder


def kept_urdf(name: str, source: Path, extra: str, write: Callable[[Path], None],
              keyed_by: Iterable[Path] = ()) -> Path:
    """The cached file `write` makes from the model at `source` (its folder's files,
    this module, the `keyed_by` files (the writer's module) and `extra` key it),
    made now if it is not there yet."""
    folder = source.resolve().parent
    digest = hashlib.sha256(f"{source.resolve()}|{extra}|".encode())
    for path in [*sorted([*folder.iterdir(), Path(__file__)]), *keyed_by]:
        with contextlib.suppress(OSError):
            st = path.stat()
            digest.update(f"{path.name}|{st.st_size}|{st.st_mtime_ns}|".encode())
    try:
        home = cache_home("models", CACHE_ENV)
        out = home / f"{name}-{digest.hexdigest()[:20]}.urdf"
        if out.is_file():
            return out
        home.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=home, suffix=".part", delete=False) as part:
            pass
        write(Path(part.name))
        os.replace(part.name, out)
        return out
    except OSError:
        out = scratch_folder() / f"{name}.urdf"
        write(out)
        return out


@lru_cache(maxsize=64)
def mesh_bounds(path: Path) -> tuple[Vec3, Vec3]:
    """The axis-aligned bounds of an OBJ file's vertices, in its own frame."""
    lo = [math.inf] * 3
    hi = [-math.inf] * 3
    with path.open(encoding="utf-8", errors="replace") as obj:
        for line in obj:
            if not line.startswith("v "):
                continue
            xyz = [float(v) for v in line.split()[1:4]]
            for i in range(3):
                lo[i] = min(lo[i], xyz[i])
                hi[i] = max(hi[i], xyz[i])
    if lo[0] == math.inf:
        raise ValueError(f"{path}: no vertices")
    return (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])


def _floats(text: str | None, default: Vec3) -> Vec3:
    if not text:
        return default
    values = [float(v) for v in text.split()]
    return (values[0], values[1], values[2])


def _rotate_rpy(rpy: Vec3, v: Vec3) -> Vec3:
    """`v` rotated by a URDF roll-pitch-yaw."""
    return rotate(tuple(p.getQuaternionFromEuler(rpy)), v)  # type: ignore[arg-type]


def _box_for(collision: ET.Element, mesh: ET.Element) -> None:
    """Replace a collision's mesh by the box of its bounds, at the same frame."""
    scale = _floats(mesh.get("scale"), (1.0, 1.0, 1.0))
    lo, hi = mesh_bounds(Path(str(mesh.get("filename"))))
    size = tuple(abs(hi[i] - lo[i]) * abs(scale[i]) for i in range(3))
    centre = tuple((hi[i] + lo[i]) / 2 * scale[i] for i in range(3))
    origin = collision.find("origin")
    if origin is None:
        origin = ET.SubElement(collision, "origin")
    xyz = _floats(origin.get("xyz"), (0.0, 0.0, 0.0))
    rpy = _floats(origin.get("rpy"), (0.0, 0.0, 0.0))
    shift = _rotate_rpy(rpy, centre)  # type: ignore[arg-type]
    origin.set("xyz", " ".join(f"{xyz[i] + shift[i]:.6f}" for i in range(3)))
    origin.set("rpy", " ".join(f"{v:.6f}" for v in rpy))
    geometry = collision.find("geometry")
    assert geometry is not None
    geometry.remove(mesh)
    ET.SubElement(geometry, "box", size=" ".join(f"{max(s, 0.002):.6f}" for s in size))


@lru_cache(maxsize=64)
def boxed_urdf(path: Path) -> Path:
    """A copy of the URDF at `path` whose collision meshes are boxes (see above)."""
    folder = path.resolve().parent

    def write(out: Path) -> None:
        tree = ET.parse(path)
        for mesh in tree.iter("mesh"):  # absolute, and resolved before boxing
            mesh.set("filename", str((folder / str(mesh.get("filename"))).resolve()))
        for collision in tree.iter("collision"):
            geometry = collision.find("geometry")
            mesh = geometry.find("mesh") if geometry is not None else None
            if mesh is not None:
                _box_for(collision, mesh)
        tree.write(out, encoding="unicode")

    return kept_urdf(f"{folder.name}-{path.stem}", path, "boxed", write)


def _frozen_origin(joint: ET.Element, value: float) -> None:
    """Fold a joint's position into its origin, so it can become a fixed joint."""
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    xyz = _floats(origin.get("xyz"), (0.0, 0.0, 0.0))
    rpy = _floats(origin.get("rpy"), (0.0, 0.0, 0.0))
    axis_el = joint.find("axis")
    axis = _floats(axis_el.get("xyz") if axis_el is not None else None, (1.0, 0.0, 0.0))
    if joint.get("type") == "prismatic":
        shift = _rotate_rpy(rpy, (axis[0] * value, axis[1] * value, axis[2] * value))
        xyz = (xyz[0] + shift[0], xyz[1] + shift[1], xyz[2] + shift[2])
    else:
        s = math.sin(value / 2)
        turn = (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(value / 2))
        orn = p.multiplyTransforms((0, 0, 0), p.getQuaternionFromEuler(rpy), (0, 0, 0), turn)[1]
        rpy = tuple(p.getEulerFromQuaternion(orn))  # type: ignore[assignment]
    origin.set("xyz", " ".join(f"{v:.6f}" for v in xyz))
    origin.set("rpy", " ".join(f"{v:.6f}" for v in rpy))


@lru_cache(maxsize=64)
def frozen_urdf(path: Path, joints: tuple[tuple[str, float], ...] = ()) -> Path:
    """The boxed copy of a URDF with every joint fixed where `joints` puts it
    (0 for the others): an obstacle robot that never moves then costs physics
    nothing per step, where its free joints cost as much as the rest of the
    kitchen's bodies together."""
    def write(out: Path) -> None:
        tree = ET.parse(boxed_urdf(path))
        values = dict(joints)
        for joint in tree.iter("joint"):
            if joint.get("type") in ("prismatic", "revolute", "continuous"):
                _frozen_origin(joint, values.get(str(joint.get("name")), 0.0))
                joint.set("type", "fixed")
        tree.write(out, encoding="unicode")

    return kept_urdf(f"{path.resolve().parent.name}-{path.stem}-frozen", path,
                     f"frozen {joints!r}", write)
