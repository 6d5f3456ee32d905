"""Static obstacles (docs/scenarios.md [obstacles]): discs and wall segments that stop the learner's
body and, with `occlude_sensor`, hide the targets behind them. Off (no obstacle) the worlds take
none of these branches.

A body that ends a tick overlapping an obstacle is moved back to contact: out of each disc along the
centre line, then off each wall along the line from its closest point, then inside the arena; if it
still overlaps one (a corner, a gap narrower than the body) it stays where the tick began.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from baldwin.sections import MAX_DISCS, MAX_WALLS

SLACK_M = 1e-9
"""A body pushed to contact may lie this much inside by rounding without counting as overlapping, m."""

OBSTACLE_PARAM_FIELDS = [
    ("obstacles_on", np.bool_),
    ("occlude", np.bool_),
    ("body_radius_m", np.float64),
    ("n_discs", np.int64),
    ("disc_x", np.float64, (MAX_DISCS,)),
    ("disc_y", np.float64, (MAX_DISCS,)),
    ("disc_r", np.float64, (MAX_DISCS,)),
    ("disc_contact_m", np.float64, (MAX_DISCS,)),  # radius + body radius
    ("n_walls", np.int64),
    ("wall_x0", np.float64, (MAX_WALLS,)),
    ("wall_y0", np.float64, (MAX_WALLS,)),
    ("wall_x1", np.float64, (MAX_WALLS,)),
    ("wall_y1", np.float64, (MAX_WALLS,)),
]


def fill_obstacle_params(p, cfg) -> None:
    o = cfg.obstacles
    if o is None or not o.on:
        return
    r = cfg.physics.body_radius_m
    p["obstacles_on"] = True
    p["occlude"] = o.occlude_sensor
    p["body_radius_m"] = r
    p["n_discs"] = len(o.discs)
    for i, d in enumerate(o.discs):
        p["disc_x"][i], p["disc_y"][i], p["disc_r"][i], p["disc_contact_m"][i] = d.x_m, d.y_m, d.radius_m, d.radius_m + r
    p["n_walls"] = len(o.walls)
    for j, s in enumerate(o.walls):
        p["wall_x0"][j], p["wall_y0"][j], p["wall_x1"][j], p["wall_y1"][j] = s.x0_m, s.y0_m, s.x1_m, s.y1_m


@nb.njit(cache=True, error_model="numpy", inline="always")
def closest_on_wall(p, j, x, y):
    ex = p.wall_x1[j] - p.wall_x0[j]
    ey = p.wall_y1[j] - p.wall_y0[j]
    length2 = ex * ex + ey * ey
    t = 0.0 if length2 == 0.0 else ((x - p.wall_x0[j]) * ex + (y - p.wall_y0[j]) * ey) / length2
    t = min(max(t, 0.0), 1.0)
    return p.wall_x0[j] + t * ex, p.wall_y0[j] + t * ey


@nb.njit(cache=True, error_model="numpy", inline="always")
def overlaps_obstacle(p, x, y):
    for i in range(p.n_discs):
        dx = x - p.disc_x[i]
        dy = y - p.disc_y[i]
        c = p.disc_contact_m[i] - SLACK_M
        if dx * dx + dy * dy < c * c:
            return True
    c = p.body_radius_m - SLACK_M
    for j in range(p.n_walls):
        qx, qy = closest_on_wall(p, j, x, y)
        dx = x - qx
        dy = y - qy
        if dx * dx + dy * dy < c * c:
            return True
    return False


@nb.njit(cache=True, error_model="numpy", inline="always")
def push_out_of_obstacles(w, p, x0, y0):
    """After the tick's motion: the body moved back to contact, or to (x0, y0) when wedged."""
    x = w.x
    y = w.y
    for i in range(p.n_discs):
        dx = x - p.disc_x[i]
        dy = y - p.disc_y[i]
        d2 = dx * dx + dy * dy
        c = p.disc_contact_m[i]
        if d2 < c * c and d2 > 0.0:
            d = math.sqrt(d2)
            x = p.disc_x[i] + dx / d * c
            y = p.disc_y[i] + dy / d * c
    r = p.body_radius_m
    for j in range(p.n_walls):
        qx, qy = closest_on_wall(p, j, x, y)
        dx = x - qx
        dy = y - qy
        d2 = dx * dx + dy * dy
        if d2 < r * r and d2 > 0.0:
            d = math.sqrt(d2)
            x = qx + dx / d * r
            y = qy + dy / d * r
    x = min(max(x, p.x_min_m), p.x_max_m)
    y = min(max(y, p.y_min_m), p.y_max_m)
    if overlaps_obstacle(p, x, y):
        x = x0
        y = y0
    w.x = x
    w.y = y


@nb.njit(cache=True, error_model="numpy", inline="always")
def sight_blocked(p, x, y, tx, ty):
    """Whether an obstacle lies on the line of sight from (x, y) to a target at (tx, ty): a disc
    closer to the segment than its radius, or a wall crossing it."""
    sx = tx - x
    sy = ty - y
    length2 = sx * sx + sy * sy
    for i in range(p.n_discs):
        t = 0.0 if length2 == 0.0 else ((p.disc_x[i] - x) * sx + (p.disc_y[i] - y) * sy) / length2
        t = min(max(t, 0.0), 1.0)
        dx = p.disc_x[i] - (x + t * sx)
        dy = p.disc_y[i] - (y + t * sy)
        if dx * dx + dy * dy < p.disc_r[i] * p.disc_r[i]:
            return True
    for j in range(p.n_walls):
        ex = p.wall_x1[j] - p.wall_x0[j]
        ey = p.wall_y1[j] - p.wall_y0[j]
        side_a = ex * (y - p.wall_y0[j]) - ey * (x - p.wall_x0[j])
        side_b = ex * (ty - p.wall_y0[j]) - ey * (tx - p.wall_x0[j])
        side_0 = sx * (p.wall_y0[j] - y) - sy * (p.wall_x0[j] - x)
        side_1 = sx * (p.wall_y1[j] - y) - sy * (p.wall_x1[j] - x)
        if side_a * side_b < 0.0 and side_0 * side_1 < 0.0:
            return True
    return False
