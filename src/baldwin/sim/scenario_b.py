"""Scenario B world: ColorBots, the TYPE1/TYPE2/TYPE3 reward schedule and Algorithm 2's two actions.

The world is one numba record (`WORLD_B`: robot, ColorBots, counters) and the constants another
(`PARAMS_B`), both built on sim/common.py. Between actions the world rests at the start of tick
`tick` with that tick's phase switch, reactivation and sensing done. `run_action_b` executes one
(action, target colour) decision to its end (Alg. 2 phase 2), tick by tick:

  1. the controller step uses the sensing of tick t and pays: SEARCH its fixed cost on its first
     tick; CAPTURE its penalty, movement cost or capture reward;
  2. physics moves the robot (kinematics.footbot_step), then the ColorBots push it back out:
     they are robots, the learner cannot drive through them;
  3. battery <= 0 ends the life (Alg. 2 l.32); the battery reading enters the phase's average;
  4. tick t+1 begins: phase switch, reactivation, sensing.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.config import COLOURS, MAX_BOTS, MAX_ENVS, MAX_PHASES, ScenarioBConfig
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
from baldwin.sim.sensing import bearing, visible_d2

SEARCH, CAPTURE = 0, 1
ACTION_NAMES = ("SEARCH", "CAPTURE")
YELLOW, RED, GREEN = 0, 1, 2
N_COLOURS = 3

# Columns of the per-phase counters (rows are phases): selections per action, target-head choices,
# captures per colour, penalties, ticks spent per action, decisions per beta zone.
COUNT_SEARCH, COUNT_CAPTURE = 0, 1
COUNT_TARGET = 2  # + colour
COUNT_CAPTURED = 5  # + colour
COUNT_PENALTY = 8
COUNT_TICKS = 9  # + action
COUNT_BETA = 11  # + zone
COUNT_NAMES = (ACTION_NAMES + tuple(f"TARGET_{c}" for c in COLOURS) + tuple(f"CAPTURED_{c}" for c in COLOURS)
               + ("PENALTY",) + tuple(f"TICKS_{a}" for a in ACTION_NAMES) + BETA_ZONE_NAMES)
N_COUNTS = len(COUNT_NAMES)

# What drives the beta schedule (config learner.beta_input)
BETA_INPUTS = ("performance", "performance_norm", "energy")
BETA_PERFORMANCE, BETA_PERFORMANCE_NORM, BETA_ENERGY = 0, 1, 2

PARAMS_B = np.dtype(
    COMMON_PARAM_FIELDS
    + [
        ("search_cost", np.float64),
        ("search_timeout_ticks", np.int64),
        ("capture_penalty", np.float64),
        ("capture_timeout_ticks", np.int64),
        ("movement_cost_per_m", np.float64),
        ("max_action_ticks", np.int64),
        ("env_colour", np.int64, (MAX_ENVS,)),  # rewarded colour of each env ...
        ("env_correct_units", np.float64, (MAX_ENVS,)),  # ... and the battery change of capturing it
        ("env_wrong_units", np.float64, (MAX_ENVS,)),  # ... or another colour
        ("capture_radius_sq", np.float64),
        ("reactivation_ticks", np.int64),
        ("contact_m", np.float64),  # centre distance of two touching bodies
        ("n_bots", np.int64),
        ("bot_colour", np.int64, (MAX_BOTS,)),
        ("bot_x0", np.float64, (MAX_BOTS,)),
        ("bot_y0", np.float64, (MAX_BOTS,)),
        ("bot_jitter_m", np.float64),
        ("average_rate", np.float64),
        ("beta_input", np.int64),  # one of BETA_INPUTS
        ("search_cost_every_tick", np.bool_),  # else once per selection
        ("search_turns_first", np.bool_),  # search_ends "after_turn", else "in_view"
        ("capture_nearest_only", np.bool_),  # capture_rule "nearest", else "target"
        ("reward_from_outcome", np.bool_),  # reward.mode "outcome", else "battery"
    ]
    + LAYOUT_PARAM_FIELDS,
    align=True,
)

WORLD_B = np.dtype(
    ROBOT_FIELDS
    + [
        ("bot_x", np.float64, (MAX_BOTS,)),
        ("bot_y", np.float64, (MAX_BOTS,)),
        ("bot_active", np.uint8, (MAX_BOTS,)),  # 1 = LEDs on (numba records hold no bool arrays)
        ("bot_ready_tick", np.int64, (MAX_BOTS,)),
        ("colour_d2", np.float64, (N_COLOURS,)),  # nearest visible ColorBot of each colour, inf if none
        ("colour_nearest", np.int64, (N_COLOURS,)),  # ... and its index, -1 if none
        ("energy_flow", np.float64),  # the current decision's energy terms, unclamped (reward.mode "outcome")
        ("sensed_x", np.float64),  # the pose of the last full sensing ...
        ("sensed_y", np.float64),
        ("sensed_heading", np.float64),
        ("bots_changed", np.bool_),  # ... and whether a capture happened since
        ("next_ready_tick", np.int64),  # earliest reactivation among inactive ColorBots
        ("counts", np.int64, (MAX_PHASES, N_COUNTS)),
        ("phase_battery_sum", np.float64, (MAX_PHASES,)),  # battery summed over each phase's ticks
    ],
    align=True,
)


def params_b(cfg: ScenarioBConfig) -> np.ndarray:
    """Flatten a validated Scenario B config into a 1-element PARAMS_B array of kernel constants."""
    envs = cfg.env_names
    a = cfg.actions
    params = np.zeros(1, dtype=PARAMS_B)
    p = params[0]
    fill_common_params(p, cfg, cfg.start.half_extent_m, cfg.start.half_extent_m)
    p["search_cost"] = a.search_cost_units
    p["search_timeout_ticks"] = a.search_timeout_ticks
    p["capture_penalty"] = a.capture_penalty_units
    p["capture_timeout_ticks"] = a.capture_timeout_ticks
    p["movement_cost_per_m"] = a.movement_cost_per_m
    p["max_action_ticks"] = max(a.search_timeout_ticks, a.capture_timeout_ticks)
    p["env_colour"][: len(envs)] = [COLOURS.index(cfg.envs[e].rewarded_colour) for e in envs]
    p["env_correct_units"][: len(envs)] = [cfg.capture_units(e)[0] for e in envs]
    p["env_wrong_units"][: len(envs)] = [cfg.capture_units(e)[1] for e in envs]
    p["capture_radius_sq"] = cfg.bots.capture_radius_m**2
    p["reactivation_ticks"] = cfg.bots.reactivation_ticks
    p["contact_m"] = 2.0 * cfg.physics.body_radius_m
    n = len(cfg.bots.layout)
    p["n_bots"] = n
    p["bot_colour"][:n] = [COLOURS.index(b.colour) for b in cfg.bots.layout]
    p["bot_x0"][:n] = [b.x_m for b in cfg.bots.layout]
    p["bot_y0"][:n] = [b.y_m for b in cfg.bots.layout]
    p["bot_jitter_m"] = cfg.bots.position_jitter_m
    p["average_rate"] = cfg.reward.average_rate
    p["beta_input"] = BETA_INPUTS.index(cfg.learner.beta_input)
    p["search_cost_every_tick"] = a.search_cost_per == "tick"
    p["search_turns_first"] = a.search_ends == "after_turn"
    p["capture_nearest_only"] = a.capture_rule == "nearest"
    p["reward_from_outcome"] = cfg.reward.mode == "outcome"
    fill_layout_params(p, cfg, cfg.bots)
    return params


@nb.njit(cache=True, error_model="numpy")
def new_world_b(p, arena_key, features):
    """A 1-element WORLD_B array at the start of tick 0 (init_world_b)."""
    worlds = np.zeros(1, dtype=WORLD_B)
    init_world_b(worlds[0], p, arena_key, features)
    return worlds  # the caller keeps `worlds` alive while it uses the record


@nb.njit(cache=True, error_model="numpy")
def init_world_b(w, p, arena_key, features):
    """Fill the zeroed record `w` at the start of tick 0: jittered (or drawn) ColorBots, random start pose.

    Draw order on the arena stream: (dx, dy) per ColorBot in layout order, then x, y, heading; with
    random positions x, y, heading, then the ColorBots (sim/layout.py).
    """
    state = np.empty(1, dtype=np.uint64)
    state[0] = arena_key
    if p.random_layout:
        place_robot(w, p, state)
        place_targets(w.bot_x, w.bot_y, p.n_bots, p, state, w.x, w.y)
    else:
        for k in range(p.n_bots):
            w.bot_x[k] = p.bot_x0[k] + (2.0 * rng.next_uniform(state) - 1.0) * p.bot_jitter_m
            w.bot_y[k] = p.bot_y0[k] + (2.0 * rng.next_uniform(state) - 1.0) * p.bot_jitter_m
        place_robot(w, p, state)
    for k in range(p.n_bots):
        w.bot_active[k] = 1
    if features is not None:
        start_options(w, p, arena_key, p.n_bots)
        start_obstacles(w, p, arena_key, w.bot_x, w.bot_y, p.n_bots)
    w.bots_changed = True  # nothing sensed yet
    enter_tick(w, p, NO_ROBOTS, 0, features)
    sense(w, p, features)


@nb.njit(cache=True, error_model="numpy", inline="always")
def enter_tick(w, p, robots, me, features):
    """Phase switch at the start of tick w.tick: only the rewarded colour changes. With [wander],
    every ColorBot first takes its step of the tick; with moving discs, the discs theirs, and one
    stepped into the body shoves it (`robots`, `me`: as act_tick_b)."""
    if features is not None and p.wander_on and w.tick > 0:
        wander(w, p, w.bot_x, w.bot_y, p.n_bots)
        w.bots_changed = True
    if features is not None and p.discs_move and w.tick > 0:
        move_discs_and_shove(w, p, robots, me)
        w.bots_changed = w.bots_changed or p.occlude  # what they hide has changed
    if w.tick >= w.next_phase_tick:
        switch_phase(w, p)


@nb.njit(cache=True, error_model="numpy", inline="always")
def sense(w, p, features):
    """Reactivation, the nearest visible ColorBot, and the nearest of each colour, at tick w.tick.

    The readings depend only on the pose and on which ColorBots are active, so while the robot
    stands still (a CAPTURE penalty, a stop) and no ColorBot changes, the last readings still hold.
    """
    t, x, y = w.tick, w.x, w.y
    if (not p.noise_on and x == w.sensed_x and y == w.sensed_y and w.heading == w.sensed_heading
            and not w.bots_changed and t < w.next_ready_tick):
        return
    ensure_trig(w)
    cos_h, sin_h = w.cos_h, w.sin_h
    w.sensed_x, w.sensed_y, w.sensed_heading = x, y, w.heading
    w.bots_changed = False
    next_ready = np.int64(2**62)
    nearest = -1
    nearest_d2 = math.inf
    for c in range(N_COLOURS):
        w.colour_d2[c] = math.inf
        w.colour_nearest[c] = -1
    for k in range(p.n_bots):
        if w.bot_active[k] == 0:
            if w.bot_ready_tick[k] > t:
                next_ready = min(next_ready, w.bot_ready_tick[k])
                continue
            w.bot_active[k] = 1  # reactivation delay over
        d2 = visible_d2(w.bot_x[k] - x, w.bot_y[k] - y, cos_h, sin_h, p.range_sq, p.cone_cos_sq)
        if features is not None and p.occlude and d2 >= 0.0 and sight_blocked(w, p, x, y, w.bot_x[k], w.bot_y[k]):
            d2 = -1.0  # [obstacles]: hidden behind one
        if d2 >= 0.0:
            c = p.bot_colour[k]
            if d2 < w.colour_d2[c]:
                w.colour_d2[c] = d2
                w.colour_nearest[c] = k
            if d2 < nearest_d2:
                nearest = k
                nearest_d2 = d2
    w.nearest = nearest
    w.nearest_d2 = nearest_d2
    w.next_ready_tick = next_ready
    if features is not None and p.noise_on:
        perceive_b(w, p)


@nb.njit(cache=True, error_model="numpy", inline="always")
def perceive_b(w, p):
    """[noise]: the tick's readings as perceived: all lost (dropout), or each colour's distance and
    bearing with its own errors of this tick."""
    if detection_dropped(w, p):
        for c in range(N_COLOURS):
            w.colour_d2[c] = math.inf
            w.colour_nearest[c] = -1
        w.nearest = -1
        w.nearest_d2 = math.inf
        return
    for c in range(N_COLOURS):
        w.colour_d2[c] = noisy_d2(w, p, w.colour_d2[c], 1 + c)
        draw_bearing_noise(w, p, c, 4 + c)


@nb.njit(cache=True, error_model="numpy", inline="always")
def observe_b(w, p, average_reward, s):
    """Model B state (3.2): bias, running average reward, 1 - d/range of the nearest visible ColorBot
    of each colour (0 when none of that colour is in the cone)."""
    s[0] = 1.0
    s[1] = average_reward
    for c in range(N_COLOURS):
        s[2 + c] = 1.0 - math.sqrt(w.colour_d2[c]) / p.range_m if w.colour_d2[c] < math.inf else 0.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def overlaps_a_bot(w, p):
    for k in range(p.n_bots):
        dx = w.x - w.bot_x[k]
        dy = w.y - w.bot_y[k]
        if dx * dx + dy * dy < p.contact_m * p.contact_m:
            return True
    return False


@nb.njit(cache=True, error_model="numpy", inline="always")
def push_out_of_bots(w, p, x0, y0):
    """ColorBots are solid: a body overlapping one is moved back along the centre line to contact.
    If a wall then stops it short of that (a ColorBot too close to a wall), the body is wedged
    and stays where it was, (x0, y0)."""
    for k in range(p.n_bots):
        dx = w.x - w.bot_x[k]
        dy = w.y - w.bot_y[k]
        d2 = dx * dx + dy * dy
        if d2 < p.contact_m * p.contact_m and d2 > 0.0:
            d = math.sqrt(d2)
            w.x = w.bot_x[k] + dx / d * p.contact_m
            w.y = w.bot_y[k] + dy / d * p.contact_m
    x = min(max(w.x, p.x_min_m), p.x_max_m)
    y = min(max(w.y, p.y_min_m), p.y_max_m)
    if x != w.x or y != w.y:
        w.x = x
        w.y = y
        if overlaps_a_bot(w, p):
            w.x = x0
            w.y = y0


@nb.njit(cache=True, error_model="numpy", inline="always")
def capture_target(w, p, target):
    """The ColorBot a CAPTURE of `target` drives to this tick, or -1 when Alg. 2 l.14's check fails:
    with capture_rule "target" the nearest ColorBot of that colour in view; with "nearest" the
    nearest ColorBot in view, if it has that colour."""
    if p.capture_nearest_only:
        k = w.nearest
        return k if k >= 0 and p.bot_colour[k] == target else -1
    return w.colour_nearest[target]


@nb.njit(cache=True, error_model="numpy", inline="always")
def run_action_b(w, p, action, target, features):
    """Execute (`action`, `target` colour) from the current tick to its end; returns its ticks.

    `w.energy_flow` sums the decision's energy terms before the clamp at capacity.
    """
    begin_action_b(w, action, target)
    start_phase = w.phase
    ticks_done = 0
    while True:
        ticks_done += 1
        ended = act_tick_b(w, p, action, target, ticks_done, NO_ROBOTS, 0, features)
        if close_tick(w, p):  # Alg. 2 l.32
            break
        if next_tick_b(w, p, action, target, ended, NO_ROBOTS, 0, features):
            break
    w.counts[start_phase, COUNT_TICKS + action] += ticks_done
    return ticks_done


@nb.njit(cache=True, error_model="numpy", inline="always")
def begin_action_b(w, action, target):
    w.counts[w.phase, action] += 1
    w.counts[w.phase, COUNT_TARGET + target] += 1
    w.energy_flow = 0.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def act_tick_b(w, p, action, target, ticks_done, robots, me, features):
    """Tick w.tick of (`action`, `target`), its `ticks_done`-th: the controller's step, physics and
    energy; True when the action ended. `robots`, `me`: as scenario_a.act_tick."""
    t = w.tick
    v_left = 0.0
    v_right = 0.0
    ended = False
    if action == SEARCH:  # rotate until the prioritised colour is in view (Alg. 2 l.10-12)
        if ticks_done == 1 or p.search_cost_every_tick:
            w.battery -= p.search_cost
            w.energy_flow -= p.search_cost
        if w.colour_d2[target] < math.inf and not p.search_turns_first:
            ended = True
        else:
            v_left = -p.search_speed_m_s
            v_right = p.search_speed_m_s
            ended = ticks_done >= p.search_timeout_ticks
    else:  # CAPTURE (Alg. 2 l.13-20)
        k = capture_target(w, p, target)
        if k < 0:  # Alg. 2 l.14-16: no target, or the wrong one
            w.battery -= p.capture_penalty
            w.energy_flow -= p.capture_penalty
            w.counts[w.phase, COUNT_PENALTY] += 1
            ended = True
        elif w.colour_d2[target] <= p.capture_radius_sq:
            gain = p.env_correct_units[w.env] if p.env_colour[w.env] == target else p.env_wrong_units[w.env]
            w.battery = min(p.capacity, w.battery + gain)
            w.energy_flow += gain
            w.bot_active[k] = 0
            w.bot_ready_tick[k] = t + p.reactivation_ticks
            w.bots_changed = True
            w.counts[w.phase, COUNT_CAPTURED + target] += 1
            ended = True
        else:  # differential steering towards it
            b = bearing(w.bot_x[k] - w.x, w.bot_y[k] - w.y, w.heading)
            if features is not None and p.noise_on:
                b = perceived_bearing(w, target, b)
            turn = p.steering_gain_m_s_per_rad * b
            v_left = p.forward_speed_m_s - turn
            v_right = p.forward_speed_m_s + turn
            ended = ticks_done >= p.capture_timeout_ticks
    x0 = w.x
    y0 = w.y
    if features is not None and p.fault_on:
        v_left, v_right = faulty_wheels(w, p, v_left, v_right)
    footbot_step(w, v_left, v_right, p)
    if w.x != x0 or w.y != y0:  # only a moving body can run into a ColorBot
        push_out_of_bots(w, p, x0, y0)
    if features is not None and p.obstacles_on and (w.x != x0 or w.y != y0):
        push_out_of_obstacles(w, p, x0, y0)
    slipped = -1.0
    if features is not None and robots.shape[0] > 1 and (w.x != x0 or w.y != y0):
        slipped = stay_clear_of_robots(w, robots, me, p.robot_contact_m, x0, y0)
    if action == CAPTURE:  # movement cost per metre actually driven in this tick
        dx = w.x - x0
        dy = w.y - y0
        moved_cost = p.movement_cost_per_m * (math.sqrt(dx * dx + dy * dy) if slipped < 0.0 else slipped)
        w.battery -= moved_cost
        w.energy_flow -= moved_cost
    if w.battery > 0.0:
        w.phase_battery_sum[w.phase] += w.battery
    return ended


@nb.njit(cache=True, error_model="numpy", inline="always")
def next_tick_b(w, p, action, target, ended, robots, me, features):
    """The start of the next tick (phase switch, sensing); True when the action has ended."""
    enter_tick(w, p, robots, me, features)
    sense(w, p, features)
    if action == SEARCH and p.search_turns_first and w.colour_d2[target] < math.inf:
        ended = True  # the turn brought (or kept) the prioritised colour in the cone
    return ended


@nb.njit(cache=True, error_model="numpy", inline="always")
def bot_taken(w, k, ready_tick):
    """Another learner captured ColorBot k this tick: it goes dark, and this robot's readings of it
    are void until it senses again."""
    w.bot_active[k] = 0
    w.bot_ready_tick[k] = ready_tick
    w.bots_changed = True
    if w.nearest == k:
        w.nearest = -1
        w.nearest_d2 = math.inf
    for c in range(N_COLOURS):
        if w.colour_nearest[c] == k:
            w.colour_nearest[c] = -1
            w.colour_d2[c] = math.inf


@nb.njit(cache=True)
def start_world_b(params, arena_key):
    """new_world_b for a world held by Python (the Gymnasium environments), which may have any feature."""
    return new_world_b(params[0], arena_key, params[0])


@nb.njit(cache=True)
def step_world_b(worlds, params, action, target):
    """run_action_b on a world held by Python (the Gymnasium environment); returns its ticks."""
    return run_action_b(worlds[0], params[0], action, target, params[0])
