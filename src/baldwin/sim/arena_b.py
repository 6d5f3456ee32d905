"""Several Scenario B learners in one arena (docs/scenarios.md [robots]), tick by tick, as
sim/arena_a.py does for Scenario A: every learner runs its tick in row order (a capture darkens the
ColorBot in every learner's copy at once, `bot_taken`), closes it, then starts the next, and the
learners whose action ended learn and choose again. One learner is exactly lifetime_b.
"""

import numba as nb
import numpy as np

from baldwin.learn.learner import init_learner
from baldwin.learn.model_b import LEARNER_B
from baldwin.sim.common import close_tick
from baldwin.sim.lifetime_b import decide_b, learn_after_b
from baldwin.sim.robots import companion_policy_keys, join_arena
from baldwin.sim.scenario_b import (CAPTURE, COUNT_TICKS, WORLD_B, act_tick_b, begin_action_b, bot_taken,
                                    capture_target, init_world_b, next_tick_b, observe_b, sense)


@nb.njit(cache=True, error_model="numpy")
def arena_lifetime_b(p, genomes, arena_key, policy_keys, counts, phase_battery, ticks, died, non_finite, battery_sum,
                     decision_logs, n_decisions):
    """The lifetimes of the genomes.shape[0] learners of one arena; row j of every output is learner j's
    (as arena_a.arena_lifetime_a, with the battery summed per phase and decisions (tick, action, target))."""
    n = genomes.shape[0]
    worlds = np.zeros(n, dtype=WORLD_B)
    learners = np.zeros(n, dtype=LEARNER_B)
    robots = np.zeros((n, 2))
    action = np.zeros(n, dtype=np.int64)
    target = np.zeros(n, dtype=np.int64)
    start_phase = np.zeros(n, dtype=np.int64)
    ticks_done = np.zeros(n, dtype=np.int64)
    battery_before = np.zeros(n)
    ended = np.zeros(n, dtype=np.bool_)
    alive = np.ones(n, dtype=np.bool_)
    for j in range(n):
        w = worlds[j]
        init_world_b(w, p, arena_key, p)
        if join_arena(w, p, arena_key, robots, j):
            sense(w, p, p)
        m = learners[j]
        init_learner(m, genomes[j], p.max_action_ticks, p.ticks_per_second, policy_keys[j])
        observe_b(w, p, m.average_reward, m.s)
    for j in range(n):
        alive[j] = choose_b(worlds[j], p, learners[j], j, action, target, start_phase, ticks_done, battery_before,
                            non_finite, decision_logs, n_decisions)
    running = alive.any()
    while running:
        for j in range(n):
            if not alive[j]:
                continue
            w = worlds[j]
            ticks_done[j] += 1
            k = capture_target(w, p, target[j]) if action[j] == CAPTURE else -1
            ended[j] = act_tick_b(w, p, action[j], target[j], ticks_done[j], robots, j, p)
            robots[j, 0] = w.x
            robots[j, 1] = w.y
            if k >= 0 and w.bot_active[k] == 0:  # captured this tick
                for o in range(n):
                    if o != j:
                        bot_taken(worlds[o], k, w.bot_ready_tick[k])
            if close_tick(w, p):  # Alg. 2 l.32
                w.counts[start_phase[j], COUNT_TICKS + action[j]] += ticks_done[j]
                alive[j] = False
        running = False
        for j in range(n):
            if not alive[j]:
                continue
            w = worlds[j]
            m = learners[j]
            ended_now = next_tick_b(w, p, action[j], target[j], ended[j], robots, j, p)
            robots[j, 0] = w.x  # a moving disc may have shoved it
            robots[j, 1] = w.y
            if ended_now:
                w.counts[start_phase[j], COUNT_TICKS + action[j]] += ticks_done[j]
                if not learn_after_b(w, p, m, action[j], target[j], battery_before[j], ticks_done[j]):
                    non_finite[j] = True
                    alive[j] = False
                    continue
                alive[j] = choose_b(w, p, m, j, action, target, start_phase, ticks_done, battery_before, non_finite,
                                    decision_logs, n_decisions)
            running = running or alive[j]
    for j in range(n):
        w = worlds[j]
        counts[j] = w.counts[: counts.shape[1]]
        phase_battery[j] = w.phase_battery_sum[: phase_battery.shape[1]]
        ticks[j] = w.tick
        died[j] = w.died
        battery_sum[j] = w.battery_sum
    learners[0].s[:] = 0.0  # keeps `learners` alive through the loop


@nb.njit(cache=True, error_model="numpy", inline="always")
def choose_b(w, p, m, j, action, target, start_phase, ticks_done, battery_before, non_finite, decision_logs,
             n_decisions):
    """Learner j chooses its next (action, target) (Alg. 2 l.3-8); False when not finite."""
    a, c = decide_b(w, p, m)
    if a < 0:
        non_finite[j] = True
        return False
    if n_decisions[j] < decision_logs.shape[1]:
        decision_logs[j, n_decisions[j], 0] = w.tick
        decision_logs[j, n_decisions[j], 1] = a
        decision_logs[j, n_decisions[j], 2] = c
    n_decisions[j] += 1
    action[j] = a
    target[j] = c
    start_phase[j] = w.phase
    begin_action_b(w, a, c)
    ticks_done[j] = 0
    battery_before[j] = w.battery
    return True


@nb.njit(cache=True, error_model="numpy")
def focal_lifetime_b(p, genome, companions, arena_key, policy_key, counts, phase_battery):
    """Learner 0's lifetime in an arena with `companions`: (ticks, died, non_finite, battery_sum)."""
    n = companions.shape[0] + 1
    genomes = np.empty((n, genome.shape[0]))
    genomes[0] = genome
    genomes[1:] = companions
    arena_counts = np.zeros((n, counts.shape[0], counts.shape[1]), dtype=np.int64)
    arena_battery = np.zeros((n, phase_battery.shape[0]))
    ticks = np.zeros(n, dtype=np.int64)
    died = np.zeros(n, dtype=np.bool_)
    non_finite = np.zeros(n, dtype=np.bool_)
    battery_sum = np.zeros(n)
    arena_lifetime_b(p, genomes, arena_key, companion_policy_keys(policy_key, n), arena_counts, arena_battery, ticks,
                     died, non_finite, battery_sum, np.empty((n, 0, 3), dtype=np.int64), np.zeros(n, dtype=np.int64))
    counts[:] = arena_counts[0]
    phase_battery[:] = arena_battery[0]
    return ticks[0], died[0], non_finite[0], battery_sum[0]


@nb.njit(cache=True, error_model="numpy", nogil=True)
def arena_population_b(params, genomes, companions, arena_keys, policy_keys, ticks, died, non_finite,
                       battery_sum, counts, phase_battery):
    """Row i: genome i's lifetime beside companions[i] in the arena of arena_keys[i]."""
    for i in range(genomes.shape[0]):
        ticks[i], died[i], non_finite[i], battery_sum[i] = focal_lifetime_b(
            params[0], genomes[i], companions[i], arena_keys[i], policy_keys[i], counts[i], phase_battery[i])
