"""What the robot knows of a kitchen as plain data, shared by the simulation
(which builds and reads it) and planning (which reasons over it).

- `world.scene`: what a kitchen is made of (fixtures, items, robot), as written in a scene file.
- `world.state`: what the robot saw when it last looked (`WorldState`).

Nothing here imports pybullet or py_trees, so planning can depend on it freely.
"""
