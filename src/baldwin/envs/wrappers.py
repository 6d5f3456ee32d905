"""Wrappers for RL on the baldwin envs: duration-aware discounting (eq. 1.4), training seeds kept
apart from the test protocol's, B's action as one Discrete for agents that need it (DQN), and an
oracle observation of the current phase (a baseline, not the thesis's state).

`VectorFlattenAction` and `VectorPhaseObservation` are the last two for the vector env
(envs/vector.py), in both of its autoreset modes; `gym.make_vec(..., vectorization_mode=
"vector_entry_point", wrappers=[FlattenAction])` applies them in place of the single-env ones.
"""

from __future__ import annotations

import math
from numbers import Integral, Real

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorWrapper
from gymnasium.vector.utils import batch_space

from baldwin.errors import brief


def check_gamma(gamma) -> float:
    """A discount per second: a real number in [0, 1] (a numpy scalar too), as a float."""
    if isinstance(gamma, bool) or not isinstance(gamma, Real) or not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must be a number in [0, 1] (per second), got {brief(repr(gamma))}")
    return float(gamma)


def check_integer(value, name: str, low: int, high: int | None = None) -> int:
    """An integer kwarg (a numpy integer too, not a bool) in [low, high], as an int."""
    if isinstance(value, bool) or not isinstance(value, Integral) or value < low or (high is not None and value > high):
        bound = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
        raise ValueError(f"{name} must be {bound}, got {brief(repr(value))}")
    return int(value)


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
        self.gamma = check_gamma(gamma)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["discount"] = math.pow(self.gamma, info["duration_s"])  # eq. 1.4: gamma^dt
        return obs, reward, terminated, truncated, info


class TrainingSeeds(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Every `reset()` without a seed takes the next of first, first + stride, first + 2 stride, ...:
    training lives on simulation seeds that are known, reproducible and (for `first` above the test
    seeds) disjoint from the test protocol's 1000-1029.

    `reset(seed=s)` lives on `s` and starts the sequence over, so that the resets after it are
    determined by it as Gymnasium's contract has them: the next `reset()` is on `first` again.
    (SB3 seeds each env's first reset when a model is made, so training still runs `first` on.)"""

    def __init__(self, env: gym.Env, first: int, stride: int = 1):
        from baldwin.simulate import MAX_SEED

        gym.utils.RecordConstructorArgs.__init__(self, first=first, stride=stride)
        gym.Wrapper.__init__(self, env)
        self.first = check_integer(first, "first", 0, MAX_SEED)
        self.stride = check_integer(stride, "stride", 1)
        self.next_seed = self.first

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seed, self.next_seed = self.next_seed, self.next_seed + self.stride
        else:
            self.next_seed = self.first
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
        return unflatten(action, self._shape, one=True)[0]


class PhaseObservation(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """An ORACLE: the observation with a one-hot of the current phase's environment appended (the
    scenario's environments in declared order, `cfg.envs`). The thesis's learners see no phase (their
    state is 3.1's); an agent given it need not detect a switch, so with it an agent is an upper
    reference for adaptation, not a comparable learner."""

    def __init__(self, env: gym.Env):
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)
        self._cfg = env.unwrapped.cfg
        self.observation_space = with_phase_space(env.observation_space, self._cfg)

    def _with_phase(self, obs, info):
        return np.concatenate([obs, phase_one_hot(self._cfg, [info["phase"]])[0].astype(obs.dtype)])

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        return self._with_phase(obs, info), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._with_phase(obs, info), reward, terminated, truncated, info


def unflatten(actions, shape: tuple[int, ...], one: bool = False) -> np.ndarray:
    """Flat actions ((N,), or `one` scalar) as rows of the MultiDiscrete `shape`, (N, len(shape));
    anything but integers in [0, prod(shape)) is refused as the env refuses it (no int() of 2.5 or "3")."""
    flat = np.asarray(actions) if isinstance(actions, (Integral, np.ndarray, list, tuple)) else np.asarray(None)
    n = int(np.prod(shape))
    if flat.dtype.kind not in "iu" or flat.ndim != (0 if one else 1) or not ((flat >= 0) & (flat < n)).all():
        raise ValueError(f"action must be an integer in [0, {n - 1}] (FlattenAction's Discrete({n})), "
                         f"got {brief(repr(actions))}")
    return np.stack(np.unravel_index(flat.reshape(-1).astype(np.int64), shape), axis=1).astype(np.int64)


def with_phase_space(box: spaces.Box, cfg) -> spaces.Box:
    """An observation Box with PhaseObservation's one-hot (one 0-1 entry per environment) appended."""
    n = len(cfg.envs)
    return spaces.Box(np.concatenate([box.low, np.zeros(n)]), np.concatenate([box.high, np.ones(n)]), dtype=box.dtype)


def phase_one_hot(cfg, phases) -> np.ndarray:
    """Per world, its phase (an index into `time.phases`) as a one-hot over the scenario's environments
    in declared order (`cfg.envs`): PhaseObservation's addition, (N, environments)."""
    names = list(cfg.envs)
    columns = [names.index(cfg.time.phases[int(p)]) for p in phases]
    one_hot = np.zeros((len(columns), len(names)))
    one_hot[np.arange(len(columns)), columns] = 1.0
    return one_hot


def _same_step(env) -> bool:
    return env.metadata.get("autoreset_mode") == gym.vector.AutoresetMode.SAME_STEP


class _VectorForm(VectorWrapper):
    """A vector wrapper that passes `call`, `get_attr` and `set_attr` on to the env it wraps
    (Gymnasium's VectorWrapper has none of them)."""

    def call(self, name: str, *args, **kwargs):
        return self.env.call(name, *args, **kwargs)

    def get_attr(self, name: str):
        return self.env.get_attr(name)

    def set_attr(self, name: str, values):
        return self.env.set_attr(name, values)


class VectorFlattenAction(_VectorForm):
    """FlattenAction for the vector env: actions (N,) in `Discrete(k)` each, unflattened row-major."""

    def __init__(self, env):
        super().__init__(env)
        single = env.single_action_space
        if not isinstance(single, spaces.MultiDiscrete):
            raise TypeError(f"VectorFlattenAction needs a MultiDiscrete action space, got {single}")
        self._shape = tuple(int(n) for n in single.nvec)
        self.single_action_space = spaces.Discrete(int(np.prod(self._shape)))
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def step(self, actions):
        flat = np.asarray(actions)
        if flat.shape != (self.num_envs,):
            raise ValueError(f"actions must be {self.num_envs} integers in {self.single_action_space}, "
                             f"got shape {flat.shape}")
        return self.env.step(unflatten(flat, self._shape))


class VectorPhaseObservation(_VectorForm):
    """PhaseObservation (an ORACLE) for the vector env: each world's observation with the one-hot of
    its phase's environment appended; in same-step autoreset also each `info["final_obs"]`, with
    the phase its life ended in."""

    def __init__(self, env):
        super().__init__(env)
        cfg = env.unwrapped.cfg
        self.single_observation_space = with_phase_space(env.single_observation_space, cfg)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rows = phase_one_hot(cfg, range(len(cfg.time.phases)))  # row p: phase p's one-hot

    def _with_phase(self, obs, phases):
        return np.concatenate([obs, self._rows[np.asarray(phases, dtype=np.int64)].astype(obs.dtype)], axis=1)

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        return self._with_phase(obs, self.env.unwrapped.phases()), info

    def step(self, actions):
        obs, rewards, terminated, truncated, info = self.env.step(actions)
        if _same_step(self.env) and "final_obs" in info:
            ended = np.flatnonzero(info["_final_obs"])
            ends = self._with_phase(np.stack(list(info["final_obs"][ended])), info["final_info"]["phase"][ended])
            info["final_obs"] = info["final_obs"].copy()
            for row, i in enumerate(ended):
                info["final_obs"][i] = ends[row]
        return self._with_phase(obs, self.env.unwrapped.phases()), rewards, terminated, truncated, info


VECTOR_FORMS = {FlattenAction: VectorFlattenAction, PhaseObservation: VectorPhaseObservation}
"""The single-env wrappers with a vector form, as `wrappers=` of the vector entry point takes them."""


def vector_wrapped(venv, wrappers):
    """`venv` in the vector forms of `wrappers` (single-env wrapper classes with one, or vector
    wrappers taking a vector env), applied in order as Gymnasium applies `wrappers=` to each env."""
    for wrap in wrappers or ():
        form = VECTOR_FORMS.get(wrap, wrap)
        if not (isinstance(form, type) and issubclass(form, VectorWrapper)):
            names = ", ".join(w.__name__ for w in VECTOR_FORMS)
            raise ValueError(f"the vector env takes the wrappers with a vector form ({names}) or vector wrappers, "
                             f"got {brief(getattr(wrap, '__name__', repr(wrap)))}: use vectorization_mode='sync' "
                             f"for others")
        venv = form(venv)
    return venv
