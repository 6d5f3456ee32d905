"""Wrappers for RL on the baldwin envs: duration-aware discounting (eq. 1.4) and training seeds
kept apart from the test protocol's."""

from __future__ import annotations

import math

import gymnasium as gym


class DurationDiscount(gym.Wrapper):
    """Adds `info["discount"] = gamma ** duration_s` to every step: the factor by which the value of
    the next state counts in the TD error of a durative action, delta = r + gamma^dt V(s') - V(s)
    (eq. 1.4; dt the decision's duration in seconds, `info["duration_s"]`). `gamma` is per second.

    A decision-level agent that discounts by a constant gamma per step treats a 1 s SEARCH and a
    10 s WAIT alike; with this factor in place of its gamma it discounts by time, as the thesis's
    learners do. baldwin.envs.ppo.DurationPPO is Stable-Baselines3's PPO reading it.
    """

    def __init__(self, env: gym.Env, gamma: float = 0.99):
        super().__init__(env)
        if not (isinstance(gamma, (int, float)) and 0.0 <= gamma <= 1.0):
            raise ValueError(f"gamma must be a number in [0, 1] (per second), got {gamma!r:.60}")
        self.gamma = float(gamma)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["discount"] = math.pow(self.gamma, info["duration_s"])  # eq. 1.4: gamma^dt
        return obs, reward, terminated, truncated, info


class TrainingSeeds(gym.Wrapper):
    """Every `reset()` without a seed takes the next of first, first + stride, first + 2 stride, ...:
    training lives on simulation seeds that are known, reproducible and (for `first` above the test
    seeds) disjoint from the test protocol's 1000-1029."""

    def __init__(self, env: gym.Env, first: int, stride: int = 1):
        super().__init__(env)
        self.next_seed, self.stride = int(first), int(stride)

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seed, self.next_seed = self.next_seed, self.next_seed + self.stride
        return self.env.reset(seed=seed, options=options)
