"""Reference of the static obstacles (sim/obstacles.py), in plain Python: discs and wall segments
that stop the robot's body and may hide targets."""

from __future__ import annotations

import math

SLACK_M = 1e-9  # a body pushed to contact may lie this far inside by rounding, m


def closest_point(wall, x: float, y: float) -> tuple[float, float]:
    """The point of a wall segment nearest to (x, y)."""
    ex, ey = wall.x1_m - wall.x0_m, wall.y1_m - wall.y0_m
    length2 = ex * ex + ey * ey
    t = 0.0 if length2 == 0.0 else ((x - wall.x0_m) * ex + (y - wall.y0_m) * ey) / length2
    t = min(max(t, 0.0), 1.0)
    return wall.x0_m + t * ex, wall.y0_m + t * ey


class Obstacles:
    def __init__(self, cfg):
        o = cfg.obstacles
        self.on = o is not None and o.on
        self.discs = list(o.discs) if self.on else []
        self.walls = list(o.walls) if self.on else []
        self.occlude = self.on and o.occlude_sensor
        self.r = cfg.physics.body_radius_m
        self.half_w = cfg.arena.width_m / 2 - self.r
        self.half_l = cfg.arena.length_m / 2 - self.r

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
