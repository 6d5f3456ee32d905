"""PPO from Stable-Baselines3 (the optional extra `pip install "baldwin-erl[rl]"`) on the baldwin
envs: a stated budget of decisions, training seeds disjoint from the test seeds, and optionally
duration-aware discounting (eq. 1.4) in the advantage estimate.

`DurationPPO` is SB3's PPO whose rollout buffer discounts each step by the `info["discount"]` of
envs.wrappers.DurationDiscount (gamma per second raised to the decision's duration) instead of one
constant gamma per step: delta_t = r_t + g_t V(s_t+1) - V(s_t), A_t = delta_t + g_t lambda A_t+1.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from baldwin.envs import SB3_MISSING
from baldwin.errors import BaldwinError

TRAIN_SEED_FIRST = 1_000_000
"""Env i's first training life is on seed + i, which SB3 sets when the model is made (VecEnv.seed);
its later ones on 1,000,000 + 10,000 * seed + i + k * n_envs (TrainingSeeds). For seed 0 that is
0-3 first, and at 20,480 decisions over 4 envs no life ends before the budget does."""
N_ENVS = 4


def require_sb3():
    try:
        import stable_baselines3
    except ImportError:
        raise BaldwinError(SB3_MISSING) from None
    return stable_baselines3


def training_env(cfg, n_envs: int = N_ENVS, gamma_per_s: float | None = None, seed: int = 0, wrappers=()):
    """An SB3 VecEnv of n_envs worlds on training seeds (envs.sb3.NativeVecEnv: one compiled step for
    all of them), with DurationDiscount's info["discount"] if `gamma_per_s` is given, in `wrappers`
    (FlattenAction, PhaseObservation). It steps as a DummyVecEnv of TrainingSeeds single envs in
    those wrappers would, bit for bit (tests/test_sb3_vec_env.py)."""
    from baldwin.envs.sb3 import NativeVecEnv

    return NativeVecEnv(cfg, n_envs, gamma_per_s, later_seeds=TRAIN_SEED_FIRST + seed * 10_000, wrappers=wrappers)


def _duration_classes():
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.buffers import RolloutBuffer
    from stable_baselines3.common.callbacks import BaseCallback

    class DurationRolloutBuffer(RolloutBuffer):
        """A rollout buffer with one discount per step and env (eq. 1.4's gamma^dt)."""

        def reset(self):
            super().reset()
            self.discounts = np.full((self.buffer_size, self.n_envs), self.gamma, dtype=np.float32)

        def compute_returns_and_advantage(self, last_values, dones):
            last_values = last_values.clone().cpu().numpy().flatten()
            last_gae_lam = 0
            for step in reversed(range(self.buffer_size)):
                if step == self.buffer_size - 1:
                    next_non_terminal, next_values = 1.0 - dones.astype(np.float32), last_values
                else:
                    next_non_terminal, next_values = 1.0 - self.episode_starts[step + 1], self.values[step + 1]
                g = self.discounts[step]
                delta = self.rewards[step] + g * next_values * next_non_terminal - self.values[step]  # eq. 1.4
                last_gae_lam = delta + g * self.gae_lambda * next_non_terminal * last_gae_lam
                self.advantages[step] = last_gae_lam
            self.returns = self.advantages + self.values

    class RecordDiscounts(BaseCallback):
        """Copies each step's info["discount"] into the buffer row the step is about to fill, and makes
        the bootstrap of a truncated life discount by it: SB3 then adds gamma V(s_end) to that step's
        reward (a constant gamma per step), so this adds (g - gamma) V(s_end) first, g V(s_end) in all."""

        def _on_step(self) -> bool:
            buffer, infos = self.model.rollout_buffer, self.locals["infos"]
            discounts = [info["discount"] for info in infos]
            buffer.discounts[buffer.pos] = discounts
            for i, info in enumerate(infos):
                if self.locals["dones"][i] and info.get("TimeLimit.truncated") and "terminal_observation" in info:
                    end = self.model.policy.obs_to_tensor(info["terminal_observation"])[0]
                    with torch.no_grad():
                        value = self.model.policy.predict_values(end)[0]
                    self.locals["rewards"][i] += (discounts[i] - self.model.gamma) * float(value)  # eq. 1.4
            return True

    class DurationPPO(PPO):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, rollout_buffer_class=DurationRolloutBuffer, **kwargs)

        def learn(self, *args, callback=None, **kwargs):
            callbacks = [RecordDiscounts()] + ([callback] if callback is not None else [])
            return super().learn(*args, callback=callbacks, **kwargs)

    return DurationPPO


@contextmanager
def one_torch_thread():
    """Torch on one thread while PPO trains or acts, restored after. Its small MLP is slower on more
    threads (3.5-5.5 ms a `predict` on 2 busy cores against 0.2-0.5 ms on one), its results change
    in the 4th decimal with the thread count, and a user's own prange kernel (numba's OpenMP layer
    shares torch's OpenMP runtime) would reset torch's count, so the count is set at each entry."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def ppo_settings(decisions: int, n_envs: int) -> dict:
    """PPO's rollout: up to 256 steps per env and update (fewer for a small budget), batches of 64."""
    n_steps = max(8, min(256, decisions // n_envs))
    return {"n_steps": n_steps, "batch_size": min(64, n_steps * n_envs)}


def check_budget(decisions: int, what: str = "an agent's budget") -> None:
    if decisions < 1:
        raise BaldwinError(f"{what} must be at least 1 decision, got {decisions}")


def fit(kind, env, decisions: int, **settings):
    """An SB3 model of class `kind` made and trained on `env` for `decisions` steps, all on one torch
    thread (the initial weights too: their orthogonal init differs in its last bits with the thread
    count): (model, seconds of training)."""
    with one_torch_thread():
        model = kind("MlpPolicy", env, device="cpu", verbose=0, **settings)
        start = time.perf_counter()
        model.learn(total_timesteps=decisions)
        return model, time.perf_counter() - start


def train_ppo(cfg, decisions: int, gamma_per_s: float | None = None, gamma: float = 0.99, seed: int = 0,
              n_envs: int = N_ENVS, out: Path | None = None) -> dict:
    """Train PPO for `decisions` env steps (summed over the n_envs envs). With `gamma_per_s`, DurationPPO
    discounts by gamma_per_s ** duration_s; else SB3's PPO discounts by `gamma` per decision.
    Returns {"model", "decisions", "wall_s", "variant"}; saves the model to `out` if given."""
    require_sb3()
    from stable_baselines3 import PPO

    check_budget(decisions, "the PPO budget")
    env = training_env(cfg, n_envs, gamma_per_s, seed)
    kind = _duration_classes() if gamma_per_s is not None else PPO
    model, wall = fit(kind, env, decisions, gamma=gamma, seed=seed, **ppo_settings(decisions, n_envs))
    if out is not None:
        model.save(str(out))
    variant = f"gamma {gamma_per_s}/s ** duration" if gamma_per_s is not None else f"gamma {gamma}/decision"
    return {"model": model, "decisions": int(model.num_timesteps), "wall_s": wall, "variant": variant}


def policy_of(model):
    """A batched deterministic policy: observations (N, d) -> actions, on one torch thread."""
    def act(obs):
        with one_torch_thread():
            return model.predict(obs, deterministic=True)[0]
    return act


ALGORITHM_NAMES = ("PPO", "A2C", "DQN")
"""The Stable-Baselines3 algorithms that act in these envs' discrete action spaces."""


def algorithm_of(data: dict) -> str:
    """Which algorithm saved a model, from the `data` of its zip: DQN's policy is its own class,
    PPO's and A2C's are both ActorCriticPolicy, and PPO alone saves `clip_range`."""
    module = str(data.get("policy_class", {}).get("__module__", "")) if isinstance(data.get("policy_class"), dict) else ""
    if module == "stable_baselines3.dqn.policies":
        return "DQN"
    if module == "stable_baselines3.common.policies":
        return "PPO" if "clip_range" in data else "A2C"
    raise BaldwinError(f"a model of policy {module or 'unknown'}, not one of {', '.join(ALGORITHM_NAMES)}: load it with "
                       f"its own class and pass the model object")


def load_model(path: Path):
    """A Stable-Baselines3 model file (PPO, A2C or DQN), loaded by the class that saved it."""
    import json
    import zipfile

    sb3 = require_sb3()
    path = Path(path)
    if not path.is_file():
        raise BaldwinError(f"{path}: no such SB3 model file")
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as err:
        raise BaldwinError(f"{path}: not a Stable-Baselines3 model file ({type(err).__name__})") from None
    try:
        name = algorithm_of(data)
    except BaldwinError as err:
        raise BaldwinError(f"{path}: {err}") from None
    try:
        return getattr(sb3, name).load(str(path), device="cpu")
    except Exception as err:
        raise BaldwinError(f"{path}: not a loadable Stable-Baselines3 {name} model ({type(err).__name__})") from None
