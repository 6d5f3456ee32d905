"""Scenario A lifetime kernel with the Model A learner fused in (Alg. 1), and its population layers.

Two layers (as in STUMPY): `live_a` runs one robot for one life and writes only its own outputs;
`population_a` loops over lifetimes without the GIL, so the Python driver in baldwin.simulate
(which validates inputs and wraps outputs) spreads rows over threads, one lifetime at a time, or
runs them all in one call on one thread.

Each comes in two builds (sim/options.py): `lifetime_a` / `population_a` run any world, and the
`_plain` ones a world without the optional features, whose code they leave out of the compile.
"""

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.learn.learner import advance_state, learned_genome
from baldwin.learn.model_a import TEMPLATE_A, TEMPLATE_A_BEARING, learn_a, new_learner_a, select_action_a
from baldwin.learn.policy import beta_zone
from baldwin.sim.common import copy_table, lifetime_over
from baldwin.sim.scenario_a import COUNT_BETA, new_world_a, observe_a, reward_a, run_action


@nb.njit(cache=True, error_model="numpy", inline="always")
def decide_a(w, m):
    """The next action at state m.s (Alg. 1 l.3-7), counted in its beta zone; -1 if not finite."""
    action = select_action_a(m, rng.next_uniform(m.rng))
    if action >= 0:
        w.counts[w.phase, COUNT_BETA + beta_zone(m.s[1], m.en1, m.en2)] += 1
    return action


@nb.njit(cache=True, error_model="numpy", inline="always")
def learn_after_a(w, p, m, action, battery_before, ticks):
    """The TD update of an action that ended (Alg. 1 l.20-24), rewarded by `reward_a`; False if not finite."""
    observe_a(w, p, m.s_next)
    if not learn_a(m, action, reward_a(p, battery_before, w.battery, ticks), ticks - p.duration_lag_ticks):
        return False
    advance_state(m)
    return True


@nb.njit(cache=True, error_model="numpy")
def live_a(p, genome, arena_key, policy_key, counts, decision_log, features, template):
    """One lifetime. Returns (ticks, died, non_finite, battery_sum, decisions, learners): `learners`
    holds the learner as the lifetime left it.

    Copies the per-phase counts into `counts`; records (start tick, action) of the first
    len(decision_log) decisions into `decision_log` (pass a (0, 2) array to record none).
    `features`: the params record, or None for a world without the optional features (sim/options.py).
    `template`: the learner's record (learn/model_a.py: TEMPLATE_A, or TEMPLATE_A_BEARING with the
    bearing input), one compile for each.

    `w` and `m` are records inside the 1-element arrays `worlds` and `learners`; numba frees an array
    after its last use, so both arrays are read again after the loop to outlive their records.
    """
    worlds = new_world_a(p, arena_key, features)
    w = worlds[0]
    learners = new_learner_a(genome, p.max_action_ticks, p.ticks_per_second, policy_key, template)
    m = learners[0]
    observe_a(w, p, m.s)
    non_finite = False
    decisions = 0
    while True:
        action = decide_a(w, m)  # Alg. 1 l.3-7
        if action < 0:
            non_finite = True
            break
        if decisions < decision_log.shape[0]:
            decision_log[decisions, 0] = w.tick
            decision_log[decisions, 1] = action
        decisions += 1
        battery_before = w.battery
        ticks = run_action(w, p, action, features)  # Alg. 1 l.8-19
        if lifetime_over(w, p):  # Alg. 1 l.27: nothing left to learn for
            break
        if not learn_after_a(w, p, m, action, battery_before, ticks):  # Alg. 1 l.20-24
            non_finite = True
            break
    end = worlds[0]
    copy_table(counts, end.counts)
    return end.tick, end.died, non_finite, end.battery_sum, decisions, learners


@nb.njit(cache=True, error_model="numpy")
def lifetime_a(p, genome, arena_key, policy_key, counts, decision_log):
    """One lifetime in any world (live_a)."""
    return _logged(live_a(p, genome, arena_key, policy_key, counts, decision_log, p, TEMPLATE_A))


@nb.njit(cache=True, error_model="numpy")
def lifetime_a_plain(p, genome, arena_key, policy_key, counts, decision_log):
    """One lifetime in a world without the optional features (live_a)."""
    return _logged(live_a(p, genome, arena_key, policy_key, counts, decision_log, None, TEMPLATE_A))


@nb.njit(cache=True, error_model="numpy", inline="always")
def _logged(outcome):
    """A lifetime's outcome without its learner: (ticks, died, non_finite, battery_sum, decisions)."""
    ticks, died, non_finite, battery_sum, decisions, _ = outcome
    return ticks, died, non_finite, battery_sum, decisions


@nb.njit(cache=True, error_model="numpy", inline="always")
def each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, learned,
                    features, template):
    """Every row's lifetime; with rows in `learned`, also the genome with the weights it ended with (the
    plain population kernels pass an empty writable array: genomes may be read-only, as Ray hands them)."""
    no_log = np.empty((0, 2), dtype=np.int64)
    for i in range(genomes.shape[0]):
        ticks[i], died[i], non_finite[i], battery_sum[i], _, learners = live_a(
            params[0], genomes[i], arena_keys[i], policy_keys[i], counts[i], no_log, features, template)
        if learned.shape[0] > 0:
            learned_genome(learners[0], genomes[i], learned[i])


@nb.njit(cache=True, error_model="numpy", nogil=True)
def population_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts):
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                    np.empty((0, 0)), params[0], TEMPLATE_A)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def population_a_plain(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts):
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                    np.empty((0, 0)), None, TEMPLATE_A)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def learned_population_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                         learned):
    """population_a, and into `learned` each genome with the weights its lifetime ended with."""
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, learned,
                    params[0], TEMPLATE_A)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def learned_population_a_plain(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                               learned):
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, learned, None,
                    TEMPLATE_A)


# ---- the same kernels for Model A with the bearing input (learn/registry.py: a_bearing)


@nb.njit(cache=True, error_model="numpy")
def lifetime_a_bearing(p, genome, arena_key, policy_key, counts, decision_log):
    return _logged(live_a(p, genome, arena_key, policy_key, counts, decision_log, p, TEMPLATE_A_BEARING))


@nb.njit(cache=True, error_model="numpy")
def lifetime_a_bearing_plain(p, genome, arena_key, policy_key, counts, decision_log):
    return _logged(live_a(p, genome, arena_key, policy_key, counts, decision_log, None, TEMPLATE_A_BEARING))


@nb.njit(cache=True, error_model="numpy", nogil=True)
def population_a_bearing(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts):
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                    np.empty((0, 0)), params[0], TEMPLATE_A_BEARING)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def population_a_bearing_plain(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts):
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts,
                    np.empty((0, 0)), None, TEMPLATE_A_BEARING)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def learned_population_a_bearing(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum,
                                 counts, learned):
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, learned,
                    params[0], TEMPLATE_A_BEARING)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def learned_population_a_bearing_plain(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum,
                                       counts, learned):
    each_lifetime_a(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts, learned,
                    None, TEMPLATE_A_BEARING)
