"""Vector environments on the world kernels: `gym.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")` steps N worlds one decision each in one compiled call
(sim/vector.py), with no Python loop over the worlds.

World i is the single env i of Gymnasium's `SyncVectorEnv` with the same seeds and actions, across
autoresets too (tests/test_vector_env.py): `reset(seed=s)` lives world i on `s + i` (or on the i-th
of a list of seeds, None drawing as below) and seeds its own generator with it, and each later life
of world i is on a seed drawn from that generator, as a single env's unseeded `reset()` draws it.

Autoreset (`autoreset_mode=`, or `vector_kwargs={"autoreset_mode": ...}` of `make_vec`):
- NEXT_STEP (the default): the step after a life ends resets that world (its action is ignored, its
  reward is 0, not done);
- SAME_STEP: the step that ends a life resets the world at once: `obs` is the next life's first,
  `info["final_obs"]` (with its mask `_final_obs`) the ended life's last, and `info["final_info"]`
  that step's `duration_s`, `ticks`, `phase`, `survived`, `fitness`, `mean_energy` (with masks).
Infos hold `duration_s` and `ticks` of each world's decision and `phase` (each world's phase index
after the step), and in NEXT_STEP for the worlds whose life ended in this step `survived`, `fitness`
and `mean_energy` with their `_survived`, `_fitness`, `_mean_energy` masks.

`call(name, ...)` / `get_attr(name)` call or read the single env's `name` with world i's state in
place, a tuple over the worlds as `SyncVectorEnv` gives (`call("render")`, `get_attr("cfg")`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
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
AUTORESET_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)


def check_autoreset_mode(mode: Any) -> AutoresetMode:
    """NEXT_STEP or SAME_STEP, as the enum or its value ("NextStep", "SameStep")."""
    try:
        mode = AutoresetMode(mode)
    except (ValueError, TypeError):
        mode = None
    if mode not in AUTORESET_MODES:
        raise ValueError(f"autoreset_mode must be AutoresetMode.NEXT_STEP or AutoresetMode.SAME_STEP, "
                         f"got {brief(repr(mode))}")
    return mode


class _WorldsVectorEnv(VectorEnv):
    single_env_class: type
    functions: Any
    """The world's kernels (envs/first_use.py)."""
    world_dtype: np.dtype

    def __init__(self, num_envs: int = 1, scenario: Any = None, render_mode: str | None = None,
                 phases: list[str] | None = None, phase_ticks: int | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= MAX_NUM_ENVS:
            raise ValueError(f"num_envs must be an integer in [1, {MAX_NUM_ENVS}], got {num_envs!r:.60}")
        self.autoreset_mode = check_autoreset_mode(autoreset_mode)
        single = self.single_env_class(*(() if scenario is None else (scenario,)), render_mode=render_mode,
                                       phases=phases, phase_ticks=phase_ticks)
        self.cfg, self._params, self._single = single.cfg, single._params, single
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.metadata = {**single.metadata, "autoreset_mode": self.autoreset_mode}
        self.single_observation_space, self.single_action_space = single.observation_space, single.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._worlds = np.zeros(self.num_envs, dtype=self.world_dtype)
        self._obs = np.zeros((self.num_envs, self.single_observation_space.shape[0]))
        self._needs_reset = np.ones(self.num_envs, dtype=np.bool_)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self.later_seeds: list[int] | None = None
        """If set (envs.sb3.NativeVecEnv's `later_seeds`), world i's unseeded lives take
        later_seeds[i], later_seeds[i] + N, ... instead of its generator's draws (TrainingSeeds)."""
        self._first_later: list[int] | None = None
        self._started = False

    # ---- the world kind's part
    def _observe(self) -> None:
        raise NotImplementedError

    def _step(self, actions: np.ndarray, active: np.ndarray, rewards: np.ndarray, ticks: np.ndarray) -> None:
        raise NotImplementedError

    def _reset_world(self, i: int, seed: int | None = None) -> None:
        """World i's next life: on `seed` (which seeds its generator, as Env.reset(seed=) does), else
        on the next of its later seeds, else on a seed drawn from its generator."""
        if seed is not None:
            self._rngs[i] = seeding.np_random(seed)[0]
            if self.later_seeds is not None:  # a seeded reset starts the sequence over (TrainingSeeds)
                self.later_seeds[i] = self._first_later[i]
        elif self.later_seeds is not None:
            seed, self.later_seeds[i] = self.later_seeds[i], self.later_seeds[i] + self.num_envs
        else:
            if self._rngs[i] is None:
                self._rngs[i] = seeding.np_random()[0]
            seed = int(self._rngs[i].integers(0, MAX_SEED))
        self._worlds[i] = self.functions.start(self._params, np.uint64(rng.stream_key(seed, rng.STREAM_ARENA)))[0]

    def set_later_seeds(self, first: int) -> None:
        """World i's unseeded lives on first + i, first + i + N, ... (TrainingSeeds(env_i, first + i, N))."""
        self._first_later = [first + i for i in range(self.num_envs)]
        self.later_seeds = list(self._first_later)

    def phases(self) -> np.ndarray:
        """Each world's current phase (an index into `cfg.time.phases`)."""
        return self._worlds["phase"].copy()

    # ---- Gymnasium's VectorEnv
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        seeds = self._seeds(seed)
        check_reset(None, options)
        self.functions.poll()
        super().reset(seed=seeds[0])
        for i in range(self.num_envs):
            self._reset_world(i, seeds[i])
        self._needs_reset[:] = False
        self._started = True
        self._observe()
        return self._obs.copy(), {}

    def _seeds(self, seed) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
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

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        actions = np.asarray(actions)
        if actions.dtype.kind not in "iu" or not self.action_space.contains(actions.astype(np.int64)):
            raise ValueError(f"actions must be a batch in {self.action_space}, got {brief(repr(actions))}")
        actions = np.ascontiguousarray(actions, dtype=np.int64)
        self.functions.poll()
        resetting = self._needs_reset.copy()
        for i in np.flatnonzero(resetting):  # next-step autoreset
            self._reset_world(i)
        rewards, ticks = np.zeros(self.num_envs), np.zeros(self.num_envs, dtype=np.int64)
        self._step(actions, ~resetting, rewards, ticks)
        if resetting.any():
            self._observe()
        died = self._worlds["died"].copy()
        terminated = died & ~resetting
        truncated = ~died & ~resetting & (self._worlds["tick"] >= self.cfg.time.lifetime_ticks)
        ended = np.flatnonzero(terminated | truncated)
        info: dict[str, Any] = {"duration_s": ticks * self.cfg.time.tick_s, "ticks": ticks}
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._needs_reset = terminated | truncated
            if len(ended):
                info.update(self._final_info(ended))
        elif len(ended):  # same-step autoreset: the ended lives' last observation and info, then new lives
            mask = terminated | truncated
            final_obs = np.empty(self.num_envs, dtype=object)
            for i in ended:
                final_obs[i] = self._obs[i].copy()
            final = {"duration_s": info["duration_s"], "ticks": ticks, "phase": self.phases(), **self._final_info(ended)}
            for key in ("duration_s", "ticks", "phase"):
                final["_" + key] = mask.copy()
            info.update(final_obs=final_obs, _final_obs=mask, final_info=final)
            for i in ended:
                self._reset_world(i)
            self._observe()
        info["phase"] = self.phases()
        return self._obs.copy(), rewards, terminated, truncated, info

    def _final_info(self, ended: np.ndarray) -> dict[str, np.ndarray]:
        values = {key: np.zeros(self.num_envs, dtype=bool if key == "survived" else float) for key in FINAL_KEYS}
        for i in ended:
            result = result_of(self.cfg, self._worlds[i])
            for key in FINAL_KEYS:
                values[key][i] = getattr(result, key)[0]
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[ended] = True
        return {**values, **{"_" + key: mask.copy() for key in FINAL_KEYS}}

    # ---- the single env, world by world
    def with_world(self, i: int, method, *args, **kwargs):
        """Call a method of the single env with world i's record (and in B its reward average) in place."""
        self._single._worlds = self._worlds[i : i + 1]
        if hasattr(self, "_average"):
            self._single._average = float(self._average[i])
        return method(*args, **kwargs)

    def call(self, name: str, *args, **kwargs) -> tuple[Any, ...]:
        """The single env's method `name` called with each world in place (its value if not callable)."""
        if name in ("step", "reset", "close"):
            raise ValueError(f"{name} the worlds through the vector env's own {name}()")

        def one():
            value = getattr(self._single, name)
            return value(*args, **kwargs) if callable(value) else value

        return tuple(self.with_world(i, one) if self._started else one() for i in range(self.num_envs))

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """The single env's attribute `name` for each world (`cfg`, `render_mode`, the spaces)."""
        return tuple(getattr(self._single, name) for _ in range(self.num_envs))

    def set_attr(self, name: str, values: Any) -> None:
        """The worlds share one single env: one value for all of them."""
        if isinstance(values, (list, tuple)):
            if len(values) != self.num_envs or any(v is not values[0] and v != values[0] for v in values):
                raise ValueError(f"the {self.num_envs} worlds share one env: set {name!r} to one value for all")
            values = values[0]
        setattr(self._single, name, values)

    def render(self):
        """One frame per world (`render_mode="rgb_array"`), a tuple as Gymnasium's SyncVectorEnv gives."""
        if self.render_mode is None:
            return None
        return tuple(self.with_world(i, self._single.render) for i in range(self.num_envs))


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
                 phases: list[str] | None = None, phase_ticks: int | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP):
        super().__init__(num_envs, scenario, render_mode, phases, phase_ticks, autoreset_mode)
        self._average = np.zeros(self.num_envs)

    def _reset_world(self, i, seed=None):
        super()._reset_world(i, seed)
        self._average[i] = 0.0

    def _observe(self):
        WORLD_B.observe_worlds(self._worlds, self._params, self._average, self._obs)

    def _step(self, actions, active, rewards, ticks):
        WORLD_B.step_worlds(self._worlds, self._params, actions, active, self._average, self._obs, rewards, ticks)


VECTOR_ENVS = {"a": ForagingAVectorEnv, "b": ColorsBVectorEnv}
