"""Standard agents of Stable-Baselines3 (the [rl] extra) on the baldwin envs, for a stated budget of
decisions: PPO, A2C and DQN, optionally with the phase as an oracle observation.

Every agent trains on `n_envs` worlds on the training seeds of envs.ppo (TRAIN_SEED_FIRST: disjoint
from the test protocol's), discounting by a constant 0.99 per decision, with SB3's default
hyperparameters except PPO's rollout (envs.ppo.ppo_settings). DQN needs one discrete action: on Scenario B
it acts through envs.wrappers.FlattenAction. `agent_policy` turns a trained agent into the batched
policy that envs.policies.evaluate_policy plays on the test seeds, the phase appended for an oracle
and a flattened action unflattened, on one torch thread.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from baldwin.errors import BaldwinError
from baldwin.sim.registry import world

ALGORITHMS = ("ppo", "a2c", "dqn")


@dataclass
class Trained:
    model: Any
    algorithm: str
    decisions: int
    wall_s: float
    phase_oracle: bool
    flat_actions: tuple[int, ...] | None
    """The MultiDiscrete shape the agent's one discrete action unflattens to, or None."""


def train_agent(cfg, algorithm: str, decisions: int, seed: int = 0, n_envs: int = 4, phase_oracle: bool = False,
                gamma: float = 0.99) -> Trained:
    """Train `algorithm` (ppo, a2c, dqn) for `decisions` env steps summed over the envs."""
    from baldwin.envs.ppo import check_budget, fit, ppo_settings, require_sb3, training_env

    sb3 = require_sb3()
    if algorithm not in ALGORITHMS:
        raise BaldwinError(f"unknown agent {algorithm!r}: use one of {', '.join(ALGORITHMS)}")
    check_budget(decisions)
    flat = algorithm == "dqn" and bool(world(cfg).target_names)  # DQN takes one Discrete, not two heads
    from baldwin.envs.wrappers import FlattenAction, PhaseObservation

    # the wrappers in their vector forms: the steps of a DummyVecEnv of wrapped single envs, bit for bit
    env = training_env(cfg, n_envs, seed=seed, wrappers=([PhaseObservation] if phase_oracle else [])
                       + ([FlattenAction] if flat else []))
    extra = ppo_settings(decisions, n_envs) if algorithm == "ppo" else {}
    kind = {"ppo": sb3.PPO, "a2c": sb3.A2C, "dqn": sb3.DQN}[algorithm]
    model, wall = fit(kind, env, decisions, gamma=gamma, seed=seed, **extra)
    shape = tuple(int(n) for n in env.base.single_action_space.nvec) if flat else None
    return Trained(model, algorithm, int(model.num_timesteps), wall, phase_oracle, shape)


def agent_policy(trained: Trained, cfg):
    """The batched deterministic policy of a trained agent, as evaluate_policy calls it:
    (observations (N, d), phases (N,)) -> actions, on one torch thread, the phase appended for an
    oracle and a flattened action unflattened (envs.policies.model_policy)."""
    from baldwin.envs.policies import model_policy

    return model_policy(trained.model, cfg)
