"""N worlds, one decision each, in one compiled call: the kernels of the vector environments.

Each world runs its action to its end exactly as the single-world envs do (run_action /
run_action_b of scenario_a / scenario_b, the kernels' own code), so world i of a batch is
bit-for-bit the single env with the same seed and actions. Worlds with `active[i]` False (a life
that is over, or one being reset) are left as they are.
"""

from __future__ import annotations

import numba as nb

from baldwin.sim.scenario_a import observe_a, reward_a, run_action
from baldwin.sim.scenario_b import observe_b, run_action_b


@nb.njit(cache=True, error_model="numpy")
def observe_worlds_a(worlds, params, obs):
    for i in range(worlds.shape[0]):
        observe_a(worlds[i], params[0], obs[i])


@nb.njit(cache=True, error_model="numpy")
def step_worlds_a(worlds, params, actions, active, obs, rewards, ticks):
    """One action per active world, rewarded as the evolved learner is (`reward_a`, [A-reward])."""
    p = params[0]
    for i in range(worlds.shape[0]):
        if not active[i]:
            continue
        w = worlds[i]
        before = w.battery
        ticks[i] = run_action(w, p, actions[i], p)
        rewards[i] = reward_a(p, before, w.battery, ticks[i])
        observe_a(w, p, obs[i])


@nb.njit(cache=True, error_model="numpy")
def observe_worlds_b(worlds, params, average, obs):
    for i in range(worlds.shape[0]):
        observe_b(worlds[i], params[0], average[i], obs[i])


@nb.njit(cache=True, error_model="numpy")
def step_worlds_b(worlds, params, actions, active, average, obs, rewards, ticks):
    """One (action, target) per active world; the reward and its running average as ColorsBEnv has them."""
    p = params[0]
    for i in range(worlds.shape[0]):
        if not active[i]:
            continue
        w = worlds[i]
        before = w.battery
        ticks[i] = run_action_b(w, p, actions[i, 0], actions[i, 1], p)
        energy = w.energy_flow if p.reward_from_outcome else w.battery - before
        rewards[i] = energy / p.reward_scale
        average[i] += p.average_rate * (rewards[i] - average[i])
        observe_b(w, p, average[i], obs[i])
