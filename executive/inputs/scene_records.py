"""Checks every scene format shares once its records are read: no item inside
itself through a chain of vessels, nothing in what holds nothing or is far too
small for it, and vessels built before what they hold."""

from __future__ import annotations

from dataclasses import replace

from executive.inputs.validation import Problems
from sim.layout import ItemGeometry, item_geometry
from sim.nesting import NestingError, nest_scale, scaled
from world.scene import FixtureSpec, ItemSpec, RobotSpec, Scene


def parse_scene_records(name: str, fixtures: tuple[FixtureSpec, ...],
                        items: tuple[ItemSpec, ...], robot: RobotSpec, path: str,
                        fixture_names: set[str], lines: dict[str, int] | None = None
                        ) -> Scene:
    """A scene built from records another format produced (AbeSim dumps): the same
    cycle and nesting checks and containers-first order as a YAML scene; `lines`
    gives each item's line in the file."""
    problems = Problems(path)
    lines = lines or {}
    numbered = [(i, lines.get(i.name, 1)) for i in items]
    check_cycles(numbered, problems)
    check_nesting(numbered, problems)
    problems.raise_if_any()
    items = tuple(replace(i, where=f"{path}:{line}") for i, line in numbered)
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


def check_nesting(items: list[tuple[ItemSpec, int]], problems: Problems) -> None:
    """Every item the scene starts in another item: in a vessel it fits, or can be
    built scaled down to fit (`sim.nesting`), as the simulation will build it from
    its kind (scenes that name items' containers use the primitive shapes). Items in
    a cycle or at an unknown name are other checks' to report."""
    by_name = {i.name: (i, line) for i, line in items}
    built: dict[str, ItemGeometry | None] = {}  # None: the item itself cannot be built

    def geometry(name: str, trail: frozenset[str]) -> ItemGeometry | None:
        if name in built:
            return built[name]
        item, line = by_name[name]
        geom: ItemGeometry | None = item_geometry(item.kind)
        if item.at in by_name and item.at not in trail:
            vessel = geometry(item.at, trail | {name})
            if vessel is None:
                geom = None  # its vessel is reported already
            else:
                try:
                    geom = scaled(geom, nest_scale(name, item.kind, geom, item.at,
                                                   by_name[item.at][0].kind, vessel))
                except NestingError as err:
                    problems.add(line, err.message)
                    geom = None
        elif item.at in trail:
            geom = None  # a cycle
        built[name] = geom
        return geom

    for name in by_name:
        geometry(name, frozenset({name}))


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
