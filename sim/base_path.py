"""Where the base drives: a collision-free path over the kitchen floor.

An A* search over a 10 cm grid of the floor, in which the floor under a
fixture, a prop (walls, tables, chairs, another robot) is closed and the band
within `ROBOT_RADIUS` of one (the reach of the folded hands and what they
carry as the base turns) is open but dear, so a path keeps clear of fixtures
wherever the room allows and still reaches a standing spot that lies in such
a band by design. The path is then pulled straight wherever a straight line
costs no more than the cells it replaces. A grid search is complete at its
resolution, deterministic (the same kitchen gives the same path, which the
sweep's comparisons rely on) and fast at kitchen size (a 10 x 10 m room is
10,000 cells); a sampling planner would add randomness for nothing in a
world of boxes on a floor.
"""

from __future__ import annotations

import copy
import heapq
import math
from collections.abc import Iterable, Iterator

Rect = tuple[float, float, float, float]  # x0, x1, y0, y1 on the floor

CELL = 0.1  # m
ROBOT_RADIUS = 0.45  # m from the base's centre to the folded hands' reach, and a margin
SIDE_REACH = 0.3  # m from the base's centre to the folded hands' outer side, and a margin
NEAR_COST = 25.0  # what a cell within ROBOT_RADIUS of an obstacle costs (a free cell: 1)


class FloorGrid:
    """The floor of `bounds`, with `obstacles` closed and their margins dear;
    with `core`, also closed within `core` of one (where the hands at the base's
    sides would touch it: a 20 cm gap between two fixtures is no way through)."""

    def __init__(self, bounds: Rect, obstacles: Iterable[Rect], core: float = 0.0) -> None:
        x0, x1, y0, y1 = bounds
        self.x0, self.y0 = x0, y0
        self.nx = max(1, math.ceil((x1 - x0) / CELL))
        self.ny = max(1, math.ceil((y1 - y0) / CELL))
        self.cost = [[1.0] * self.ny for _ in range(self.nx)]
        rects = list(obstacles)
        for ox0, ox1, oy0, oy1 in rects:
            self._mark(ox0 - ROBOT_RADIUS, ox1 + ROBOT_RADIUS, oy0 - ROBOT_RADIUS,
                       oy1 + ROBOT_RADIUS, NEAR_COST)
            self._mark(ox0, ox1, oy0, oy1, math.inf)
        # what a cell costs where the core is let open (near the start and the goal)
        self.loose = [column[:] for column in self.cost] if core > 0 else self.cost
        for ox0, ox1, oy0, oy1 in rects if core > 0 else ():
            self._mark(ox0 - core, ox1 + core, oy0 - core, oy1 + core, math.inf)

    def _mark(self, x0: float, x1: float, y0: float, y1: float, value: float) -> None:
        i0, j0 = self.cell((x0, y0))
        i1, j1 = self.cell((x1, y1))
        for i in range(i0, i1 + 1):
            column = self.cost[i]
            for j in range(j0, j1 + 1):
                if column[j] < value:
                    column[j] = value

    def cell(self, point: tuple[float, float]) -> tuple[int, int]:
        i = int((point[0] - self.x0) / CELL)
        j = int((point[1] - self.y0) / CELL)
        return min(max(i, 0), self.nx - 1), min(max(j, 0), self.ny - 1)

    def centre(self, cell: tuple[int, int]) -> tuple[float, float]:
        return self.x0 + (cell[0] + 0.5) * CELL, self.y0 + (cell[1] + 0.5) * CELL

    def _costs_along(self, a: tuple[float, float], b: tuple[float, float],
                     ends: bool) -> Iterator[float]:
        """The cost of the cell under each point of a straight drive from a to b,
        every half cell: at both ends and between (`ends`), or at each step's middle."""
        steps = max(1, int(math.dist(a, b) / (CELL / 2)))
        for k in range(steps + 1) if ends else range(steps):
            f = k / steps if ends else (k + 0.5) / steps
            i, j = self.cell((a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f))
            yield self.cost[i][j]

    def line_cost(self, a: tuple[float, float], b: tuple[float, float]) -> float:
        """The dearest cell a straight drive from a to b crosses."""
        return max(1.0, *self._costs_along(a, b, ends=True))

    def line_price(self, a: tuple[float, float], b: tuple[float, float]) -> float:
        """What a straight drive from a to b costs: each cell's cost times the
        length driven over it (what the search adds up, sampled)."""
        costs = list(self._costs_along(a, b, ends=False))
        return sum(costs) * math.dist(a, b) / len(costs)

    def without_core(self) -> FloorGrid:
        """This grid with the floor near fixtures only dear, not closed (no copy)."""
        bare = copy.copy(self)
        bare.cost = self.loose
        return bare


FUNNEL = 0.7  # m around the start and the goal where a grid's core is open (dear)


def plan_path(grid: FloorGrid, start: tuple[float, float],
              goal: tuple[float, float]) -> list[tuple[float, float]] | None:
    """Waypoints from start to goal (goal last, start left out); None if the goal
    cannot be reached. The start and goal cells are open even inside an
    obstacle's footprint: the base is where it is, and a standing spot is
    where the scene puts the robot to work; within FUNNEL of them the grid's
    core is open too (a standing spot may lie that near a neighbour)."""
    s, g = grid.cell(start), grid.cell(goal)
    near = FUNNEL / CELL

    def cost(cell: tuple[int, int]) -> float:
        value = grid.cost[cell[0]][cell[1]]
        if math.isinf(value) and (math.dist(cell, s) <= near or math.dist(cell, g) <= near):
            return grid.loose[cell[0]][cell[1]]
        return value

    if grid.line_cost(start, goal) <= 1.0:
        return [goal]
    best = {s: 0.0}
    came: dict[tuple[int, int], tuple[int, int]] = {}
    frontier = [(0.0, s)]
    moves = [(di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1)
             if di or dj]
    while frontier:
        _, here = heapq.heappop(frontier)
        if here == g:
            break
        for di, dj, step in moves:
            nxt = (here[0] + di, here[1] + dj)
            if not (0 <= nxt[0] < grid.nx and 0 <= nxt[1] < grid.ny):
                continue
            cell_cost = 1.0 if nxt == g else cost(nxt)
            if math.isinf(cell_cost):
                continue
            total = best[here] + step * cell_cost
            if total < best.get(nxt, math.inf):
                best[nxt] = total
                came[nxt] = here
                guess = total + math.dist(nxt, g)
                heapq.heappush(frontier, (guess, nxt))
    if g not in best:
        return None
    cells = [g]
    while cells[-1] != s:
        cells.append(came[cells[-1]])
    cells.reverse()
    points = [start, *(grid.centre(c) for c in cells[1:-1]), goal]
    return _pull_straight(grid, points)


def _pull_straight(grid: FloorGrid,
                   points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Drop waypoints a straight line can skip for no more than they cost: by
    price, not by the dearest cell (a path that had to start beside a fixture
    crossed one dear cell, and its pulled line then ran along the next fixture's
    band, where a hand caught a fridge)."""
    kept = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1:
            line = grid.line_price(points[i], points[j])
            if line < math.inf and line <= 1.001 * sum(
                    grid.line_price(points[k], points[k + 1]) for k in range(i, j)):
                break
            j -= 1
        kept.append(points[j])
        i = j
    return kept[1:]
