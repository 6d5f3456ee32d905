"""Vector environments on the world kernels: `gym.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")` steps N worlds one decision each in one compiled call
(sim/vector.py), with no Python loop over the worlds.

World i behaves exactly as the single env reset with seed `seed + i` and given the same actions
(tests/test_vector_env.py). Autoreset is Gymnasium's next-step mode: the step after a life ends
resets that world (its action is ignored, its reward is 0). Infos hold `duration_s` and `ticks`
of each world's decision, and for the worlds whose life ended in this step `survived`, `fitness`
and `mean_energy` with their `_survived`, `_fitness`, `_mean_energy` masks.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from baldwin import rng
from baldwin.envs import check_reset
from baldwin.envs.colors_b import ColorsBEnv
from baldwin.envs.episode import result_of
from baldwin.envs.first_use import WORLD_A, WORLD_B
from baldwin.envs.foraging_a import ForagingAEnv
from baldwin.errors import brief
from baldwin.sim import scenario_a, scenario_b
from baldwin.simulate import MAX_SEED

MAX_NUM_ENVS = 1 << 20
FINAL_KEYS = ("survived", "fitness", "mean_energy")


class _WorldsVectorEnv(VectorEnv):
    single_env_class: type
    functions: Any
    """The world's kernels (envs/first_use.py)."""
    world_dtype: np.dtype

    def __init__(self, num_envs: int = 1, scenario: Any = None, render_mode: str | None = None,
                 phases: list[str] | None = None, phase_ticks: int | None = None):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= MAX_NUM_ENVS:
            raise ValueError(f"num_envs must be an integer in [1, {MAX_NUM_ENVS}], got {num_envs!r:.60}")
        single = self.single_env_class(*(() if scenario is None else (scenario,)), render_mode=render_mode,
                                       phases=phases, phase_ticks=phase_ticks)
        self.cfg, self._params, self._single = single.cfg, single._params, single
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.metadata = {**single.metadata, "autoreset_mode": AutoresetMode.NEXT_STEP}
        self.single_observation_space, self.single_action_space = single.observation_space, single.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._worlds = np.zeros(self.num_envs, dtype=self.world_dtype)
        self._obs = np.zeros((self.num_envs, self.single_observation_space.shape[0]))
        self._needs_reset = np.ones(self.num_envs, dtype=np.bool_)
        self._started = False

    # ---- the world kind's part
    def _observe(self) -> None:
        raise NotImplementedError

    def _step(self, actions: np.ndarray, active: np.ndarray, rewards: np.ndarray, ticks: np.ndarray) -> None:
        raise NotImplementedError

    def _reset_world(self, i: int, seed: int) -> None:
        self._worlds[i] = self.functions.start(self._params, np.uint64(rng.stream_key(seed, rng.STREAM_ARENA)))[0]

    # ---- Gymnasium's VectorEnv
    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        seeds = self._seeds(seed)
        check_reset(None, options)
        self.functions.poll()
        super().reset(seed=None if seed is None else int(seeds[0]))
        for i in range(self.num_envs):
            self._reset_world(i, int(seeds[i]) if seeds is not None else self._fresh_seed())
        self._needs_reset[:] = False
        self._started = True
        self._observe()
        return self._obs.copy(), {}

    def _seeds(self, seed) -> list[int] | None:
        if seed is None:
            return None
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [seed + i for i in range(self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = list(seed)
        else:
            raise ValueError(f"reset(seed=...) takes None, an integer or a list of {self.num_envs} integers, "
                             f"got {brief(repr(seed))}")
        if len(seeds) != self.num_envs:
            raise ValueError(f"reset(seed=...) takes one seed or {self.num_envs} of them, got {len(seeds)}")
        return [check_reset(s, None) for s in seeds]

    def _fresh_seed(self) -> int:
        return int(self.np_random.integers(0, MAX_SEED))

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        actions = np.asarray(actions)
        if actions.dtype.kind not in "iu" or not self.action_space.contains(actions.astype(np.int64)):
            raise ValueError(f"actions must be a batch in {self.action_space}, got shape {actions.shape}")
        actions = np.ascontiguousarray(actions, dtype=np.int64)
        self.functions.poll()
        resetting = self._needs_reset.copy()
        for i in np.flatnonzero(resetting):  # next-step autoreset
            self._reset_world(i, self._fresh_seed())
        rewards, ticks = np.zeros(self.num_envs), np.zeros(self.num_envs, dtype=np.int64)
        self._step(actions, ~resetting, rewards, ticks)
        if resetting.any():
            self._observe()
        died = self._worlds["died"].copy()
        terminated = died & ~resetting
        truncated = ~died & ~resetting & (self._worlds["tick"] >= self.cfg.time.lifetime_ticks)
        self._needs_reset = terminated | truncated
        info: dict[str, Any] = {"duration_s": ticks * self.cfg.time.tick_s, "ticks": ticks}
        if self._needs_reset.any():
            self._final_info(info, np.flatnonzero(self._needs_reset))
        return self._obs.copy(), rewards, terminated, truncated, info

    def _final_info(self, info: dict, ended: np.ndarray) -> None:
        values = {key: np.zeros(self.num_envs, dtype=bool if key == "survived" else float) for key in FINAL_KEYS}
        for i in ended:
            result = result_of(self.cfg, self._worlds[i])
            for key in FINAL_KEYS:
                values[key][i] = getattr(result, key)[0]
        for key in FINAL_KEYS:
            info[key], info["_" + key] = values[key], self._needs_reset.copy()

    def render(self):
        """One frame per world (`render_mode="rgb_array"`), a tuple as Gymnasium's SyncVectorEnv gives."""
        if self.render_mode is None:
            return None
        frames = []
        for i in range(self.num_envs):
            self._single._worlds = self._worlds[i:i + 1]
            frames.append(self._single.render())
        return tuple(frames)


class ForagingAVectorEnv(_WorldsVectorEnv):
    """N `baldwin/ForagingA-v0` worlds stepped together; actions (N,) in 0-2."""

    single_env_class = ForagingAEnv
    functions = WORLD_A
    world_dtype = scenario_a.WORLD_A

    def _observe(self):
        WORLD_A.observe_worlds(self._worlds, self._params, self._obs)

    def _step(self, actions, active, rewards, ticks):
        WORLD_A.step_worlds(self._worlds, self._params, actions, active, self._obs, rewards, ticks)


class ColorsBVectorEnv(_WorldsVectorEnv):
    """N `baldwin/ColorsB-v0` worlds stepped together; actions (N, 2): action head, target colour."""

    single_env_class = ColorsBEnv
    functions = WORLD_B
    world_dtype = scenario_b.WORLD_B

    def __init__(self, num_envs: int = 1, scenario: Any = None, render_mode: str | None = None,
                 phases: list[str] | None = None, phase_ticks: int | None = None):
        super().__init__(num_envs, scenario, render_mode, phases, phase_ticks)
        self._average = np.zeros(self.num_envs)

    def _reset_world(self, i, seed):
        super()._reset_world(i, seed)
        self._average[i] = 0.0

    def _observe(self):
        WORLD_B.observe_worlds(self._worlds, self._params, self._average, self._obs)

    def _step(self, actions, active, rewards, ticks):
        WORLD_B.step_worlds(self._worlds, self._params, actions, active, self._average, self._obs, rewards, ticks)


VECTOR_ENVS = {"a": ForagingAVectorEnv, "b": ColorsBVectorEnv}
