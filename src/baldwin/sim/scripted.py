"""Hand-coded strategies run through the same world kernels as the learners (run_action,
run_action_b): the yardsticks of the task design of 2.1.1 / 2.1.2.

Each strategy reads only what the learner can sense (a target in view, its colour) except where
its name says it is an oracle (it knows the environment or the rewarded colour). A strategy's
random choices draw from the simulation seed's policy stream, like a learner's.

Scenario A
  random          SEARCH, WAIT, CAPTURE uniformly at random
  search-capture  CAPTURE a pack in view, else SEARCH (2.1.1's ENV1 strategy)
  wait-by-pack    CAPTURE a pack in view; after a capture WAIT by it until it is back (giving up
                  after the longest reactivation of the scenario), else SEARCH (the ENV2 strategy)
  phase-oracle    in each environment the strategy of `env_strategy` (baselines.py measures it)
Scenario B
  random            action and target colour uniformly at random
  capture-any       CAPTURE the nearest ColorBot in view, whatever its colour, else SEARCH a random colour
  capture-rewarded  oracle of the rewarded colour: CAPTURE it when in view, else SEARCH it
  capture-wrong     oracle: CAPTURE the nearest ColorBot in view of an unrewarded colour, else SEARCH one
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from baldwin import rng
from baldwin.sim.common import copy_row, copy_table, lifetime_over
from baldwin.sim.scenario_a import CAPTURE, COUNT_CAPTURED, SEARCH, WAIT, new_world_a, run_action
from baldwin.sim import scenario_b as sb

STRATEGIES_A = ("random", "search-capture", "wait-by-pack", "phase-oracle")
STRATEGIES_B = ("random", "capture-any", "capture-rewarded", "capture-wrong")
RANDOM, SEARCH_CAPTURE, WAIT_BY_PACK, PHASE_ORACLE = range(4)
CAPTURE_ANY, CAPTURE_REWARDED, CAPTURE_WRONG = 1, 2, 3


@nb.njit(cache=True, error_model="numpy", inline="always")
def _random_index(state, n):
    return min(int(rng.next_uniform(state) * n), n - 1)


@nb.njit(cache=True, error_model="numpy")
def scripted_a(p, strategy, env_strategy, give_up_ticks, arena_key, policy_key, counts, features):
    """One Scenario A lifetime of `strategy`; returns (ticks, died, battery_sum). `features`: as live_a's."""
    worlds = new_world_a(p, arena_key, features)
    w = worlds[0]
    state = np.empty(1, dtype=np.uint64)
    state[0] = policy_key
    by_pack = False  # a capture happened and the pack has not been given up on
    waited = 0
    while True:
        plays = env_strategy[w.env] if strategy == PHASE_ORACLE else strategy
        if plays == RANDOM:
            action = _random_index(state, 3)
        elif w.nearest >= 0:
            action = CAPTURE
        elif plays == WAIT_BY_PACK and by_pack and waited < give_up_ticks:
            action = WAIT
        else:
            action = SEARCH
        captured_before = w.counts[:, COUNT_CAPTURED].sum()
        ticks = run_action(w, p, action, features)
        if lifetime_over(w, p):
            break
        if action == CAPTURE:
            by_pack = w.counts[:, COUNT_CAPTURED].sum() > captured_before
            waited = 0
        elif action == WAIT:
            waited += ticks
        else:
            by_pack = False
    end = worlds[0]
    copy_table(counts, end.counts)
    return end.tick, end.died, end.battery_sum


@nb.njit(cache=True, error_model="numpy")
def scripted_b(p, strategy, arena_key, policy_key, counts, phase_battery, features):
    """One Scenario B lifetime of `strategy`; returns (ticks, died, battery_sum). `features`: as live_b's."""
    worlds = sb.new_world_b(p, arena_key, features)
    w = worlds[0]
    state = np.empty(1, dtype=np.uint64)
    state[0] = policy_key
    while True:
        rewarded = p.env_colour[w.env]
        action = sb.SEARCH
        if strategy == RANDOM:
            action = _random_index(state, 2)
            target = _random_index(state, sb.N_COLOURS)
        elif strategy == CAPTURE_ANY:
            if w.nearest >= 0:
                action, target = sb.CAPTURE, p.bot_colour[w.nearest]
            else:
                target = _random_index(state, sb.N_COLOURS)
        elif strategy == CAPTURE_REWARDED:
            target = rewarded
            if w.colour_d2[rewarded] < math.inf:
                action = sb.CAPTURE
        else:  # CAPTURE_WRONG: the nearer unrewarded colour in view, else search one of them
            first, second = (rewarded + 1) % sb.N_COLOURS, (rewarded + 2) % sb.N_COLOURS
            target = first if w.colour_d2[first] <= w.colour_d2[second] else second
            if w.colour_d2[target] < math.inf:
                action = sb.CAPTURE
            else:
                target = first if _random_index(state, 2) == 0 else second
        sb.run_action_b(w, p, action, target, features)
        if lifetime_over(w, p):
            break
    end = worlds[0]
    copy_table(counts, end.counts)
    copy_row(phase_battery, end.phase_battery_sum)
    return end.tick, end.died, end.battery_sum


# the population kernels, in the two builds of the learners' (sim/lifetime_a.py)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def scripted_population_a(params, strategy, env_strategy, give_up_ticks, arena_keys, policy_keys,
                          ticks, died, non_finite, battery_sum, counts):
    for i in range(arena_keys.shape[0]):
        ticks[i], died[i], battery_sum[i] = scripted_a(params[0], strategy, env_strategy, give_up_ticks,
                                                       arena_keys[i], policy_keys[i], counts[i], params[0])


@nb.njit(cache=True, error_model="numpy", nogil=True)
def scripted_population_a_plain(params, strategy, env_strategy, give_up_ticks, arena_keys, policy_keys,
                                ticks, died, non_finite, battery_sum, counts):
    for i in range(arena_keys.shape[0]):
        ticks[i], died[i], battery_sum[i] = scripted_a(params[0], strategy, env_strategy, give_up_ticks,
                                                       arena_keys[i], policy_keys[i], counts[i], None)


@nb.njit(cache=True, error_model="numpy", nogil=True)
def scripted_population_b(params, strategy, arena_keys, policy_keys, ticks, died, non_finite, battery_sum,
                          counts, phase_battery):
    for i in range(arena_keys.shape[0]):
        ticks[i], died[i], battery_sum[i] = scripted_b(params[0], strategy, arena_keys[i], policy_keys[i],
                                                       counts[i], phase_battery[i], params[0])


@nb.njit(cache=True, error_model="numpy", nogil=True)
def scripted_population_b_plain(params, strategy, arena_keys, policy_keys, ticks, died, non_finite, battery_sum,
                                counts, phase_battery):
    for i in range(arena_keys.shape[0]):
        ticks[i], died[i], battery_sum[i] = scripted_b(params[0], strategy, arena_keys[i], policy_keys[i],
                                                       counts[i], phase_battery[i], None)
