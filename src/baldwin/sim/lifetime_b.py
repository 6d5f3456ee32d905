"""Scenario B lifetime kernel with the Model B learner fused in (Alg. 2), and its population layers.

The same two layers as sim/lifetime_a.py: one lifetime, and a loop over lifetimes without the GIL.
"""

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.learn.learner import advance_state, learned_genome
from baldwin.learn.model_b import learn_b, new_learner_b, normalised_performance, performance_metric, select_b
from baldwin.learn.policy import beta_zone
from baldwin.sim.common import copy_row, copy_table, lifetime_over
from baldwin.sim.scenario_b import (
    BETA_ENERGY,
    BETA_PERFORMANCE_NORM,
    COUNT_BETA,
    new_world_b,
    observe_b,
    run_action_b,
)


@nb.njit(cache=True, error_model="numpy", inline="always")
def beta_input_b(w, p, average_reward):
    """What the thresholds of the beta schedule compare with (config learner.beta_input, 3.2)."""
    if p.beta_input == BETA_ENERGY:
        return w.battery / p.capacity
    if p.beta_input == BETA_PERFORMANCE_NORM:
        return normalised_performance(average_reward)
    return performance_metric(average_reward)  # eq. 3.2


@nb.njit(cache=True, error_model="numpy", inline="always")
def decide_b(w, p, m):
    """The next (action, target) at state m.s (Alg. 2 l.3-8), counted in its beta zone; action -1
    if not finite."""
    beta_input = beta_input_b(w, p, m.average_reward)
    u_action = rng.next_uniform(m.rng)
    u_target = rng.next_uniform(m.rng)
    action, target = select_b(m, beta_input, u_action, u_target)
    if action >= 0:
        w.counts[w.phase, COUNT_BETA + beta_zone(beta_input, m.en1, m.en2)] += 1
    return action, target


@nb.njit(cache=True, error_model="numpy", inline="always")
def learn_after_b(w, p, m, action, target, battery_before, ticks):
    """The reward of an action that ended (Alg. 2 l.26), the running average and the TD update
    (l.27-28); False if not finite."""
    energy = w.energy_flow if p.reward_from_outcome else w.battery - battery_before
    reward = energy / p.reward_scale
    m.average_reward += p.average_rate * (reward - m.average_reward)
    observe_b(w, p, m.average_reward, m.s_next)
    if not learn_b(m, action, target, reward, ticks - p.duration_lag_ticks):
        return False
    advance_state(m)
    return True


@nb.njit(cache=True, error_model="numpy")
def live_b(p, genome, arena_key, policy_key, counts, phase_battery, decision_log, features):
    """One lifetime. Returns (ticks, died, non_finite, battery_sum, decisions, learners): `learners`
    holds the learner as the lifetime left it.

    Copies the per-phase counts and battery sums; records (start tick, action, target) of the first
    len(decision_log) decisions into `decision_log` (pass a (0, 3) array to record none).
    `features`: the params record, or None for a world without the optional features (sim/options.py).
    `w` and `m` are records inside `worlds` and `learners`, read again after the loop so that numba
    keeps both arrays alive while the records are in use.
    """
    worlds = new_world_b(p, arena_key, features)
    w = worlds[0]
    learners = new_learner_b(genome, p.max_action_ticks, p.ticks_per_second, policy_key)
    m = learners[0]
    observe_b(w, p, m.average_reward, m.s)
    non_finite = False
    decisions = 0
    while True:
        action, target = decide_b(w, p, m)  # Alg. 2 l.3-8
        if action < 0:
            non_finite = True
            break
        if decisions < decision_log.shape[0]:
            decision_log[decisions, 0] = w.tick
            decision_log[decisions, 1] = action
            decision_log[decisions, 2] = target
        decisions += 1
        battery_before = w.battery
        ticks = run_action_b(w, p, action, target, features)  # Alg. 2 l.9-22
        if lifetime_over(w, p):  # Alg. 2 l.32
            break
        if not learn_after_b(w, p, m, action, target, battery_before, ticks):  # Alg. 2 l.26-28
            non_finite = True
            break
    end = worlds[0]
    copy_table(counts, end.counts)
    copy_row(phase_battery, end.phase_battery_sum)
    return end.tick, end.died, non_finite, end.battery_sum, decisions, learners


@nb.njit(cache=True, error_model="numpy")
def lifetime_b(p, genome, arena_key, policy_key, counts, phase_battery, decision_log):
    """One lifetime in any world (live_b)."""
    ticks, died, non_finite, battery_sum, decisions, _ = live_b(p, genome, arena_key, policy_key, counts, phase_battery,
                                                                decision_log, p)
    return ticks, died, non_finite, battery_sum, decisions


@nb.njit(cache=True, error_model="numpy")
def lifetime_b_plain(p, genome, arena_key, policy_key, counts, phase_battery, decision_log):
    """One lifetime in a world without the optional features (live_b)."""
    ticks, died, non_finite, battery_sum, decisions, _ = live_b(p, genome, arena_key, policy_key, counts, phase_battery,
                                                                decision_log, None)
    return ticks, died, non_finite, battery_sum, decisions


@nb.njit(cache=True, error_model="numpy", inline="always")
def each_lifetime_b(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, phase_battery,
                    learned, features):
    """Every row's lifetime; with rows in `learned`, also the genome with the weights it ended with (the
    plain population kernels pass an empty writable array: genomes may be read-only, as Ray hands them)."""
    no_log = np.empty((0, 3), dtype=np.int64)
    for i in range(genomes.shape[0]):
        ticks[i], died[i], non_finite[i], battery_sum[i], _, learners = live_b(
            params[0], genomes[i], arena_keys[i], policy_keys[i], counts[i], phase_battery[i], no_log, features)
        if learned.shape[0] > 0:
            learned_genome(learners[0], genomes[i], learned[i])


@nb.njit(cache=True, error_model="numpy", nogil=True)
def population_b(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, phase_battery):
    each_lifetime_b(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, phase_battery,
                    np.empty((0, 0)), params[0])


@nb.njit(cache=True, error_model="numpy", nogil=True)
def population_b_plain(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                       phase_battery):
    each_lifetime_b(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, phase_battery,
                    np.empty((0, 0)), None)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def learned_population_b(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                         phase_battery, learned):
    """population_b, and into `learned` each genome with the weights its lifetime ended with."""
    each_lifetime_b(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, phase_battery,
                    learned, params[0])


@nb.njit(cache=True, error_model="numpy", nogil=True)
def learned_population_b_plain(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                               phase_battery, learned):
    each_lifetime_b(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, phase_battery,
                    learned, None)
