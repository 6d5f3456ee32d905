"""Several Scenario A learners in one arena (docs/scenarios.md [robots]), tick by tick.

A lone learner runs each action to its end (lifetime_a.py); learners that share packs must take
their ticks in turn instead, since one's capture changes what the others see. Each tick t:
  1. every learner still alive, in row order, runs tick t of its action (scenario_a.act_tick): a
     capture is told at once to every other learner's copy of the packs (`pack_taken`), so a later
     learner of the same tick finds the pack gone; a body that would overlap another stays put;
  2. every learner closes the tick (close_tick): a battery at 0 ends its life, and its body stays
     where it stopped, an obstacle to the others;
  3. tick t+1 begins for each (phase switch, sensing), and a learner whose action ended learns from
     it and chooses the next.
With one learner this is exactly lifetime_a (tests/test_robots.py checks it bit for bit).
"""

import numba as nb
import numpy as np

from baldwin.learn.learner import init_learner
from baldwin.learn.model_a import LEARNER_A
from baldwin.sim.common import close_tick
from baldwin.sim.lifetime_a import decide_a, learn_after_a
from baldwin.sim.robots import companion_policy_keys, join_arena
from baldwin.sim.scenario_a import (CAPTURE, COUNT_TICKS, WORLD_A, act_tick, init_world_a, next_tick, observe_a,
                                    pack_taken, sense)


@nb.njit(cache=True, error_model="numpy")
def arena_lifetime_a(p, genomes, arena_key, policy_keys, counts, ticks, died, non_finite, battery_sum,
                     decision_logs, n_decisions):
    """The lifetimes of the genomes.shape[0] learners of one arena; row j of every output is learner j's:
    per-phase counts, ticks lived, died, non_finite, battery sum, and its first decisions
    (start tick, action) in decision_logs[j] (pass shape (n, 0, 2) to record none)."""
    n = genomes.shape[0]
    worlds = np.zeros(n, dtype=WORLD_A)
    learners = np.zeros(n, dtype=LEARNER_A)
    robots = np.zeros((n, 2))  # body centres
    action = np.zeros(n, dtype=np.int64)
    start_phase = np.zeros(n, dtype=np.int64)
    ticks_done = np.zeros(n, dtype=np.int64)
    ahead_pack = np.full(n, -1, dtype=np.int64)
    ahead_angle = np.zeros(n)
    battery_before = np.zeros(n)
    ended = np.zeros(n, dtype=np.bool_)
    alive = np.ones(n, dtype=np.bool_)
    for j in range(n):
        w = worlds[j]
        init_world_a(w, p, arena_key, p)  # every copy of the packs is drawn from the same arena key
        if join_arena(w, p, arena_key, robots, j):
            sense(w, p, p)
        m = learners[j]
        init_learner(m, genomes[j], p.max_action_ticks, p.ticks_per_second, policy_keys[j])
        observe_a(w, p, m.s)
    for j in range(n):
        alive[j] = begin_decision(worlds[j], learners[j], j, action, start_phase, ticks_done, ahead_pack,
                                  battery_before, non_finite, decision_logs, n_decisions)
    running = alive.any()
    while running:
        for j in range(n):  # 1-2: the tick of every learner's action
            if not alive[j]:
                continue
            w = worlds[j]
            ticks_done[j] += 1
            k = w.nearest
            ended[j], ahead_pack[j], ahead_angle[j] = act_tick(w, p, action[j], ticks_done[j], ahead_pack[j],
                                                               ahead_angle[j], robots, j, p)
            robots[j, 0] = w.x
            robots[j, 1] = w.y
            if action[j] == CAPTURE and k >= 0 and w.pack_active[k] == 0:  # captured this tick
                for o in range(n):
                    if o != j:
                        pack_taken(worlds[o], k, w.pack_ready_tick[k])
            if close_tick(w, p):  # Alg. 1 l.27
                w.counts[start_phase[j], COUNT_TICKS + action[j]] += ticks_done[j]
                alive[j] = False
        running = False
        for j in range(n):  # 3: the next tick, and the next decision of every learner whose action ended
            if not alive[j]:
                continue
            w = worlds[j]
            m = learners[j]
            next_tick(w, p, action[j], ended[j], robots, j, p)
            robots[j, 0] = w.x  # a moving disc may have shoved it
            robots[j, 1] = w.y
            if ended[j]:
                w.counts[start_phase[j], COUNT_TICKS + action[j]] += ticks_done[j]
                if not learn_after_a(w, p, m, action[j], battery_before[j], ticks_done[j]):  # Alg. 1 l.20-24
                    non_finite[j] = True
                    alive[j] = False
                    continue
                alive[j] = begin_decision(w, m, j, action, start_phase, ticks_done, ahead_pack, battery_before,
                                          non_finite, decision_logs, n_decisions)
            running = running or alive[j]
    for j in range(n):
        w = worlds[j]
        counts[j] = w.counts[: counts.shape[1]]
        ticks[j] = w.tick
        died[j] = w.died
        battery_sum[j] = w.battery_sum
    learners[0].s[:] = 0.0  # keeps `learners` alive through the loop


@nb.njit(cache=True, error_model="numpy", inline="always")
def begin_decision(w, m, j, action, start_phase, ticks_done, ahead_pack, battery_before, non_finite,
                   decision_logs, n_decisions):
    """Learner j chooses its next action (Alg. 1 l.3-7); False when its logits are not finite."""
    a = decide_a(w, m)
    if a < 0:
        non_finite[j] = True
        return False
    if n_decisions[j] < decision_logs.shape[1]:
        decision_logs[j, n_decisions[j], 0] = w.tick
        decision_logs[j, n_decisions[j], 1] = a
    n_decisions[j] += 1
    action[j] = a
    start_phase[j] = w.phase
    w.counts[w.phase, a] += 1
    ticks_done[j] = 0
    ahead_pack[j] = -1
    battery_before[j] = w.battery
    return True


@nb.njit(cache=True, error_model="numpy")
def focal_lifetime_a(p, genome, companions, arena_key, policy_key, counts):
    """Learner 0's lifetime in an arena with `companions` (rows of genomes): (ticks, died, non_finite,
    battery_sum); its per-phase counts go to `counts`."""
    n = companions.shape[0] + 1
    genomes = np.empty((n, genome.shape[0]))
    genomes[0] = genome
    genomes[1:] = companions
    arena_counts = np.zeros((n, counts.shape[0], counts.shape[1]), dtype=np.int64)
    ticks = np.zeros(n, dtype=np.int64)
    died = np.zeros(n, dtype=np.bool_)
    non_finite = np.zeros(n, dtype=np.bool_)
    battery_sum = np.zeros(n)
    arena_lifetime_a(p, genomes, arena_key, companion_policy_keys(policy_key, n), arena_counts, ticks, died,
                     non_finite, battery_sum, np.empty((n, 0, 2), dtype=np.int64), np.zeros(n, dtype=np.int64))
    counts[:] = arena_counts[0]
    return ticks[0], died[0], non_finite[0], battery_sum[0]


@nb.njit(cache=True, error_model="numpy", nogil=True)
def arena_population_a(params, genomes, companions, arena_keys, policy_keys, ticks, died, non_finite,
                       battery_sum, counts):
    """Row i: genome i's lifetime beside companions[i] in the arena of arena_keys[i]."""
    for i in range(genomes.shape[0]):
        ticks[i], died[i], non_finite[i], battery_sum[i] = focal_lifetime_a(
            params[0], genomes[i], companions[i], arena_keys[i], policy_keys[i], counts[i])
