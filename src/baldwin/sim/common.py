"""What the Scenario A and B worlds share: the robot's record fields, the common constants, the
start pose and the end-of-tick bookkeeping.

Each scenario's world record is `ROBOT_FIELDS` plus its targets and counters; its constants record
is `COMMON_PARAM_FIELDS` plus its own. Numba reads record fields without reference counting, which
keeps the tick loops lean.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.config import MAX_PHASES
from baldwin.sim.obstacles import OBSTACLE_PARAM_FIELDS, OBSTACLE_WORLD_FIELDS, fill_obstacle_params
from baldwin.sim.options import OPTION_PARAM_FIELDS, OPTION_WORLD_FIELDS, fill_option_params

BETA_ZONE_NAMES = ("BETA_BELOW_EN1", "BETA_EN1_EN2", "BETA_ABOVE_EN2")
"""Counter columns of the decisions whose beta input fell in each segment of the beta schedule
(learn/policy.py: beta_zone), so that a report can show which of en1, en2, beta1-3 acted."""

ROBOT_FIELDS = [
    ("tick", np.int64),  # the tick about to run
    ("phase", np.int64),
    ("next_phase_tick", np.int64),  # first tick of the next phase
    ("env", np.int64),
    ("x", np.float64),  # robot pose (m, rad) and last tick's body velocity (kinematics.py)
    ("y", np.float64),
    ("heading", np.float64),
    ("cos_h", np.float64),
    ("sin_h", np.float64),
    ("trig_stale", np.bool_),  # cos_h, sin_h lag the heading (kinematics.ensure_trig)
    ("prev_vx", np.float64),
    ("prev_vy", np.float64),
    ("prev_w", np.float64),
    ("battery", np.float64),
    ("battery_sum", np.float64),  # sum over lived ticks of the battery after the tick, units
    ("died", np.bool_),
    ("nearest", np.int64),  # nearest visible target at this tick, -1 if none
    ("nearest_d2", np.float64),
] + OPTION_WORLD_FIELDS + OBSTACLE_WORLD_FIELDS  # the optional features' state (sim/options.py), the walls

COMMON_PARAM_FIELDS = [  # kernel units: m, m/s, s, ticks, energy units
    ("tick_s", np.float64),
    ("ticks_per_second", np.float64),
    ("lifetime_ticks", np.int64),
    ("n_phases", np.int64),
    ("phase_start", np.int64, (MAX_PHASES + 1,)),  # first tick of each phase, then the last one's end
    ("phase_env", np.int64, (MAX_PHASES,)),  # env index of each phase
    ("substep_s", np.float64),  # h: one physics substep
    ("late_substeps_s", np.float64),  # (n - 1) h
    ("wheel_base_m", np.float64),
    ("x_min_m", np.float64),  # bounds of the body centre
    ("x_max_m", np.float64),
    ("y_min_m", np.float64),
    ("y_max_m", np.float64),
    ("range_m", np.float64),
    ("range_sq", np.float64),
    ("cone_cos_sq", np.float64),
    ("cone_half_rad", np.float64),
    ("capacity", np.float64),
    ("initial_battery", np.float64),
    ("search_speed_m_s", np.float64),
    ("forward_speed_m_s", np.float64),
    ("steering_gain_m_s_per_rad", np.float64),
    ("start_x_min_m", np.float64),  # the start position is uniform in this rectangle
    ("start_x_max_m", np.float64),
    ("start_y_min_m", np.float64),
    ("start_y_max_m", np.float64),
    ("reward_scale", np.float64),
    ("duration_lag_ticks", np.int64),  # eq. 1.4's dt is (ticks run - this) / ticks_per_second
] + OPTION_PARAM_FIELDS + OBSTACLE_PARAM_FIELDS


def fill_common_params(p, cfg, start_half_width_m: float, start_half_length_m: float) -> None:
    """Set the COMMON_PARAM_FIELDS of record `p` from a validated scenario config."""
    t = cfg.time
    envs = cfg.env_names
    substep = t.tick_s / cfg.physics.substeps_per_tick
    half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    r = cfg.physics.body_radius_m
    p["tick_s"] = t.tick_s
    p["ticks_per_second"] = t.ticks_per_second
    p["lifetime_ticks"] = t.lifetime_ticks
    p["n_phases"] = len(t.phases)
    p["phase_start"][: len(t.phases)] = t.phase_starts
    p["phase_start"][len(t.phases)] = t.phase_starts[-1] + t.declared_phase_ticks[-1]  # >= lifetime_ticks
    p["phase_env"][: len(t.phases)] = [envs.index(name) for name in t.phases]
    p["substep_s"] = substep
    p["late_substeps_s"] = (cfg.physics.substeps_per_tick - 1) * substep
    p["wheel_base_m"] = float(np.float32(cfg.physics.wheel_base_m))  # ARGoS stores it as a float32
    p["x_min_m"], p["x_max_m"] = -half_w + r, half_w - r
    p["y_min_m"], p["y_max_m"] = -half_l + r, half_l - r
    p["range_m"] = cfg.sensor.range_m
    p["range_sq"] = cfg.sensor.range_m**2
    p["cone_cos_sq"] = math.cos(math.radians(cfg.sensor.cone_half_angle_deg)) ** 2
    p["cone_half_rad"] = math.radians(cfg.sensor.cone_half_angle_deg)
    p["capacity"] = cfg.battery.capacity_units
    p["initial_battery"] = cfg.battery.initial_fraction * cfg.battery.capacity_units
    p["search_speed_m_s"] = cfg.motion.search_wheel_speed_cm_s / 100.0
    p["forward_speed_m_s"] = cfg.motion.forward_speed_cm_s / 100.0
    p["steering_gain_m_s_per_rad"] = cfg.motion.steering_gain_cm_s_per_rad / 100.0
    p["start_x_min_m"], p["start_x_max_m"] = -start_half_width_m, start_half_width_m
    p["start_y_min_m"], p["start_y_max_m"] = -start_half_length_m, start_half_length_m
    p["reward_scale"] = cfg.reward.energy_scale_units
    p["duration_lag_ticks"] = 1 if cfg.reward.action_duration == "step_counter" else 0
    fill_option_params(p, cfg)
    fill_obstacle_params(p, cfg)


@nb.njit(cache=True, error_model="numpy")
def place_robot(w, p, state):
    """Start pose from the arena stream `state` (x, y, heading, in that order) and a birth battery."""
    w.x = p.start_x_min_m + rng.next_uniform(state) * (p.start_x_max_m - p.start_x_min_m)
    w.y = p.start_y_min_m + rng.next_uniform(state) * (p.start_y_max_m - p.start_y_min_m)
    w.heading = (2.0 * rng.next_uniform(state) - 1.0) * math.pi
    w.cos_h = math.cos(w.heading)
    w.sin_h = math.sin(w.heading)
    w.battery = p.initial_battery


@nb.njit(cache=True, error_model="numpy")
def switch_phase(w, p):
    """At a phase's first tick (w.tick >= w.next_phase_tick): the phase that w.tick lies in, its
    environment and the next switch. Runs once per phase; the tick loops only compare."""
    phase = 0
    while phase + 1 < p.n_phases and p.phase_start[phase + 1] <= w.tick:
        phase += 1
    w.phase = phase
    w.next_phase_tick = p.phase_start[phase + 1]
    w.env = p.phase_env[phase]


@nb.njit(cache=True, error_model="numpy", inline="always")
def close_tick(w, p):
    """End of a tick: a battery at or below 0 ends the life (Alg. 1 l.27, Alg. 2 l.32); else the
    battery reading enters the average. Returns True when the life is over."""
    w.tick += 1
    if w.battery <= 0.0:
        w.battery = 0.0
        w.died = True
        return True
    w.battery_sum += w.battery  # divided once at the end (the mean of eqs. 2.1-2.4)
    return w.tick >= p.lifetime_ticks


@nb.njit(cache=True, error_model="numpy", inline="always")
def lifetime_over(w, p):
    return w.died or w.tick >= p.lifetime_ticks


@nb.njit(cache=True, error_model="numpy", inline="always")
def copy_table(out, kept):
    """out[:] = kept[: len(out)] for a per-phase table, element by element: numba's slice assignment
    compiles a shape check whose error message alone takes seconds to compile."""
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            out[i, j] = kept[i, j]


@nb.njit(cache=True, error_model="numpy", inline="always")
def copy_row(out, kept):
    """copy_table for one value per phase."""
    for i in range(out.shape[0]):
        out[i] = kept[i]
