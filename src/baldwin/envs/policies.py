"""Any Gymnasium policy on the test protocol's seeds, scored as the kernels score a lifetime.

`evaluate_policy(scenario, policy, seeds)` lives one life per seed in the vector env (envs/vector.py:
world i on seeds[i], the same arena as a kernel lifetime on that seed) until every life has ended,
and returns a PopulationResult (survival, fitness of eqs. 2.1-2.4, mean energy, per-phase counts).
`scenario` is a built-in id, a TOML path or a config. `policy` is what a user has:
- a callable obs -> action, or with `batched=True` observations (N, d) -> actions;
- a Stable-Baselines3 model object (PPO, A2C, DQN, ...), acting deterministically;
- the path of a saved model's zip, loaded by the class that saved it (envs.ppo.load_model).
A model trained in FlattenAction (B's action as one Discrete, as DQN needs) has its actions
unflattened, one trained in PhaseObservation (the oracle) is given the phase: each is told apart by
its spaces. `protocol_scores` is the same function under a name that does not shadow SB3's own
`evaluate_policy`. `tests_csv_text` / `write_policy_tests` give tests.csv rows (protocol.py's
format, the policy's name as the cohort, trial 1).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Callable

import numpy as np

from baldwin.envs.episode import concatenate, raw_outputs
from baldwin.errors import BaldwinError, brief
from baldwin.store.files import write_atomically
from baldwin.experiments.protocol import tests_csv_text
from baldwin.sim.registry import world
from baldwin.simulate import PopulationResult, check_seed, population_result


def scenario_of(scenario):
    """A config from a built-in id, a TOML path or a config of either world kind."""
    from baldwin.config import load_scenario

    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(os.fspath(scenario))
    if getattr(scenario, "scenario", None) not in ("a", "b"):
        raise BaldwinError(f"scenario must be a built-in id (e.g. 'a'), a TOML path or a scenario config, "
                           f"got {brief(repr(scenario))}")
    return scenario


def is_sb3_model(policy) -> bool:
    if "stable_baselines3" not in sys.modules:  # no model without it
        return False
    from stable_baselines3.common.base_class import BaseAlgorithm

    return isinstance(policy, BaseAlgorithm)


def model_policy(model, cfg) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """An SB3 model as a batched deterministic policy (observations, phases) -> actions on the
    scenario's spaces: a FlattenAction model's actions unflattened, a PhaseObservation model given
    the phase; a model of other spaces refused."""
    from gymnasium import spaces

    from baldwin.envs.ppo import policy_of
    from baldwin.envs.vector import VECTOR_ENVS
    from baldwin.envs.wrappers import phase_one_hot, unflatten

    single = VECTOR_ENVS[cfg.scenario].single_env_class(cfg)
    obs_shape, action_space = single.observation_space.shape, single.action_space
    oracle = model.observation_space.shape == (obs_shape[0] + len(cfg.envs),)
    shape = tuple(int(n) for n in action_space.nvec) if isinstance(action_space, spaces.MultiDiscrete) else None
    flat = shape is not None and model.action_space == spaces.Discrete(int(np.prod(shape)))
    if not ((model.observation_space.shape == obs_shape or oracle) and (model.action_space == action_space or flat)):
        raise BaldwinError(f"the {type(model).__name__} model's spaces ({model.observation_space.shape}, "
                           f"{model.action_space}) are not Scenario {cfg.scenario.upper()}'s ({obs_shape}, "
                           f"{action_space}), nor them in PhaseObservation or FlattenAction")
    predict = policy_of(model)

    def act(obs, phases):
        actions = predict(np.concatenate([obs, phase_one_hot(cfg, phases)], axis=1) if oracle else obs)
        return unflatten(np.asarray(actions), shape) if flat else actions

    return act


def acting(policy, cfg, batched: bool = False, with_phases: bool = False) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """Any policy evaluate_policy takes as (observations (N, d), phases (N,)) -> actions."""
    if isinstance(policy, (str, os.PathLike)):
        from baldwin.envs.ppo import load_model

        return model_policy(load_model(Path(policy)), cfg)
    if is_sb3_model(policy):
        return model_policy(policy, cfg)
    if not callable(policy):
        raise BaldwinError(f"policy must be a callable, a Stable-Baselines3 model or the path of a saved model, "
                           f"got {brief(type(policy).__name__)}")
    if with_phases:
        return policy
    if batched:
        return lambda obs, phases: policy(obs)
    return lambda obs, phases: np.array([policy(o) for o in obs])


def checked_seeds(seeds) -> list[int]:
    if isinstance(seeds, (str, bytes)) or not isinstance(seeds, Iterable):
        raise BaldwinError(f"seeds must be integers (e.g. range(1000, 1030)), got {brief(repr(seeds))}")
    seeds = [check_seed(s) for s in seeds]
    if not seeds:
        raise BaldwinError("seeds must hold at least one seed")
    return seeds


def evaluate_policy(scenario, policy, seeds, batched: bool = False, with_phases: bool = False) -> PopulationResult:
    """One life per seed (module docstring). `with_phases`: a batched callable of (observations,
    each world's phase index) -> actions, for an oracle that is told the phase (envs.agents)."""
    import gymnasium as gym

    cfg = scenario_of(scenario)
    seeds = checked_seeds(seeds)
    act = acting(policy, cfg, batched, with_phases)
    venv = gym.make_vec(world(cfg).env_id, num_envs=len(seeds), vectorization_mode="vector_entry_point", scenario=cfg)
    obs, _ = venv.reset(seed=seeds)
    outputs: list = [None] * len(seeds)
    while any(o is None for o in outputs):
        chosen = np.asarray(act(obs, venv.unwrapped.phases()))
        if chosen.dtype.kind not in "iu" or chosen.size != int(np.prod(venv.action_space.shape)):
            raise BaldwinError(f"the policy must return {venv.action_space.shape} integer actions for "
                               f"{len(seeds)} observations, got {brief(repr(chosen))}")
        obs, _, terminated, truncated, _ = venv.step(chosen.astype(np.int64).reshape(venv.action_space.shape))
        for i in np.flatnonzero(terminated | truncated):
            if outputs[i] is None:  # its first life, before the next step resets the world
                outputs[i] = raw_outputs(cfg, venv.unwrapped._worlds[i])
    return population_result(cfg, *concatenate(outputs))


protocol_scores = evaluate_policy


def policy_tests_text(cfg, results: dict[str, tuple[list[int], PopulationResult]]) -> str:
    """tests.csv text of several policies: name -> (seeds, result)."""
    keys, parts = [], []
    for name, (seeds, result) in results.items():
        keys += [(0, name, seed) for seed in seeds]
        parts.append(result)
    extra = {k: np.concatenate([r.extra[k] for r in parts]) for k in parts[0].extra}
    rows = PopulationResult(parts[0].scenario, parts[0].phases, parts[0].count_names,
                            *(np.concatenate([getattr(r, f) for r in parts]) for f in
                              ("ticks", "survived", "non_finite", "mean_energy", "fitness", "counts")),
                            extra=world(cfg).extra.pack(extra, len(keys)))  # packed, as the store gives them
    return tests_csv_text(cfg, keys, rows)


def write_policy_tests(cfg, results: dict[str, tuple[list[int], PopulationResult]], path: Path) -> Path:
    return write_atomically(Path(path), policy_tests_text(cfg, results))


def ppo_baseline(cfg, seeds, budget: int | None, model_file: Path | None, gamma_per_s: float | None = None,
                 save: Path | None = None) -> tuple[str, dict, PopulationResult]:
    """PPO trained for `budget` decisions (or loaded from `model_file`), tested on `seeds`:
    (its name in the baselines, what it is: budget and wall time or the file, its results)."""
    from baldwin.envs.ppo import N_ENVS, TRAIN_SEED_FIRST, load_model, train_ppo

    if (gamma_per_s is not None or save is not None) and budget is None:
        raise BaldwinError("--ppo-gamma-per-s and --ppo-save go with --ppo-budget")
    if (budget is None) == (model_file is None):
        raise BaldwinError("give --ppo-budget (train) or --ppo-model (a trained model), not both")
    if budget is not None:
        trained = train_ppo(cfg, budget, gamma_per_s=gamma_per_s, out=save)
        model, name = trained["model"], f"ppo ({trained['decisions']:,} decisions)"
        info = {"decisions": trained["decisions"], "wall_s": trained["wall_s"], "discount": trained["variant"],
                "training_seeds": f"0-{N_ENVS - 1} (each env's first life), then {TRAIN_SEED_FIRST:,} on"}
    else:
        model = load_model(model_file)
        name, info = f"{type(model).__name__.lower()} ({Path(model_file).name})", {"model": str(model_file)}
    return name, info, evaluate_policy(cfg, model, seeds)
