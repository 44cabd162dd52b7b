"""Checks every scene format shares once its records are read: no item inside
itself through a chain of vessels, and vessels built before what they hold."""

from __future__ import annotations

from executive.inputs.validation import Problems
from world.scene import FixtureSpec, ItemSpec, RobotSpec, Scene


def parse_scene_records(name: str, fixtures: tuple[FixtureSpec, ...],
                        items: tuple[ItemSpec, ...], robot: RobotSpec, path: str,
                        fixture_names: set[str]) -> Scene:
    """A scene built from records another format produced (AbeSim dumps): the same
    cycle check and containers-first order as a YAML scene."""
    problems = Problems(path)
    check_cycles([(i, 1) for i in items], problems)
    problems.raise_if_any()
    return Scene(name=name, fixtures=fixtures,
                 items=containers_first(items), robot=robot, source=path)


def check_cycles(items: list[tuple[ItemSpec, int]], problems: Problems) -> None:
    at = {i.name: i.at for i, _ in items}
    lines = {i.name: line for i, line in items}
    reported: set[str] = set()
    for start in at:
        chain = [start]
        node = at[start]
        while node in at and node not in chain:
            chain.append(node)
            node = at[node]
        if node in chain and node not in reported:
            cycle = chain[chain.index(node):]
            reported.update(cycle)
            problems.add(lines[node], "items contain each other in a cycle: "
                         + " -> ".join([*cycle, node]))


def containers_first(items: tuple[ItemSpec, ...]) -> tuple[ItemSpec, ...]:
    """Order items so every vessel comes before what it holds (the sim builds in order)."""
    by_name = {i.name: i for i in items}
    ordered: list[ItemSpec] = []
    placed: set[str] = set()

    def place(item: ItemSpec) -> None:
        if item.name in placed:
            return
        placed.add(item.name)
        if item.at in by_name:
            place(by_name[item.at])
        ordered.append(item)

    for item in items:
        place(item)
    return tuple(ordered)
