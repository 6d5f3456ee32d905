"""The optional world features of the thesis's future work (Chapter 5), shared by both worlds:
sensor noise, an actuator fault (in a tick window, optionally only in some environments' phases) and
wandering targets (docs/scenarios.md).

Each is off unless its scenario section is present and non-zero; off, the worlds take none of the
branches below and run bit for bit as without them. Their random numbers come from the world's own
streams, keyed from the arena key (`rng.sub_key`), and are counter-based: the draw of tick t, slot j
depends on (t, j) alone, so a kernel that skips sensing on some ticks and the reference that senses
on every tick read the same numbers.

Two builds. The world functions take a `features` argument and enter a feature's branch only when
it is not None: the full kernels pass the params record, and the plain ones (`*_plain`, for a
scenario with none of these sections: WorldKind.kernels) pass None, so numba prunes those branches
before typing them and none of this code is compiled into them. The plain build compiles in about
0.6 of the full one's time and lives the same lifetimes (tests/test_builds.py).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.config.sections import MAX_ENVS
from baldwin.sim.sensing import wrap_angle

MAX_TARGETS = 32  # config MAX_PACKS == MAX_BOTS
NOISE_SLOTS = 8  # noise draws reserved per tick: 0 dropout, 1-3 distance, 4-6 bearing (B: per colour)
NO_TICK = 2**62

OPTION_PARAM_FIELDS = [
    ("noise_on", np.bool_),
    ("distance_sd_m", np.float64),
    ("bearing_sd_rad", np.float64),
    ("dropout_probability", np.float64),
    ("fault_on", np.bool_),
    ("fault_right_wheel", np.bool_),
    ("fault_keep_fraction", np.float64),  # 1 - speed_loss_fraction
    ("fault_start_tick", np.int64),
    ("fault_start_spread_ticks", np.int64),
    ("fault_duration_ticks", np.int64),  # NO_TICK: permanent
    ("fault_in_env", np.uint8, (MAX_ENVS,)),  # 1: faulty in this env's phases (fault.envs; absent: all)
    ("wander_on", np.bool_),
    ("wander_step_m", np.float64),  # metres per tick
    ("wander_turn_rad", np.float64),  # largest heading change per tick
    ("wander_x_max_m", np.float64),  # targets stay in [-max, max]
    ("wander_y_max_m", np.float64),
    ("n_robots", np.int64),  # [robots]: learners in the arena, the evaluated one included
    ("robot_contact_m", np.float64),  # two body centres closer than this overlap: 2 body radii
]

OPTION_WORLD_FIELDS = [
    ("noise_key", np.uint64),
    ("bearing_noise", np.float64, (3,)),  # this tick's bearing error of each reading, rad (A: index 0)
    ("fault_from_tick", np.int64),
    ("fault_until_tick", np.int64),
    ("wander_key", np.uint64),
    ("target_heading", np.float64, (MAX_TARGETS,)),
]


def fill_option_params(p, cfg) -> None:
    """Set the OPTION_PARAM_FIELDS of record `p` from a validated scenario config (absent: off)."""
    n, f, wd = cfg.noise, cfg.fault, cfg.wander
    p["n_robots"] = 1 if cfg.robots is None else cfg.robots.count
    p["robot_contact_m"] = 2.0 * cfg.physics.body_radius_m
    if n is not None and n.on:
        p["noise_on"] = True
        p["distance_sd_m"] = n.distance_sd_m
        p["bearing_sd_rad"] = math.radians(n.bearing_sd_deg)
        p["dropout_probability"] = n.dropout_probability
    if f is not None and f.on:
        p["fault_on"] = True
        p["fault_right_wheel"] = f.wheel == "right"
        p["fault_keep_fraction"] = 1.0 - f.speed_loss_fraction
        p["fault_start_tick"] = f.start_tick
        p["fault_start_spread_ticks"] = f.start_spread_ticks
        p["fault_duration_ticks"] = NO_TICK if f.duration_ticks is None else f.duration_ticks
        for e, name in enumerate(cfg.env_names):
            p["fault_in_env"][e] = f.envs is None or name in f.envs
    if wd is not None and wd.on:
        p["wander_on"] = True
        p["wander_step_m"] = wd.speed_cm_s / 100.0 * cfg.time.tick_s
        p["wander_turn_rad"] = math.radians(wd.turn_deg_s) * cfg.time.tick_s
        p["wander_x_max_m"] = max(0.0, cfg.arena.width_m / 2 - wd.wall_margin_m)
        p["wander_y_max_m"] = max(0.0, cfg.arena.length_m / 2 - wd.wall_margin_m)


@nb.njit(cache=True, error_model="numpy")
def start_options(w, p, arena_key, n_targets):
    """At the world's creation: the option streams' keys, the fault's window, the targets' headings."""
    start_robot_options(w, p, arena_key)
    if p.wander_on:
        w.wander_key = rng.sub_key_nb(arena_key, rng.STREAM_WANDER)
        for k in range(n_targets):  # draws 0 .. n-1: the initial headings
            w.target_heading[k] = (2.0 * rng.uniform_at_nb(w.wander_key, k) - 1.0) * math.pi


@nb.njit(cache=True, error_model="numpy")
def start_robot_options(w, p, key):
    """The options that belong to the robot, not to the arena: its noise stream and fault window,
    from `key` (the arena key, or a companion's key in an arena of several learners)."""
    if p.noise_on:
        w.noise_key = rng.sub_key_nb(key, rng.STREAM_NOISE)
    w.fault_from_tick = NO_TICK
    w.fault_until_tick = NO_TICK
    if p.fault_on:
        start = p.fault_start_tick
        if p.fault_start_spread_ticks > 0:
            u = rng.uniform_at_nb(rng.sub_key_nb(key, rng.STREAM_FAULT), 0)
            start += min(np.int64(u * (p.fault_start_spread_ticks + 1)), p.fault_start_spread_ticks)
        w.fault_from_tick = start
        w.fault_until_tick = min(start + p.fault_duration_ticks, NO_TICK)


# --- sensor noise ------------------------------------------------------------------------------


@nb.njit(cache=True, error_model="numpy")
def noise_normal(w, slot):
    """A standard normal of this tick's noise slot (Box-Muller on draws 2i, 2i + 1)."""
    i = 2 * (w.tick * NOISE_SLOTS + slot)
    u1 = 1.0 - rng.uniform_at_nb(w.noise_key, i)
    u2 = rng.uniform_at_nb(w.noise_key, i + 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@nb.njit(cache=True, error_model="numpy")
def detection_dropped(w, p):
    """Whether this tick's detection is lost (slot 0)."""
    if p.dropout_probability <= 0.0:
        return False
    return rng.uniform_at_nb(w.noise_key, 2 * w.tick * NOISE_SLOTS) < p.dropout_probability


@nb.njit(cache=True, error_model="numpy")
def noisy_d2(w, p, d2, slot):
    """A squared distance as perceived (inf stays inf): the distance plus sd N(0, 1), in [0, range]."""
    if d2 == math.inf or p.distance_sd_m <= 0.0:
        return d2
    d = min(max(math.sqrt(d2) + p.distance_sd_m * noise_normal(w, slot), 0.0), p.range_m)
    return d * d


@nb.njit(cache=True, error_model="numpy")
def draw_bearing_noise(w, p, reading, slot):
    w.bearing_noise[reading] = p.bearing_sd_rad * noise_normal(w, slot) if p.bearing_sd_rad > 0.0 else 0.0


@nb.njit(cache=True, error_model="numpy")
def perceived_bearing(w, reading, b):
    """A bearing (in (-pi, pi]) with this tick's error of that reading."""
    if w.bearing_noise[reading] != 0.0:
        return wrap_angle(b + w.bearing_noise[reading])
    return b


# --- actuator fault ----------------------------------------------------------------------------


@nb.njit(cache=True, error_model="numpy")
def faulty_wheels(w, p, v_left, v_right):
    """The wheel speeds the body gets from the commanded ones this tick: faulty inside the fault's
    tick window in a phase of one of its environments."""
    if w.tick >= w.fault_from_tick and w.tick < w.fault_until_tick and p.fault_in_env[w.env] == 1:
        if p.fault_right_wheel:
            return v_left, v_right * p.fault_keep_fraction
        return v_left * p.fault_keep_fraction, v_right
    return v_left, v_right


# --- wandering targets -------------------------------------------------------------------------


@nb.njit(cache=True, error_model="numpy")
def wander(w, p, xs, ys, n_targets):
    """At the start of tick w.tick (> 0): every target turns by a uniform amount, steps forward and
    bounces off the arena's walls (mirrored position and heading); a step that would cross an
    obstacle wall is not taken and the target turns back. Draw n_targets * tick + k turns target k."""
    for k in range(n_targets):
        u = rng.uniform_at_nb(w.wander_key, n_targets * w.tick + k)
        h = wrap_angle(w.target_heading[k] + (2.0 * u - 1.0) * p.wander_turn_rad)
        x, y, h = bounce_inside(xs[k] + p.wander_step_m * math.cos(h), ys[k] + p.wander_step_m * math.sin(h), h,
                                p.wander_x_max_m, p.wander_y_max_m)
        if w.n_walls > 0 and crosses_a_wall(w, xs[k], ys[k], x, y):  # [wander-walls]: it stays and turns back
            w.target_heading[k] = wrap_angle(h + math.pi)
        else:
            xs[k], ys[k], w.target_heading[k] = x, y, h


@nb.njit(cache=True, error_model="numpy")
def crosses_a_wall(w, x, y, tx, ty):
    """Whether the segment from (x, y) to (tx, ty) crosses one of the world's walls (the config's
    and its maze's; obstacles.py), each strictly between its ends."""
    sx = tx - x
    sy = ty - y
    for j in range(w.n_walls):
        ex = w.wall_x1[j] - w.wall_x0[j]
        ey = w.wall_y1[j] - w.wall_y0[j]
        side_a = ex * (y - w.wall_y0[j]) - ey * (x - w.wall_x0[j])
        side_b = ex * (ty - w.wall_y0[j]) - ey * (tx - w.wall_x0[j])
        side_0 = sx * (w.wall_y0[j] - y) - sy * (w.wall_x0[j] - x)
        side_1 = sx * (w.wall_y1[j] - y) - sy * (w.wall_x1[j] - x)
        if side_a * side_b < 0.0 and side_0 * side_1 < 0.0:
            return True
    return False


@nb.njit(cache=True, error_model="numpy")
def bounce_inside(x, y, h, x_max, y_max):
    """(x, y, heading) of a walker that stepped to (x, y) with heading h, mirrored back inside
    [-x_max, x_max] x [-y_max, y_max] at the side it crossed (position and heading), then clamped."""
    if x > x_max:
        x = 2.0 * x_max - x
        h = wrap_angle(math.pi - h)
    elif x < -x_max:
        x = -2.0 * x_max - x
        h = wrap_angle(math.pi - h)
    if y > y_max:
        y = 2.0 * y_max - y
        h = wrap_angle(-h)
    elif y < -y_max:
        y = -2.0 * y_max - y
        h = wrap_angle(-h)
    return min(max(x, -x_max), x_max), min(max(y, -y_max), y_max), h
