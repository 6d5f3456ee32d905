"""Several learners in one arena (docs/scenarios.md [robots]): what the worlds share about the
companions of the evaluated learner. Each learner keeps its own world record (its body, battery,
counters and a copy of the targets, all built from the same arena key); the arena kernels
(sim/arena_a.py, sim/arena_b.py) keep the copies of the targets equal by telling every copy of each
capture, and keep the bodies apart.

Learner 0 is the evaluated one and is born exactly as a lone learner; companion j >= 1 draws its
start pose, its noise and its fault from its own key, `companion_key(arena key, j)`, and samples its
actions from `companion_key(policy key, j)`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.sim.common import place_robot
from baldwin.sim.options import start_robot_options
from baldwin.sim.obstacles import in_a_moving_disc, move_discs, push_out_of_obstacles, settle_in_cell

NO_ROBOTS = np.empty((0, 2))
"""The `robots` argument of a lone learner's tick: no other body to keep clear of."""
MAX_START_DRAWS = 1000
"""A companion redraws its start pose this many times at most while it would overlap another body."""


def companion_key(key: int, j: int) -> int:
    """The key of companion j's stream derived from an arena or a policy key."""
    return rng.sub_key(rng.sub_key(key, rng.STREAM_COMPANIONS), j)


@nb.njit(cache=True, error_model="numpy")
def companion_key_nb(key, j):
    return rng.sub_key_nb(rng.sub_key_nb(key, rng.STREAM_COMPANIONS), j)


@nb.njit(cache=True, error_model="numpy")
def overlaps_robot(robots, me, x, y, contact_m):
    """Whether a body centred at (x, y) overlaps the body of another learner (rows other than `me`)."""
    for j in range(robots.shape[0]):
        if j != me:
            dx = x - robots[j, 0]
            dy = y - robots[j, 1]
            if dx * dx + dy * dy < contact_m * contact_m:
                return True
    return False


@nb.njit(cache=True, error_model="numpy")
def stay_clear_of_robots(w, robots, me, contact_m, x0, y0):
    """After the tick's motion: a body that would overlap another learner's stays at (x0, y0).
    Returns the metres its wheels drove against it (they slip, and a CAPTURE pays for them), or -1
    when it was not blocked."""
    if overlaps_robot(robots, me, w.x, w.y, contact_m):
        dx = w.x - x0
        dy = w.y - y0
        w.x = x0
        w.y = y0
        return math.sqrt(dx * dx + dy * dy)
    return -1.0


@nb.njit(cache=True, error_model="numpy")
def move_discs_and_shove(w, p, robots, me):
    """[obstacles] moving discs, at the start of tick w.tick (> 0): the discs step (obstacles.move_discs);
    a body one has stepped into is pushed out as after its own move, from where it stands, and stays
    there when that would wedge it or overlap another learner's body (so learners never overlap)."""
    move_discs(w, p)
    if in_a_moving_disc(w, p):
        x0 = w.x
        y0 = w.y
        push_out_of_obstacles(w, p, x0, y0)
        if robots.shape[0] > 1 and (w.x != x0 or w.y != y0):
            stay_clear_of_robots(w, robots, me, p.robot_contact_m, x0, y0)


@nb.njit(cache=True, error_model="numpy")
def place_companion(w, p, key, robots, j):
    """Companion j's start pose and battery (common.place_robot on `key`'s stream), drawn again while
    its body would overlap one of robots[:j]. In a maze each pose drawn is first settled in its cell,
    as learner 0's is."""
    state = np.empty(1, dtype=np.uint64)
    state[0] = key
    for _ in range(MAX_START_DRAWS):
        place_robot(w, p, state)
        if p.maze_on:
            w.x, w.y = settle_in_cell(p, w.x, w.y, p.body_radius_m)
        if not overlaps_robot(robots[:j], j, w.x, w.y, p.robot_contact_m):
            break
    w.trig_stale = False


@nb.njit(cache=True, error_model="numpy")
def join_arena(w, p, arena_key, robots, j):
    """Learner j's world, built like a lone learner's, joins the arena: a companion (j >= 1) takes
    its own start pose, noise and fault; every body's centre enters robots[j]. True when the world
    must sense again (its pose changed)."""
    if j > 0:
        key = companion_key_nb(arena_key, j)
        place_companion(w, p, key, robots, j)
        start_robot_options(w, p, key)
    robots[j, 0] = w.x
    robots[j, 1] = w.y
    return j > 0


@nb.njit(cache=True, error_model="numpy")
def companion_policy_keys(policy_key, n):
    """The action-sampling keys of an arena's n learners: the evaluated learner's own, then each
    companion's."""
    keys = np.empty(n, dtype=np.uint64)
    keys[0] = policy_key
    for j in range(1, n):
        keys[j] = companion_key_nb(policy_key, j)
    return keys
