"""Wrappers for RL on the baldwin envs: duration-aware discounting (eq. 1.4), training seeds kept
apart from the test protocol's, B's action as one Discrete for agents that need it (DQN), and an
oracle observation of the current phase (a baseline, not the thesis's state)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class DurationDiscount(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Adds `info["discount"] = gamma ** duration_s` to every step: the factor by which the value of
    the next state counts in the TD error of a durative action, delta = r + gamma^dt V(s') - V(s)
    (eq. 1.4; dt the decision's duration in seconds, `info["duration_s"]`). `gamma` is per second.

    A decision-level agent that discounts by a constant gamma per step treats a 1 s SEARCH and a
    10 s WAIT alike; with this factor in place of its gamma it discounts by time, as the thesis's
    learners do. baldwin.envs.ppo.DurationPPO is Stable-Baselines3's PPO reading it.
    """

    def __init__(self, env: gym.Env, gamma: float = 0.99):
        gym.utils.RecordConstructorArgs.__init__(self, gamma=gamma)
        gym.Wrapper.__init__(self, env)
        if not (isinstance(gamma, (int, float)) and 0.0 <= gamma <= 1.0):
            raise ValueError(f"gamma must be a number in [0, 1] (per second), got {gamma!r:.60}")
        self.gamma = float(gamma)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["discount"] = math.pow(self.gamma, info["duration_s"])  # eq. 1.4: gamma^dt
        return obs, reward, terminated, truncated, info


class TrainingSeeds(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Every `reset()` without a seed takes the next of first, first + stride, first + 2 stride, ...:
    training lives on simulation seeds that are known, reproducible and (for `first` above the test
    seeds) disjoint from the test protocol's 1000-1029."""

    def __init__(self, env: gym.Env, first: int, stride: int = 1):
        gym.utils.RecordConstructorArgs.__init__(self, first=first, stride=stride)
        gym.Wrapper.__init__(self, env)
        self.next_seed, self.stride = int(first), int(stride)

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seed, self.next_seed = self.next_seed, self.next_seed + self.stride
        return self.env.reset(seed=seed, options=options)


class FlattenAction(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """Scenario B's `MultiDiscrete([2, 3])` (action head, target colour) as `Discrete(6)`: action
    k is head k // 3 with colour k % 3, so agents that take one discrete action (SB3's DQN) run on B.
    Any MultiDiscrete space flattens the same way (row-major)."""

    def __init__(self, env: gym.Env):
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ActionWrapper.__init__(self, env)
        if not isinstance(env.action_space, spaces.MultiDiscrete):
            raise TypeError(f"FlattenAction needs a MultiDiscrete action space, got {env.action_space}")
        self._shape = tuple(int(n) for n in env.action_space.nvec)
        self.action_space = spaces.Discrete(int(np.prod(self._shape)))

    def action(self, action):
        return np.array(np.unravel_index(int(action), self._shape), dtype=np.int64)


class PhaseObservation(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """An ORACLE: the observation with a one-hot of the current phase's environment appended (the
    scenario's environments in declared order, `cfg.envs`). The thesis's learners see no phase (their
    state is 3.1's); an agent given it need not detect a switch, so with it an agent is an upper
    reference for adaptation, not a comparable learner."""

    def __init__(self, env: gym.Env):
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)
        self._cfg = env.unwrapped.cfg
        box, n = env.observation_space, len(self._cfg.envs)
        self.observation_space = spaces.Box(np.concatenate([box.low, np.zeros(n)]), np.concatenate([box.high, np.ones(n)]),
                                            dtype=box.dtype)

    def _with_phase(self, obs, info):
        return np.concatenate([obs, phase_one_hot(self._cfg, [info["phase"]])[0].astype(obs.dtype)])

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        return self._with_phase(obs, info), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._with_phase(obs, info), reward, terminated, truncated, info


def phase_one_hot(cfg, phases) -> np.ndarray:
    """Per world, its phase (an index into `time.phases`) as a one-hot over the scenario's environments
    in declared order (`cfg.envs`): PhaseObservation's addition, (N, environments)."""
    names = list(cfg.envs)
    columns = [names.index(cfg.time.phases[int(p)]) for p in phases]
    one_hot = np.zeros((len(columns), len(names)))
    one_hot[np.arange(len(columns)), columns] = 1.0
    return one_hot
