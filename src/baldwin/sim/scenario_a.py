"""Scenario A world: battery packs, the ENV1/ENV2 schedule and the three durative actions (2.1.1, 2.2).

The world is one numba record (`WORLD_A`: robot, packs, counters) and the constants another
(`PARAMS_A`), both built on sim/common.py. Between actions the world rests at the start of tick
`tick`, with the phase switch, pack reactivation and sensing of that tick already done, so the
observation of the next decision is ready. `run_action` executes one action to its end (Alg. 1
phase 2), tick by tick: controller, physics, energy, then the next tick's sensing.

Tick order, each tick t:
  1. the action's controller step uses the sensing of tick t (Alg. 1 l.2, l.8-18) and pays its cost;
  2. physics moves the robot (kinematics.footbot_step); a CAPTURE tick pays per metre moved;
  3. battery <= 0 ends the life (Alg. 1 l.27); the battery reading enters the energy average;
  4. tick t+1 begins: phase switch, reactivation, sensing.
"""

from __future__ import annotations

import math
import numba as nb
import numpy as np

from baldwin import rng
from baldwin.config import MAX_ENVS, MAX_PACKS, MAX_PHASES, ScenarioAConfig
from baldwin.sim.common import (
    BETA_ZONE_NAMES,
    COMMON_PARAM_FIELDS,
    ROBOT_FIELDS,
    close_tick,
    fill_common_params,
    place_robot,
    switch_phase,
)
from baldwin.sim.kinematics import ensure_trig, footbot_step
from baldwin.sim.obstacles import push_out_of_obstacles, sight_blocked, start_obstacles
from baldwin.sim.robots import NO_ROBOTS, move_discs_and_shove, stay_clear_of_robots
from baldwin.sim.options import (detection_dropped, draw_bearing_noise, faulty_wheels, noisy_d2, perceived_bearing,
                                 start_options, wander)
from baldwin.sim.layout import LAYOUT_PARAM_FIELDS, fill_layout_params, place_targets
from baldwin.sim.sensing import bearing, visible_d2, wrap_angle

SEARCH, WAIT, CAPTURE = 0, 1, 2
ACTION_NAMES = ("SEARCH", "WAIT", "CAPTURE")
N_ACTIONS = 3
REWARD_SIGNALS = ("change", "level", "level_duration")  # reward.signal, in kernel code order
REWARD_CHANGE, REWARD_LEVEL, REWARD_LEVEL_DURATION = 0, 1, 2

# Columns of the per-phase counters of a lifetime (rows are phases): selections per action,
# captures, penalties, ticks spent per action, decisions per beta zone.
COUNT_SEARCH, COUNT_WAIT, COUNT_CAPTURE, COUNT_CAPTURED, COUNT_PENALTY = 0, 1, 2, 3, 4
COUNT_TICKS = 5  # + action
COUNT_BETA = 8  # + zone
COUNT_NAMES = ACTION_NAMES + ("CAPTURED", "PENALTY") + tuple(f"TICKS_{a}" for a in ACTION_NAMES) + BETA_ZONE_NAMES
N_COUNTS = len(COUNT_NAMES)

PARAMS_A = np.dtype(
    COMMON_PARAM_FIELDS
    + [
        ("search_ticks", np.int64),
        ("search_cost", np.float64),
        ("wait_max_ticks", np.int64),
        ("wait_cost", np.float64),
        ("capture_penalty", np.float64),
        ("capture_timeout_ticks", np.int64),
        ("max_action_ticks", np.int64),
        ("movement_cost_per_m", np.float64, (MAX_ENVS,)),
        ("reactivation_ticks", np.int64, (MAX_ENVS,)),
        ("capture_radius_sq", np.float64),
        ("capture_gain", np.float64),
        ("n_packs", np.int64),
        ("env_pack_count", np.int64, (MAX_ENVS,)),  # packs active in each env ...
        ("env_packs", np.int64, (MAX_ENVS, MAX_PACKS)),  # ... and their indices, in layout order
        ("pack_x0", np.float64, (MAX_PACKS,)),
        ("pack_y0", np.float64, (MAX_PACKS,)),
        ("pack_jitter_m", np.float64),
        ("pack_half_width_m", np.float64),
        ("pack_half_length_m", np.float64),
        ("recharging_in_distance", np.bool_),
        ("wait_ends_in_range", np.bool_),  # any available pack within range ends a WAIT, not only one in the cone
        ("reward_signal", np.int64),  # REWARD_* of reward.signal
        ("ahead_holds", np.bool_),  # a pack's direction taken after a tick's motion holds at the next tick
    ]
    + LAYOUT_PARAM_FIELDS,
    align=True,
)

WORLD_A = np.dtype(
    ROBOT_FIELDS
    + [
        ("pack_x", np.float64, (MAX_PACKS,)),
        ("pack_y", np.float64, (MAX_PACKS,)),
        ("pack_active", np.uint8, (MAX_PACKS,)),  # 1 = active (numba records hold no bool arrays)
        ("pack_ready_tick", np.int64, (MAX_PACKS,)),  # an inactive pack of the env reactivates then
        ("seen_d2", np.float64),  # nearest pack in view for the distance input s2, inf if none
        ("pack_in_range", np.bool_),  # an available pack within range, in any direction (wait_ends_in_range only)
        ("counts", np.int64, (MAX_PHASES, N_COUNTS)),
    ],
    align=True,
)


def params_a(cfg: ScenarioAConfig) -> np.ndarray:
    """Flatten a validated Scenario A config into a 1-element PARAMS_A array of kernel constants."""
    envs = cfg.env_names
    half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    margin = cfg.physics.body_radius_m + cfg.start.wall_margin_m
    a = cfg.actions
    params = np.zeros(1, dtype=PARAMS_A)
    p = params[0]
    fill_common_params(p, cfg, half_w - margin, half_l - margin)
    p["search_ticks"] = a.search_ticks
    p["search_cost"] = a.search_cost_per_tick
    p["wait_max_ticks"] = a.wait_max_ticks
    p["wait_cost"] = a.wait_cost_per_tick
    p["capture_penalty"] = a.capture_penalty_units
    p["capture_timeout_ticks"] = a.capture_timeout_ticks
    p["max_action_ticks"] = max(a.search_ticks, a.wait_max_ticks, a.capture_timeout_ticks)
    p["movement_cost_per_m"][: len(envs)] = [cfg.envs[e].movement_cost_per_m for e in envs]
    p["reactivation_ticks"][: len(envs)] = [cfg.envs[e].reactivation_ticks for e in envs]
    p["capture_radius_sq"] = cfg.packs.capture_radius_m**2
    p["capture_gain"] = cfg.packs.capture_gain_units
    n = len(cfg.packs.layout)
    p["n_packs"] = n
    for e, name in enumerate(envs):
        members = [i for i, k in enumerate(cfg.packs.layout) if name in k.envs]
        p["env_pack_count"][e] = len(members)
        p["env_packs"][e, : len(members)] = members
    p["pack_x0"][:n] = [k.x_m for k in cfg.packs.layout]
    p["pack_y0"][:n] = [k.y_m for k in cfg.packs.layout]
    p["pack_jitter_m"] = cfg.packs.position_jitter_m
    p["pack_half_width_m"], p["pack_half_length_m"] = half_w, half_l
    p["recharging_in_distance"] = cfg.sensor.recharging_packs_in_distance
    p["wait_ends_in_range"] = a.wait_ends_on == "range"
    p["reward_signal"] = REWARD_SIGNALS.index(cfg.reward.signal)
    p["ahead_holds"] = not (p["wander_on"] or p["discs_move"])  # no pack walks, no disc shoves the body
    fill_layout_params(p, cfg, cfg.packs)
    return params


@nb.njit(cache=True, error_model="numpy")
def new_world_a(p, arena_key, features):
    """A 1-element WORLD_A array at the start of tick 0 (init_world_a)."""
    worlds = np.zeros(1, dtype=WORLD_A)
    init_world_a(worlds[0], p, arena_key, features)
    return worlds  # the caller keeps `worlds` alive while it uses the record


@nb.njit(cache=True, error_model="numpy")
def init_world_a(w, p, arena_key, features):
    """Fill the zeroed record `w` at the start of tick 0: jittered (or drawn) packs, random start pose.

    Draw order on the arena stream: (dx, dy) per pack in layout order, then x, y, heading; with
    random positions x, y, heading, then the packs (sim/layout.py).
    """
    state = np.empty(1, dtype=np.uint64)
    state[0] = arena_key
    if p.random_layout:
        place_robot(w, p, state)
        place_targets(w.pack_x, w.pack_y, p.n_packs, p, state, w.x, w.y)
    else:
        for k in range(p.n_packs):
            dx = (2.0 * rng.next_uniform(state) - 1.0) * p.pack_jitter_m
            dy = (2.0 * rng.next_uniform(state) - 1.0) * p.pack_jitter_m
            w.pack_x[k] = min(max(p.pack_x0[k] + dx, -p.pack_half_width_m), p.pack_half_width_m)
            w.pack_y[k] = min(max(p.pack_y0[k] + dy, -p.pack_half_length_m), p.pack_half_length_m)
        place_robot(w, p, state)
    if features is not None:
        start_options(w, p, arena_key, p.n_packs)
        start_obstacles(w, p, arena_key, w.pack_x, w.pack_y, p.n_packs)
    enter_tick(w, p, NO_ROBOTS, 0, features)
    sense(w, p, features)


@nb.njit(cache=True, error_model="numpy", inline="always")
def enter_tick(w, p, robots, me, features):
    """Phase switch at the start of tick w.tick: the new environment's packs all start active.
    With [wander], every pack first takes its step of the tick; with moving discs, the discs theirs,
    and one stepped into the body shoves it (`robots`, `me`: as act_tick)."""
    if features is not None and p.wander_on and w.tick > 0:
        wander(w, p, w.pack_x, w.pack_y, p.n_packs)
    if features is not None and p.discs_move and w.tick > 0:
        move_discs_and_shove(w, p, robots, me)
    if w.tick >= w.next_phase_tick:  # compare, not divide: an integer division costs ~10 ns a tick
        switch_phase(w, p)
        for k in range(p.n_packs):
            w.pack_active[k] = 0
            w.pack_ready_tick[k] = 0
        for j in range(p.env_pack_count[w.env]):
            w.pack_active[p.env_packs[w.env, j]] = 1


@nb.njit(cache=True, error_model="numpy", inline="always")
def sense(w, p, features):
    """Pack reactivation, the nearest available pack in view (hasBattery, Alg. 1 l.2) and the
    nearest pack in view for the distance input (the same, or with `recharging_in_distance` also a
    recharging one) at the start of tick w.tick.

    Only ticks that read the sensors call it; a reactivation it finds due is the same whether it is
    applied at the due tick or later, because nothing reads a pack's state in between.
    """
    ensure_trig(w)
    # locals: the compiler cannot tell that the pack writes below leave these fields alone
    t, env, x, y, cos_h, sin_h = w.tick, w.env, w.x, w.y, w.cos_h, w.sin_h
    range_sq, cone_cos_sq = p.range_sq, p.cone_cos_sq
    nearest = -1
    nearest_d2 = math.inf
    recharging_d2 = math.inf
    in_range = False
    for j in range(p.env_pack_count[env]):  # other environments' packs are all inactive
        k = p.env_packs[env, j]
        if w.pack_active[k] == 0:
            if w.pack_ready_tick[k] > t:
                if p.recharging_in_distance:
                    d2 = visible_d2(w.pack_x[k] - x, w.pack_y[k] - y, cos_h, sin_h, range_sq, cone_cos_sq)
                    if features is not None and p.occlude and d2 >= 0.0 and sight_blocked(w, p, x, y, w.pack_x[k], w.pack_y[k]):
                        d2 = -1.0
                    if d2 >= 0.0 and d2 < recharging_d2:
                        recharging_d2 = d2
                continue
            w.pack_active[k] = 1  # reactivation delay over
        d2 = visible_d2(w.pack_x[k] - x, w.pack_y[k] - y, cos_h, sin_h, range_sq, cone_cos_sq)
        if features is not None and p.occlude and d2 >= 0.0 and sight_blocked(w, p, x, y, w.pack_x[k], w.pack_y[k]):
            d2 = -1.0  # [obstacles]: hidden behind one
        if d2 >= 0.0 and d2 < nearest_d2:
            nearest = k
            nearest_d2 = d2
        if p.wait_ends_in_range and not in_range:
            dx, dy = w.pack_x[k] - x, w.pack_y[k] - y
            in_range = dx * dx + dy * dy < range_sq
            if in_range and features is not None and p.occlude:
                in_range = not sight_blocked(w, p, x, y, w.pack_x[k], w.pack_y[k])
    w.pack_in_range = in_range
    w.nearest = nearest
    w.nearest_d2 = nearest_d2
    w.seen_d2 = min(nearest_d2, recharging_d2)
    if features is not None and p.noise_on:
        perceive_a(w, p)


@nb.njit(cache=True, error_model="numpy", inline="always")
def perceive_a(w, p):
    """[noise]: the tick's readings as perceived: lost (dropout, the range reading of a WAIT's early
    end too), or the distances (both inputs, one error) and the bearing with this tick's errors."""
    if detection_dropped(w, p):
        w.nearest = -1
        w.nearest_d2 = math.inf
        w.seen_d2 = math.inf
        w.pack_in_range = False
        return
    w.nearest_d2 = noisy_d2(w, p, w.nearest_d2, 1)
    w.seen_d2 = noisy_d2(w, p, w.seen_d2, 1)
    draw_bearing_noise(w, p, 0, 4)


@nb.njit(cache=True, error_model="numpy", inline="always")
def observe_a(w, p, s):
    """Model A state (3.1): bias, battery / MAX, distance to the nearest pack in view / range (1 if none);
    a learner with a fourth input (a_bearing) also gets the bearing of the nearest available pack in
    view / the cone's half-angle, in [-1, 1] (0 if none)."""
    s[0] = 1.0
    s[1] = w.battery / p.capacity
    s[2] = math.sqrt(w.seen_d2) / p.range_m if w.seen_d2 < math.inf else 1.0
    if s.shape[0] > 3:
        k = w.nearest
        s[3] = 0.0 if k < 0 else wrap_angle(math.atan2(w.pack_y[k] - w.y, w.pack_x[k] - w.x) - w.heading) / p.cone_half_rad


@nb.njit(cache=True, error_model="numpy", inline="always")
def reward_a(p, battery_before, battery, ticks):
    """The critic's reward of an action that ran `ticks` ticks from `battery_before` to `battery`
    (REGISTERREWARDANDUPDATEAGENT(duration, batteryLevel), Alg. 1 l.23; reward.signal, [A-reward])."""
    if p.reward_signal == REWARD_CHANGE:
        return (battery - battery_before) / p.reward_scale
    level = battery / p.capacity
    if p.reward_signal == REWARD_LEVEL:
        return level
    return level * (ticks - p.duration_lag_ticks) * p.tick_s  # level x the duration of eq. 1.4, seconds


@nb.njit(cache=True, error_model="numpy", inline="always")
def run_action(w, p, action, features):
    """Execute `action` from the current tick to its end (or the end of the life); returns its ticks.

    `w.counts[phase, column]` accumulates selections and ticks per action (in the phase the action
    started), captures and penalties (in the phase of their tick).
    """
    start_phase = w.phase
    w.counts[start_phase, action] += 1
    ticks_done = 0
    ahead_pack = -1  # the pack whose world-frame direction `ahead_angle` was computed last tick
    ahead_angle = 0.0
    while True:
        ticks_done += 1
        ended, ahead_pack, ahead_angle = act_tick(w, p, action, ticks_done, ahead_pack, ahead_angle, NO_ROBOTS, 0, features)
        if close_tick(w, p):  # Alg. 1 l.27
            break
        next_tick(w, p, action, ended, NO_ROBOTS, 0, features)
        if ended:
            break
    w.counts[start_phase, COUNT_TICKS + action] += ticks_done
    return ticks_done


@nb.njit(cache=True, error_model="numpy", inline="always")
def act_tick(w, p, action, ticks_done, ahead_pack, ahead_angle, robots, me, features):
    """Tick w.tick of `action`, its `ticks_done`-th: the controller's step, physics and energy.
    Returns (ended, ahead_pack, ahead_angle).

    With several learners in the arena, `robots` holds their bodies' centres and `me` is this one's
    row: a body that would end the tick overlapping another stays where the tick began.
    """
    t = w.tick
    env = w.env
    v_left = 0.0
    v_right = 0.0
    ended = False
    if action == SEARCH:  # rotate on the spot (Alg. 1 l.12-14)
        v_left = -p.search_speed_m_s
        v_right = p.search_speed_m_s
        w.battery -= p.search_cost
        ended = ticks_done >= p.search_ticks
    elif action == WAIT:  # motors stopped; a battery in view (or, wait_ends_in_range, in range) ends it early (Alg. 1 l.15-17)
        w.battery -= p.wait_cost
        ended = w.nearest >= 0 or (p.wait_ends_in_range and w.pack_in_range) or ticks_done >= p.wait_max_ticks
    else:  # CAPTURE (Alg. 1 l.9-11)
        k = w.nearest
        if k < 0:  # nothing in view: a penalty if it was so from the start, else the target is lost
            if ticks_done == 1:
                w.battery -= p.capture_penalty
                w.counts[w.phase, COUNT_PENALTY] += 1
            ended = True
        elif w.nearest_d2 <= p.capture_radius_sq:
            w.battery = min(p.capacity, w.battery + p.capture_gain)
            w.pack_active[k] = 0
            w.pack_ready_tick[k] = t + p.reactivation_ticks[env]
            w.counts[w.phase, COUNT_CAPTURED] += 1
            ended = True
        else:  # differential steering towards the nearest visible pack
            if k == ahead_pack and p.ahead_holds:  # else a wandering pack or a shoved body has moved since
                b = wrap_angle(ahead_angle - w.heading)
            else:
                b = bearing(w.pack_x[k] - w.x, w.pack_y[k] - w.y, w.heading)
            if features is not None and p.noise_on:
                b = perceived_bearing(w, 0, b)
            turn = p.steering_gain_m_s_per_rad * b
            v_left = p.forward_speed_m_s - turn
            v_right = p.forward_speed_m_s + turn
            ended = ticks_done >= p.capture_timeout_ticks
    x0 = w.x
    y0 = w.y
    if features is not None and p.fault_on:
        v_left, v_right = faulty_wheels(w, p, v_left, v_right)
    footbot_step(w, v_left, v_right, p)
    if features is not None and p.obstacles_on and (w.x != x0 or w.y != y0):
        push_out_of_obstacles(w, p, x0, y0)
    slipped = -1.0
    if features is not None and robots.shape[0] > 1 and (w.x != x0 or w.y != y0):
        slipped = stay_clear_of_robots(w, robots, me, p.robot_contact_m, x0, y0)
    if action == CAPTURE:  # movement cost per metre actually driven in this tick
        dx = w.x - x0
        dy = w.y - y0
        w.battery -= p.movement_cost_per_m[env] * (math.sqrt(dx * dx + dy * dy) if slipped < 0.0 else slipped)
        if not ended:  # the next tick most likely steers to the same pack: start its atan2 now,
            ahead_pack = w.nearest  # where it overlaps the sensing instead of waiting for it
            ahead_angle = math.atan2(w.pack_y[ahead_pack] - w.y, w.pack_x[ahead_pack] - w.x)
    return ended, ahead_pack, ahead_angle


@nb.njit(cache=True, error_model="numpy", inline="always")
def next_tick(w, p, action, ended, robots, me, features):
    """The start of the next tick: phase switch, and the sensing the action or the next decision reads."""
    enter_tick(w, p, robots, me, features)
    if ended or action != SEARCH:  # a SEARCH under way reads no sensor
        sense(w, p, features)


@nb.njit(cache=True, error_model="numpy", inline="always")
def pack_taken(w, k, ready_tick):
    """Another learner captured pack k this tick: it recharges, and this robot's reading of it is void."""
    w.pack_active[k] = 0
    w.pack_ready_tick[k] = ready_tick
    if w.nearest == k:
        w.nearest = -1
        w.nearest_d2 = math.inf


@nb.njit(cache=True, error_model="numpy")
def start_world_a(params, arena_key):
    """new_world_a for a world held by Python (the Gymnasium environments), which may have any feature."""
    return new_world_a(params[0], arena_key, params[0])


@nb.njit(cache=True, error_model="numpy")
def step_world_a(worlds, params, action):
    """run_action on a world held by Python (the Gymnasium environment); returns the action's ticks."""
    return run_action(worlds[0], params[0], action, params[0])
