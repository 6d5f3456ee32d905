"""Reference of the obstacles and the procedural maze (sim/obstacles.py), in plain Python: discs, static
or moving, and wall segments that stop the robot's body and may hide targets, and the walls of a
maze carved per simulation seed."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from baldwin import rng
from baldwin.reference.common import bounce_inside, wrap_angle
from baldwin.config.sections import MOVING_DISC_CLEARANCE_BODY_RADII

SLACK_M = 1e-9  # a body pushed to contact may lie this far inside by rounding, m


@dataclass
class Disc:
    """A disc obstacle as it stands this tick: centre and radius, m; a moving one's step (m a tick),
    largest turn (rad a tick), heading (rad), reach (its radius and the clearance it keeps from every
    other obstacle, m) and bounds of its centre (m)."""

    x: float
    y: float
    radius: float
    step: float = 0.0
    turn: float = 0.0
    heading: float = 0.0
    reach: float = 0.0
    x_max: float = 0.0
    y_max: float = 0.0

    @property
    def moving(self) -> bool:
        return self.step > 0.0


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


def settle_in_cell(cfg, thing, r: float | None = None) -> None:
    """With a maze: move `thing` (with x, y) at least r (default: a body radius) inside its cell."""
    o = cfg.obstacles
    maze = o.maze if o is not None else None
    if maze is None:
        return
    r = cfg.physics.body_radius_m if r is None else r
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
        self.walls = list(o.walls) if self.on else []
        self.maze = o.maze if self.on else None
        if self.maze is not None:  # this seed's maze, after the config's walls
            self.walls += maze_walls(cfg, rng.sub_key(arena_key, rng.STREAM_MAZE))
        self.occlude = self.on and o.occlude_sensor
        self.r = cfg.physics.body_radius_m
        self.half_w = cfg.arena.width_m / 2 - self.r
        self.half_l = cfg.arena.length_m / 2 - self.r
        self.discs = [self._disc(d) for d in o.discs] if self.on else []
        self.key = rng.sub_key(arena_key, rng.STREAM_OBSTACLES)
        for i, d in enumerate(self.discs):
            if d.moving:  # its heading is draw i; in a maze it starts its reach inside its cell, in its bounds
                d.heading = (2.0 * rng.uniform_at(self.key, i) - 1.0) * math.pi
                settle_in_cell(cfg, d, d.reach)
                d.x, d.y = min(max(d.x, -d.x_max), d.x_max), min(max(d.y, -d.y_max), d.y_max)

    def _disc(self, d) -> Disc:
        if not d.moving:
            return Disc(d.x_m, d.y_m, d.radius_m)
        tick_s = self.cfg.time.tick_s
        reach = d.radius_m + MOVING_DISC_CLEARANCE_BODY_RADII * self.r  # a body diameter of room to every obstacle
        return Disc(d.x_m, d.y_m, d.radius_m, d.speed_cm_s / 100.0 * tick_s, math.radians(d.turn_deg_s) * tick_s,
                    reach=reach, x_max=max(0.0, self.cfg.arena.width_m / 2 - reach),
                    y_max=max(0.0, self.cfg.arena.length_m / 2 - reach))

    @property
    def moving(self) -> bool:
        return any(d.moving for d in self.discs)

    def settle(self, things: list) -> None:
        """With a maze: move each thing (with x, y) at least a body radius inside its cell."""
        for thing in things:
            settle_in_cell(self.cfg, thing)

    def overlapped(self, x: float, y: float) -> bool:
        for d in self.discs:
            c = d.radius + self.r - SLACK_M
            if (x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) < c * c:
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
            dx, dy = x - d.x, y - d.y
            d2 = dx * dx + dy * dy
            contact = d.radius + self.r
            if 0.0 < d2 < contact * contact:
                dist = math.sqrt(d2)
                x, y = d.x + dx / dist * contact, d.y + dy / dist * contact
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
            t = 0.0 if length2 == 0.0 else ((d.x - x) * sx + (d.y - y) * sy) / length2
            t = min(max(t, 0.0), 1.0)
            dx, dy = d.x - (x + t * sx), d.y - (y + t * sy)
            if dx * dx + dy * dy < d.radius * d.radius:
                return True
        return self.crosses(x, y, tx, ty)

    def crosses(self, x: float, y: float, tx: float, ty: float) -> bool:
        """Whether the segment from (x, y) to (tx, ty) crosses a wall, strictly between its ends."""
        sx, sy = tx - x, ty - y
        for wall in self.walls:
            ex, ey = wall.x1_m - wall.x0_m, wall.y1_m - wall.y0_m
            side_a = ex * (y - wall.y0_m) - ey * (x - wall.x0_m)
            side_b = ex * (ty - wall.y0_m) - ey * (tx - wall.x0_m)
            side_0 = sx * (wall.y0_m - y) - sy * (wall.x0_m - x)
            side_1 = sx * (wall.y1_m - y) - sy * (wall.x1_m - x)
            if side_a * side_b < 0.0 and side_0 * side_1 < 0.0:
                return True
        return False

    # --- moving discs ---

    def move(self, tick: int) -> None:
        """At the start of tick `tick` (> 0): each moving disc, in order, turns by a uniform amount,
        steps, bounces off the arena walls, and does not take a step that brings it nearer than its
        reach to a wall or another disc (plus its radius), and nearer than it was (it turns away instead)."""
        if tick == 0:
            return
        n = len(self.discs)
        for i, d in enumerate(self.discs):
            if not d.moving:
                continue
            u = rng.uniform_at(self.key, n * tick + i)
            h = wrap_angle(d.heading + (2.0 * u - 1.0) * d.turn)
            # mirrored at the arena wall it crossed, as a wandering target
            x, y, h = bounce_inside(d.x + d.step * math.cos(h), d.y + d.step * math.sin(h), h, d.x_max, d.y_max)
            blocker = self._blocker(d, x, y)
            if blocker is None:
                d.x, d.y = x, y
            else:  # it stays; pointing into the obstacle, it turns off the normal at its nearest point
                nx, ny = x - blocker[0], y - blocker[1]
                c, s = math.cos(h), math.sin(h)
                dot = c * nx + s * ny
                n2 = nx * nx + ny * ny
                if n2 > 0.0 and dot < 0.0:
                    k = 2.0 * dot / n2
                    h = math.atan2(s - k * ny, c - k * nx)
            d.heading = h

    def _blocker(self, disc: Disc, x: float, y: float) -> tuple[float, float] | None:
        """The nearest point of the first obstacle (another disc, then a wall) that a step of `disc` to
        (x, y) would come too near and nearer than before, or None."""
        for other in self.discs:
            if other is disc:
                continue
            contact = disc.reach + other.radius
            d2 = (x - other.x) * (x - other.x) + (y - other.y) * (y - other.y)
            before = (disc.x - other.x) * (disc.x - other.x) + (disc.y - other.y) * (disc.y - other.y)
            if d2 < contact * contact and d2 < before:
                return other.x, other.y
        for wall in self.walls:
            qx, qy = closest_point(wall, x, y)
            d2 = (x - qx) * (x - qx) + (y - qy) * (y - qy)
            if d2 < disc.reach * disc.reach:
                ox, oy = closest_point(wall, disc.x, disc.y)
                if d2 < (disc.x - ox) * (disc.x - ox) + (disc.y - oy) * (disc.y - oy):
                    return qx, qy
        return None

    def shoved(self, robot) -> bool:
        """Whether the robot's body overlaps a moving disc (one has stepped into it)."""
        for d in self.discs:
            c = d.radius + self.r - SLACK_M
            if d.moving and (robot.x - d.x) * (robot.x - d.x) + (robot.y - d.y) * (robot.y - d.y) < c * c:
                return True
        return False
