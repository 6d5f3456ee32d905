"""A Stable-Baselines3 `VecEnv` on the vector environments (envs/vector.py): N worlds take their
decisions in one compiled call, where SB3's `DummyVecEnv` steps N single envs one by one in Python.

`NativeVecEnv` follows SB3's VecEnv contract as `DummyVecEnv` does: a world whose life ends in a
step is reset within that step, its last observation in `infos[i]["terminal_observation"]` and
`infos[i]["TimeLimit.truncated"]` True when the life ran to `time.lifetime_ticks` rather than
emptying the battery. With the same seeds and actions it returns, bit for bit, the observations,
rewards, dones and those infos of a `DummyVecEnv` of `DurationDiscount(TrainingSeeds(single env))`
or of plain single envs (tests/test_sb3_vec_env.py); `dummy_vec_env` builds that DummyVecEnv.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from baldwin.envs import SB3_MISSING
from baldwin.errors import BaldwinError

try:
    from stable_baselines3.common.vec_env import VecEnv
except ImportError:
    raise BaldwinError(SB3_MISSING) from None

from baldwin.envs import check_reset
from baldwin.envs.vector import FINAL_KEYS, VECTOR_ENVS
from baldwin.envs.wrappers import DurationDiscount, TrainingSeeds
from baldwin.simulate import MAX_SEED


class NativeVecEnv(VecEnv):
    """`n_envs` worlds of one scenario as an SB3 VecEnv, stepped together in one compiled call.

    - `scenario`: a built-in id, a TOML path or a config object (A or B).
    - `gamma_per_s`: if given, every step's info has `discount = gamma_per_s ** duration_s`
      (envs.wrappers.DurationDiscount, eq. 1.4), which DurationPPO reads.
    - `later_seeds`: if given, env i's lives after its first are on later_seeds + i + k * n_envs
      (k = 0, 1, ...), as `TrainingSeeds(env, later_seeds + i, n_envs)` has them; if None, each env
      draws them from its own generator, seeded by its last seeded reset, as a Gymnasium env does.
      A life's seed set by `seed(s)` (env i: s + i, what SB3 does when a model is made) or a reset
      is used once, for the next reset, and leaves the sequence where it was.

    Infos carry `duration_s` and `ticks` of each decision (and `discount`), and for a life that
    ended `survived`, `fitness`, `mean_energy`; the single env's other keys (`tick`, `battery`,
    `phase`, ..., the `lifetime` record) are not built, `dummy_vec_env` has them. `reset_infos` are
    empty.
    The worlds share one configuration: `get_attr` reads the single env of that configuration
    (`cfg`, `render_mode`, spaces), and `env_method` calls its methods with world i's state in
    place (e.g. `env_method("render", indices=2)`).
    """

    def __init__(self, scenario: Any, n_envs: int = 4, gamma_per_s: float | None = None,
                 later_seeds: int | None = None, render_mode: str | None = None):
        from baldwin.config import load_scenario

        cfg = load_scenario(scenario) if isinstance(scenario, str) else scenario
        kind = getattr(cfg, "scenario", None)
        if kind not in VECTOR_ENVS:
            raise ValueError(f"scenario must be a Scenario A or B id, TOML path or config, got {scenario!r:.60}")
        self.venv = VECTOR_ENVS[kind](n_envs, cfg, render_mode=render_mode)
        self._template = self.venv._single
        if gamma_per_s is not None and not (isinstance(gamma_per_s, (int, float)) and 0.0 <= gamma_per_s <= 1.0):
            raise ValueError(f"gamma must be a number in [0, 1] (per second), got {gamma_per_s!r:.60}")
        self.gamma_per_s = None if gamma_per_s is None else float(gamma_per_s)
        if later_seeds is not None:
            later_seeds = check_reset(later_seeds, None)
        n = self.venv.num_envs
        self._next_seeds = None if later_seeds is None else [later_seeds + i for i in range(n)]
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._actions: np.ndarray | None = None
        super().__init__(n, self.venv.single_observation_space, self.venv.single_action_space)
        self.cfg = self.venv.cfg
        self.metadata = self._template.metadata

    # ---- seeds of the lives
    def _life_seed(self, i: int, seed: int | None) -> int:
        """The simulation seed of env i's next life: `seed` if given, else the next of its sequence."""
        if seed is not None:
            seed = check_reset(seed, None)
            self._rngs[i] = seeding.np_random(seed)[0]  # Gymnasium's Env.reset(seed=) seeds the env's generator
            return seed
        if self._next_seeds is not None:
            seed, self._next_seeds[i] = self._next_seeds[i], self._next_seeds[i] + self.num_envs
            return seed
        if self._rngs[i] is None:
            self._rngs[i] = seeding.np_random()[0]
        return int(self._rngs[i].integers(0, MAX_SEED))

    # ---- SB3's VecEnv
    def reset(self) -> np.ndarray:
        for options in self._options:
            check_reset(None, options or None)  # these envs take no options: refused as the single env does
        seeds = [self._life_seed(i, s) for i, s in enumerate(self._seeds)]
        obs, _ = self.venv.reset(seed=seeds)
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs.astype(self.observation_space.dtype, copy=False)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("call step_async() before step_wait()")
        actions, self._actions = self._actions, None
        obs, rewards, terminated, truncated, info = self.venv.step(actions)
        dones = terminated | truncated
        durations = info["duration_s"].tolist()
        ticks = info["ticks"].tolist()
        cut = (truncated & ~terminated).tolist()
        infos = [{"duration_s": d, "ticks": t, "TimeLimit.truncated": c} for d, t, c in zip(durations, ticks, cut)]
        if self.gamma_per_s is not None:
            for entry, d in zip(infos, durations):
                entry["discount"] = math.pow(self.gamma_per_s, d)  # as DurationDiscount computes it, bit for bit
        ended = np.flatnonzero(dones)
        if len(ended):
            for i in ended:
                entry = infos[i]
                entry["terminal_observation"] = obs[i].copy()
                for key in FINAL_KEYS:
                    entry[key] = info[key][i].item()
                # SB3 wants the new life's first observation now, the vector env gives it a step later
                self.venv._reset_world(int(i), self._life_seed(int(i), None))
            self.venv._needs_reset[ended] = False
            self.venv._observe()
            obs = self.venv._obs.copy()
        # DummyVecEnv keeps rewards in a float32 buffer
        return obs.astype(self.observation_space.dtype, copy=False), rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [self._with_world(i, self._template.render) for i in range(self.num_envs)]

    def render(self, mode: str | None = None) -> np.ndarray | None:
        """The worlds' frames tiled into one (render_mode="rgb_array"), as SB3's VecEnvs do."""
        return super().render(mode=mode)

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        value = getattr(self._template, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        if sorted(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(f"the {self.num_envs} worlds share one env: set {attr_name!r} for all of them")
        setattr(self._template, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        if method_name in ("step", "reset", "close"):
            raise ValueError(f"{method_name} the worlds through the VecEnv's own {method_name}()")
        method = getattr(self._template, method_name)
        return [self._with_world(i, method, *method_args, **method_kwargs) for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices=None) -> list[bool]:
        """True for the wrappers whose behaviour is built in: DurationDiscount (with `gamma_per_s`)
        and TrainingSeeds (with `later_seeds`)."""
        built_in = {DurationDiscount: self.gamma_per_s is not None, TrainingSeeds: self._next_seeds is not None}
        return [built_in.get(wrapper_class, False) for _ in self._get_indices(indices)]

    def _with_world(self, i: int, method, *args, **kwargs):
        """Call a method of the single env with world i's record (and in B its reward average) in place."""
        self._template._worlds = self.venv._worlds[i : i + 1]
        if hasattr(self.venv, "_average"):
            self._template._average = float(self.venv._average[i])
        return method(*args, **kwargs)


def dummy_vec_env(scenario: Any, n_envs: int = 4, gamma_per_s: float | None = None, later_seeds: int | None = None,
                  wrappers: Sequence[Any] = ()):
    """SB3's DummyVecEnv of `n_envs` single envs that `NativeVecEnv` with the same arguments
    reproduces: each `gym.make` of the world's id, in TrainingSeeds(env, later_seeds + i, n_envs)
    if `later_seeds` is given, in DurationDiscount(env, gamma_per_s) if `gamma_per_s` is given.
    Slower, but its infos are the single env's in full, and `wrappers` (env -> env, applied in
    order, e.g. envs.wrappers.FlattenAction) can change its spaces."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    from baldwin.config import load_scenario
    from baldwin.sim.registry import world

    cfg = load_scenario(scenario) if isinstance(scenario, str) else scenario

    def make(i):
        def thunk():
            env = gym.make(world(cfg).env_id, scenario=cfg)
            env = TrainingSeeds(env, later_seeds + i, n_envs) if later_seeds is not None else env
            env = DurationDiscount(env, gamma_per_s) if gamma_per_s is not None else env
            for wrap in wrappers:
                env = wrap(env)
            return env
        return thunk

    return DummyVecEnv([make(i) for i in range(n_envs)])
