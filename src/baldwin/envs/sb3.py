"""A Stable-Baselines3 `VecEnv` on the vector environments (envs/vector.py): N worlds take their
decisions in one compiled call, where SB3's `DummyVecEnv` steps N single envs one by one in Python.

`NativeVecEnv` follows SB3's VecEnv contract as `DummyVecEnv` does: a world whose life ends in a
step is reset within that step, its last observation in `infos[i]["terminal_observation"]` and
`infos[i]["TimeLimit.truncated"]` True when the life ran to `time.lifetime_ticks` rather than
emptying the battery. With the same seeds and actions it returns, bit for bit, the observations,
rewards, dones and those infos of a `DummyVecEnv` of `DurationDiscount(TrainingSeeds(single env))`
or of plain single envs, in FlattenAction and PhaseObservation too (tests/test_sb3_vec_env.py);
`dummy_vec_env` builds that DummyVecEnv.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from numbers import Integral
from typing import Any

import numpy as np

from baldwin.envs import SB3_MISSING
from baldwin.errors import BaldwinError

try:
    from stable_baselines3.common.vec_env import VecEnv
except ImportError:
    raise BaldwinError(SB3_MISSING) from None

from baldwin.envs import check_reset
from baldwin.envs.vector import FINAL_KEYS, VECTOR_ENVS
from baldwin.envs.wrappers import (VECTOR_FORMS, DurationDiscount, TrainingSeeds, check_gamma, check_integer,
                                   vector_wrapped)


class NativeVecEnv(VecEnv):
    """`n_envs` worlds of one scenario as an SB3 VecEnv, stepped together in one compiled call.

    - `scenario`: a built-in id, a TOML path or a config object (A or B); `phases`, `phase_ticks`:
      another schedule, as the single env takes them.
    - `gamma_per_s`: if given, every step's info has `discount = gamma_per_s ** duration_s`
      (envs.wrappers.DurationDiscount, eq. 1.4), which DurationPPO reads.
    - `later_seeds`: if given, env i's lives after its first are on later_seeds + i + k * n_envs
      (k = 0, 1, ...), as `TrainingSeeds(env, later_seeds + i, n_envs)` has them; if None, each env
      draws them from its own generator, seeded by its last seeded reset, as a Gymnasium env does.
      A life's seed set by `seed(s)` (env i: s + i, what SB3 does when a model is made) is used for
      the next reset and, as TrainingSeeds does, starts the later seeds over.
    - `wrappers`: envs.wrappers.FlattenAction and PhaseObservation (in any order), applied in their
      vector forms (envs.wrappers.VectorFlattenAction, VectorPhaseObservation) at the vector env's
      speed; it then steps as a DummyVecEnv of single envs in those wrappers.

    Infos carry `duration_s` and `ticks` of each decision (and `discount`), and for a life that
    ended `survived`, `fitness`, `mean_energy`; the single env's other keys (`tick`, `battery`,
    `phase`, ..., the `lifetime` record) are not built, `dummy_vec_env` has them. `reset_infos` are
    empty.
    The worlds share one configuration: `get_attr` reads the single env of that configuration
    (`cfg`, `render_mode`, spaces: the unwrapped env's), and `env_method` calls its methods with
    world i's state in place (e.g. `env_method("render", indices=2)`).
    """

    def __init__(self, scenario: Any, n_envs: int = 4, gamma_per_s: float | None = None,
                 later_seeds: int | None = None, render_mode: str | None = None, phases: list[str] | None = None,
                 phase_ticks: int | None = None, wrappers: Sequence[type] = ()):
        from baldwin.config import load_scenario
        from gymnasium.vector import AutoresetMode

        cfg = load_scenario(scenario) if isinstance(scenario, str) else scenario
        kind = getattr(cfg, "scenario", None)
        if kind not in VECTOR_ENVS:
            raise ValueError(f"scenario must be a Scenario A or B id, TOML path or config, got {scenario!r:.60}")
        wrappers = list(wrappers)
        if any(w not in VECTOR_FORMS for w in wrappers):
            names = ", ".join(w.__name__ for w in VECTOR_FORMS)
            raise ValueError(f"NativeVecEnv takes the wrappers {names}, got "
                             f"{[getattr(w, '__name__', repr(w)) for w in wrappers]}: use dummy_vec_env for others")
        self.gamma_per_s = None if gamma_per_s is None else check_gamma(gamma_per_s)
        base = VECTOR_ENVS[kind](n_envs, cfg, render_mode=render_mode, phases=phases, phase_ticks=phase_ticks,
                                 autoreset_mode=AutoresetMode.SAME_STEP)  # SB3 resets a world within the step
        if later_seeds is not None:
            base.set_later_seeds(check_reset(later_seeds, None))
        self.base, self.wrappers = base, wrappers
        self.venv = vector_wrapped(base, wrappers)
        self._template = base._single
        self._actions: np.ndarray | None = None
        super().__init__(base.num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self.cfg = base.cfg
        self.metadata = self._template.metadata

    # ---- SB3's VecEnv
    def reset(self) -> np.ndarray:
        for options in self._options:
            check_reset(None, options or None)  # these envs take no options: refused as the single env does
        obs, _ = self.venv.reset(seed=list(self._seeds))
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
        dtype = self.observation_space.dtype
        for i in np.flatnonzero(dones):  # the vector env reset these worlds in this step (same-step autoreset)
            entry = infos[i]
            entry["terminal_observation"] = info["final_obs"][i].astype(dtype, copy=False)
            for key in FINAL_KEYS:
                entry[key] = info["final_info"][key][i].item()
        # DummyVecEnv keeps rewards in a float32 buffer
        return obs.astype(dtype, copy=False), rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [self.base.with_world(i, self._template.render) for i in range(self.num_envs)]

    def render(self, mode: str | None = None) -> np.ndarray | None:
        """The worlds' frames tiled into one (render_mode="rgb_array"), as SB3's VecEnvs do."""
        return super().render(mode=mode)

    def _get_indices(self, indices) -> list[int]:
        """SB3's indices (None: all, an integer, or integers), each checked to be a world."""
        if indices is None:
            return list(range(self.num_envs))
        chosen = [indices] if isinstance(indices, Integral) or not isinstance(indices, Iterable) else list(indices)
        return [check_integer(i, f"indices (worlds 0-{self.num_envs - 1})", 0, self.num_envs - 1) for i in chosen]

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
        return [self.base.with_world(i, method, *method_args, **method_kwargs) for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices=None) -> list[bool]:
        """True for the wrappers whose behaviour is built in: DurationDiscount (with `gamma_per_s`),
        TrainingSeeds (with `later_seeds`) and those given as `wrappers`."""
        built_in = {DurationDiscount: self.gamma_per_s is not None, TrainingSeeds: self.base.later_seeds is not None,
                    **{w: True for w in self.wrappers}}
        return [built_in.get(wrapper_class, False) for _ in self._get_indices(indices)]


def dummy_vec_env(scenario: Any, n_envs: int = 4, gamma_per_s: float | None = None, later_seeds: int | None = None,
                  wrappers: Sequence[Any] = (), phases: list[str] | None = None, phase_ticks: int | None = None):
    """SB3's DummyVecEnv of `n_envs` single envs that `NativeVecEnv` with the same arguments
    reproduces: each `gym.make` of the world's id (with `phases`, `phase_ticks`), in
    TrainingSeeds(env, later_seeds + i, n_envs) if `later_seeds` is given, in
    DurationDiscount(env, gamma_per_s) if `gamma_per_s` is given, then in `wrappers` (env -> env,
    applied in order; NativeVecEnv takes FlattenAction and PhaseObservation, this any).
    Slower, but its infos are the single env's in full."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    from baldwin.config import load_scenario
    from baldwin.sim.registry import world

    cfg = load_scenario(scenario) if isinstance(scenario, str) else scenario

    def make(i):
        def thunk():
            env = gym.make(world(cfg).env_id, scenario=cfg, phases=phases, phase_ticks=phase_ticks)
            env = TrainingSeeds(env, later_seeds + i, n_envs) if later_seeds is not None else env
            env = DurationDiscount(env, gamma_per_s) if gamma_per_s is not None else env
            for wrap in wrappers:
                env = wrap(env)
            return env
        return thunk

    return DummyVecEnv([make(i) for i in range(n_envs)])
