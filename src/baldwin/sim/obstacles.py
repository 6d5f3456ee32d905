"""Obstacles and the procedural maze (docs/scenarios.md [obstacles]): discs, static or moving, and wall
segments that stop the learner's body and, with `occlude_sensor`, hide the targets behind them. Off
(no obstacle) the worlds take none of these branches; with no moving disc, none of the motion's.

The discs and walls the kernels read live in the world record (OBSTACLE_WORLD_FIELDS), because a
maze differs from seed to seed and moving discs from tick to tick: at the world's creation
`start_obstacles` copies the config's discs and walls in, then appends the seed's maze walls.

A body that ends a tick overlapping an obstacle is moved back to contact: out of each disc along the
centre line, then off each wall along the line from its closest point, then inside the arena; if it
still overlaps one (a corner, a gap narrower than the body) it stays where the tick began.

The maze (`carve_maze`) is a grid of cells over the whole arena (the arena's walls are its outer
walls). Its interior cell sides are numbered: first the sides between cells (i, j) and (i + 1, j),
j-major (j * (cells_x - 1) + i), then those between (i, j) and (i, j + 1) (after the first
(cells_x - 1) * cells_y: j * cells_x + i); cell (i, j) is number j * cells_x + i. A randomized
depth-first search (recursive backtracker) from cell 0 carves a perfect maze: at the cell on top of
the stack, the unvisited neighbours in the order -x, +x, -y, +y; none: pop; else draw u (the next
draw of the maze stream, from draw 0) and open the side to neighbour min(floor(u m), m - 1) of the m,
which is pushed. Then `extra_openings_fraction` of the k remaining sides, n = floor(f k + 0.5), are
opened by a partial Fisher-Yates shuffle of the remaining sides in number order (step t < n: draw u,
swap entry t with entry t + min(floor(u (k - t)), k - t - 1), open entry t). The sides still closed
become walls, in number order, after the config's walls. Finally the start position and every
target are moved (each coordinate clamped) at least a body radius inside their cell, so that no
target lies behind or on a wall out of reach and the body starts clear of every maze wall.

A moving disc (speed > 0) walks as a wandering target does, on its own stream (`rng.STREAM_OBSTACLES`
keyed from the arena key), and keeps its reach (its radius plus a body diameter,
MOVING_DISC_CLEARANCE_BODY_RADII) from every other obstacle, so that the robot always fits between.
Its initial heading is draw i (disc i, of all n discs, static ones drawing nothing); with a maze it
is first settled its reach inside its cell, then clamped into its bounds (its reach inside the arena
walls). At the start of each tick t > 0 (`move_discs`), disc by disc in index order: its heading
turns by (2u - 1) turn, u = draw n t + i; it steps; past its bound along x or y it is mirrored back
and its heading mirrored, as a wandering target is; then, if the step leaves it nearer than its
reach to a wall of the world or than its reach plus the other's radius to another disc at that
disc's current place, and nearer than before, the disc does not take the step: it stays, and its
heading is mirrored off the normal from the first such obstacle's nearest point (other discs in
index order, then the walls), when it pointed into it. So a disc never crosses a wall or enters
another disc, and depends on the arena key and the tick alone: every learner's copy in an arena
moves the same. Then a body a moving disc has stepped into is pushed out as if it had moved there
itself (`push_out_of_obstacles` from where it stands): out along the centre line, which the
clearance keeps clear of every other obstacle; only another learner's body (or a disc that started
too close to something, see config) can block it, and then it stays, inside the disc, until the
disc moves off.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.config.sections import MAX_DISCS, MAX_MAZE_WALLS, MAX_WALLS, MOVING_DISC_CLEARANCE_BODY_RADII
from baldwin.sim.options import bounce_inside, crosses_a_wall
from baldwin.sim.sensing import wrap_angle

SLACK_M = 1e-9
"""A body pushed to contact may lie this much inside by rounding without counting as overlapping, m."""

MAX_WORLD_WALLS = MAX_WALLS + MAX_MAZE_WALLS
"""Walls of one world: the config's and the seed's maze walls."""

OBSTACLE_PARAM_FIELDS = [
    ("obstacles_on", np.bool_),
    ("occlude", np.bool_),
    ("body_radius_m", np.float64),
    ("n_discs", np.int64),
    ("disc_x0", np.float64, (MAX_DISCS,)),  # centres at the world's creation (moving discs: config's)
    ("disc_y0", np.float64, (MAX_DISCS,)),
    ("disc_r", np.float64, (MAX_DISCS,)),
    ("disc_contact_m", np.float64, (MAX_DISCS,)),  # radius + body radius
    ("discs_move", np.bool_),  # some disc moves
    ("disc_step_m", np.float64, (MAX_DISCS,)),  # metres per tick; 0: static
    ("disc_turn_rad", np.float64, (MAX_DISCS,)),  # largest heading change per tick
    ("disc_reach_m", np.float64, (MAX_DISCS,)),  # radius + the clearance a moving disc keeps
    ("disc_x_max_m", np.float64, (MAX_DISCS,)),  # a moving disc's centre stays in [-max, max]
    ("disc_y_max_m", np.float64, (MAX_DISCS,)),
    ("n_static_walls", np.int64),  # the config's walls, copied into every world
    ("static_wall_x0", np.float64, (MAX_WALLS,)),
    ("static_wall_y0", np.float64, (MAX_WALLS,)),
    ("static_wall_x1", np.float64, (MAX_WALLS,)),
    ("static_wall_y1", np.float64, (MAX_WALLS,)),
    ("maze_on", np.bool_),
    ("maze_cells_x", np.int64),
    ("maze_cells_y", np.int64),
    ("maze_cell_w_m", np.float64),  # arena.width_m / cells_x
    ("maze_cell_l_m", np.float64),  # arena.length_m / cells_y
    ("maze_half_w_m", np.float64),  # half the arena's width and length
    ("maze_half_l_m", np.float64),
    ("maze_extra_fraction", np.float64),
]

OBSTACLE_WORLD_FIELDS = [
    ("disc_key", np.uint64),  # the moving discs' stream
    ("disc_x", np.float64, (MAX_DISCS,)),
    ("disc_y", np.float64, (MAX_DISCS,)),
    ("disc_heading", np.float64, (MAX_DISCS,)),
    ("n_walls", np.int64),
    ("wall_x0", np.float64, (MAX_WORLD_WALLS,)),
    ("wall_y0", np.float64, (MAX_WORLD_WALLS,)),
    ("wall_x1", np.float64, (MAX_WORLD_WALLS,)),
    ("wall_y1", np.float64, (MAX_WORLD_WALLS,)),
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
    clearance = MOVING_DISC_CLEARANCE_BODY_RADII * r
    for i, d in enumerate(o.discs):
        p["disc_x0"][i], p["disc_y0"][i] = d.x_m, d.y_m
        p["disc_r"][i], p["disc_contact_m"][i] = d.radius_m, d.radius_m + r
        if d.moving:
            p["discs_move"] = True
            p["disc_step_m"][i] = d.speed_cm_s / 100.0 * cfg.time.tick_s
            p["disc_turn_rad"][i] = math.radians(d.turn_deg_s) * cfg.time.tick_s
            p["disc_reach_m"][i] = reach = d.radius_m + clearance
            p["disc_x_max_m"][i] = max(0.0, cfg.arena.width_m / 2 - reach)
            p["disc_y_max_m"][i] = max(0.0, cfg.arena.length_m / 2 - reach)
    p["n_static_walls"] = len(o.walls)
    for j, s in enumerate(o.walls):
        p["static_wall_x0"][j], p["static_wall_y0"][j] = s.x0_m, s.y0_m
        p["static_wall_x1"][j], p["static_wall_y1"][j] = s.x1_m, s.y1_m
    if o.maze is not None:
        p["maze_on"] = True
        p["maze_cells_x"], p["maze_cells_y"] = o.maze.cells_x, o.maze.cells_y
        p["maze_cell_w_m"], p["maze_cell_l_m"] = o.maze.cell_size_m(cfg.arena.width_m, cfg.arena.length_m)
        p["maze_half_w_m"], p["maze_half_l_m"] = cfg.arena.width_m / 2, cfg.arena.length_m / 2
        p["maze_extra_fraction"] = o.maze.extra_openings_fraction


@nb.njit(cache=True, error_model="numpy")
def start_obstacles(w, p, arena_key, xs, ys, n_targets):
    """At the world's creation, after the start pose and the targets: the config's discs and walls,
    then the seed's maze walls; with a maze, the start position and targets 0..n-1 settled in their
    cells; the moving discs' headings and start (module docstring)."""
    if not p.obstacles_on:
        return
    for i in range(p.n_discs):
        w.disc_x[i] = p.disc_x0[i]
        w.disc_y[i] = p.disc_y0[i]
    for j in range(p.n_static_walls):
        w.wall_x0[j] = p.static_wall_x0[j]
        w.wall_y0[j] = p.static_wall_y0[j]
        w.wall_x1[j] = p.static_wall_x1[j]
        w.wall_y1[j] = p.static_wall_y1[j]
    w.n_walls = p.n_static_walls
    if p.maze_on:
        carve_maze(w, p, rng.sub_key_nb(arena_key, rng.STREAM_MAZE))
        w.x, w.y = settle_in_cell(p, w.x, w.y, p.body_radius_m)
        for k in range(n_targets):
            xs[k], ys[k] = settle_in_cell(p, xs[k], ys[k], p.body_radius_m)
    if p.discs_move:
        w.disc_key = rng.sub_key_nb(arena_key, rng.STREAM_OBSTACLES)
        for i in range(p.n_discs):
            if p.disc_step_m[i] == 0.0:
                continue
            w.disc_heading[i] = (2.0 * rng.uniform_at_nb(w.disc_key, i) - 1.0) * math.pi
            x = w.disc_x[i]
            y = w.disc_y[i]
            if p.maze_on:
                x, y = settle_in_cell(p, x, y, p.disc_reach_m[i])
            w.disc_x[i] = min(max(x, -p.disc_x_max_m[i]), p.disc_x_max_m[i])
            w.disc_y[i] = min(max(y, -p.disc_y_max_m[i]), p.disc_y_max_m[i])


@nb.njit(cache=True, error_model="numpy")
def carve_maze(w, p, key):
    """Append the maze walls of stream `key` to the world's walls (see the module docstring)."""
    cx = p.maze_cells_x
    cy = p.maze_cells_y
    n_between_x = (cx - 1) * cy  # sides between (i, j) and (i + 1, j); then those between (i, j), (i, j + 1)
    n_sides = n_between_x + cx * (cy - 1)
    closed = np.ones(n_sides, dtype=np.uint8)
    visited = np.zeros(cx * cy, dtype=np.uint8)
    stack = np.empty(cx * cy, dtype=np.int64)
    next_cell = np.empty(4, dtype=np.int64)
    next_side = np.empty(4, dtype=np.int64)
    draw = 0
    visited[0] = 1
    stack[0] = 0
    top = 0
    while top >= 0:
        c = stack[top]
        i = c % cx
        j = c // cx
        m = 0
        if i > 0 and visited[c - 1] == 0:
            next_cell[m] = c - 1
            next_side[m] = j * (cx - 1) + i - 1
            m += 1
        if i < cx - 1 and visited[c + 1] == 0:
            next_cell[m] = c + 1
            next_side[m] = j * (cx - 1) + i
            m += 1
        if j > 0 and visited[c - cx] == 0:
            next_cell[m] = c - cx
            next_side[m] = n_between_x + (j - 1) * cx + i
            m += 1
        if j < cy - 1 and visited[c + cx] == 0:
            next_cell[m] = c + cx
            next_side[m] = n_between_x + j * cx + i
            m += 1
        if m == 0:
            top -= 1
            continue
        u = rng.uniform_at_nb(key, draw)
        draw += 1
        pick = min(np.int64(u * m), m - 1)
        closed[next_side[pick]] = 0
        visited[next_cell[pick]] = 1
        top += 1
        stack[top] = next_cell[pick]
    remaining = np.empty(n_sides, dtype=np.int64)
    k = 0
    for e in range(n_sides):
        if closed[e] == 1:
            remaining[k] = e
            k += 1
    n_open = np.int64(p.maze_extra_fraction * k + 0.5)
    for t in range(n_open):
        u = rng.uniform_at_nb(key, draw)
        draw += 1
        s = t + min(np.int64(u * (k - t)), k - t - 1)
        e = remaining[s]
        remaining[s] = remaining[t]
        remaining[t] = e
        closed[e] = 0
    n = w.n_walls
    for e in range(n_sides):
        if closed[e] == 0:
            continue
        if e < n_between_x:
            i = e % (cx - 1)
            j = e // (cx - 1)
            x = -p.maze_half_w_m + (i + 1) * p.maze_cell_w_m
            w.wall_x0[n] = x
            w.wall_x1[n] = x
            w.wall_y0[n] = -p.maze_half_l_m + j * p.maze_cell_l_m
            w.wall_y1[n] = -p.maze_half_l_m + (j + 1) * p.maze_cell_l_m
        else:
            i = (e - n_between_x) % cx
            j = (e - n_between_x) // cx
            y = -p.maze_half_l_m + (j + 1) * p.maze_cell_l_m
            w.wall_x0[n] = -p.maze_half_w_m + i * p.maze_cell_w_m
            w.wall_x1[n] = -p.maze_half_w_m + (i + 1) * p.maze_cell_w_m
            w.wall_y0[n] = y
            w.wall_y1[n] = y
        n += 1
    w.n_walls = n


@nb.njit(cache=True, error_model="numpy")
def settle_in_cell(p, x, y, r):
    """(x, y) clamped to at least r (a body radius, a disc's radius) inside its maze cell."""
    i = min(max(np.int64(math.floor((x + p.maze_half_w_m) / p.maze_cell_w_m)), 0), p.maze_cells_x - 1)
    j = min(max(np.int64(math.floor((y + p.maze_half_l_m) / p.maze_cell_l_m)), 0), p.maze_cells_y - 1)
    x_lo = -p.maze_half_w_m + i * p.maze_cell_w_m
    x_hi = -p.maze_half_w_m + (i + 1) * p.maze_cell_w_m
    y_lo = -p.maze_half_l_m + j * p.maze_cell_l_m
    y_hi = -p.maze_half_l_m + (j + 1) * p.maze_cell_l_m
    return min(max(x, x_lo + r), x_hi - r), min(max(y, y_lo + r), y_hi - r)


@nb.njit(cache=True, error_model="numpy")
def closest_on_wall(w, j, x, y):
    ex = w.wall_x1[j] - w.wall_x0[j]
    ey = w.wall_y1[j] - w.wall_y0[j]
    length2 = ex * ex + ey * ey
    t = 0.0 if length2 == 0.0 else ((x - w.wall_x0[j]) * ex + (y - w.wall_y0[j]) * ey) / length2
    t = min(max(t, 0.0), 1.0)
    return w.wall_x0[j] + t * ex, w.wall_y0[j] + t * ey


@nb.njit(cache=True, error_model="numpy")
def overlaps_obstacle(w, p, x, y):
    for i in range(p.n_discs):
        dx = x - w.disc_x[i]
        dy = y - w.disc_y[i]
        c = p.disc_contact_m[i] - SLACK_M
        if dx * dx + dy * dy < c * c:
            return True
    c = p.body_radius_m - SLACK_M
    for j in range(w.n_walls):
        qx, qy = closest_on_wall(w, j, x, y)
        dx = x - qx
        dy = y - qy
        if dx * dx + dy * dy < c * c:
            return True
    return False


@nb.njit(cache=True, error_model="numpy")
def push_out_of_obstacles(w, p, x0, y0):
    """After the tick's motion: the body moved back to contact, or to (x0, y0) when wedged."""
    x = w.x
    y = w.y
    for i in range(p.n_discs):
        dx = x - w.disc_x[i]
        dy = y - w.disc_y[i]
        d2 = dx * dx + dy * dy
        c = p.disc_contact_m[i]
        if d2 < c * c and d2 > 0.0:
            d = math.sqrt(d2)
            x = w.disc_x[i] + dx / d * c
            y = w.disc_y[i] + dy / d * c
    r = p.body_radius_m
    for j in range(w.n_walls):
        qx, qy = closest_on_wall(w, j, x, y)
        dx = x - qx
        dy = y - qy
        d2 = dx * dx + dy * dy
        if d2 < r * r and d2 > 0.0:
            d = math.sqrt(d2)
            x = qx + dx / d * r
            y = qy + dy / d * r
    x = min(max(x, p.x_min_m), p.x_max_m)
    y = min(max(y, p.y_min_m), p.y_max_m)
    if overlaps_obstacle(w, p, x, y):
        x = x0
        y = y0
    w.x = x
    w.y = y


@nb.njit(cache=True, error_model="numpy")
def sight_blocked(w, p, x, y, tx, ty):
    """Whether an obstacle lies on the line of sight from (x, y) to a target at (tx, ty): a disc
    closer to the segment than its radius, or a wall crossing it."""
    sx = tx - x
    sy = ty - y
    length2 = sx * sx + sy * sy
    for i in range(p.n_discs):
        t = 0.0 if length2 == 0.0 else ((w.disc_x[i] - x) * sx + (w.disc_y[i] - y) * sy) / length2
        t = min(max(t, 0.0), 1.0)
        dx = w.disc_x[i] - (x + t * sx)
        dy = w.disc_y[i] - (y + t * sy)
        if dx * dx + dy * dy < p.disc_r[i] * p.disc_r[i]:
            return True
    return crosses_a_wall(w, x, y, tx, ty)


# --- moving discs --------------------------------------------------------------------------------


@nb.njit(cache=True, error_model="numpy")
def move_discs(w, p):
    """At the start of tick w.tick (> 0): every moving disc turns, steps and bounces (module docstring)."""
    n = p.n_discs
    for i in range(n):
        step = p.disc_step_m[i]
        if step == 0.0:
            continue
        u = rng.uniform_at_nb(w.disc_key, n * w.tick + i)
        h = wrap_angle(w.disc_heading[i] + (2.0 * u - 1.0) * p.disc_turn_rad[i])
        x0 = w.disc_x[i]
        y0 = w.disc_y[i]
        # the arena walls: mirrored, as a wandering target
        x, y, h = bounce_inside(x0 + step * math.cos(h), y0 + step * math.sin(h), h, p.disc_x_max_m[i],
                                p.disc_y_max_m[i])
        blocked, qx, qy = disc_blocker(w, p, i, x0, y0, x, y)
        if blocked:  # it stays, its heading mirrored off the obstacle when it pointed into it
            nx = x - qx
            ny = y - qy
            n2 = nx * nx + ny * ny
            c = math.cos(h)
            s = math.sin(h)
            dot = c * nx + s * ny
            if n2 > 0.0 and dot < 0.0:
                k = 2.0 * dot / n2
                h = math.atan2(s - k * ny, c - k * nx)
            x = x0
            y = y0
        w.disc_x[i] = x
        w.disc_y[i] = y
        w.disc_heading[i] = h


@nb.njit(cache=True, error_model="numpy")
def disc_blocker(w, p, i, x0, y0, x, y):
    """(blocked, qx, qy): whether disc i's step from (x0, y0) to (x, y) comes nearer than its reach to a
    wall, or than its reach plus the other's radius to another disc, and nearer than before; (qx, qy)
    the first such obstacle's nearest point (another disc's centre, in index order, then a wall's
    closest point)."""
    r = p.disc_reach_m[i]
    for j in range(p.n_discs):
        if j == i:
            continue
        c = r + p.disc_r[j]
        dx = x - w.disc_x[j]
        dy = y - w.disc_y[j]
        d2 = dx * dx + dy * dy
        if d2 < c * c:
            ox = x0 - w.disc_x[j]
            oy = y0 - w.disc_y[j]
            if d2 < ox * ox + oy * oy:
                return True, w.disc_x[j], w.disc_y[j]
    for j in range(w.n_walls):
        qx, qy = closest_on_wall(w, j, x, y)
        dx = x - qx
        dy = y - qy
        d2 = dx * dx + dy * dy
        if d2 < r * r:
            ox, oy = closest_on_wall(w, j, x0, y0)
            if d2 < (x0 - ox) * (x0 - ox) + (y0 - oy) * (y0 - oy):
                return True, qx, qy
    return False, 0.0, 0.0


@nb.njit(cache=True, error_model="numpy")
def in_a_moving_disc(w, p):
    """Whether the body overlaps a moving disc (by more than the rounding of a push to contact)."""
    for i in range(p.n_discs):
        if p.disc_step_m[i] > 0.0:
            dx = w.x - w.disc_x[i]
            dy = w.y - w.disc_y[i]
            c = p.disc_contact_m[i] - SLACK_M
            if dx * dx + dy * dy < c * c:
                return True
    return False
