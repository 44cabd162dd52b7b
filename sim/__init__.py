"""The pybullet kitchen: a world built from a Scene, a two-handed robot whose
skills advance a little every tick, and snapshots read back from physics.

Importing the package imports pybullet once with its C banner silenced
(`sim.quiet`); the modules are:

- `sim.kitchen`: `Kitchen`, the world and its skill factories; `write_png`.
- `sim.skills`: the skill state machines (navigate, open/close, turn_on/off,
  grasp, place, cut, wait).
- `sim.perception`: `snapshot` and free-space search, from physics only.
- `sim.layout`: shapes and floor plan from kind names (no pybullet).
- `sim.bodies`: pybullet body builders; `sim.camera`: images and PNG output.
- `sim.geometry`: pure-Python pose math.
"""

from sim import quiet as _quiet  # noqa: F401  (first pybullet import, silenced)
