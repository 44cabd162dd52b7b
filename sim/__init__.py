"""The pybullet kitchen: a world built from a Scene, a two-handed robot whose
skills advance a little every tick, and snapshots read back from physics."""
