"""Reference of the static obstacles and the procedural maze (sim/obstacles.py), in plain Python: discs
and wall segments that stop the robot's body and may hide targets, and the walls of a maze carved
per simulation seed."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from baldwin import rng

SLACK_M = 1e-9  # a body pushed to contact may lie this far inside by rounding, m


@dataclass(frozen=True)
class Wall:
    """A wall segment of the maze, m (named as the config's walls are)."""

    x0_m: float
    y0_m: float
    x1_m: float
    y1_m: float


def maze_walls(cfg, key: int) -> list[Wall]:
    """The walls of the maze of stream `key`: a recursive backtracker carves a perfect maze from the
    corner cell (0, 0), each step to a random unvisited neighbour (looked at in the order -x, +x, -y,
    +y); then a random `extra_openings_fraction` of the sides it left closed are opened too. The
    closed sides between two cells become walls, those across x first, row by row."""
    maze = cfg.obstacles.maze
    nx, ny = maze.cells_x, maze.cells_y
    cell_w, cell_l = maze.cell_size_m(cfg.arena.width_m, cfg.arena.length_m)
    half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    sides = ([((i, j), (i + 1, j)) for j in range(ny) for i in range(nx - 1)]
             + [((i, j), (i, j + 1)) for j in range(ny - 1) for i in range(nx)])
    draws = itertools.count()  # the maze stream's draws, in order
    visited = {(0, 0)}
    passages: set[frozenset] = set()

    def carve(cell: tuple[int, int]) -> None:
        while True:
            i, j = cell
            around = [(i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)]
            unvisited = [c for c in around if 0 <= c[0] < nx and 0 <= c[1] < ny and c not in visited]
            if not unvisited:
                return
            u = rng.uniform_at(key, next(draws))
            step = unvisited[min(int(u * len(unvisited)), len(unvisited) - 1)]
            passages.add(frozenset((cell, step)))
            visited.add(step)
            carve(step)

    carve((0, 0))
    closed = [side for side in sides if frozenset(side) not in passages]
    n_open = int(maze.extra_openings_fraction * len(closed) + 0.5)
    pool = list(closed)  # a partial Fisher-Yates shuffle picks the extra openings
    for t in range(n_open):
        u = rng.uniform_at(key, next(draws))
        s = t + min(int(u * (len(pool) - t)), len(pool) - t - 1)
        pool[t], pool[s] = pool[s], pool[t]
    opened = set(pool[:n_open])
    walls = []
    for a, b in closed:
        if (a, b) in opened:
            continue
        if a[1] == b[1]:  # cells side by side along x: a wall along y at their shared x
            x = -half_w + b[0] * cell_w
            walls.append(Wall(x, -half_l + a[1] * cell_l, x, -half_l + (a[1] + 1) * cell_l))
        else:
            y = -half_l + b[1] * cell_l
            walls.append(Wall(-half_w + a[0] * cell_w, y, -half_w + (a[0] + 1) * cell_w, y))
    return walls


def settle_in_cell(cfg, thing) -> None:
    """With a maze: move `thing` (with x, y) at least a body radius inside its cell."""
    o = cfg.obstacles
    maze = o.maze if o is not None else None
    if maze is None:
        return
    r = cfg.physics.body_radius_m
    cell_w, cell_l = maze.cell_size_m(cfg.arena.width_m, cfg.arena.length_m)
    left, bottom = -cfg.arena.width_m / 2, -cfg.arena.length_m / 2
    i = min(max(int(math.floor((thing.x - left) / cell_w)), 0), maze.cells_x - 1)
    j = min(max(int(math.floor((thing.y - bottom) / cell_l)), 0), maze.cells_y - 1)
    thing.x = min(max(thing.x, left + i * cell_w + r), left + (i + 1) * cell_w - r)
    thing.y = min(max(thing.y, bottom + j * cell_l + r), bottom + (j + 1) * cell_l - r)


def closest_point(wall, x: float, y: float) -> tuple[float, float]:
    """The point of a wall segment nearest to (x, y)."""
    ex, ey = wall.x1_m - wall.x0_m, wall.y1_m - wall.y0_m
    length2 = ex * ex + ey * ey
    t = 0.0 if length2 == 0.0 else ((x - wall.x0_m) * ex + (y - wall.y0_m) * ey) / length2
    t = min(max(t, 0.0), 1.0)
    return wall.x0_m + t * ex, wall.y0_m + t * ey


class Obstacles:
    def __init__(self, cfg, arena_key: int):
        o = cfg.obstacles
        self.cfg = cfg
        self.on = o is not None and o.on
        self.discs = list(o.discs) if self.on else []
        self.walls = list(o.walls) if self.on else []
        self.maze = o.maze if self.on else None
        if self.maze is not None:  # this seed's maze, after the config's walls
            self.walls += maze_walls(cfg, rng.sub_key(arena_key, rng.STREAM_MAZE))
        self.occlude = self.on and o.occlude_sensor
        self.r = cfg.physics.body_radius_m
        self.half_w = cfg.arena.width_m / 2 - self.r
        self.half_l = cfg.arena.length_m / 2 - self.r

    def settle(self, things: list) -> None:
        """With a maze: move each thing (with x, y) at least a body radius inside its cell."""
        for thing in things:
            settle_in_cell(self.cfg, thing)

    def overlapped(self, x: float, y: float) -> bool:
        for d in self.discs:
            c = d.radius_m + self.r - SLACK_M
            if (x - d.x_m) * (x - d.x_m) + (y - d.y_m) * (y - d.y_m) < c * c:
                return True
        c = self.r - SLACK_M
        for wall in self.walls:
            qx, qy = closest_point(wall, x, y)
            if (x - qx) * (x - qx) + (y - qy) * (y - qy) < c * c:
                return True
        return False

    def collide(self, robot, x0: float, y0: float) -> None:
        """Move a robot that overlaps an obstacle back to contact (discs, then walls, then inside
        the arena); wedged, it goes back to (x0, y0)."""
        x, y = robot.x, robot.y
        for d in self.discs:
            dx, dy = x - d.x_m, y - d.y_m
            d2 = dx * dx + dy * dy
            contact = d.radius_m + self.r
            if 0.0 < d2 < contact * contact:
                dist = math.sqrt(d2)
                x, y = d.x_m + dx / dist * contact, d.y_m + dy / dist * contact
        for wall in self.walls:
            qx, qy = closest_point(wall, x, y)
            dx, dy = x - qx, y - qy
            d2 = dx * dx + dy * dy
            if 0.0 < d2 < self.r * self.r:
                dist = math.sqrt(d2)
                x, y = qx + dx / dist * self.r, qy + dy / dist * self.r
        x, y = min(max(x, -self.half_w), self.half_w), min(max(y, -self.half_l), self.half_l)
        robot.x, robot.y = (x0, y0) if self.overlapped(x, y) else (x, y)

    def hides(self, x: float, y: float, tx: float, ty: float) -> bool:
        """Whether an obstacle lies on the line of sight from (x, y) to (tx, ty)."""
        if not self.occlude:
            return False
        sx, sy = tx - x, ty - y
        length2 = sx * sx + sy * sy
        for d in self.discs:
            t = 0.0 if length2 == 0.0 else ((d.x_m - x) * sx + (d.y_m - y) * sy) / length2
            t = min(max(t, 0.0), 1.0)
            dx, dy = d.x_m - (x + t * sx), d.y_m - (y + t * sy)
            if dx * dx + dy * dy < d.radius_m * d.radius_m:
                return True
        for wall in self.walls:
            ex, ey = wall.x1_m - wall.x0_m, wall.y1_m - wall.y0_m
            side_a = ex * (y - wall.y0_m) - ey * (x - wall.x0_m)
            side_b = ex * (ty - wall.y0_m) - ey * (tx - wall.x0_m)
            side_0 = sx * (wall.y0_m - y) - sy * (wall.x0_m - x)
            side_1 = sx * (wall.y1_m - y) - sy * (wall.x1_m - x)
            if side_a * side_b < 0.0 and side_0 * side_1 < 0.0:
                return True
        return False
