"""The pybullet kitchen: a world built from a Scene, a two-handed robot whose
skills advance a little every tick, and snapshots read back from physics.

Modules (import what you need; this package imports nothing heavy itself, so
`sim.scene` / `sim.world_state` / `sim.skill` stay usable without pybullet):

- `sim.kitchen`: `Kitchen`, the world and its skill factories; `write_png`.
- `sim.skills`: the skill state machines (navigate, open/close, turn_on/off,
  grasp, place, cut, wait).
- `sim.perception`: `snapshot` and free-space search, from physics only.
- `sim.layout`: shapes and floor plan from kind names (no pybullet).
- `sim.bodies`: pybullet body builders; `sim.camera`: images and PNG output.
- `sim.geometry`: pure-Python pose math.
"""
